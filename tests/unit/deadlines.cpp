// Deadlines (issue 12): with a time budget set, every engine returns within
// the budget plus one hypothesis (a sample's scoring, a Hough candidate or
// direction pass, a grown region) and says StopReason::Deadline.
//
// Not timing-flaky: a zero budget is exact (the clock never reads below 0,
// so nothing may run), and the positive budgets are checked against work
// that would take seconds without the deadline, with a slack of 50 ms plus
// twice the measured cost of one hypothesis (with the engine's set-up) on
// this machine under its current load (sanitizers included). The overshoot itself is measured by
// benchmarks/bench_deadline.cpp, not here.
//
// Also the regressions the engine fuzzers (tests/fuzz/) found, one test each.
#include <doctest/doctest.h>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/region/region_growing.hpp>
#include <shapesac/spatial/plane_hull.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <chrono>
#include <thread>
#include <vector>

using namespace shapesac;

namespace {

constexpr double kSlackMs = 50.0;

/// 200,000 points, 5 % on a plane: the adaptive rule wants ~37,000 samples,
/// seconds of work, so only the deadline can end a run within milliseconds.
const PointCloud& hard_cloud() {
    static const PointCloud cloud = [] {
        Random rng(12);
        return PointCloud(testing::make_random_plane_scene(rng, testing::PlaneSceneSpec{200000, 0.05, 0.004, 1.0, 1.0}).points);
    }();
    return cloud;
}

/// An organized 64 x 48 frame of a tilted plane (for the region engines).
PointCloud small_frame() {
    const int w = 64, h = 48;
    PointMatrix px(w * h, 3);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) px.row(r * w + c) << float(c) * 0.01f, float(r) * 0.01f, 1.f + 0.002f * float(c);
    return PointCloud::organized(w, h, px);
}

}  // namespace

TEST_CASE("deadline: a zero budget stops every engine before its first hypothesis") {
    const PointCloud& cloud = hard_cloud();
    ConsensusOptions o{0.01};
    o.time_budget_ms = 0.0;
    std::vector<float> quality(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) quality[i] = float(i % 97);
    for (const Estimator e : all_estimators()) {
        CAPTURE(to_string(e));
        for (const unsigned threads : {1u, 3u}) {
            o.threads = threads;
            const auto r = fit_with<Plane<float>>(e, cloud, o, 1, NoConstraint{}, EstimatorInputs{&quality});
            CHECK(r.stop_reason == StopReason::Deadline);
            CHECK_FALSE(r.found());
            CHECK(r.iterations == 0);
        }
    }
    hough::RhtOptions rho;
    rho.time_budget_ms = 0.0;
    const auto rht = hough::RandomizedHough(rho).detect(cloud, 1);
    CHECK(rht.stop_reason == StopReason::Deadline);
    CHECK(rht.empty());
    CHECK(rht.iterations == 0);

    hough::StandardHoughOptions sho;
    sho.time_budget_ms = 0.0;
    const auto sht = hough::StandardHough(sho).detect(cloud, 1);
    CHECK(sht.stop_reason == StopReason::Deadline);
    CHECK(sht.empty());
    CHECK(sht.message.find("deadline") != std::string::npos);

    const PointCloud frame = small_frame();
    const region::PixelGrid grid(frame);
    const region::SpdField field = region::spd_field(frame, grid);
    REQUIRE(field.valid_count() > 1000);
    const region::GridNeighbours query(grid);
    region::PlaneGrowingOptions g;
    region::IndexOrder unbudgeted(frame.size());
    REQUIRE(region::grow_planes(query, frame, field, unbudgeted, g).regions.size() == 1);  // without a budget: the plane
    g.time_budget_ms = 0.0;
    region::IndexOrder order(frame.size());
    const auto grown = region::grow_planes(query, frame, field, order, g);
    CHECK(grown.regions.deadline_reached);
    CHECK(grown.regions.size() == 0);
    CHECK(grown.regions.seeds_offered == 0);
}

TEST_CASE("deadline: every estimator returns within the budget plus one hypothesis") {
    const PointCloud& cloud = hard_cloud();
    std::vector<float> quality(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) quality[i] = float(i % 97);
    for (const Estimator e : all_estimators()) {
        for (const unsigned threads : {1u, 2u}) {
            CAPTURE(to_string(e));
            CAPTURE(threads);
            ConsensusOptions one{0.01, 0.99, 1};  // one hypothesis (and the final refit): its cost here and now
            one.threads = threads;
            const double hypothesis_ms = fit_with<Plane<float>>(e, cloud, one, 1, NoConstraint{}, EstimatorInputs{&quality}).elapsed_ms;
            ConsensusOptions o{0.01, 0.99, 100000000};
            o.threads = threads;
            o.time_budget_ms = 20.0;
            const auto r = fit_with<Plane<float>>(e, cloud, o, 1, NoConstraint{}, EstimatorInputs{&quality});
            CHECK(r.stop_reason == StopReason::Deadline);
            CHECK(r.elapsed_ms <= *o.time_budget_ms + 2.0 * hypothesis_ms + kSlackMs);
        }
    }
    // A model with another solver and scorer path.
    PointMatrix normals = PointMatrix::Zero(cloud.size(), 3);
    normals.col(2).setOnes();
    const PointCloud with_normals(cloud.points(), normals);
    ConsensusOptions o{0.01, 0.99, 100000000};
    o.time_budget_ms = 20.0;
    const auto c = Msac<Cylinder<float>>(o).fit(with_normals, 1);
    CHECK(c.elapsed_ms <= *o.time_budget_ms + kSlackMs + 100.0);
}

