// The sample-consensus engine with the plane model: every estimator against
// known truth, invariances, determinism across seeds and threads, deadlines,
// constraints after refit, hostile input, sequential extraction.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/shapesac.hpp>
#include <shapesac/testing/generators.hpp>

#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <vector>

using namespace shapesac;
using shapesac::testing::make_plane_scene;
using shapesac::testing::make_random_plane_scene;
using shapesac::testing::PlaneScene;
using shapesac::testing::PlaneSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double rad) { return rad * 180.0 / kPi; }

/// A quality that ranks true inliers higher, with overlap (PROSAC's input).
std::vector<float> informative_quality(const PlaneScene& s, Random& rng) {
    std::vector<float> q(s.is_inlier.size());
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = float((s.is_inlier[i] ? 1.0 : 0.0) + rng.uniform(0.0, 1.5));
    return q;
}

template <class R>
void check_recovered(const R& result, const PlaneScene& scene, double max_angle_deg, double min_recall) {
    REQUIRE(result.found());
    CHECK(deg(result.model->template cast<double>().angle_to(scene.truth)) < max_angle_deg);
    CHECK(result.model->template cast<double>().distance(scene.center) < 0.02);
    std::size_t true_positive = 0;
    for (const Index i : result.inliers) true_positive += scene.is_inlier[i];
    const double recall = double(true_positive) / double(scene.inlier_count);
    CHECK(recall >= min_recall);
    CHECK(std::is_sorted(result.inliers.begin(), result.inliers.end()));
}

/// Outliers fill a cube of half-size a around the patch. A plane cuts the cube in at most
/// its diagonal rectangle, 4 sqrt(2) a^2, so a band of half-width t holds at most the share
/// 4 sqrt(2) a^2 * 2 t / (2 a)^3 = sqrt(2) t / a of them. The inliers may hold twice that
/// many outliers, plus 10 for small counts: an estimator that takes in points off the band
/// (a threshold read wrong, a sloppy refit) fails here even when its plane is right.
template <class R>
void check_outliers_taken(const R& result, const PlaneScene& scene, double threshold, double outlier_extent) {
    std::size_t false_positive = 0;
    for (const Index i : result.inliers) false_positive += !scene.is_inlier[i];
    const double outliers = double(scene.is_inlier.size() - scene.inlier_count);
    const double band_share = std::sqrt(2.0) * threshold / outlier_extent;
    CAPTURE(false_positive);
    CHECK(double(false_positive) <= 2.0 * band_share * outliers + 10.0);
}

Result<Plane<float>> run(Estimator e, const PointCloud& cloud, const ConsensusOptions& o, std::uint64_t seed,
                         const std::vector<float>* quality) {
    return fit_with<Plane<float>>(e, cloud, o, seed, NoConstraint{}, EstimatorInputs{quality});
}

}  // namespace

TEST_CASE("every estimator recovers the plane across inlier shares and noise") {
    for (const Estimator e : all_estimators()) {
        const std::vector<double> shares = e == Estimator::Lmeds ? std::vector<double>{0.55, 0.7, 0.9} : std::vector<double>{0.3, 0.5, 0.8};
        for (const double share : shares)
            for (const double noise : {0.001, 0.005}) {
                for (std::uint64_t seed = 1; seed <= 3; ++seed) {
                    const std::string estimator_name = to_string(e);
                    CAPTURE(estimator_name);
                    CAPTURE(share);
                    CAPTURE(noise);
                    CAPTURE(seed);
                    Random rng(seed * 7919);
                    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{3000, share, noise, 1.0, 1.0});
                    const PointCloud cloud(scene.points);
                    const auto quality = informative_quality(scene, rng);
                    const ConsensusOptions o{std::max(3.0 * noise, 0.005)};
                    const auto r = run(e, cloud, o, seed, &quality);
                    check_recovered(r, scene, 1.0, 0.9);
                    CHECK(r.stop_reason == StopReason::Converged);
                    check_outliers_taken(r, scene, o.threshold, 1.0);
                    CHECK(r.iterations > 0);
                    CHECK(std::isfinite(r.elapsed_ms));
                    CHECK(r.elapsed_ms > 0.0);
                }
            }
    }
}

