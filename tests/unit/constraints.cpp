// Constraint predicates: the built-ins, lambdas, and the algebra's stage semantics.
#include <doctest/doctest.h>

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/constraints/height_range.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/constraints/region_of_interest.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/models/plane.hpp>

#include <cmath>
#include <vector>

using namespace shapesac;

namespace {
Plane<float> tilted(double deg_from_z, float offset = -1.f) {
    const double a = deg_to_rad(deg_from_z);
    return Plane<float>(Eigen::Vector3f(float(std::sin(a)), 0.f, float(std::cos(a))), offset);
}
}  // namespace

TEST_CASE("direction constraints judge hypotheses, sign-agnostic") {
    const auto near_z = normal_within_deg(Eigen::Vector3d(0, 0, 2), 10);
    CHECK(check_hypothesis(near_z, tilted(9.9)));
    CHECK(check_hypothesis(near_z, tilted(170.5)));  // the same plane, flipped normal
    CHECK_FALSE(check_hypothesis(near_z, tilted(10.1)));
    const auto wall = normal_perpendicular_deg(Eigen::Vector3d::UnitZ(), 5);
    CHECK(check_hypothesis(wall, tilted(86)));
    CHECK_FALSE(check_hypothesis(wall, tilted(84)));
    CHECK_THROWS_AS(normal_within_deg(Eigen::Vector3d::Zero(), 10), InvalidArgument);
    CHECK_THROWS_AS(normal_within_deg(Eigen::Vector3d::UnitZ(), -1), InvalidArgument);
    CHECK_THROWS_AS(normal_within_deg(Eigen::Vector3d::UnitZ(), 91), InvalidArgument);
}

TEST_CASE("height range along an axis") {
    // Camera frame, y down: the table 0.5-1.2 m below the camera.
    const PlaneHeightRange below(Eigen::Vector3d::UnitY(), 0.5, 1.2);
    CHECK(check_hypothesis(below, Plane<float>(Eigen::Vector3f::UnitY(), -0.8f)));   // y = 0.8
    CHECK(check_hypothesis(below, Plane<float>(-Eigen::Vector3f::UnitY(), 0.8f)));   // same plane
    CHECK_FALSE(check_hypothesis(below, Plane<float>(Eigen::Vector3f::UnitY(), -1.5f)));
    CHECK_FALSE(check_hypothesis(below, Plane<float>(Eigen::Vector3f::UnitY(), 0.8f)));  // above the camera
    CHECK_FALSE(check_hypothesis(below, Plane<float>(Eigen::Vector3f::UnitX(), -0.8f)));  // parallel to the axis
    CHECK(below.height_of(Plane<float>(Eigen::Vector3f(0, 1, 1).normalized(), -0.5f)) == doctest::Approx(0.5 * std::sqrt(2.0)));
    CHECK_THROWS_AS(PlaneHeightRange(Eigen::Vector3d::UnitY(), 2, 1), InvalidArgument);
    const PlaneDistanceRange dist(0.5, 1.0);
    CHECK(check_hypothesis(dist, Plane<float>(Eigen::Vector3f::UnitZ(), -0.7f)));
    CHECK_FALSE(check_hypothesis(dist, Plane<float>(Eigen::Vector3f::UnitZ(), 1.7f)));
}

TEST_CASE("consensus constraints see the inliers") {
    PointMatrix pts(10, 3);
    for (int i = 0; i < 10; ++i) pts.row(i) << float(i), 0.f, 0.f;
    const auto view = view_of(pts);
    const std::vector<Index> four{0, 1, 2, 3};
    const Consensus<CloudView> c{view, four};
    const Plane<float> any(Eigen::Vector3f::UnitZ(), 0);
    CHECK(accepts(MinInliers(4), any, c));
    CHECK_FALSE(accepts(MinInliers(5), any, c));
    CHECK(accepts(MinInlierShare(0.4), any, c));
    CHECK_FALSE(accepts(MinInlierShare(0.41), any, c));
    CHECK_FALSE(accepts(MinInlierShare(0.1, 100), any, c));  // against a larger scene
    CHECK(c.centroid().isApprox(Eigen::Vector3d(1.5, 0, 0)));
    CHECK_THROWS_AS(MinInlierShare(1.5), InvalidArgument);
}