TEST_CASE("deadline: the Hough engines return within the budget plus one candidate or direction pass") {
    const PointCloud& cloud = hard_cloud();
    SUBCASE("randomized Hough: every triple a candidate, none accepted") {
        hough::RhtOptions o;
        o.accum_max = 1;                 // each vote fills a cell: a pass over all points per triple
        o.min_inliers = cloud.size();    // ... and every candidate is rejected
        o.max_rejected = 1000000;
        o.remove_rejected_inliers = false;
        o.max_iterations = 100000000;
        hough::RhtOptions one = o;
        one.max_iterations = 1;
        // The set-up and one candidate, here and now; the budget leaves room for them.
        const double candidate_ms = hough::RandomizedHough(one).detect(cloud, 1).elapsed_ms;
        o.time_budget_ms = 20.0 + 2.0 * candidate_ms;
        const auto r = hough::RandomizedHough(o).detect(cloud, 1);
        CHECK(r.stop_reason == StopReason::Deadline);
        CHECK(r.candidates > 0);
        CHECK(r.elapsed_ms <= *o.time_budget_ms + 2.0 * candidate_ms + kSlackMs);
    }
    SUBCASE("standard Hough: 200,000 voters x 10,314 directions is seconds of voting") {
        hough::StandardHoughOptions o;
        // One direction cell: the set-up, one voting pass and one peak, here and now.
        hough::StandardHoughOptions one = o;
        one.ball.phi_num = 1;
        one.ball.theta_num = 1;
        one.max_planes = 1;
        const double pass_ms = hough::StandardHough(one).detect(cloud, 1).elapsed_ms;
        o.time_budget_ms = 20.0;
        const auto r = hough::StandardHough(o).detect(cloud, 1);
        CHECK(r.stop_reason == StopReason::Deadline);
        CHECK(r.elapsed_ms <= *o.time_budget_ms + 2.0 * pass_ms + kSlackMs);
    }
}

namespace {
/// A region predicate whose every seed costs 1 ms of wall time: growing
/// 2,000 seeds would take two seconds.
struct SlowSeeds {
    bool begin(Index) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        return true;
    }
    bool accept(Index, Index) const { return false; }
};
struct Isolated {
    Index n;
    Index size() const noexcept { return n; }
    template <class F>
    void for_each_neighbour(Index, F&&) const {}
};
}  // namespace

TEST_CASE("deadline: region growing returns within the budget plus one region") {
    const Isolated query{2000};
    SlowSeeds predicate;
    region::IndexOrder order(query.size());
    region::GrowingOptions o;
    o.time_budget_ms = 20.0;
    const Stopwatch clock;
    const auto r = region::grow_regions(query, predicate, order, o);
    const double elapsed = clock.elapsed_ms();
    CHECK(r.deadline_reached);
    CHECK(r.size() >= 1);
    CHECK(r.size() < 2000);
    CHECK(elapsed <= *o.time_budget_ms + kSlackMs);
    // Without the budget every seed grows its (one-point) region.
    SlowSeeds again;
    region::IndexOrder all(50);
    const auto full = region::grow_regions(Isolated{50}, again, all, region::GrowingOptions{});
    CHECK_FALSE(full.deadline_reached);
    CHECK(full.size() == 50);
}

TEST_CASE("deadline: a negative or NaN budget is refused by every engine") {
    ConsensusOptions o{0.01};
    o.time_budget_ms = -1.0;
    CHECK_THROWS_AS(Ransac<Plane<float>>(o).fit(hard_cloud(), 1), InvalidArgument);
    hough::StandardHoughOptions sho;
    sho.time_budget_ms = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(hough::StandardHough{sho}, InvalidArgument);
    hough::RhtOptions rho;
    rho.time_budget_ms = -0.5;
    CHECK_THROWS_AS(hough::RandomizedHough{rho}, InvalidArgument);
    region::GrowingOptions g;
    g.time_budget_ms = -1.0;
    CHECK_THROWS_AS(g.validate(), InvalidArgument);
    region::PlaneGrowingOptions pg;
    pg.time_budget_ms = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(pg.validate(), InvalidArgument);
}

TEST_CASE("fuzz regression (fuzz_spatial): a plane far from the origin gives a hull area >= 0, not rounding noise") {
    // A unit square and planes whose offset is up to 1e30: the projected
    // coordinates share an offset of about |d| * 1e-16, which the absolute
    // shoelace formula squared into a signed error of up to 1e12.
    PointMatrix square(4, 3);
    square << 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f;
    const PointCloud cloud(square);
    Random rng(3);
    for (const float d : {1e10f, 1e20f, 1e30f, -1e30f}) {
        for (int k = 0; k < 20; ++k) {
            const Eigen::Vector3f n = (Eigen::Vector3f::UnitZ() + 0.3f * Eigen::Vector3f(float(rng.normal()), float(rng.normal()), 0.f)).normalized();
            CAPTURE(d);
            const auto hull = spatial::plane_hull(cloud, n, d);
            CHECK(std::isfinite(hull.area));
            CHECK(hull.area >= 0.0);
            CHECK(hull.area <= 2.0);  // the square projects to at most its own area (1); not noise of 1e12
        }
    }
    const auto exact = spatial::plane_hull(cloud, Eigen::Vector3f::UnitZ(), 0.f);
    CHECK(exact.area == doctest::Approx(1.0));
}