TEST_CASE("property: RANSAC and MSAC recover any noisy plane with >= 30 % inliers") {
    SHAPESAC_PROPERTY("ransac/msac recover the plane", [](std::uint64_t seed) {
        Random rng(seed);
        PlaneSceneSpec spec{1500, rng.uniform(0.3, 0.9), rng.uniform(0.0, 0.01), 1.0, 1.0};
        const auto scene = make_random_plane_scene(rng, spec);
        const PointCloud cloud(scene.points);
        const ConsensusOptions o{std::max(3.0 * spec.noise_sigma, 0.004)};
        for (const auto& r : {Ransac<Plane<float>>(o).fit(cloud, seed), Result<Plane<float>>(Msac<Plane<float>>(o).fit(cloud, seed))}) {
            RC_ASSERT(r.found());
            RC_ASSERT(deg(r.model->cast<double>().angle_to(scene.truth)) < 2.0);
            RC_ASSERT(r.inliers.size() >= std::size_t(0.85 * double(scene.inlier_count)));
        }
    });
}

TEST_CASE("the result moves with a rigid motion of the cloud") {
    SHAPESAC_PROPERTY("fit(motion * cloud) == motion * fit(cloud)", [](std::uint64_t seed) {
        Random rng(seed);
        const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{2000, 0.5, 0.003, 1.0, 1.0});
        const auto motion = shapesac::testing::random_rigid_motion(rng, 20.0);
        PointMatrix moved(scene.points.rows(), 3);
        for (Eigen::Index i = 0; i < moved.rows(); ++i)
            moved.row(i) = (motion * scene.points.row(i).transpose().cast<double>()).cast<float>().transpose();
        const ConsensusOptions o{0.01};
        const auto a = Msac<Plane<float>>(o).fit(PointCloud(scene.points), seed);
        const auto b = Msac<Plane<float>>(o).fit(PointCloud(moved), seed);
        RC_ASSERT(a.found() && b.found());
        const Plane<double> expected = a.model->cast<double>().transformed(motion);
        RC_ASSERT(deg(expected.angle_to(b.model->cast<double>())) < 0.1);
        // Offsets compared where the data is (20 m away a 0.01 degree tilt moves the origin's offset by mm).
        RC_ASSERT(b.model->cast<double>().distance(motion * scene.center) < 0.003);
        RC_ASSERT(expected.distance(motion * scene.center) < 0.003);
        const double ratio = double(a.inliers.size()) / double(b.inliers.size());
        RC_ASSERT(ratio > 0.99 && ratio < 1.01);
    });
}

TEST_CASE("the result does not depend on point order") {
    Random rng(5);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{4000, 0.4, 0.004, 1.0, 1.0});
    std::vector<Index> perm(4000);
    std::iota(perm.begin(), perm.end(), Index(0));
    for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.uniform_index(std::uint32_t(i))]);
    PointMatrix shuffled(4000, 3);
    for (Index k = 0; k < 4000; ++k) shuffled.row(k) = scene.points.row(perm[k]);
    for (const Estimator e : {Estimator::Ransac, Estimator::Msac, Estimator::Mlesac}) {
        const std::string estimator_name = to_string(e);
        CAPTURE(estimator_name);
        const auto a = run(e, PointCloud(scene.points), ConsensusOptions{0.012}, 3, nullptr);
        const auto b = run(e, PointCloud(shuffled), ConsensusOptions{0.012}, 3, nullptr);
        REQUIRE(a.found());
        REQUIRE(b.found());
        CHECK(deg(a.model->angle_to(*b.model)) < 0.2);
        std::set<Index> a_set(a.inliers.begin(), a.inliers.end()), b_mapped;
        for (const Index k : b.inliers) b_mapped.insert(perm[k]);
        std::size_t common = 0;
        for (const Index i : b_mapped) common += a_set.count(i);
        CHECK(double(common) >= 0.98 * double(std::max(a_set.size(), b_mapped.size())));
    }
}

