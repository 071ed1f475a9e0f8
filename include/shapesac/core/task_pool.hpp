// shapesac/core/task_pool.hpp — a tiny fork-join pool, kept for many calls.
//
// The calling thread works too, so TaskPool(1) starts no thread at all. Work
// items are claimed through an atomic counter; what an item computes must not
// depend on which thread ran it (the engines reduce results in item order).
//
// A pool outlives the fits that use it (an estimator keeps one, or the caller
// passes one in ConsensusOptions::pool), so a fit does not pay for starting
// threads. It may be shared: a parallel_for that finds the pool busy (another
// thread's fit, or a job calling back into its own pool) runs its items on the
// calling thread alone, which gives the same result by the rule above.
//
// Hand-over: a fit calls parallel_for a few times in quick succession (a
// batch's scoring, then the refit's moments, score and inlier list), so each
// side first spins for a short while (kSpinBudget) on an atomic before it
// sleeps on the condition variable, and prepare() wakes the workers early so
// that they spin while the caller finishes a serial stretch. A futex sleep and
// wake-up can cost tens of microseconds each on a virtual machine, several per
// fit, a large share of a fit of a few milliseconds (BM_FitPlane1MThreadsPaired
// compares one and two threads). Spinning is bounded, so an idle pool sleeps
// within the budget.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace shapesac {

class TaskPool {
public:
    explicit TaskPool(unsigned threads) : threads_(threads == 0 ? 1 : threads) {
        for (unsigned w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
    }
    TaskPool(const TaskPool&) = delete;
    TaskPool& operator=(const TaskPool&) = delete;
    ~TaskPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stopping_.store(true);
        }
        wake_.notify_all();
        for (auto& t : workers_) t.join();
    }

    unsigned size() const noexcept { return threads_; }

    /// Runs job(item, worker) for item in [0, count); returns when all are done.
    /// The first exception thrown by a job is rethrown here.
    void parallel_for(std::size_t count, const std::function<void(std::size_t, unsigned)>& job) {
        if (count == 0) return;
        std::unique_lock<std::mutex> busy(busy_, std::defer_lock);
        if (threads_ == 1 || count == 1 || !busy.try_lock()) {
            for (std::size_t i = 0; i < count; ++i) job(i, 0);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &job;
            count_ = count;
            next_.store(0);
            pending_.store(threads_ - 1);
            error_ = nullptr;
            generation_.fetch_add(1, std::memory_order_release);  // publishes the job to spinning workers
        }
        wake_.notify_all();
        run_items(0);
        if (!spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
            std::unique_lock<std::mutex> lock(mutex_);
            done_.wait(lock, [this] { return pending_.load() == 0; });
        }
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = nullptr;
        if (error_) std::rethrow_exception(error_);
    }

    /// Wakes the workers to spin for kSpinBudget, waiting for a job: a caller
    /// that will call parallel_for after a short serial stretch (a fit's
    /// sampling) calls this first, so the workers' wake-up overlaps it.
    void prepare() {
        if (threads_ == 1) return;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            nudges_.fetch_add(1, std::memory_order_relaxed);
        }
        wake_.notify_all();
    }

    /// How long each side of a hand-over spins before it sleeps.
    static constexpr std::chrono::microseconds kSpinBudget{50};

private:
    void run_items(unsigned worker) {
        for (;;) {
            const std::size_t i = next_.fetch_add(1);
            if (i >= count_) return;
            try {
                (*job_)(i, worker);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!error_) error_ = std::current_exception();
            }
        }
    }

    /// Spins until ready() or kSpinBudget has passed; returns ready().
    template <class Ready>
    static bool spin_until(Ready ready) {
        const auto until = std::chrono::steady_clock::now() + kSpinBudget;
        for (;;) {
            for (int k = 0; k < 64; ++k) {
                if (ready()) return true;
#if defined(__x86_64__) || defined(__i386__)
                __builtin_ia32_pause();  // a polite spin: yields the core's resources to its sibling
#endif
            }
            if (std::chrono::steady_clock::now() >= until) return ready();
        }
    }

    void worker_loop(unsigned worker) {
        std::size_t seen = 0, nudged = 0;
        for (;;) {
            const auto woken = [&] { return stopping_.load() || generation_.load(std::memory_order_acquire) != seen; };
            // Asleep, a nudge (prepare()) sends the worker back to spinning.
            while (!spin_until(woken)) {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return woken() || nudges_.load(std::memory_order_relaxed) != nudged; });
                nudged = nudges_.load(std::memory_order_relaxed);
                if (woken()) break;
            }
            if (stopping_.load()) return;
            seen = generation_.load(std::memory_order_acquire);
            run_items(worker);
            {
                std::lock_guard<std::mutex> lock(mutex_);
                pending_.fetch_sub(1, std::memory_order_release);
            }
            done_.notify_one();
        }
    }

    unsigned threads_;
    std::vector<std::thread> workers_;
    std::mutex busy_;  ///< held by the one parallel_for the workers serve
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(std::size_t, unsigned)>* job_ = nullptr;
    std::size_t count_ = 0;
    std::atomic<std::size_t> next_{0};
    std::atomic<unsigned> pending_{0};
    std::atomic<std::size_t> generation_{0};
    std::atomic<std::size_t> nudges_{0};  ///< prepare() calls
    std::atomic<bool> stopping_{false};
    std::exception_ptr error_;
};

/// A pool an object keeps for its calls, started on first use and restarted
/// when the wanted size changes. Copies start empty (a pool is not shared by
/// accident); get() is thread-safe.
class PoolSlot {
public:
    PoolSlot() = default;
    PoolSlot(const PoolSlot&) {}
    PoolSlot& operator=(const PoolSlot&) { return *this; }

    /// The pool of `threads` threads, or nothing for one thread.
    std::shared_ptr<TaskPool> get(unsigned threads) const {
        if (threads <= 1) return nullptr;
        std::lock_guard<std::mutex> lock(mutex_);
        if (!pool_ || pool_->size() != threads) pool_ = std::make_shared<TaskPool>(threads);
        return pool_;
    }

private:
    mutable std::mutex mutex_;
    mutable std::shared_ptr<TaskPool> pool_;
};

}  // namespace shapesac
