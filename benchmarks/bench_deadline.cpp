// Deadline overshoot: with a time budget set, how far past it does
// each engine return? One simulated Kinect VGA frame (640 x 480, a tabletop
// scene); every engine is given work that cannot finish within the budget
// (a fixed-iteration loop, many planes wanted, a full Hough vote, region
// growing from every pixel), so the deadline ends each call. Each iteration
// is one call with another seed, timed from outside (call + return); the
// counters are percentiles of the overshoot, wall time minus budget, in ms
// over the iterations, the share of calls that ended on the deadline, the
// median cost of the one step the overshoot may add (step_ms: a hypothesis
// with the final refit, an RHT candidate, one SHT direction pass and peak)
// and the p99 overshoot in such steps (p99_steps). Wall time: on a loaded
// machine, time the process waits for a core counts as overshoot too.
// The test of the bound is tests/unit/deadlines.cpp.
//
//   shapesac_bench --benchmark_filter=Deadline
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using namespace shapesac;

const PointCloud& vga_frame() {
    static const PointCloud frame = [] {
        Random rng(2026);
        const auto scene = sim::make_tabletop_scene(rng);
        return sim::render(sim::DepthCameraModel::kinect_v1(), scene.scene, scene.world_from_camera, rng).cloud;
    }();
    return frame;
}

const std::vector<float>& vga_quality() {
    static const std::vector<float> quality = [] {
        const PointCloud& f = vga_frame();
        std::vector<float> q(f.size());
        for (Index i = 0; i < f.size(); ++i) q[i] = 1.f / (f.point(i).z() * f.point(i).z());  // Kinect sigma ~ z^2
        return q;
    }();
    return quality;
}

/// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
    if (sorted.empty()) return 0.0;
    const std::size_t rank = std::size_t(std::ceil(p / 100.0 * double(sorted.size())));
    return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

/// Median wall time of five runs of `step` (one hypothesis, candidate, or
/// pass), before the timed loop: the unit the overshoot is promised in.
template <class Step>
double step_ms(Step&& step) {
    std::vector<double> t;
    for (int k = 0; k < 5; ++k) {
        const Stopwatch clock;
        step();
        t.push_back(clock.elapsed_ms());
    }
    std::sort(t.begin(), t.end());
    return t[2];
}

/// `call(seed)` returns true when the call ended on its deadline; `step_ms`
/// is the cost of the one step the overshoot may add.
template <class Call>
void measure(benchmark::State& state, double budget_ms, double one_step_ms, Call&& call) {
    std::vector<double> overshoot;
    std::size_t on_deadline = 0;
    std::uint64_t seed = 1;
    for (auto _ : state) {
        const Stopwatch clock;
        const bool deadline = call(seed++);
        overshoot.push_back(clock.elapsed_ms() - budget_ms);
        on_deadline += deadline;
    }
    std::sort(overshoot.begin(), overshoot.end());
    state.counters["budget_ms"] = budget_ms;
    state.counters["over_p50_ms"] = percentile(overshoot, 50);
    state.counters["over_p90_ms"] = percentile(overshoot, 90);
    state.counters["over_p99_ms"] = percentile(overshoot, 99);
    state.counters["over_max_ms"] = overshoot.empty() ? 0.0 : overshoot.back();
    state.counters["deadline_share"] = overshoot.empty() ? 0.0 : double(on_deadline) / double(overshoot.size());
    state.counters["step_ms"] = one_step_ms;
    state.counters["p99_steps"] = one_step_ms > 0 ? percentile(overshoot, 99) / one_step_ms : 0.0;
    state.counters["points"] = double(vga_frame().size());
}

template <class Sampler, class Scorer>
void BM_DeadlineConsensus(benchmark::State& state) {
    const double budget = double(state.range(0));
    ConsensusOptions o{0.01, 0.99, 100000000};
    o.time_budget_ms = budget;
    o.threads = unsigned(state.range(1));
    SampleConsensus<Plane<float>, Sampler, Scorer, FixedIterations> estimator(o);
    if constexpr (std::is_same_v<Sampler, ProgressiveSampler>) estimator.sampler().set_quality(vga_quality());
    const PointCloud& frame = vga_frame();
    ConsensusOptions one = o;  // one hypothesis and the final refit
    one.time_budget_ms.reset();
    one.max_iterations = 1;
    SampleConsensus<Plane<float>, Sampler, Scorer, FixedIterations> single(one);
    if constexpr (std::is_same_v<Sampler, ProgressiveSampler>) single.sampler().set_quality(vga_quality());
    const double step = step_ms([&] { benchmark::DoNotOptimize(single.fit(frame, 1).inliers.data()); });
    measure(state, budget, step, [&](std::uint64_t seed) {
        const auto r = estimator.fit(frame, seed);
        benchmark::DoNotOptimize(r.inliers.data());
        return r.stop_reason == StopReason::Deadline;
    });
}

