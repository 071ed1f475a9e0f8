// The Randomized Hough Transform with the ball accumulator (paper 002, Table I
// defaults): every plane of a room (floor, two walls, table) within the
// accumulator's resolution and then within the threshold after the refit;
// determinism; constraint predicates; hostile input; the road of a real KITTI
// frame against its published plane.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/constraints/region_of_interest.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include "hough_scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

using namespace shapesac;
using namespace shapesac::hough;
using hough_test::make_room;
using hough_test::Room;

namespace {

double deg(double rad) { return rad * 180.0 / kPi; }

/// The found plane that matches `truth` best (smallest angle, then offset).
const Result<Plane<float>>* match(const HoughResult& r, const Plane<double>& truth, double max_angle_rad, double max_offset) {
    const Result<Plane<float>>* best = nullptr;
    for (const auto& p : r.planes) {
        const Plane<double> m = p.model->cast<double>();
        if (m.angle_to(truth) <= max_angle_rad && m.offset_difference(truth) <= max_offset) best = &p;
    }
    return best;
}

/// The four corners of a true patch (half-size `extent`), to measure a found plane over the whole patch.
std::vector<Eigen::Vector3d> corners(const hough_test::TruePlane& t, double extent) {
    const auto [u, v] = shapesac::testing::orthonormal_basis(t.plane.normal());
    const Eigen::Vector3d c = t.plane.project(t.center);
    return {c + extent * (u + v), c + extent * (u - v), c - extent * (u + v), c - extent * (u - v)};
}

void check_inliers_disjoint_sorted(const HoughResult& r, Index n) {
    std::vector<int> owner(n, 0);
    std::size_t out_of_range = 0, shared = 0;
    for (const auto& p : r.planes) {
        CHECK(std::is_sorted(p.inliers.begin(), p.inliers.end()));
        for (const Index i : p.inliers) {
            if (i >= n) {
                ++out_of_range;
                continue;
            }
            shared += owner[i]++ != 0;
        }
    }
    CHECK(out_of_range == 0);
    CHECK(shared == 0);
}

RhtOptions four_planes() {
    RhtOptions o;  // Table I
    o.max_planes = 4;
    return o;
}

}  // namespace

TEST_CASE("rht: Table I defaults") {
    const RhtOptions o;
    CHECK(o.ball.rho_num == 7);
    CHECK(o.ball.phi_num == 90);
    CHECK(o.ball.theta_num == 180);
    CHECK(o.ball.rho_max == 5.0);
    CHECK(o.accum_max == 10);
    CHECK(o.max_iterations == 10000);
    CHECK(o.threshold == 0.05);
    CHECK(o.min_distance == 0.0);
    CHECK(o.max_distance >= 1.7e308);
}

TEST_CASE("rht: recovers every plane of a room, within the threshold after the refit") {
    const std::vector<double> extent = {1.5, 1.5, 1.3, 0.4};
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        CAPTURE(seed);
        const Room room = make_room(100 + seed);
        const PointCloud cloud = room.cloud();
        const HoughResult r = RandomizedHough(four_planes()).detect(cloud, seed);
        CHECK(r.stop_reason == StopReason::Converged);
        REQUIRE(r.size() == 4);
        check_inliers_disjoint_sorted(r, cloud.size());
        for (std::size_t k = 0; k < room.planes.size(); ++k) {
            const auto& t = room.planes[k];
            CAPTURE(t.name);
            const auto* found = match(r, t.plane, 1.0 * kPi / 180, 0.05);
            REQUIRE(found != nullptr);
            CHECK(found->found());
            CHECK(found->stop_reason == StopReason::Converged);
            const Plane<double> m = found->model->cast<double>();
            // The whole true patch lies within the inlier threshold of the plane.
            for (const auto& c : corners(t, extent[k])) CHECK(m.distance(c) < 0.05);
            CHECK(deg(m.angle_to(t.plane)) < 1.0);
            // Inliers: most of the plane's points, few others.
            std::size_t mine = 0;
            for (const Index i : found->inliers) mine += room.label[i] == int(k);
            CHECK(double(mine) / double(t.points) > 0.95);
            CHECK(double(mine) / double(found->inliers.size()) > 0.9);
            CHECK(found->score == -double(found->inliers.size()));
        }
    }
}