TEST_CASE("same seed gives the same result, for every estimator and thread count") {
    Random rng(9);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{20000, 0.6, 0.005, 1.0, 1.0});  // LMedS needs > 50 %
    const PointCloud cloud(scene.points);
    const auto quality = informative_quality(scene, rng);
    for (const Estimator e : all_estimators()) {
        const std::string estimator_name = to_string(e);
        CAPTURE(estimator_name);
        ConsensusOptions o{0.015};
        const auto reference = run(e, cloud, o, 42, &quality);
        REQUIRE(reference.found());
        for (const unsigned threads : {1u, 2u, 3u, 8u}) {
            CAPTURE(threads);
            o.threads = threads;
            const auto r = run(e, cloud, o, 42, &quality);
            REQUIRE(r.found());
            CHECK(r.model->normal() == reference.model->normal());
            CHECK(r.model->offset() == reference.model->offset());
            CHECK(r.inliers == reference.inliers);
            CHECK(r.iterations == reference.iterations);
            CHECK(r.score == reference.score);
        }
        o.threads = 1;
        const auto other_seed = run(e, cloud, o, 43, &quality);
        REQUIRE(other_seed.found());
        CHECK(deg(other_seed.model->angle_to(*reference.model)) < 1.0);  // another seed, the same answer
    }
}

TEST_CASE("a deadline stops the loop and says so") {
    Random rng(1);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{200000, 0.3, 0.005, 1.0, 1.0});
    const PointCloud cloud(scene.points);
    ConsensusOptions o{0.01};
    o.max_iterations = 100000000;
    SUBCASE("zero budget: nothing found, reason deadline") {
        o.time_budget_ms = 0.0;
        const auto r = Ransac<Plane<float>>(o).fit(cloud, 1);
        CHECK(r.stop_reason == StopReason::Deadline);
        CHECK_FALSE(r.found());
        CHECK(r.message.find("deadline") != std::string::npos);
    }
    SUBCASE("a budget that the fixed-iteration loop cannot meet") {
        o.time_budget_ms = 30.0;
        SampleConsensus<Plane<float>, UniformSampler, TruncatedQuadratic, FixedIterations> msac(o);
        const auto r = msac.fit(cloud, 1);
        CHECK(r.stop_reason == StopReason::Deadline);
        CHECK(r.found());
        // Generous slack: the test machine may be loaded; the benchmark measures the real overshoot.
        CHECK(r.elapsed_ms < 30.0 + 250.0);
        CHECK(r.iterations < o.max_iterations);
    }
}

TEST_CASE("the iteration cap is reported when the adaptive rule wants more") {
    Random rng(3);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{3000, 0.3, 0.005, 1.0, 1.0});
    ConsensusOptions o{0.015};
    o.max_iterations = 5;
    const auto r = Ransac<Plane<float>>(o).fit(PointCloud(scene.points), 1);
    CHECK(r.stop_reason == StopReason::MaxIterations);
    CHECK(r.iterations == 5);
    CHECK(r.statistics.samples_drawn == 5);
}

TEST_CASE("PROSAC needs fewer samples than RANSAC when quality correlates with inliers") {
    std::size_t prosac_samples = 0, ransac_samples = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        Random rng(seed);
        const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{5000, 0.25, 0.003, 1.0, 1.0});
        const PointCloud cloud(scene.points);
        const auto quality = informative_quality(scene, rng);
        const ConsensusOptions o{0.01};
        Prosac<Plane<float>> prosac(o);
        prosac.sampler().set_quality(quality);
        const auto p = prosac.fit(cloud, seed);
        const auto r = Ransac<Plane<float>>(o).fit(cloud, seed);
        REQUIRE(p.found());
        REQUIRE(r.found());
        CHECK(deg(p.model->cast<double>().angle_to(scene.truth)) < 1.0);
        prosac_samples += p.statistics.samples_drawn;
        ransac_samples += r.statistics.samples_drawn;
    }
    MESSAGE("samples over 10 scenes: PROSAC " << prosac_samples << ", RANSAC " << ransac_samples);
    CHECK(prosac_samples * 3 < ransac_samples);
}

