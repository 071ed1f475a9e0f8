// The hard cases a user meets, every estimator side by side: success rate
// (normal within 1°, offset within 1 cm), error and time per fit.
//
//  * BM_RobustNoise/<estimator>/<noise mm>/<outlier %>: a 1 m x 1 m plane in
//    a cloud of 10,000 points, Gaussian noise sigma = 1, 5, 20, 50 mm along its normal,
//    50 % or 90 % uniform outliers in the 2 m cube around it, every
//    estimator at the command line's default threshold of 2 cm (MAGSAC++
//    reads it as sigma_max); magsac_5cm is MAGSAC++ at its own default bound,
//    sigma_max = 5 cm (MagsacScore::kDefaultMaxSigma), and msac_best is
//    MSAC at 2.5 sigma (the band that holds 99 % of the inliers: a threshold
//    chosen knowing the noise); 20 scenes per case;
//  * BM_RobustClutter/<estimator>/<share %>: a room-sized cloud of 300,000
//    points in which the wanted plane (1.5 m x 1.5 m) holds 2, 5 or 10 % of
//    the points, four smaller planes half as many each, uniform clutter in a
//    4 m cube the rest; 5 mm noise, threshold 2 cm, the default iteration
//    cap of 10,000; 10 scenes per case, and for the 2 % case also 10 seeds
//    of each (100 fits). Local samplers are paired with LO-RANSAC's
//    local optimisation (a sample from one cell tilts within the band).
// Counters: success (share of seeds), angle_deg and offset_mm (medians over
// the seeds), cpu_ms_per_fit (mean CPU time of one fit on this thread: the
// rows do not depend on what else the machine runs), iterations (mean).
// One core: ./shapesac_bench --benchmark_filter=Robust (docs/estimators.md
// has the table and the machine).
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include "robust_scenes.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::bench::Scene;
using shapesac::bench::clutter_scene;
using shapesac::bench::noise_scene;

