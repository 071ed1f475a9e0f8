// The standard 3-D Hough transform (paper 000, Eq. 1): votes against brute
// force, every plane of a room, determinism, constraints, hostile input.
#include <doctest/doctest.h>

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/hough/standard_hough.hpp>

#include "hough_scene.hpp"

#include <cmath>
#include <limits>

using namespace shapesac;
using namespace shapesac::hough;
using hough_test::make_room;

namespace {

double deg(double rad) { return rad * 180.0 / kPi; }

bool has_plane(const HoughResult& r, const Plane<double>& truth, double max_angle_deg, double max_offset) {
    for (const auto& p : r.planes) {
        const Plane<double> m = p.model->cast<double>();
        if (deg(m.angle_to(truth)) <= max_angle_deg && m.offset_difference(truth) <= max_offset) return true;
    }
    return false;
}

StandardHoughOptions fast_options() {
    StandardHoughOptions o;
    o.max_points = 1500;  // voters; inliers still come from every point
    o.max_planes = 4;
    return o;
}

}  // namespace

TEST_CASE("sht: votes match brute force over paper 000's Eq. 1") {
    StandardHoughOptions o;
    o.ball.phi_num = 12;
    o.ball.theta_num = 24;
    o.ball.rho_num = 10;
    o.ball.rho_max = 3.0;
    const StandardHough sht(o);
    const BallLayout& layout = sht.layout();
    Random rng(5);
    PointMatrix pts(40, 3);
    for (int i = 0; i < 40; ++i) pts.row(i) = Eigen::RowVector3f(float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)));
    std::vector<Index> voters(40);
    for (Index i = 0; i < 40; ++i) voters[i] = i;
    const auto counts = sht.vote(view_of(pts), voters);
    std::vector<std::uint32_t> brute(layout.cells(), 0);
    for (Index i = 0; i < 40; ++i)
        for (Index d = 0; d < layout.directions(); ++d) {
            const double rho = layout.direction_centre(d).dot(pts.row(i).transpose().cast<double>());
            if (rho < 0.0 || rho >= o.ball.rho_max) continue;
            const auto k = std::min<std::size_t>(o.ball.rho_num - 1, std::size_t(rho / layout.rho_step()));
            ++brute[std::size_t(d) * o.ball.rho_num + k];
        }
    // Float against double may put a vote on the other side of a bin edge: compare per direction, and per cell allow one.
    std::size_t differing = 0;
    for (std::size_t c = 0; c < brute.size(); ++c) differing += counts[c] != brute[c];
    CHECK(differing <= 2);
    for (Index d = 0; d < layout.directions(); ++d) {
        std::uint32_t a = 0, b = 0;
        for (std::size_t k = 0; k < o.ball.rho_num; ++k) {
            a += counts[std::size_t(d) * o.ball.rho_num + k];
            b += brute[std::size_t(d) * o.ball.rho_num + k];
        }
        CHECK(std::abs(int(a) - int(b)) <= 1);
    }
}

TEST_CASE("sht: the strongest cell of a lone plane holds its parameters") {
    Random rng(9);
    const Plane<double> truth = Plane<double>::through(Eigen::Vector3d(0.3, 0.2, 2.0), Eigen::Vector3d(0.2, -0.9, -0.3));
    const auto [u, v] = shapesac::testing::orthonormal_basis(truth.normal());
    PointMatrix pts(800, 3);
    for (int i = 0; i < 800; ++i)
        pts.row(i) = (truth.project(Eigen::Vector3d(0.3, 0.2, 2.0)) + u * rng.uniform(-1, 1) + v * rng.uniform(-1, 1)).cast<float>().transpose();
    StandardHoughOptions o;
    o.refit_rounds = 0;  // the plane returned is the peak cell's centre
    o.max_planes = 1;
    const StandardHough sht(o);
    const HoughResult r = sht.detect(view_of(pts), 1);
    REQUIRE(r.size() == 1);
    const BallLayout& layout = sht.layout();
    const auto cell = layout.cell_of(*r.planes[0].model);
    REQUIRE(cell);
    const auto b = layout.bounds(*cell);
    CHECK(deg(r.planes[0].model->cast<double>().angle_to(truth)) <= deg(2.0 * layout.direction_radius(b.ring)));
    CHECK(r.planes[0].model->cast<double>().offset_difference(truth) <= layout.rho_step() + 0.02);
    // With the refit: exact up to float.
    o.refit_rounds = 3;
    const HoughResult refit = StandardHough(o).detect(view_of(pts), 1);
    REQUIRE(refit.size() == 1);
    CHECK(deg(refit.planes[0].model->cast<double>().angle_to(truth)) < 0.01);
    CHECK(refit.planes[0].inliers.size() == 800);
}