TEST_CASE("PROSAC samples from the top of the order first (not uniformly)") {
    // With every point on the plane, the first samples must come from the best-ranked points.
    Random rng(4);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{10000, 1.0, 0.001, 1.0, 1.0});
    ProgressiveSampler sampler;
    std::vector<float> q(10000);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = float(i);  // the last index is best
    sampler.set_quality(q);
    auto state = sampler.start(10000, 3);
    Random draw_rng(1);
    std::array<Index, 3> s{};
    for (std::size_t t = 0; t < 100; ++t) {
        sampler.draw(state, draw_rng, t, s.data());
        for (const Index i : s) REQUIRE(i >= 10000 - 200);  // within the top 200 after 100 samples
    }
    CHECK(state.n <= 200);
    CHECK(state.n >= 100);
}

TEST_CASE("a refit never returns a model that breaks a constraint its hypothesis passed") {
    // The true plane is tilted 3 degrees from z; the constraint allows 2.5.
    // Noisy hypotheses can pass, their least-squares refit (about 3 degrees)
    // cannot; the engine must keep the unrefined hypothesis.
    std::size_t found = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        Random rng(seed);
        const Eigen::Vector3d n(std::sin(3.0 * kPi / 180), 0, std::cos(3.0 * kPi / 180));
        const auto scene = make_plane_scene(rng, Plane<double>::through(Eigen::Vector3d::Zero(), n), Eigen::Vector3d::Zero(),
                                            PlaneSceneSpec{2000, 0.9, 0.02, 0.3, 0.3});
        const auto constraint = normal_within_deg(Eigen::Vector3d::UnitZ(), 2.5);
        for (const Estimator e : {Estimator::Ransac, Estimator::Msac}) {
            const auto r = fit_with<Plane<float>, LocalOptimization>(e, PointCloud(scene.points), ConsensusOptions{0.05}, seed, constraint);
            if (!r.found()) continue;
            ++found;
            CHECK(deg(r.model->angle_to_axis(Eigen::Vector3f::UnitZ())) <= 2.5 + 1e-6);
        }
    }
    CHECK(found > 10);  // the constraint is satisfiable, so most runs find a model
}

TEST_CASE("constraints steer the estimator to the wanted plane") {
    // Floor (large, z = 0) and a wall (x = 2): ask for the wall.
    Random rng(8);
    const auto floor = make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitZ(), 0), Eigen::Vector3d(1, 0, 0),
                                        PlaneSceneSpec{6000, 1.0, 0.003, 2.0, 2.0});
    const auto wall = make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitX(), -2), Eigen::Vector3d(2, 0, 1),
                                       PlaneSceneSpec{2000, 1.0, 0.003, 1.0, 1.0});
    PointMatrix both(8000, 3);
    both << floor.points, wall.points;
    const PointCloud cloud(both);
    const ConsensusOptions o{0.01};
    const auto dominant = Ransac<Plane<float>>(o).fit(cloud, 1);
    REQUIRE(dominant.found());
    CHECK(deg(dominant.model->angle_to_axis(Eigen::Vector3f::UnitZ())) < 1.0);
    const auto constraint = normal_perpendicular_deg(Eigen::Vector3d::UnitZ(), 5.0) && MinInliers(1500);
    const auto w = Ransac<Plane<float>>(o).fit(cloud, 1, constraint);
    REQUIRE(w.found());
    CHECK(deg(w.model->angle_to_axis(Eigen::Vector3f::UnitX())) < 1.0);
    CHECK(w.inliers.size() >= 1900);
    CHECK(w.statistics.rejected_hypotheses > 0);
    // An unsatisfiable constraint: a result saying why.
    const auto none = Ransac<Plane<float>>(o).fit(
        cloud, 1, normal_within_deg(Eigen::Vector3d::UnitY(), 1.0) && PlaneHeightRange(Eigen::Vector3d::UnitY(), 5.0, 6.0));
    CHECK_FALSE(none.found());
    CHECK(none.stop_reason == StopReason::NoValidModel);
    CHECK(none.message.find("rejected before scoring") != std::string::npos);
}