namespace {

const std::vector<Scene>& noise_scenes(int sigma_mm, int outlier_pct) {
    static std::map<std::pair<int, int>, std::unique_ptr<std::vector<Scene>>> cache;
    auto& slot = cache[{sigma_mm, outlier_pct}];
    if (!slot) {
        slot = std::make_unique<std::vector<Scene>>();
        for (std::uint64_t s = 0; s < 20; ++s) slot->push_back(noise_scene(1000 + s, sigma_mm * 1e-3, outlier_pct / 100.0));
    }
    return *slot;
}

const std::vector<Scene>& clutter_scenes(int share_pct) {
    static std::map<int, std::unique_ptr<std::vector<Scene>>> cache;
    auto& slot = cache[share_pct];
    if (!slot) {
        slot = std::make_unique<std::vector<Scene>>();
        for (std::uint64_t s = 0; s < 10; ++s) slot->push_back(clutter_scene(2000 + s, share_pct / 100.0));
    }
    return *slot;
}

/// Fits every scene `seeds` times per benchmark iteration (seed k + 1 + 1000 j
/// for scene k, j < seeds) and reports the counters.
template <class Fit>
void run_rows(benchmark::State& state, const std::vector<Scene>& scenes, Fit&& fit, int seeds = 1) {
    std::vector<double> angle, offset;
    double ms = 0.0, iterations = 0.0;
    int ok = 0, fits = 0;
    for (auto _ : state) {
        angle.clear();
        offset.clear();
        ok = 0;
        fits = 0;
        ms = iterations = 0.0;
        for (int j = 0; j < seeds; ++j)
            for (std::size_t k = 0; k < scenes.size(); ++k) {
                const Scene& s = scenes[k];
                const double start = bench::thread_cpu_ms();
                const Result<Plane<float>> r = fit(s.cloud, std::uint64_t(k + 1) + 1000u * std::uint64_t(j));
                ms += bench::thread_cpu_ms() - start;
                iterations += double(r.iterations);
                ++fits;
                bench::PlaneError e;
                if (r.found()) e = bench::plane_error(s, r.model->normal().cast<double>(), double(r.model->offset()));
                angle.push_back(e.angle_deg);
                offset.push_back(e.offset_mm);
                ok += e.success() ? 1 : 0;
                benchmark::DoNotOptimize(r.model);
            }
    }
    state.counters["success"] = double(ok) / double(std::max(fits, 1));
    state.counters["angle_deg"] = bench::median(angle);
    state.counters["offset_mm"] = bench::median(offset);
    state.counters["cpu_ms_per_fit"] = ms / double(std::max(fits, 1));
    state.counters["iterations"] = iterations / double(std::max(fits, 1));
}

/// The estimators of the rows, by name.
enum class Row { Ransac, Msac, Mlesac, Lmeds, Magsac, Magsac5cm, MsacBest, RansacSprt, MsacNapsac, MsacPnapsac, MagsacPnapsacSprt, RansacPnapsacSprt };

Result<Plane<float>> fit_row(Row row, const PointCloud& cloud, std::uint64_t seed, double threshold, double sigma) {
    using P = Plane<float>;
    const ConsensusOptions o(threshold);
    switch (row) {
        case Row::Ransac: return Ransac<P>(o).fit(cloud, seed);
        case Row::Msac: return Msac<P>(o).fit(cloud, seed);
        case Row::Mlesac: return Mlesac<P>(o).fit(cloud, seed);
        case Row::Lmeds: return Lmeds<P>(o).fit(cloud, seed);
        case Row::Magsac: return Magsac<P>(o).fit(cloud, seed);
        case Row::Magsac5cm: return Magsac<P>(ConsensusOptions(MagsacScore::kDefaultMaxSigma)).fit(cloud, seed);
        case Row::MsacBest: return Msac<P>(ConsensusOptions(2.5 * sigma)).fit(cloud, seed);
        case Row::RansacSprt: return SprtRansac<P>(o).fit(cloud, seed);
        case Row::MsacNapsac: return Napsac<P, LocalOptimization>(o).fit(cloud, seed);
        case Row::MsacPnapsac: return ProgressiveNapsac<P, LocalOptimization>(o).fit(cloud, seed);
        case Row::MagsacPnapsacSprt: return MagsacPlusPlus<P>(o).fit(cloud, seed);
        case Row::RansacPnapsacSprt:
            return SampleConsensus<P, ProgressiveNapsacSampler, InlierCount, AdaptiveStopping, LocalOptimization, SprtVerification>(o).fit(
                cloud, seed);
    }
    return {};
}

/// Args: noise in mm, outliers in %.
template <Row R>
void BM_RobustNoise(benchmark::State& state) {
    const int sigma_mm = int(state.range(0)), outliers = int(state.range(1));
    run_rows(state, noise_scenes(sigma_mm, outliers),
             [&](const PointCloud& c, std::uint64_t seed) { return fit_row(R, c, seed, 0.02, sigma_mm * 1e-3); });
}

/// Args: the wanted plane's share in %, seeds per scene.
template <Row R>
void BM_RobustClutter(benchmark::State& state) {
    run_rows(
        state, clutter_scenes(int(state.range(0))), [&](const PointCloud& c, std::uint64_t seed) { return fit_row(R, c, seed, 0.02, 0.005); },
        int(state.range(1)));
}

void noise_args(benchmark::internal::Benchmark* b) {
    for (const int outliers : {50, 90})
        for (const int sigma : {1, 5, 20, 50}) b->Args({sigma, outliers});
    b->ArgNames({"noise_mm", "outliers_pct"})->Iterations(1)->Unit(benchmark::kMillisecond);
}
void clutter_args(benchmark::internal::Benchmark* b) {
    b->Args({2, 1})->Args({5, 1})->Args({10, 1})->ArgNames({"share_pct", "seeds"})->Iterations(1)->Unit(benchmark::kMillisecond);
}
/// The 2 % case over 10 seeds of each of the 10 scenes: 100 fits, enough to
/// tell 99 % from 90 %.
void clutter_seed_args(benchmark::internal::Benchmark* b) {
    b->Args({2, 10})->ArgNames({"share_pct", "seeds"})->Iterations(1)->Unit(benchmark::kMillisecond);
}

BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Ransac)->Name("BM_RobustNoise/ransac")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Msac)->Name("BM_RobustNoise/msac")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Mlesac)->Name("BM_RobustNoise/mlesac")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Lmeds)->Name("BM_RobustNoise/lmeds")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Magsac)->Name("BM_RobustNoise/magsac")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::Magsac5cm)->Name("BM_RobustNoise/magsac_5cm")->Apply(noise_args);
BENCHMARK_TEMPLATE(BM_RobustNoise, Row::MsacBest)->Name("BM_RobustNoise/msac_best")->Apply(noise_args);

BENCHMARK_TEMPLATE(BM_RobustClutter, Row::Ransac)->Name("BM_RobustClutter/ransac")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::Ransac)->Name("BM_RobustClutter/ransac")->Apply(clutter_seed_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::Magsac)->Name("BM_RobustClutter/magsac")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::RansacSprt)->Name("BM_RobustClutter/ransac_sprt")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::MsacNapsac)->Name("BM_RobustClutter/msac_napsac")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::MsacPnapsac)->Name("BM_RobustClutter/msac_pnapsac")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::RansacPnapsacSprt)->Name("BM_RobustClutter/ransac_pnapsac_sprt")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::RansacPnapsacSprt)->Name("BM_RobustClutter/ransac_pnapsac_sprt")->Apply(clutter_seed_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::MagsacPnapsacSprt)->Name("BM_RobustClutter/magsac_pnapsac_sprt")->Apply(clutter_args);
BENCHMARK_TEMPLATE(BM_RobustClutter, Row::MagsacPnapsacSprt)->Name("BM_RobustClutter/magsac_pnapsac_sprt")->Apply(clutter_seed_args);

}  // namespace