TEST_CASE("sht: recovers every plane of a room") {
    const auto room = make_room(51, 0.5);
    const HoughResult r = StandardHough(fast_options()).detect(room.cloud(), 1);
    CHECK(r.stop_reason == StopReason::Converged);
    REQUIRE(r.size() == 4);
    for (const auto& t : room.planes) {
        CAPTURE(t.name);
        // Within the 5 cm inlier band over the whole room; clutter inside the band tilts small planes a little.
        CHECK(has_plane(r, t.plane, 1.0, 0.03));
    }
    CHECK(r.iterations == 1500);
    CHECK(r.votes > 0);
}

TEST_CASE("sht: deterministic; constraints respected") {
    const auto room = make_room(61, 0.5);
    const PointCloud cloud = room.cloud();
    const StandardHough sht(fast_options());
    const HoughResult a = sht.detect(cloud, 7), b = sht.detect(cloud, 7);
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a.planes[k].model->coefficients() == b.planes[k].model->coefficients());
        CHECK(a.planes[k].inliers == b.planes[k].inliers);
    }
    CHECK(a.votes == b.votes);

    const auto horizontal = normal_within_deg(Eigen::Vector3d::UnitY(), 10.0);
    const HoughResult h = sht.detect(cloud, 7, horizontal);
    CHECK(has_plane(h, room.planes[0].plane, 0.5, 0.02));
    for (const auto& p : h.planes) CHECK(accepts(horizontal, *p.model, Consensus<CloudView>{cloud.view(), p.inliers}));
    CHECK_FALSE(has_plane(h, room.planes[1].plane, 10, 0.5));
    CHECK_FALSE(has_plane(h, room.planes[2].plane, 10, 0.5));

    const Result<Plane<float>> f = sht.fit(cloud, 7);
    REQUIRE(f.found());
    CHECK(has_plane(a, f.model->cast<double>(), 1e-6, 1e-6));
}

TEST_CASE("sht: hostile input") {
    const StandardHough sht(fast_options());
    for (int n = 0; n < 3; ++n) CHECK(sht.detect(PointCloud(PointMatrix::Random(n, 3)), 1).stop_reason == StopReason::TooFewPoints);
    PointMatrix same(30, 3);
    same.rowwise() = Eigen::RowVector3f(0.5f, 0.5f, 0.5f);
    const HoughResult r = sht.detect(PointCloud(same), 1);
    CHECK(r.stop_reason == StopReason::NoValidModel);
    CHECK(r.message.find("coincide") != std::string::npos);
    PointMatrix bad = PointMatrix::Random(10, 3);
    bad(3, 2) = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS(sht.detect(view_of(bad), 1), doctest::Contains("non-finite"), InvalidArgument);
    // No cell reaches min_votes: nothing is found, and the result says so.
    StandardHoughOptions strict = fast_options();
    strict.min_votes = 1000000;
    const HoughResult none = StandardHough(strict).detect(make_room(3, 0.1).cloud(), 1);
    CHECK(none.empty());
    CHECK(none.stop_reason == StopReason::NoValidModel);
    CHECK(none.message.find("no further peak") != std::string::npos);

    const auto refuses = [](auto edit, const char* name) {
        StandardHoughOptions o;
        edit(o);
        CHECK_THROWS_WITH_AS(StandardHough{o}, doctest::Contains(name), InvalidArgument);
    };
    refuses([](StandardHoughOptions& o) { o.peak_fraction = 0.0; }, "peak_fraction");
    refuses([](StandardHoughOptions& o) { o.peak_fraction = 1.5; }, "peak_fraction");
    refuses([](StandardHoughOptions& o) { o.merge_angle = -0.1; }, "merge_angle");
    refuses([](StandardHoughOptions& o) { o.merge_rho = std::nan(""); }, "merge_rho");
    refuses([](StandardHoughOptions& o) { o.threshold = 0.0; }, "threshold");
    refuses([](StandardHoughOptions& o) { o.min_votes = 0; }, "min_votes");
    refuses([](StandardHoughOptions& o) { o.max_planes = 0; }, "max_planes");
    refuses([](StandardHoughOptions& o) { o.ball.theta_num = 0; }, "theta_num");
}
