// The roofline of the plane residual kernel on this machine.
//
// Williams, Waterman & Patterson's roofline: a kernel's rate is bounded by
// min(peak compute, bandwidth x arithmetic intensity). The kernel
// (Plane::count_within) reads 12 bytes per point (x, y, z floats, one column
// each) and does 3 multiply-adds (6 flops), an absolute value, a compare and a
// count: 0.5 flop/byte, far below this VM's ridge point, so it is memory-bound
// once the cloud leaves the cache. Rows, each at the cloud's own working set
// of 12 N bytes so that small N is compared with cache bandwidth:
//   BM_RooflineRead/N      STREAM-like read of the cloud's 12 N bytes (integer sum: no FP latency chain)
//   BM_RooflineTriad/N     STREAM triad a = b + s c over three arrays of N floats
//   BM_RooflineFma         peak single-precision FMA rate (16 independent vector chains)
//   BM_RooflineKernel/N    the fused count kernel over the cloud, blocks of 2048 as in the engine
//   .../threads:2          the same split over 2 threads (each its half)
//   BM_RooflineFitPlane/N  the whole RANSAC fit, for cost linear in N
//   BM_FitPlaneThreads/1M  options.threads = 1 and 2 (wall time, CPU time as a counter)
// Rates are per CPU second (Google Benchmark's default), not per wall
// second: on this 2-core VM shared with other builds, wall time counts other
// jobs' slices. For the 2-thread rows the CPU time is summed over both
// threads, so their aggregate rate is twice the reported per-thread rate.
//   BM_PlaneFitPeakMemory  peak resident memory of a 10M-point fit beyond the cloud
// scripts/bench-peers.sh turns these into the table of docs/performance.md
// (kernel rate / min(read bandwidth / 12, FMA rate / 3)).
#include "frames.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/models/plane.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <fstream>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

using namespace shapesac;

namespace {

const bench::Frame& roofline_frame(std::size_t n) {
    static std::mutex mutex;
    static std::map<std::size_t, std::unique_ptr<bench::Frame>> cache;
    const std::lock_guard<std::mutex> lock(mutex);
    auto& slot = cache[n];
    if (!slot) slot = std::make_unique<bench::Frame>(bench::make_frame(n, 0.5));
    return *slot;
}

void roofline_sizes(benchmark::internal::Benchmark* b) {
    for (const int n : {30000, 100000, 300000, 1000000, 3000000, 10000000}) b->Arg(n);
}

/// This thread's share [begin, end) of n items.
std::pair<std::size_t, std::size_t> thread_share(const benchmark::State& state, std::size_t n) {
    const std::size_t t = std::size_t(state.threads()), i = std::size_t(state.thread_index());
    return {n * i / t, n * (i + 1) / t};
}

// ---- machine limits ----------------------------------------------------------

/// Read bandwidth over the cloud's own 12 N bytes, the three columns
/// streamed side by side as the kernel streams them: their bits summed as
/// integers (integer adds reassociate, so the compiler keeps independent
/// vector accumulators and only the loads limit the loop).
void BM_RooflineRead(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const auto& pts = roofline_frame(n).cloud.points();
    const float* x = pts.data();
    const float* y = x + pts.outerStride();
    const float* z = y + pts.outerStride();
    const auto [begin, end] = thread_share(state, n);
    for (auto _ : state) {
        std::uint32_t sum = 0;
        for (std::size_t i = begin; i < end; ++i) {
            std::uint32_t u, v, w;
            std::memcpy(&u, x + i, sizeof u);
            std::memcpy(&v, y + i, sizeof v);
            std::memcpy(&w, z + i, sizeof w);
            sum += u + v + w;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t((end - begin) * 12));
}
BENCHMARK(BM_RooflineRead)->Apply(roofline_sizes);
BENCHMARK(BM_RooflineRead)->Arg(1000000)->Arg(10000000)->Threads(2);

/// STREAM triad (McCalpin 1995): a = b + s c; counted as 12 bytes per element
/// (STREAM's convention: the write-allocate read of `a` is not counted).
void BM_RooflineTriad(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    std::vector<float> a(n, 0.f), b(n, 1.f), c(n, 2.f);
    const float s = 3.f;
    for (auto _ : state) {
        float* __restrict pa = a.data();
        const float* __restrict pb = b.data();
        const float* __restrict pc = c.data();
        for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
        benchmark::DoNotOptimize(a.data());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(n * 12));
}
BENCHMARK(BM_RooflineTriad)->Arg(1000000)->Arg(10000000);

/// Peak FMA rate: 16 independent Eigen packets' worth of chains (enough to
/// cover the FMA latency on two ports with 512-bit vectors).
void BM_RooflineFma(benchmark::State& state) {
    using Packet = Eigen::Array<float, 256, 1>;
    Packet acc = Packet::Zero();
    const Packet a = Packet::Constant(1.0001f), b = Packet::Constant(0.9999f);
    const int reps = 1 << 12;
    for (auto _ : state) {
        for (int i = 0; i < reps; ++i) acc = acc * b + a;
        benchmark::DoNotOptimize(acc);
    }
    const double fmas = double(state.iterations()) * reps * 256;
    state.counters["fma_per_s"] = benchmark::Counter(fmas, benchmark::Counter::kIsRate);
    state.counters["flops"] = benchmark::Counter(2 * fmas, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RooflineFma);
BENCHMARK(BM_RooflineFma)->Threads(2);

// ---- the residual kernel ------------------------------------------------------

void BM_RooflineKernel(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const auto& f = roofline_frame(n);
    const auto view = f.cloud.view();
    const Plane<float> p = f.dominant.cast<float>();
    const auto [begin, end] = thread_share(state, n);
    constexpr Index kBlock = 2048;
    for (auto _ : state) {
        std::size_t inside = 0;
        for (std::size_t b = begin; b < end; b += kBlock)
            inside += p.count_within(view, Index(b), Index(std::min<std::size_t>(kBlock, end - b)), 0.02f);
        benchmark::DoNotOptimize(inside);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(end - begin));
    state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t((end - begin) * 12));
}
BENCHMARK(BM_RooflineKernel)->Apply(roofline_sizes);
BENCHMARK(BM_RooflineKernel)->Arg(1000000)->Arg(10000000)->Threads(2);

// ---- the whole fit ------------------------------------------------------------

void BM_RooflineFitPlane(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const auto& f = roofline_frame(n);
    const ConsensusOptions options(0.02, 0.99, 1000);
    std::uint64_t seed = 0;
    std::size_t inliers = 0;
    for (auto _ : state) {
        const auto r = Ransac<Plane<float>>(options).fit(f.cloud, ++seed);
        inliers = r.inlier_count();
        benchmark::DoNotOptimize(r.model);
    }
    state.counters["inliers"] = double(inliers);
    state.counters["ns_per_point"] =
        benchmark::Counter(double(n) * double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RooflineFitPlane)->Apply(roofline_sizes)->Unit(benchmark::kMillisecond);

double process_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// One fit with 1 and 2 scoring threads. The row's time is wall time (manual);
/// cpu_ms is the CPU time of all the process's threads per fit, so that on a
/// machine shared with other jobs the two can be told apart.
void BM_FitPlaneThreads(benchmark::State& state) {
    const auto& f = roofline_frame(std::size_t(state.range(0)));
    ConsensusOptions options(0.02, 0.99, 1000);
    options.threads = unsigned(state.range(1));
    std::uint64_t seed = 0;
    double cpu = 0.0;
    for (auto _ : state) {
        const auto w0 = std::chrono::steady_clock::now();
        const double c0 = process_cpu_seconds();
        const auto r = Ransac<Plane<float>>(options).fit(f.cloud, ++seed);
        benchmark::DoNotOptimize(r.model);
        cpu += process_cpu_seconds() - c0;
        state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
    }
    state.counters["cpu_ms"] = 1e3 * cpu / double(std::max<benchmark::IterationCount>(state.iterations(), 1));
}
BENCHMARK(BM_FitPlaneThreads)->Args({1000000, 1})->Args({1000000, 2})->UseManualTime()->Unit(benchmark::kMillisecond);

// ---- peak memory ------------------------------------------------------------------

/// VmHWM (peak resident set) of this process in bytes, or -1 where /proc is absent.
double peak_resident_bytes() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "VmHWM:") {
            double kb = 0;
            status >> kb;
            return kb * 1024.0;
        }
        status.ignore(1 << 12, '\n');
    }
    return -1.0;
}

