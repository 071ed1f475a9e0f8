// A user-defined scorer and model (examples/custom_policy/), each in one file,
// through the engine and through the registry's facade; the slots' contracts
// as traits.
#include "../../examples/custom_policy/floor_height.hpp"
#include "../../examples/custom_policy/truncated_l1.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/models/plane.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace shapesac;

namespace {

/// A horizontal floor at `height` (60 % of the points, 5 mm noise) under clutter.
PointCloud floor_cloud(std::uint64_t seed, double height) {
    Random rng(seed);
    const Eigen::Index n = 12000;
    PointMatrix pts(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        const bool on_floor = rng.uniform(0.0, 1.0) < 0.6;
        const double z = on_floor ? height + 0.005 * rng.normal() : height + rng.uniform(-0.8, 0.8);
        pts.row(i) << float(rng.uniform(-1.0, 1.0)), float(rng.uniform(-1.0, 1.0)), float(z);
    }
    return PointCloud(std::move(pts));
}

ConsensusOptions options_10mm() {
    ConsensusOptions o;
    o.threshold = 0.01;
    return o;
}

struct NoFinish {  // a scorer that forgot finish()
    static constexpr bool kNeedsAllResiduals = false;
    struct Accumulator {};
    void prepare(const ScoringContext&) {}
    bool accumulate(Accumulator&, const float*, std::size_t, std::size_t, const Score&) const { return true; }
};

struct NoDraw {  // a sampler that forgot draw()
    struct State {};
    State start(Index, std::size_t) const { return {}; }
};

}  // namespace

TEST_CASE("custom policy: a user's scorer and model recover the floor through the engine") {
    const double truth = 0.80;
    const PointCloud cloud = floor_cloud(3, truth);
    SampleConsensus<custom::FloorHeight, UniformSampler, custom::TruncatedL1> engine(options_10mm());
    const auto r = engine.fit(cloud, 11);
    REQUIRE(r.model);
    CHECK(std::abs(r.model->height - truth) < 0.002);
    // About 60 % of the points lie within the 10 mm band (5 mm noise: 95 % of the floor's).
    CHECK(r.inliers.size() > 6000);
    CHECK(r.inliers.size() < 8000);
}

TEST_CASE("custom policy: the facade by name composes the same engine, and follows a translation") {
    const PointCloud cloud = floor_cloud(5, 0.80), lifted = floor_cloud(5, 1.10);
    SampleConsensus<custom::FloorHeight, UniformSampler, custom::TruncatedL1> engine(options_10mm());
    const auto direct = engine.fit(cloud, 21);
    const auto by_name = custom::Estimators::fit<custom::FloorHeight>("l1sac", cloud, options_10mm(), 21);
    REQUIRE(direct.model);
    REQUIRE(by_name.model);
    CHECK(by_name.model->height == direct.model->height);
    CHECK(by_name.inliers == direct.inliers);
    const auto up = custom::Estimators::fit<custom::FloorHeight>("L1SAC", lifted, options_10mm(), 21);
    REQUIRE(up.model);
    CHECK(std::abs((up.model->height - by_name.model->height) - 0.30) < 0.002);
}

TEST_CASE("custom policy: the user's scorer fits the library's plane, the library's scorer the user's model") {
    const PointCloud cloud = floor_cloud(9, 0.80);
    const auto plane = custom::Estimators::fit<Plane<float>>("l1sac", cloud, options_10mm(), 4);
    REQUIRE(plane.model);
    CHECK(std::abs(std::abs(plane.model->normal().z()) - 1.f) < 0.01f);
    CHECK(std::abs(std::abs(double(plane.model->offset())) - 0.80) < 0.01);
    const auto floor = custom::Estimators::fit<custom::FloorHeight>("msac", cloud, options_10mm(), 4);
    REQUIRE(floor.model);
    CHECK(std::abs(floor.model->height - 0.80) < 0.002);
}

TEST_CASE("registry: names, choices, and an unknown name naming them") {
    CHECK(BuiltinEstimators::names() == std::vector<std::string>{"ransac", "msac", "mlesac", "lmeds", "prosac"});
    CHECK(custom::Estimators::contains("l1sac"));
    CHECK_FALSE(BuiltinEstimators::contains("l1sac"));
    CHECK(RobustEstimators::contains("MAGSAC"));
    const PointCloud cloud = floor_cloud(1, 0.5);
    try {
        (void)custom::Estimators::fit<custom::FloorHeight>("l2sac", cloud, options_10mm(), 1);
        FAIL("an unknown estimator must throw");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("unknown estimator 'l2sac' (choose ransac, msac, mlesac, lmeds, prosac or l1sac)") != std::string::npos);
    }
    // PROSAC's sampler needs its quality: the facade says so instead of fitting blind.
    CHECK_THROWS_WITH_AS((void)BuiltinEstimators::fit<custom::FloorHeight>("prosac", cloud, options_10mm(), 1),
                         doctest::Contains("prosac needs a per-point quality"), std::invalid_argument);
}

TEST_CASE("contracts: the library's and the user's policies meet them, broken ones do not") {
    CHECK(is_scorer_v<custom::TruncatedL1>);
    CHECK(is_scorer_v<InlierCount>);
    CHECK(is_scorer_v<MagsacScore>);
    CHECK_FALSE(is_scorer_v<NoFinish>);
    CHECK(is_sampler_v<UniformSampler, CloudView>);
    CHECK(is_sampler_v<NapsacSampler, CloudView>);
    CHECK_FALSE(is_sampler_v<NoDraw, CloudView>);
    CHECK(is_consensus_model_v<custom::FloorHeight, CloudView>);
    CHECK(is_consensus_model_v<Plane<float>, CloudView>);
    CHECK_FALSE(is_consensus_model_v<NoDraw, CloudView>);
    CHECK(is_stopping_v<AdaptiveStopping, UniformSampler::State>);
    CHECK(is_refiner_v<LocalOptimization>);
    CHECK(is_verification_v<SprtVerification>);
    // Capabilities are traits of the policy: what the bail-out test may read.
    CHECK(bail_out_statistic_v<InlierCount> == BailOutStatistic::InlierCount);
    CHECK(bail_out_statistic_v<TruncatedQuadratic> == BailOutStatistic::BoundedCost);
    CHECK(bail_out_statistic_v<custom::TruncatedL1> == BailOutStatistic::BoundedCost);
    CHECK(bail_out_statistic_v<LeastMedian> == BailOutStatistic::None);
    CHECK(bail_out_statistic_v<MixtureLikelihood> == BailOutStatistic::None);
}