TEST_CASE("rht: without refit the plane is within the accumulator's resolution") {
    RhtOptions o = four_planes();
    o.refit_rounds = 0;  // the plane returned is the full cell's vote mean
    const BallLayout layout(o.ball);
    const Room room = make_room(7);
    const HoughResult r = RandomizedHough(o).detect(room.cloud(), 3);
    REQUIRE(r.size() == 4);
    for (const auto& t : room.planes) {
        CAPTURE(t.name);
        const auto truth_cell = layout.cell_of(t.plane);
        REQUIRE(truth_cell);
        const auto b = layout.bounds(*truth_cell);
        const double cell_angle = 2.0 * layout.direction_radius(b.ring);  // the vote mean lies in this cell or a neighbour
        const auto* found = match(r, t.plane, cell_angle, layout.rho_step());
        REQUIRE(found != nullptr);
        CHECK(found->statistics.refits == 0);
    }
    // The refit then improves on the cell: within a degree and 3 cm for all four.
    const HoughResult refit = RandomizedHough(four_planes()).detect(room.cloud(), 3);
    for (const auto& t : room.planes) CHECK(match(refit, t.plane, 1.0 * kPi / 180, 0.03) != nullptr);
}

TEST_CASE("rht: Borrmann's cell-centre candidate with a fine rho resolution") {
    RhtOptions o = four_planes();
    o.candidate = CandidatePlane::CellCentre;
    o.ball.rho_num = 100;  // 5 cm cells: the centre lies within the inlier band
    o.refit_rounds = 3;
    const Room room = make_room(11);
    const HoughResult r = RandomizedHough(o).detect(room.cloud(), 5);
    REQUIRE(r.size() == 4);
    for (const auto& t : room.planes) CHECK(match(r, t.plane, 1.0 * kPi / 180, 0.03) != nullptr);
}

TEST_CASE("rht: the ring-by-circumference and uniform layouts are selectable") {
    const Room room = make_room(13);
    for (const RingLayout layout : {RingLayout::Circumference, RingLayout::Uniform}) {
        CAPTURE(to_string(layout));
        RhtOptions o = four_planes();
        o.ball.layout = layout;
        const HoughResult r = RandomizedHough(o).detect(room.cloud(), 8);
        REQUIRE(r.size() == 4);
        for (const auto& t : room.planes) CHECK(match(r, t.plane, 1.0 * kPi / 180, 0.03) != nullptr);
    }
}

TEST_CASE("rht: the ball finds a plane with a polar normal as fast as any other; the array does not") {
    // Borrmann et al.'s argument for the ball: polar cells of a (theta x phi)
    // array are tiny, so a normal near +-z spreads its votes over many cells.
    const auto mean_iterations = [](RingLayout layout, double tilt) {
        Random rng(3);
        const Eigen::Vector3d n(std::sin(tilt), 0, std::cos(tilt));
        shapesac::testing::PlaneSceneSpec spec;
        spec.points = 2000;
        spec.inlier_share = 0.7;
        spec.noise_sigma = 0.01;
        const auto scene = shapesac::testing::make_plane_scene(rng, Plane<double>::through(n, n), n, spec);
        const PointCloud cloud(scene.points);
        RhtOptions o;
        o.ball.layout = layout;
        double total = 0;
        for (std::uint64_t seed = 0; seed < 10; ++seed) {
            const auto r = RandomizedHough(o).fit(cloud, seed);
            CHECK(r.found());
            total += double(r.iterations);
        }
        return total / 10;
    };
    const double ball_polar = mean_iterations(RingLayout::EqualArea, 0.0), array_polar = mean_iterations(RingLayout::Uniform, 0.0);
    const double ball_tilted = mean_iterations(RingLayout::EqualArea, 0.5);
    CHECK(array_polar > 5 * ball_polar);     // measured: about 3000 against 100 triples
    CHECK(ball_polar < 2 * ball_tilted);     // the ball does not care where the normal points
}