TEST_CASE("regions of interest reject samples and judge the inlier centroid") {
    PointMatrix pts(4, 3);
    pts << 0, 0, 0, 1, 0, 0, 5, 0, 0, 0.5f, 0.5f, 0;
    const auto view = view_of(pts);
    const auto box = within(BoxRegion(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(2, 2, 2)));
    const Index inside[] = {0, 1, 3}, outside[] = {0, 1, 2};
    CHECK(check_sample(box, view, inside, 3));
    CHECK_FALSE(check_sample(box, view, outside, 3));
    const std::vector<Index> ids{0, 1, 3};
    CHECK(accepts(box, Plane<float>(), Consensus<CloudView>{view, ids}));
    // Paper 002 Eq. 2: radius 2, height 0.2 around p_q along n.
    const HeightLimitedSphere sphere(Eigen::Vector3d(0, 0, -0.145), Eigen::Vector3d::UnitZ(), 2.0, 0.2);
    CHECK(sphere.contains(Eigen::Vector3d(1.9, 0, -0.145)));
    CHECK(sphere.contains(Eigen::Vector3d(0, 0, -0.0451)));
    CHECK_FALSE(sphere.contains(Eigen::Vector3d(0, 0, 0.0)));    // 0.145 above the centre: outside h/2
    CHECK_FALSE(sphere.contains(Eigen::Vector3d(2.1, 0, -0.145)));
    CHECK_THROWS_AS(HeightLimitedSphere(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0, 1), InvalidArgument);
    const SampleSpread spread(0.5, 3.0);
    CHECK(check_sample(spread, view, inside, 3));   // distances 1, 0.71, 0.71
    CHECK_FALSE(check_sample(spread, view, outside, 3));  // 5 > 3
    CHECK_THROWS_AS(SampleSpread(2, 1), InvalidArgument);
}

TEST_CASE("&&, || and ! compose soundly across stages") {
    PointMatrix pts = PointMatrix::Zero(10, 3);
    const auto view = view_of(pts);
    const std::vector<Index> five{0, 1, 2, 3, 4};
    const Consensus<CloudView> c{view, five};
    const auto near_z = normal_within_deg(Eigen::Vector3d::UnitZ(), 10);
    const auto big = MinInliers(6);
    const Plane<float> flat = tilted(0), steep = tilted(45);

    const auto both = near_z && big;
    CHECK(check_hypothesis(both, flat));
    CHECK_FALSE(check_hypothesis(both, steep));   // rejected early
    CHECK_FALSE(accepts(both, flat, c));          // too few inliers

    const auto either = near_z || big;
    CHECK(check_hypothesis(either, steep));       // cannot reject early: big might still hold
    CHECK_FALSE(accepts(either, steep, c));       // neither branch holds on the whole candidate
    CHECK(accepts(either, flat, c));

    const auto not_near = !near_z;
    CHECK(check_hypothesis(not_near, flat));      // no early rejection for a negation
    CHECK_FALSE(accepts(not_near, flat, c));
    CHECK(accepts(not_near, steep, c));
    CHECK(accepts(!(near_z && big), flat, c));    // De Morgan on the whole candidate

    int calls = 0;
    const auto user = hypothesis_constraint([&](const Plane<float>& p) {
        ++calls;
        return p.offset() < 0;
    });
    CHECK(check_hypothesis(user && near_z, flat));
    CHECK(calls == 1);
    const auto share = consensus_constraint([](const Plane<float>&, const Consensus<CloudView>& cc) { return cc.inlier_share() >= 0.5; });
    CHECK(accepts(share, flat, c));
    const auto first_two = sample_constraint([](const CloudView&, const Index* s, std::size_t) { return s[0] < 2; });
    const Index ok[] = {1, 5, 6}, bad[] = {3, 5, 6};
    CHECK(check_sample(first_two, view, ok, 3));
    CHECK_FALSE(check_sample(first_two || first_two, view, bad, 3));
    CHECK(check_sample(NoConstraint{}, view, bad, 3));
}