TEST_CASE("a constraint with hypothesis stages only costs no inlier lists and changes nothing it accepts") {
    // Such a constraint has judged every scored hypothesis before scoring, so
    // the engine treats a new best as final (no inlier list per new best, the
    // batch's earlier hypotheses may raise the bail-out reference): the fit
    // must equal the unconstrained one exactly when the constraint accepts
    // everything. 40k points, so the bail-out test and block-major scoring run.
    Random rng(21);
    const auto scene = make_plane_scene(rng, Plane<double>(Eigen::Vector3d(0.1, 0.2, 1.0).normalized(), -1.0), Eigen::Vector3d(0, 0, 1),
                                        PlaneSceneSpec{40000, 0.4, 0.004, 2.0, 2.0});
    const PointCloud cloud(scene.points);
    int calls = 0;
    const auto everything = hypothesis_constraint([&](const Plane<float>&) {
        ++calls;
        return true;
    });
    const auto also_everything = everything && normal_within_deg(Eigen::Vector3d::UnitZ(), 90.0);
    static_assert(!detail::has_consensus_stage<decltype(also_everything), Plane<float>, CloudView>::value,
                  "a conjunction of hypothesis stages has no consensus stage");
    static_assert(detail::has_consensus_stage<decltype(everything && MinInliers(1)), Plane<float>, CloudView>::value,
                  "a conjunction with a consensus branch keeps it");
    static_assert(detail::has_consensus_stage<decltype(!everything), Plane<float>, CloudView>::value,
                  "a negation is decided on the whole candidate");
    for (const unsigned threads : {1u, 2u})
        for (const Estimator e : {Estimator::Ransac, Estimator::Msac}) {
            CAPTURE(threads);
            const std::string estimator_name = to_string(e);
            CAPTURE(estimator_name);
            ConsensusOptions o{0.01};
            o.threads = threads;
            const auto plain = fit_with<Plane<float>>(e, cloud, o, 5);
            calls = 0;
            const auto judged = fit_with<Plane<float>>(e, cloud, o, 5, also_everything);
            REQUIRE(plain.found());
            REQUIRE(judged.found());
            CHECK(calls > 0);
            CHECK(judged.model->normal() == plain.model->normal());
            CHECK(judged.model->offset() == plain.model->offset());
            CHECK(judged.inliers == plain.inliers);
            CHECK(judged.iterations == plain.iterations);
            CHECK(judged.statistics.early_exits == plain.statistics.early_exits);
        }
}