TEST_CASE("rht: paper 002's ground plane, r_s = 0.145 m below a rotated sensor") {
    Random rng(2026);
    for (int trial = 0; trial < 5; ++trial) {
        const Eigen::Vector3d down = shapesac::testing::random_unit_vector(rng);
        const Plane<double> ground = Plane<double>::through(0.145 * down, down);  // p_q = r_s n (paper 002, Eq. 1)
        shapesac::testing::PlaneSceneSpec spec;
        spec.points = 3000;
        spec.inlier_share = 0.8;
        spec.extent = 1.4;
        spec.outlier_extent = 1.0;
        spec.noise_sigma = 0.01;
        const auto scene = shapesac::testing::make_plane_scene(rng, ground, 0.145 * down, spec);
        const PointCloud cloud(scene.points);
        const Result<Plane<float>> r = RandomizedHough().fit(cloud, std::uint64_t(trial));
        REQUIRE(r.found());
        CHECK(deg(r.model->cast<double>().angle_to(ground)) < 1.0);
        const SphericalPlane s = to_spherical(*r.model);
        CHECK(s.rho == doctest::Approx(0.145).epsilon(0.1));
        // Eqs. 3-5: (theta, phi) give back the ground normal pointing away from the sensor.
        CHECK(normal_from_angles(s.theta, s.phi).dot(down) > 0.999);
    }
}

TEST_CASE("rht: the road of KITTI frame 000000 (real data)") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "kitti/velodyne/000000.bin");
    // float32 x y z reflectance per point (KITTI's Velodyne format).
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    REQUIRE(file);
    const auto bytes = std::size_t(file.tellg());
    REQUIRE(bytes % 16 == 0);
    std::vector<float> raw(bytes / 4);
    file.seekg(0);
    file.read(reinterpret_cast<char*>(raw.data()), std::streamsize(bytes));
    PointMatrix pts(Eigen::Index(bytes / 16), 3);
    for (Eigen::Index i = 0; i < pts.rows(); ++i)
        for (int k = 0; k < 3; ++k) pts(i, k) = raw[std::size_t(4 * i + k)];
    const PointCloud cloud(pts);
    REQUIRE(cloud.size() == 115384);
    // MANIFEST.md: AVOD's road plane in the Velodyne frame, n = (-0.0145, -0.0058, 0.9999), d = 1.747.
    const Plane<double> road(Eigen::Vector3d(-0.0145, -0.0058, 0.9999), 1.747);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        CAPTURE(seed);
        const auto r = RandomizedHough().fit(cloud, seed, normal_within_deg(Eigen::Vector3d::UnitZ(), 10.0));
        REQUIRE(r.found());
        // A real road is not one plane: within 2 degrees and 15 cm of the published fit.
        CHECK(deg(r.model->cast<double>().angle_to(road)) < 2.0);
        CHECK(r.model->cast<double>().offset_difference(road) < 0.15);
        CHECK(r.inliers.size() > 10000);
    }
}

TEST_CASE("rht: deterministic for a seed, whatever the view") {
    const Room room = make_room(21);
    const PointCloud cloud = room.cloud();
    const RandomizedHough rht(four_planes());
    const HoughResult a = rht.detect(cloud, 42), b = rht.detect(view_of(room.points), 42);
    REQUIRE(a.size() == b.size());
    CHECK(a.iterations == b.iterations);
    CHECK(a.votes == b.votes);
    for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a.planes[k].model->coefficients() == b.planes[k].model->coefficients());
        CHECK(a.planes[k].inliers == b.planes[k].inliers);
        CHECK(a.planes[k].iterations == b.planes[k].iterations);
    }
    const HoughResult c = rht.detect(cloud, 43);
    CHECK(c.size() == 4);
    CHECK(c.iterations != a.iterations);  // another seed draws other triples
    // fit() is the first plane of a one-plane run.
    RhtOptions one = four_planes();
    one.max_planes = 1;
    const Result<Plane<float>> f = rht.fit(cloud, 42);
    const HoughResult d = RandomizedHough(one).detect(cloud, 42);
    REQUIRE(f.found());
    CHECK(f.model->coefficients() == d.planes[0].model->coefficients());
    CHECK(f.inliers == d.planes[0].inliers);
}