void BM_DeadlineRandomizedHough(benchmark::State& state) {
    const double budget = double(state.range(0));
    hough::RhtOptions o;
    o.max_planes = 1000;  // more than the frame holds: only the deadline or the points can end it
    o.max_rejected = 1000;
    o.max_iterations = 100000000;
    o.time_budget_ms = budget;
    const hough::RandomizedHough rht(o);
    hough::RhtOptions one = o;  // one triple that fills its cell: one candidate's refits
    one.time_budget_ms.reset();
    one.accum_max = 1;
    one.max_iterations = 1;
    const double step = step_ms([&] { benchmark::DoNotOptimize(hough::RandomizedHough(one).detect(vga_frame(), 1).planes.data()); });
    measure(state, budget, step, [&](std::uint64_t seed) {
        const auto r = rht.detect(vga_frame(), seed);
        benchmark::DoNotOptimize(r.planes.data());
        return r.stop_reason == StopReason::Deadline;
    });
}

void BM_DeadlineStandardHough(benchmark::State& state) {
    const double budget = double(state.range(0));
    hough::StandardHoughOptions o;  // every point votes in 10,314 directions: seconds without a budget
    o.time_budget_ms = budget;
    const hough::StandardHough sht(o);
    hough::StandardHoughOptions one = o;  // a single direction cell: one voting pass and one peak
    one.time_budget_ms.reset();
    one.ball.phi_num = 1;
    one.ball.theta_num = 1;
    one.max_planes = 1;
    const hough::StandardHough single(one);
    const double step = step_ms([&] { benchmark::DoNotOptimize(single.detect(vga_frame(), 1).planes.data()); });
    measure(state, budget, step, [&](std::uint64_t seed) {
        const auto r = sht.detect(vga_frame(), seed);
        benchmark::DoNotOptimize(r.planes.data());
        return r.stop_reason == StopReason::Deadline;
    });
}

void BM_DeadlineRegionGrowing(benchmark::State& state) {
    const double budget = double(state.range(0));
    const PointCloud& frame = vga_frame();
    const region::PixelGrid grid(frame);
    const region::SpdField field = region::spd_field(frame, grid);
    const region::GridNeighbours query(grid);
    region::PlaneGrowingOptions o;
    o.min_region_size = 1;  // every pixel seeds: the whole frame is tens of ms of growing
    // The step, one region, is at most the whole frame's growing: reported as full_ms.
    const double full = step_ms([&] {
        region::IndexOrder order(frame.size());
        benchmark::DoNotOptimize(region::grow_planes(query, frame, field, order, o).fits.data());
    });
    state.counters["full_ms"] = full;
    o.time_budget_ms = budget;
    measure(state, budget, 0.0, [&](std::uint64_t) {
        region::IndexOrder order(frame.size());
        const auto r = region::grow_planes(query, frame, field, order, o);
        benchmark::DoNotOptimize(r.fits.data());
        return r.regions.deadline_reached;
    });
}

// Budgets of 2 and 10 ms; the sample-consensus loops also with 2 threads.
BENCHMARK_TEMPLATE(BM_DeadlineConsensus, UniformSampler, InlierCount)
    ->Name("BM_DeadlineRansac")->ArgsProduct({{2, 10}, {1, 2}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_DeadlineConsensus, UniformSampler, TruncatedQuadratic)
    ->Name("BM_DeadlineMsac")->ArgsProduct({{2, 10}, {1, 2}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_DeadlineConsensus, UniformSampler, MixtureLikelihood)
    ->Name("BM_DeadlineMlesac")->ArgsProduct({{2, 10}, {1}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_DeadlineConsensus, UniformSampler, LeastMedian)
    ->Name("BM_DeadlineLmeds")->ArgsProduct({{2, 10}, {1}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_DeadlineConsensus, ProgressiveSampler, InlierCount)
    ->Name("BM_DeadlineProsac")->ArgsProduct({{2, 10}, {1}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeadlineRandomizedHough)->Arg(2)->Arg(10)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeadlineStandardHough)->Arg(2)->Arg(10)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DeadlineRegionGrowing)->Arg(2)->Arg(10)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
