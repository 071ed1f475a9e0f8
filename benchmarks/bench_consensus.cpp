// The sample-consensus engine with the plane model: the residual kernel's
// throughput beside this machine's measured limits, and full fits per
// estimator across N and inlier shares.
#include "frames.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/models/plane.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <vector>

using namespace shapesac;

namespace {

const bench::Frame& frame(std::size_t n, double share) {
    static std::map<std::pair<std::size_t, int>, std::unique_ptr<bench::Frame>> cache;
    auto& slot = cache[{n, int(share * 100)}];
    if (!slot) slot = std::make_unique<bench::Frame>(bench::make_frame(n, share));
    return *slot;
}

// ---- machine limits --------------------------------------------------------

/// Streaming read bandwidth: sum a 64 MiB float array (well beyond L2).
void BM_MemoryReadBandwidth(benchmark::State& state) {
    std::vector<float> data(std::size_t(16) << 20, 1.0f);
    for (auto _ : state) {
        const Eigen::Map<const Eigen::ArrayXf> a(data.data(), Eigen::Index(data.size()));
        benchmark::DoNotOptimize(a.sum());
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(data.size() * sizeof(float)));
}
BENCHMARK(BM_MemoryReadBandwidth)->Unit(benchmark::kMillisecond);

/// Peak single-precision multiply-add rate: 8 independent Eigen packets.
void BM_FmaThroughput(benchmark::State& state) {
    using Packet = Eigen::Array<float, 64, 1>;
    Packet a = Packet::Constant(1.0001f), b = Packet::Constant(0.9999f), acc = Packet::Zero();
    const int reps = 1 << 14;
    for (auto _ : state) {
        for (int i = 0; i < reps; ++i) acc = acc * b + a;
        benchmark::DoNotOptimize(acc);
    }
    state.counters["flops"] = benchmark::Counter(double(state.iterations()) * reps * 64 * 2, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FmaThroughput);

// ---- the residual kernel -----------------------------------------------------

/// RANSAC's fused kernel (count within threshold), point-evaluations per second.
void BM_PlaneCountKernel(benchmark::State& state) {
    const auto& f = frame(std::size_t(state.range(0)), 0.5);
    const auto view = f.cloud.view();
    const Plane<float> p = f.dominant.cast<float>();
    for (auto _ : state) {
        std::size_t total = 0;
        for (Index b = 0; b < view.size(); b += 2048) total += p.count_within(view, b, std::min<Index>(2048, view.size() - b), 0.02f);
        benchmark::DoNotOptimize(total);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * state.range(0));
    state.SetBytesProcessed(std::int64_t(state.iterations()) * state.range(0) * 12);
}
BENCHMARK(BM_PlaneCountKernel)->RangeMultiplier(10)->Range(1000, 1000000);

/// The buffered residual kernel (|n.p + d| into a block), as MLESAC and LMedS use it.
void BM_PlaneResidualKernel(benchmark::State& state) {
    const auto& f = frame(std::size_t(state.range(0)), 0.5);
    const auto view = f.cloud.view();
    const Plane<float> p = f.dominant.cast<float>();
    std::vector<float> block(2048);
    for (auto _ : state) {
        for (Index b = 0; b < view.size(); b += 2048) p.residuals(view, b, std::min<Index>(2048, view.size() - b), block.data());
        benchmark::DoNotOptimize(block.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * state.range(0));
}
BENCHMARK(BM_PlaneResidualKernel)->RangeMultiplier(10)->Range(1000, 1000000);

// ---- full fits ------------------------------------------------------------

template <Estimator E>
void BM_FitPlane(benchmark::State& state) {
    const double share = double(state.range(1)) / 100.0;
    const auto& f = frame(std::size_t(state.range(0)), share);
    const ConsensusOptions options{0.02, 0.99};
    std::size_t inliers = 0, iterations = 0;
    std::uint64_t seed = 0;
    for (auto _ : state) {
        const auto r = fit_with<Plane<float>>(E, f.cloud, options, ++seed, NoConstraint{}, EstimatorInputs{&f.quality});
        inliers = r.inlier_count();
        iterations = r.iterations;
        benchmark::DoNotOptimize(r.model);
    }
    state.counters["inliers"] = double(inliers);
    state.counters["iterations"] = double(iterations);
}

void fit_args(benchmark::internal::Benchmark* b) {
    for (const int n : {1000, 10000, 100000, 1000000})
        for (const int share : {20, 50, 80}) b->Args({n, share});
    b->Unit(benchmark::kMillisecond);
}
void lmeds_args(benchmark::internal::Benchmark* b) {
    for (const int n : {1000, 10000, 100000, 1000000})
        for (const int share : {60, 80}) b->Args({n, share});  // LMedS breaks down below 50 %
    b->Unit(benchmark::kMillisecond);
}

BENCHMARK_TEMPLATE(BM_FitPlane, Estimator::Ransac)->Apply(fit_args);
BENCHMARK_TEMPLATE(BM_FitPlane, Estimator::Msac)->Apply(fit_args);
BENCHMARK_TEMPLATE(BM_FitPlane, Estimator::Mlesac)->Apply(fit_args);
BENCHMARK_TEMPLATE(BM_FitPlane, Estimator::Lmeds)->Apply(lmeds_args);
BENCHMARK_TEMPLATE(BM_FitPlane, Estimator::Prosac)->Apply(fit_args);

/// The final refit's streamed moments (Plane::inlier_moments) over a 1M-point
/// frame in the engine's 2048-point blocks, merged in order: one of the passes
/// of every plane fit (items: points).
void BM_PlaneInlierMoments1M(benchmark::State& state) {
    const auto& f = frame(1000000, 0.5);
    const auto view = f.cloud.view();
    const Plane<float> plane = f.dominant.cast<float>();
    constexpr Index kBlock = 2048;
    std::size_t inside = 0;
    for (auto _ : state) {
        Plane<float>::InlierMoments total;
        for (Index b = 0; b < view.size(); b += kBlock) total.merge(plane.inlier_moments(view, b, std::min(kBlock, view.size() - b), 0.02f));
        inside = total.count;
        benchmark::DoNotOptimize(total.scatter);
    }
    state.counters["inliers"] = double(inside);
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(view.size()));
}
BENCHMARK(BM_PlaneInlierMoments1M)->Unit(benchmark::kMillisecond);

/// The target row: the dominant plane of a 300k-point frame, 2 cm, p = 0.99.
template <Estimator E>
void BM_DominantPlane300k(benchmark::State& state) {
    const auto& f = frame(300000, 0.5);
    const ConsensusOptions options{0.02, 0.99};
    std::size_t inliers = 0;
    std::uint64_t seed = 0;
    for (auto _ : state) {
        const auto r = fit_with<Plane<float>>(E, f.cloud, options, ++seed, NoConstraint{}, EstimatorInputs{&f.quality});
        inliers = r.inlier_count();
        benchmark::DoNotOptimize(r.model);
    }
    state.counters["inliers"] = double(inliers);
}
BENCHMARK_TEMPLATE(BM_DominantPlane300k, Estimator::Ransac)->Unit(benchmark::kMillisecond);

double process_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

/// The thread-scaling pair: the whole RANSAC fit of a 1M-point frame (50 % on
/// the dominant plane) with options.threads = 1 and 2, wall time (UseRealTime)
/// in the same run. One estimator serves all iterations, so its pool is
/// started once, as in a per-frame loop. cpu_ms: CPU time of all threads per fit.
void BM_FitPlane1MThreads(benchmark::State& state) {
    const auto& f = frame(1000000, 0.5);
    ConsensusOptions options{0.02, 0.99};
    options.threads = unsigned(state.range(0));
    const Ransac<Plane<float>> ransac(options);
    std::uint64_t seed = 0;
    std::size_t inliers = 0;
    double cpu = 0.0;
    for (auto _ : state) {
        const double c0 = process_cpu_ms();
        const auto r = ransac.fit(f.cloud, ++seed);
        cpu += process_cpu_ms() - c0;
        inliers = r.inlier_count();
        benchmark::DoNotOptimize(r.model);
    }
    state.counters["cpu_ms"] = cpu / double(std::max<benchmark::IterationCount>(state.iterations(), 1));
    state.counters["inliers"] = double(inliers);
}
BENCHMARK(BM_FitPlane1MThreads)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

/// The same pair fit by fit: each iteration runs the 1-thread and the 2-thread
/// fit back to back (alternating which goes first) on the same seed, and the
/// row reports the median wall time of each and their ratio. This VM's memory
/// speed moves by up to 2x between minutes, so two rows measured a second
/// apart can disagree by more than the speed-up itself; paired fits share the
/// machine's state. The row's own time is that of the pair.
void BM_FitPlane1MThreadsPaired(benchmark::State& state) {
    const auto& f = frame(1000000, 0.5);
    ConsensusOptions one_thread{0.02, 0.99};
    ConsensusOptions two_threads = one_thread;
    two_threads.threads = 2;
    const Ransac<Plane<float>> serial(one_thread), parallel(two_threads);
    std::vector<double> t1, t2;
    std::uint64_t seed = 0;
    const auto timed = [&](const Ransac<Plane<float>>& estimator, std::vector<double>& into) {
        const auto start = std::chrono::steady_clock::now();
        const auto r = estimator.fit(f.cloud, seed);
        into.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        benchmark::DoNotOptimize(r.model);
    };
    for (auto _ : state) {
        ++seed;
        if (seed % 2) {
            timed(serial, t1);
            timed(parallel, t2);
        } else {
            timed(parallel, t2);
            timed(serial, t1);
        }
    }
    const auto median = [](std::vector<double> v) {
        if (v.empty()) return 0.0;
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    const double m1 = median(t1), m2 = median(t2);
    state.counters["one_thread_ms"] = m1;
    state.counters["two_threads_ms"] = m2;
    state.counters["speedup"] = m2 > 0 ? m1 / m2 : 0.0;
}
BENCHMARK(BM_FitPlane1MThreadsPaired)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_TEMPLATE(BM_DominantPlane300k, Estimator::Msac)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_DominantPlane300k, Estimator::Prosac)->Unit(benchmark::kMillisecond);

}  // namespace
