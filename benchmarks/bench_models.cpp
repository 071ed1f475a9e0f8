// Benchmarks of the cylinder, circle and cuboid models: scoring
// throughput (hypotheses per second over a cloud, the engine's hot loop) and
// full fits per model and estimator on synthetic scenes from
// shapesac/testing/shape_scenes.hpp: a mug-sized cylinder (r = 4 cm, half
// visible, 10,000 points, 35 % outliers, 1 mm noise) and a box showing three
// faces (30 x 20 x 12 cm, 10,000 points, 35 % outliers, 1 mm noise).
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/circle2.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/upright_cylinder.hpp>
#include <shapesac/testing/shape_scenes.hpp>

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace shapesac;
using shapesac::testing::BoxScene;
using shapesac::testing::CylinderScene;

constexpr double kPi = 3.14159265358979323846;

struct Scenes {
    CylinderScene mug;      // general pose
    CylinderScene upright;  // axis = z (the table frame)
    BoxScene box;
    std::vector<float> mug_quality, box_quality, upright_quality;
    Scenes() {
        Random rng(2026);
        testing::CylinderSceneSpec cs;
        cs.points = 10000;
        cs.inlier_share = 0.65;
        cs.noise_sigma = 0.001;
        cs.visible_arc = kPi;
        mug = testing::make_cylinder_scene(
            rng, Cylinder<double>(Eigen::Vector3d(0.05, 0.09, 0.79), Eigen::Vector3d(0.2, -0.72, -0.66), 0.04).with_extents(-0.05, 0.05),
            Eigen::Vector3d::Zero(), cs);
        upright = testing::make_cylinder_scene(rng, Cylinder<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.04).with_extents(0, 0.1),
                                               Eigen::Vector3d(0, -1, 0.5), cs);
        testing::BoxSceneSpec bs;
        bs.points = 10000;
        bs.inlier_share = 0.65;
        bs.noise_sigma = 0.001;
        const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 0.3).normalized()).toRotationMatrix();
        box = testing::make_box_scene(rng, Cuboid<double>(Eigen::Vector3d(0.1, -0.2, 1.1), r, Eigen::Vector3d(0.3, 0.2, 0.12)), bs);
        const auto quality = [&](const std::vector<bool>& inl) {
            std::vector<float> q(inl.size());
            for (std::size_t i = 0; i < q.size(); ++i) q[i] = float(inl[i] ? rng.uniform(0.3, 1.0) : rng.uniform(0.0, 0.7));
            return q;
        };
        mug_quality = quality(mug.is_inlier);
        upright_quality = quality(upright.is_inlier);
        box_quality = quality(box.is_inlier);
    }
};

const Scenes& scenes() {
    static const Scenes s;
    return s;
}

/// One hypothesis scored over the whole cloud (residuals in 2048-point blocks), per iteration.
template <class Model>
void score_all(benchmark::State& state, const Model& model, const CloudView& view) {
    std::vector<float> r(2048);
    const Index n = view.size();
    for (auto _ : state) {
        float acc = 0.f;
        for (Index b = 0; b < n; b += 2048) {
            const Index c = std::min<Index>(2048, n - b);
            model.residuals(view, b, c, r.data());
            acc += r[0];
        }
        benchmark::DoNotOptimize(acc);
    }
    state.counters["hypotheses/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["points/s"] = benchmark::Counter(double(state.iterations()) * n, benchmark::Counter::kIsRate);
}

void BM_Score_Cylinder(benchmark::State& state) {
    const auto& s = scenes().mug;
    score_all(state, s.truth.unbounded().cast<float>(), view_of(s.points, s.normals));
}
void BM_Score_CylinderNormalAngle(benchmark::State& state) {
    const auto& s = scenes().mug;
    score_all(state, s.truth.unbounded().cast<float, NormalAngleWithinDeg<20>>(), view_of(s.points, s.normals));
}
void BM_Score_UprightCylinder(benchmark::State& state) {
    const auto& s = scenes().upright;
    score_all(state, UprightCylinder<float>(Circle2<float>(Vector2<float>::Zero(), 0.04f)), view_of(s.points));
}
void BM_Score_CuboidBounded(benchmark::State& state) {
    const auto& s = scenes().box;
    score_all(state, s.truth.cast<float>(), view_of(s.points));
}
void BM_Score_CuboidPlanes(benchmark::State& state) {
    const auto& s = scenes().box;
    score_all(state, Cuboid<float>::corner(s.truth.center().cast<float>(), s.truth.rotation().cast<float>()), view_of(s.points));
}
BENCHMARK(BM_Score_Cylinder);
BENCHMARK(BM_Score_CylinderNormalAngle);
BENCHMARK(BM_Score_UprightCylinder);
BENCHMARK(BM_Score_CuboidBounded);
BENCHMARK(BM_Score_CuboidPlanes);

/// A full fit (hypotheses, scoring, final refit) per iteration.
template <class Model, class C = NoConstraint>
void full_fit(benchmark::State& state, const CloudView& view, double threshold, const std::vector<float>& quality, const C& c = C{}) {
    const auto e = static_cast<Estimator>(state.range(0));
    state.SetLabel(to_string(e));
    EstimatorInputs in;
    in.quality = &quality;
    std::size_t inliers = 0, hypotheses = 0;
    std::uint64_t seed = 1;
    for (auto _ : state) {
        const auto res = fit_with<Model>(e, view, ConsensusOptions(threshold), seed++, c, in);
        inliers += res.inlier_count();
        hypotheses += res.statistics.scored_hypotheses;
        benchmark::DoNotOptimize(res.model);
    }
    state.counters["inliers"] = double(inliers) / double(state.iterations());
    state.counters["hypotheses"] = double(hypotheses) / double(state.iterations());
}

void BM_Fit_Cylinder(benchmark::State& state) {
    const auto& s = scenes().mug;
    full_fit<Cylinder<float, NormalAngleWithinDeg<20>>>(state, view_of(s.points, s.normals), 0.004, scenes().mug_quality,
                                                         RadiusRange(0.01, 0.1));
}
void BM_Fit_UprightCylinder(benchmark::State& state) {
    const auto& s = scenes().upright;
    full_fit<UprightCylinder<float>>(state, view_of(s.points), 0.004, scenes().upright_quality, RadiusRange(0.01, 0.1));
}
void BM_Fit_Circle2(benchmark::State& state) {
    const auto& s = scenes().upright;
    full_fit<Circle2<float>>(state, view_of(s.points), 0.004, scenes().upright_quality);
}
void BM_Fit_Cuboid(benchmark::State& state) {
    const auto& s = scenes().box;
    full_fit<Cuboid<float>>(state, view_of(s.points), 0.004, scenes().box_quality);
}
void BM_Fit_CuboidFromNormals(benchmark::State& state) {
    const auto& s = scenes().box;
    full_fit<CuboidFromNormals<float>>(state, view_of(s.points, s.normals), 0.004, scenes().box_quality);
}
#define SHAPESAC_ALL_ESTIMATORS DenseRange(0, 4)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_Fit_Cylinder)->SHAPESAC_ALL_ESTIMATORS;
BENCHMARK(BM_Fit_UprightCylinder)->SHAPESAC_ALL_ESTIMATORS;
BENCHMARK(BM_Fit_Circle2)->SHAPESAC_ALL_ESTIMATORS;
BENCHMARK(BM_Fit_Cuboid)->SHAPESAC_ALL_ESTIMATORS;
BENCHMARK(BM_Fit_CuboidFromNormals)->SHAPESAC_ALL_ESTIMATORS;

}  // namespace