TEST_CASE("hostile input gives a clear error or a result with its reason") {
    const ConsensusOptions o{0.01};
    const Ransac<Plane<float>> ransac(o);
    SUBCASE("empty cloud") {
        const auto r = ransac.fit(PointCloud(), 1);
        CHECK(r.stop_reason == StopReason::TooFewPoints);
        CHECK_FALSE(r.found());
        CHECK(r.message.find("0 points") != std::string::npos);
    }
    SUBCASE("fewer than 3 points") {
        PointMatrix p(2, 3);
        p << 0, 0, 0, 1, 1, 1;
        CHECK(ransac.fit(PointCloud(p), 1).stop_reason == StopReason::TooFewPoints);
    }
    SUBCASE("all NaN") {
        const PointMatrix p = PointMatrix::Constant(100, 3, std::numeric_limits<float>::quiet_NaN());
        const PointCloud cloud(p);
        CHECK(cloud.dropped_non_finite() == 100);
        CHECK(ransac.fit(cloud, 1).stop_reason == StopReason::TooFewPoints);
        // An unchecked view with NaN is refused with the count and first index.
        try {
            (void)ransac.fit(view_of(p), 1);
            FAIL("expected InvalidArgument");
        } catch (const InvalidArgument& e) {
            CHECK(std::string(e.what()).find("100 non-finite") != std::string::npos);
        }
    }
    SUBCASE("collinear points") {
        PointMatrix p(500, 3);
        for (int i = 0; i < 500; ++i) p.row(i) << float(i) * 0.01f, float(i) * 0.02f, 1.f - float(i) * 0.01f;
        const auto r = ransac.fit(PointCloud(p), 1);
        CHECK_FALSE(r.found());
        CHECK(r.stop_reason == StopReason::NoValidModel);
        CHECK(r.statistics.degenerate_samples == r.iterations);
        CHECK(r.message.find("degenerate") != std::string::npos);
    }
    SUBCASE("all duplicates") {
        const PointMatrix p = PointMatrix::Constant(300, 3, 0.25f);
        const auto r = Msac<Plane<float>>(o).fit(PointCloud(p), 1);
        CHECK_FALSE(r.found());
        CHECK(r.stop_reason == StopReason::NoValidModel);
    }
    SUBCASE("bad parameters name themselves") {
        PointMatrix p = PointMatrix::Random(100, 3);
        const PointCloud cloud(p);
        for (const double t : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()})
            CHECK_THROWS_WITH_AS(Ransac<Plane<float>>(ConsensusOptions{t}).fit(cloud, 1), doctest::Contains("threshold"), InvalidArgument);
        for (const double c : {0.0, 1.0, 1.5, -0.2})
            CHECK_THROWS_WITH_AS(Ransac<Plane<float>>(ConsensusOptions{0.01, c}).fit(cloud, 1), doctest::Contains("confidence"), InvalidArgument);
        CHECK_THROWS_WITH_AS(Ransac<Plane<float>>(ConsensusOptions{0.01, 0.99, 0}).fit(cloud, 1), doctest::Contains("max_iterations"),
                             InvalidArgument);
        ConsensusOptions bad_threads{0.01};
        bad_threads.threads = 0;
        CHECK_THROWS_WITH_AS(Ransac<Plane<float>>(bad_threads).fit(cloud, 1), doctest::Contains("threads"), InvalidArgument);
        ConsensusOptions bad_budget{0.01};
        bad_budget.time_budget_ms = -1.0;
        CHECK_THROWS_WITH_AS(Ransac<Plane<float>>(bad_budget).fit(cloud, 1), doctest::Contains("time_budget_ms"), InvalidArgument);
    }
    SUBCASE("PROSAC without or with a wrong quality") {
        PointMatrix p = PointMatrix::Random(100, 3);
        const PointCloud cloud(p);
        Prosac<Plane<float>> prosac(o);
        CHECK_THROWS_WITH_AS(prosac.fit(cloud, 1), doctest::Contains("quality"), InvalidArgument);
        prosac.sampler().set_quality(std::vector<float>(99, 1.f));
        CHECK_THROWS_WITH_AS(prosac.fit(cloud, 1), doctest::Contains("99 entries for 100"), InvalidArgument);
        std::vector<float> q(100, 1.f);
        q[7] = std::nanf("");
        CHECK_THROWS_WITH_AS(prosac.sampler().set_quality(q), doctest::Contains("index 7"), InvalidArgument);
        CHECK_THROWS_AS(prosac.sampler().set_order({0, 0, 1}), InvalidArgument);
        CHECK_THROWS_AS(fit_with<Plane<float>>(Estimator::Prosac, cloud, o, 1), InvalidArgument);
    }
}

TEST_CASE("LMedS reports the robust scale and its 2.5-sigma inliers") {
    Random rng(12);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{4000, 0.7, 0.004, 1.0, 1.0});
    const auto r = Lmeds<Plane<float>, NoRefit>(ConsensusOptions{0.01}).fit(PointCloud(scene.points), 1);
    REQUIRE(r.found());
    // sqrt(median r^2) of the best model is about 0.6745 sigma for Gaussian inliers when they are the majority.
    const double robust_sigma = 1.4826 * (1 + 5.0 / (4000 - 3)) * std::sqrt(r.score);
    CHECK(robust_sigma > 0.002);
    CHECK(robust_sigma < 0.012);
    std::size_t tp = 0;
    for (const Index i : r.inliers) tp += scene.is_inlier[i];
    CHECK(double(tp) / double(scene.inlier_count) > 0.9);
    CHECK(double(tp) / double(r.inliers.size()) > 0.9);
}