TEST_CASE("rht: constraint predicates are respected") {
    const Room room = make_room(31);
    const PointCloud cloud = room.cloud();
    const auto check_all_accepted = [&](const HoughResult& r, const auto& c) {
        for (const auto& p : r.planes) CHECK(accepts(c, *p.model, Consensus<CloudView>{cloud.view(), p.inliers}));
    };

    SUBCASE("hypothesis: horizontal planes only (the walls never vote)") {
        const auto c = normal_within_deg(Eigen::Vector3d::UnitY(), 10.0);
        const HoughResult r = RandomizedHough(four_planes()).detect(cloud, 1, c);
        check_all_accepted(r, c);
        CHECK(match(r, room.planes[0].plane, 0.01, 0.02) != nullptr);  // floor
        // The table's inlier band also cuts the walls (still present here), so it is tilted a little.
        CHECK(match(r, room.planes[3].plane, 3.0 * kPi / 180, 0.1) != nullptr);  // table
        for (const auto& p : r.planes) CHECK(deg(p.model->angle_to_axis(Eigen::Vector3f::UnitY())) <= 10.0);
        CHECK(r.statistics.rejected_hypotheses > 0);
    }
    SUBCASE("consensus: at least 5000 inliers leaves only the floor") {
        RhtOptions o = four_planes();
        o.max_rejected = 6;
        const MinInliers c(5000);
        const HoughResult r = RandomizedHough(o).detect(cloud, 2, c);
        check_all_accepted(r, c);
        REQUIRE(r.size() == 1);
        CHECK(match(r, room.planes[0].plane, 0.01, 0.02) != nullptr);
        CHECK(r.rejected_candidates >= 1);
        CHECK(r.statistics.rejected_consensus == r.rejected_candidates);
    }
    SUBCASE("sample: triples from x > -1.5 m only never find the left wall") {
        const auto c = within(BoxRegion(Eigen::Vector3d(-1.5, -5, -5), Eigen::Vector3d(5, 5, 10)));
        const HoughResult r = RandomizedHough(four_planes()).detect(cloud, 3, c);
        check_all_accepted(r, c);
        CHECK(match(r, room.planes[2].plane, 0.2, 0.3) == nullptr);
        CHECK(match(r, room.planes[0].plane, 0.01, 0.02) != nullptr);
        CHECK(r.statistics.degenerate_samples > 0);
    }
    SUBCASE("the same constraint object the engine takes, composed") {
        const auto c = normal_within_deg(Eigen::Vector3d::UnitY(), 10.0) && MinInliers(2000);
        const Result<Plane<float>> r = RandomizedHough(four_planes()).fit(cloud, 4, c);
        REQUIRE(r.found());
        CHECK(r.inliers.size() >= 2000);
        HoughResult one;
        one.planes.push_back(r);
        CHECK(match(one, room.planes[0].plane, 0.01, 0.02) != nullptr);
    }
}

TEST_CASE("rht: stops for the stated reasons") {
    const Room room = make_room(41);
    const PointCloud cloud = room.cloud();
    SUBCASE("iteration cap") {
        RhtOptions o = four_planes();
        o.max_iterations = 20;
        const HoughResult r = RandomizedHough(o).detect(cloud, 1);
        CHECK(r.stop_reason == StopReason::MaxIterations);
        CHECK(r.iterations == 20);
        CHECK(r.message.find("iteration cap") != std::string::npos);
        CHECK_FALSE(r.first().found());
        CHECK(r.first().message == r.message);
    }
    SUBCASE("deadline") {
        RhtOptions o = four_planes();
        o.time_budget_ms = 0.0;
        const HoughResult r = RandomizedHough(o).detect(cloud, 1);
        CHECK(r.stop_reason == StopReason::Deadline);
        CHECK(r.empty());
    }
    SUBCASE("too few points left") {
        RhtOptions o = four_planes();
        o.max_planes = 10;
        o.min_inliers = 800;  // the clutter cannot hold a plane of 800
        o.max_rejected = 100;
        const HoughResult r = RandomizedHough(o).detect(cloud, 1);
        CHECK(r.size() == 4);
        CHECK((r.stop_reason == StopReason::TooFewPoints || r.stop_reason == StopReason::MaxIterations ||
               r.stop_reason == StopReason::NoValidModel));
        CHECK(r.stop_reason != StopReason::Converged);
        CHECK(r.remaining_points < cloud.size());
    }
    SUBCASE("too many rejected candidates") {
        RhtOptions o = four_planes();
        o.max_rejected = 2;
        const HoughResult r = RandomizedHough(o).detect(cloud, 1, MinInliers(100000));
        CHECK(r.stop_reason == StopReason::NoValidModel);
        CHECK(r.rejected_candidates == 2);
        CHECK(r.message.find("rejected") != std::string::npos);
        CHECK(r.empty());
        CHECK(r.remaining_points < cloud.size());  // paper 002: a false plane's inliers are deleted
        o.remove_rejected_inliers = false;           // ... or only its cell is emptied
        const HoughResult kept = RandomizedHough(o).detect(cloud, 1, MinInliers(100000));
        CHECK(kept.rejected_candidates == 2);
        CHECK(kept.remaining_points == cloud.size());
    }
}

