// shapesac/core/task_pool.hpp — a tiny fork-join pool for one estimator call.
//
// The calling thread works too, so TaskPool(1) starts no thread at all. Work
// items are claimed through an atomic counter; what an item computes must not
// depend on which thread ran it (the engines reduce results in item order).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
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
            stopping_ = true;
        }
        wake_.notify_all();
        for (auto& t : workers_) t.join();
    }

    unsigned size() const noexcept { return threads_; }

    /// Runs job(item, worker) for item in [0, count); returns when all are done.
    /// The first exception thrown by a job is rethrown here.
    void parallel_for(std::size_t count, const std::function<void(std::size_t, unsigned)>& job) {
        if (count == 0) return;
        if (threads_ == 1) {
            for (std::size_t i = 0; i < count; ++i) job(i, 0);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &job;
            count_ = count;
            next_.store(0);
            pending_ = threads_ - 1;
            error_ = nullptr;
            ++generation_;
        }
        wake_.notify_all();
        run_items(0);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return pending_ == 0; });
        job_ = nullptr;
        if (error_) std::rethrow_exception(error_);
    }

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

    void worker_loop(unsigned worker) {
        std::size_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
                if (stopping_) return;
                seen = generation_;
            }
            run_items(worker);
            {
                std::lock_guard<std::mutex> lock(mutex_);
                --pending_;
            }
            done_.notify_one();
        }
    }

    unsigned threads_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(std::size_t, unsigned)>* job_ = nullptr;
    std::size_t count_ = 0;
    std::atomic<std::size_t> next_{0};
    unsigned pending_ = 0;
    std::size_t generation_ = 0;
    bool stopping_ = false;
    std::exception_ptr error_;
};

}  // namespace shapesac