TEST_CASE("MLESAC can estimate sigma from the residuals") {
    Random rng(13);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{3000, 0.5, 0.003, 1.0, 1.0});
    Mlesac<Plane<float>> mlesac(ConsensusOptions{0.02});
    mlesac.scorer().estimate_sigma = true;
    const auto r = mlesac.fit(PointCloud(scene.points), 2);
    check_recovered(r, scene, 0.5, 0.95);
    mlesac.scorer().em_iterations = 0;
    CHECK_THROWS_AS(mlesac.fit(PointCloud(scene.points), 2), InvalidArgument);
}

TEST_CASE("sequential extraction finds floor and two walls") {
    Random rng(21);
    const auto floor = make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitZ(), 0), Eigen::Vector3d(0, 0, 0),
                                        PlaneSceneSpec{5000, 1.0, 0.003, 2.0, 2.0});
    const auto wall1 = make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitX(), -2.5), Eigen::Vector3d(2.5, 0, 1),
                                        PlaneSceneSpec{3000, 1.0, 0.003, 1.0, 1.0});
    const auto wall2 = make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitY(), -2.5), Eigen::Vector3d(0, 2.5, 1),
                                        PlaneSceneSpec{2000, 1.0, 0.003, 1.0, 1.0});
    const auto clutter = make_random_plane_scene(rng, PlaneSceneSpec{1000, 0.0, 0.0, 1.0, 2.0});
    PointMatrix all(11000, 3);
    all << floor.points, wall1.points, wall2.points, clutter.points;
    const auto result = extract_sequential(Ransac<Plane<float>>(ConsensusOptions{0.01}), PointCloud(all), SequentialOptions{5, 500}, 3);
    REQUIRE(result.models.size() == 3);
    const Eigen::Vector3f axes[] = {Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY()};
    const std::size_t sizes[] = {5000, 3000, 2000};
    std::set<Index> seen;
    for (std::size_t k = 0; k < 3; ++k) {
        CAPTURE(k);
        CHECK(deg(result.models[k].model->angle_to_axis(axes[k])) < 1.0);
        CHECK(result.models[k].inliers.size() >= sizes[k] * 95 / 100);
        for (const Index i : result.models[k].inliers) CHECK(seen.insert(i).second);  // no point claimed twice
    }
    CHECK(result.stop_message.find("min_inliers") != std::string::npos);
    CHECK_THROWS_AS(extract_sequential(Ransac<Plane<float>>(ConsensusOptions{0.01}), PointCloud(all), SequentialOptions{0, 1}), InvalidArgument);
}

TEST_CASE("the runtime facade picks estimators by name") {
    CHECK(estimator_from_string("RANSAC") == Estimator::Ransac);
    CHECK(estimator_from_string("msac") == Estimator::Msac);
    CHECK(estimator_from_string("MLESAC") == Estimator::Mlesac);
    CHECK(estimator_from_string("lmeds") == Estimator::Lmeds);
    CHECK(estimator_from_string("Prosac") == Estimator::Prosac);
    CHECK_THROWS_WITH_AS(estimator_from_string("rrransac"), doctest::Contains("choose ransac"), InvalidArgument);
    for (const Estimator e : all_estimators()) CHECK(estimator_from_string(to_string(e)) == e);
}