TEST_CASE("rht: hostile input") {
    const RandomizedHough rht;
    for (int n = 0; n < 3; ++n) {
        PointMatrix m = PointMatrix::Random(n, 3);
        const HoughResult r = rht.detect(PointCloud(m), 1);
        CHECK(r.stop_reason == StopReason::TooFewPoints);
        CHECK(r.message.find("a plane needs 3") != std::string::npos);
        CHECK_FALSE(rht.fit(PointCloud(m), 1).found());
    }
    {
        PointMatrix same(50, 3);
        same.rowwise() = Eigen::RowVector3f(1, 2, 3);
        const HoughResult r = rht.detect(PointCloud(same), 1);
        CHECK(r.stop_reason == StopReason::NoValidModel);
        CHECK(r.message.find("coincide") != std::string::npos);
    }
    {
        PointMatrix line(200, 3);
        for (int i = 0; i < 200; ++i) line.row(i) = Eigen::RowVector3f(0.01f * float(i), 0.02f * float(i), 1.0f);
        RhtOptions o;
        o.max_iterations = 500;
        const HoughResult r = RandomizedHough(o).detect(PointCloud(line), 1);
        CHECK(r.empty());
        CHECK(r.stop_reason == StopReason::MaxIterations);
        CHECK(r.statistics.degenerate_samples == 500);
        CHECK(r.message.find("500 degenerate") != std::string::npos);
    }
    {
        RhtOptions o;
        o.min_distance = 100.0;  // no triple is that spread out
        o.max_distance = 200.0;
        o.max_iterations = 300;
        const HoughResult r = RandomizedHough(o).detect(make_room(1, 0.1).cloud(), 1);
        CHECK(r.empty());
        CHECK(r.statistics.degenerate_samples == 300);
    }
    {
        PointMatrix m = PointMatrix::Random(20, 3);
        m(7, 1) = std::numeric_limits<float>::quiet_NaN();
        CHECK_THROWS_WITH_AS(rht.detect(view_of(m), 1), doctest::Contains("non-finite"), InvalidArgument);
        CHECK(PointCloud(m).size() == 19);  // a PointCloud drops the row instead
    }
    const auto refuses = [](auto edit, const char* name) {
        RhtOptions o;
        edit(o);
        CHECK_THROWS_WITH_AS(RandomizedHough{o}, doctest::Contains(name), InvalidArgument);
    };
    refuses([](RhtOptions& o) { o.min_distance = 2.0;
        o.max_distance = 1.0; }, "max_distance must be >= min_distance");
    refuses([](RhtOptions& o) { o.min_distance = -1.0; }, "min_distance");
    refuses([](RhtOptions& o) { o.max_distance = 0.0; }, "max_distance");
    refuses([](RhtOptions& o) { o.max_distance = std::nan(""); }, "max_distance");
    refuses([](RhtOptions& o) { o.threshold = 0.0; }, "threshold");
    refuses([](RhtOptions& o) { o.threshold = -0.05; }, "threshold");
    refuses([](RhtOptions& o) { o.threshold = std::numeric_limits<double>::infinity(); }, "threshold");
    refuses([](RhtOptions& o) { o.accum_max = 0; }, "accum_max");
    refuses([](RhtOptions& o) { o.max_iterations = 0; }, "max_iterations");
    refuses([](RhtOptions& o) { o.max_planes = 0; }, "max_planes");
    refuses([](RhtOptions& o) { o.max_rejected = 0; }, "max_rejected");
    refuses([](RhtOptions& o) { o.time_budget_ms = -1.0; }, "time_budget_ms");
    refuses([](RhtOptions& o) { o.ball.rho_num = 0; }, "rho_num");
    refuses([](RhtOptions& o) { o.ball.rho_max = 0.0; }, "rho_max");
    refuses([](RhtOptions& o) { o.ball.phi_num = std::size_t(1) << 40; }, "too large");
    // Options edited after construction are checked again.
    RandomizedHough late;
    late.options().accum_max = 0;
    CHECK_THROWS_AS(late.detect(make_room(1, 0.1).cloud(), 1), InvalidArgument);
}