/// Resets VmHWM to the current resident set (Linux >= 4.0, /proc/self/clear_refs "5").
/// The heap's free pages are returned first (glibc's malloc_trim): earlier
/// benchmarks' freed buffers would otherwise stay resident, and a fit that
/// reuses them would look as if it allocated nothing.
bool reset_peak_resident() {
#ifdef __GLIBC__
    malloc_trim(0);
#endif
    std::ofstream clear("/proc/self/clear_refs");
    if (!clear) return false;
    clear << "5";
    return bool(clear);
}

/// Peak resident memory a 10M-point plane fit adds to the process: the
/// high-water mark is reset after the cloud is built, so what the fit
/// allocates and touches (inlier lists, buffers) is what rises above it.
void BM_PlaneFitPeakMemory(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const auto& f = roofline_frame(n);
    const double cloud_bytes = double(n) * 3 * sizeof(float);
    const ConsensusOptions options(0.02, 0.99, 1000);
    double extra = 0.0;
    std::uint64_t seed = 0;
    for (auto _ : state) {
        state.PauseTiming();
        const bool reset = reset_peak_resident();
        const double before = peak_resident_bytes();
        state.ResumeTiming();
        const auto r = Ransac<Plane<float>>(options).fit(f.cloud, ++seed);
        benchmark::DoNotOptimize(r.model);
        state.PauseTiming();
        if (!reset || before < 0) {
            state.SkipWithError("cannot reset or read the peak resident set (/proc/self/clear_refs, VmHWM)");
            state.ResumeTiming();
            break;
        }
        extra = std::max(extra, peak_resident_bytes() - before);
        state.ResumeTiming();
    }
    state.counters["cloud_MB"] = cloud_bytes / 1e6;
    state.counters["fit_extra_MB"] = extra / 1e6;
    state.counters["peak_over_cloud"] = (cloud_bytes + extra) / cloud_bytes;
}
BENCHMARK(BM_PlaneFitPeakMemory)->Arg(10000000)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