TEST_CASE("strided views (PCL PointXYZ layout) fit without a copy") {
    Random rng(31);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{3000, 0.5, 0.003, 1.0, 1.0});
    struct P {
        float x, y, z, pad;
    };
    std::vector<P> structs(3000);
    for (int i = 0; i < 3000; ++i) structs[std::size_t(i)] = {scene.points(i, 0), scene.points(i, 1), scene.points(i, 2), 0.f};
    const auto view = view_of_structs(structs.data(), structs.size(), sizeof(P));
    const auto a = Ransac<Plane<float>>(ConsensusOptions{0.01}).fit(view, 5);
    const auto b = Ransac<Plane<float>>(ConsensusOptions{0.01}).fit(PointCloud(scene.points), 5);
    REQUIRE(a.found());
    REQUIRE(b.found());
    CHECK(a.inliers == b.inliers);
    CHECK(a.model->normal().isApprox(b.model->normal()));
}

namespace {
/// A plane model with only the required hooks (no fused count_within kernel).
struct BarePlane {
    using Scalar = float;
    static constexpr std::size_t kSampleSize = 3, kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;
    Plane<float> plane;
    template <class V>
    static std::size_t solve(const V& v, const Index* s, BarePlane* out) { return Plane<float>::solve(v, s, &out->plane); }
    template <class V>
    void residuals(const V& v, Index begin, Index count, float* out) const { plane.residuals(v, begin, count, out); }
    template <class V>
    static std::optional<BarePlane> refit(const V& v, const std::vector<Index>& inliers, const BarePlane& hint) {
        const auto r = Plane<float>::refit(v, inliers, hint.plane);
        if (!r) return std::nullopt;
        return BarePlane{*r};
    }
};
}  // namespace

TEST_CASE("a model with only the required hooks works with every estimator and gives the fused kernel's answer") {
    Random rng(41);
    const auto scene = make_random_plane_scene(rng, PlaneSceneSpec{5000, 0.6, 0.003, 1.0, 1.0});
    const PointCloud cloud(scene.points);
    const auto quality = informative_quality(scene, rng);
    for (const Estimator e : all_estimators()) {
        const std::string estimator_name = to_string(e);
        CAPTURE(estimator_name);
        const auto bare = fit_with<BarePlane>(e, cloud, ConsensusOptions{0.01}, 3, NoConstraint{}, EstimatorInputs{&quality});
        const auto fused = fit_with<Plane<float>>(e, cloud, ConsensusOptions{0.01}, 3, NoConstraint{}, EstimatorInputs{&quality});
        REQUIRE(bare.found());
        REQUIRE(fused.found());
        CHECK(bare.inliers == fused.inliers);
    }
}

TEST_CASE("inlier marks and their expansion equal a plain scan, for every count and pattern") {
    // mark_below and expand_mask take the SIMD paths (AVX-512 compare masks
    // and compress, or SSE2 movemask) where the build targets them; the
    // reference here is the scalar definition.
    Random rng(2024);
    for (const Index count : {Index(1), Index(15), Index(16), Index(63), Index(64), Index(65), Index(777), Index(2048)}) {
        for (const double share : {0.0, 0.03, 0.5, 0.97, 1.0}) {
            CAPTURE(count);
            CAPTURE(share);
            std::vector<float> r(count);
            for (auto& v : r) v = rng.uniform01() < share ? 0.5f : 2.0f;
            if (count > 3) r[2] = std::numeric_limits<float>::quiet_NaN();  // NaN is never below
            std::vector<std::uint64_t> words((count + 63) / 64, ~std::uint64_t(0));
            const Index marked = detail::mark_below(r.data(), count, 1.0f, words.data());
            std::vector<Index> expected;
            for (Index i = 0; i < count; ++i)
                if (r[i] < 1.0f) expected.push_back(1000 + i);
            CHECK(marked == expected.size());
            // A guard past the end: the expansion writes exactly `marked` indices.
            std::vector<Index> out(expected.size() + 16, Index(7));
            CHECK(detail::expand_mask(words.data(), count, 1000, out.data()) == marked);
            CHECK(std::equal(expected.begin(), expected.end(), out.begin()));
            CHECK(std::all_of(out.begin() + std::ptrdiff_t(expected.size()), out.end(), [](Index v) { return v == 7; }));
        }
    }
}
