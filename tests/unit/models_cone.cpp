// Cone<T>: the 3-point solver with normals and its degenerate samples with
// the reason given, residuals against brute force (with the normal term),
// recovery from the generator with every estimator, the extents along the
// axis, invariance under rigid motion and point order, and the refit's
// covariance against the spread over noise draws.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/testing/primitive_generators.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::testing::ConeScene;
using shapesac::testing::PrimitiveSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;
using TrafficCone = Cone<float, NormalAngleWithinDeg<20>>;

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

/// Axis angle, apex distance, half-angle error.
struct ConeError {
    double axis, apex, angle;
};
template <class C, class N>
ConeError error_of(const C& est, const Cone<double, N>& truth) {
    return {line_angle(est.axis().template cast<double>(), truth.axis()), (est.apex().template cast<double>() - truth.apex()).norm(),
            std::abs(double(est.half_angle()) - truth.half_angle())};
}

/// A point of the cone at distance t along the axis and azimuth phi, with its normal.
std::pair<Eigen::Vector3d, Eigen::Vector3d> on_cone(const Cone<double>& c, double t, double phi) {
    const auto [u, v] = shapesac::testing::orthonormal_basis(c.axis());
    const Eigen::Vector3d e = std::cos(phi) * u + std::sin(phi) * v;
    return {c.apex() + t * c.axis() + t * std::tan(c.half_angle()) * e,
            std::cos(c.half_angle()) * e - std::sin(c.half_angle()) * c.axis()};
}

}  // namespace

TEST_CASE("cone from three points with normals is exact at every scale") {
    for (const double scale : {1e-2, 1.0, 1e2}) {
        const Cone<double> truth(Eigen::Vector3d(0.2, -0.4, 1.0) * scale, Eigen::Vector3d(0.3, 0.1, -1.0), 0.35);
        Eigen::Vector3d p[3], n[3];
        const double ts[3] = {0.2, 0.35, 0.5}, phis[3] = {0.1, 2.0, 4.0};
        for (int k = 0; k < 3; ++k) std::tie(p[k], n[k]) = on_cone(truth, ts[k] * scale, phis[k]);
        n[1] = -n[1];  // the sign of a normal does not matter
        SampleDefect why = SampleDefect::Inconsistent;
        const auto c = Cone<double>::from_points_normals(p, n, &why);
        REQUIRE(c);
        CHECK(why == SampleDefect::None);
        const auto e = error_of(*c, truth);
        CHECK(e.axis < 1e-9);
        CHECK(e.apex < 1e-9 * scale);
        CHECK(e.angle < 1e-9);
        CHECK(c->axis().dot(truth.axis()) > 0.0);  // oriented into the opening
    }
}

TEST_CASE("cone samples that define no cone are refused with the reason") {
    const Cone<double> truth(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.4);
    Eigen::Vector3d p[3], n[3];
    SampleDefect why = SampleDefect::None;
    // Coincident points.
    std::tie(p[0], n[0]) = on_cone(truth, 0.3, 0.0);
    p[1] = p[0], n[1] = n[0];
    std::tie(p[2], n[2]) = on_cone(truth, 0.4, 2.0);
    CHECK_FALSE(Cone<double>::from_points_normals(p, n, &why));
    CHECK(why == SampleDefect::Coincident);
    // Collinear points (one generator line).
    for (int k = 0; k < 3; ++k) std::tie(p[k], n[k]) = on_cone(truth, 0.2 + 0.1 * k, 1.0);
    CHECK_FALSE(Cone<double>::from_points_normals(p, n, &why));
    CHECK(why == SampleDefect::Collinear);
    // Normals of a cylinder: the tangent planes meet in a line.
    const Eigen::Vector3d radial[3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
    for (int k = 0; k < 3; ++k) {
        p[k] = 0.1 * radial[k] + Eigen::Vector3d(0, 0, 0.1 * k);
        n[k] = radial[k];
    }
    CHECK_FALSE(Cone<double>::from_points_normals(p, n, &why));
    CHECK(why == SampleDefect::ParallelNormals);
    // A near-flat cone (89 degrees) is a plane, not a cone.
    const Cone<double> flat(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 89.5 * kPi / 180.0);
    for (int k = 0; k < 3; ++k) std::tie(p[k], n[k]) = on_cone(flat, 0.002 * (k + 1), 2.0 * k);
    CHECK_FALSE(Cone<double>::from_points_normals(p, n, &why));
    CHECK(why != SampleDefect::None);
    CHECK_THROWS(Cone<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.6));
}

TEST_CASE("cone residuals equal per-point distances; the normal term rejects by angle") {
    const Cone<double> truth(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1), 0.3);
    Random rng(2);
    PointMatrix pts(60, 3);
    for (int i = 0; i < 60; ++i) pts.row(i) = Eigen::Vector3f(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0, 1.5)));
    const auto model = truth.cast<float>();
    std::vector<float> r(60);
    model.residuals(view_of(pts), 0, 60, r.data());
    for (int i = 0; i < 60; ++i) {
        const Eigen::Vector3d p = pts.row(i).transpose().cast<double>();
        // Brute force: the nearest point of the generator ray in the point's half-plane.
        const Eigen::Vector3d q = p - truth.apex();
        const double t = q.dot(truth.axis()), rho = q.cross(truth.axis()).norm();
        const Eigen::Vector2d g(std::cos(truth.half_angle()), std::sin(truth.half_angle()));
        const double along = std::max(0.0, Eigen::Vector2d(t, rho).dot(g));
        const double brute = (Eigen::Vector2d(t, rho) - along * g).norm();
        CHECK(double(r[std::size_t(i)]) == doctest::Approx(brute).epsilon(1e-4).scale(1.0));
    }
    const auto [p, n] = on_cone(truth, 0.5, 0.3);
    PointMatrix p1(2, 3), n1(2, 3);
    p1.row(0) = p.cast<float>().transpose();
    p1.row(1) = p1.row(0);
    n1.row(0) = n.cast<float>().transpose();
    n1.row(1) = Eigen::AngleAxisd(0.6, truth.axis()).toRotationMatrix().cast<float>() * n.cast<float>();
    float out[2];
    truth.cast<float, NormalAngleWithinDeg<20>>().residuals(view_of(p1, n1), 0, 2, out);
    CHECK(out[0] < 1e-5f);
    CHECK(std::isinf(out[1]));
}

TEST_CASE("cone with every estimator, half visible, with outliers, bounded along its axis") {
    Random rng(23);
    PrimitiveSceneSpec spec;
    spec.inlier_share = 0.6;
    spec.visible = 1.2 * kPi;
    const auto truth = Cone<double>(Eigen::Vector3d(0.1, 0.0, 1.2), Eigen::Vector3d(0, 0.2, -1), 0.3).with_extents(0.1, 0.4);
    const auto scene = shapesac::testing::make_cone_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
    std::vector<float> quality(std::size_t(scene.points.rows()), 1.0f);
    const auto view = view_of(scene.points, scene.normals);
    for (const Estimator e : all_estimators()) {
        CAPTURE(std::string(to_string(e)));
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<TrafficCone>(e, view, ConsensusOptions(0.004), 4, NoConstraint{}, in);
        REQUIRE(res.found());
        const auto err = error_of(*res.model, truth);
        CHECK(err.axis < 0.02);
        CHECK(err.apex < 0.01);
        CHECK(err.angle < 0.01);
        REQUIRE(res.model->bounded());
        CHECK(double(res.model->extent_min()) == doctest::Approx(0.1).epsilon(0.1).scale(1.0));
        CHECK(double(res.model->extent_max()) == doctest::Approx(0.4).epsilon(0.05));
    }
    // An axis constraint that excludes the cone's axis finds no cone near it.
    const auto constrained = Msac<TrafficCone>(ConsensusOptions(0.004)).fit(view, 4, DirectionNearAxis(Eigen::Vector3d::UnitX(), 0.2));
    if (constrained.found()) CHECK(line_angle(constrained.model->axis().cast<double>(), Eigen::Vector3d::UnitX()) <= 0.2 + 1e-6);
}

TEST_CASE("property: MSAC recovers random cones from the generator") {
    SHAPESAC_PROPERTY("cone recovered", [] {
        const ConeScene s = *shapesac::testing::gen::cone_scene(1500, 0.5, 0.9, 0.002, kPi, 2 * kPi);
        const auto res = Msac<TrafficCone>(ConsensusOptions(0.006)).fit(view_of(s.points, s.normals), 5);
        RC_ASSERT(res.found());
        const auto err = error_of(*res.model, s.truth);
        RC_ASSERT(err.axis < 0.05);
        RC_ASSERT(err.angle < 0.03);
        RC_ASSERT(err.apex < 0.03);
    });
}

TEST_CASE("cone fit is invariant under rigid motion and point order") {
    SHAPESAC_PROPERTY("moved or shuffled scene, same cone", [](std::uint64_t seed) {
        Random rng(seed);
        PrimitiveSceneSpec spec;
        spec.points = 1000;
        spec.inlier_share = 0.8;
        const auto scene = shapesac::testing::make_random_cone_scene(rng, spec);
        const Eigen::Isometry3d motion = shapesac::testing::random_rigid_motion(rng, 2.0);
        const PointMatrix moved = ((scene.points.cast<double>() * motion.linear().transpose()).rowwise() + motion.translation().transpose()).cast<float>();
        const PointMatrix moved_n = (scene.normals.cast<double>() * motion.linear().transpose()).cast<float>();
        const PointMatrix rev = scene.points.colwise().reverse(), rev_n = scene.normals.colwise().reverse();
        const ConsensusOptions opt(0.004);
        const auto a = Ransac<TrafficCone>(opt).fit(view_of(scene.points, scene.normals), 1);
        const auto b = Ransac<TrafficCone>(opt).fit(view_of(moved, moved_n), 1);
        const auto c = Ransac<TrafficCone>(opt).fit(view_of(rev, rev_n), 1);
        RC_ASSERT(a.found() && b.found() && c.found());
        const auto e = error_of(*b.model, a.model->cast<double>().transformed(motion));
        RC_ASSERT(e.axis < 5e-3);
        RC_ASSERT(e.apex < 5e-3);
        RC_ASSERT(e.angle < 2e-3);
        // Reversed rows draw other samples: the same cone within the fit's accuracy.
        const auto f = error_of(*c.model, scene.truth);
        RC_ASSERT(f.axis < 0.05);
        RC_ASSERT(f.angle < 0.05);
    });
}

TEST_CASE("cone refit covariance matches the spread over noise draws") {
    const auto truth = Cone<double>(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0, 0, -1), 0.4).with_extents(0.1, 0.35);
    std::vector<double> angles;
    double predicted = 0.0;
    const int draws = 30;
    for (int d = 0; d < draws; ++d) {
        Random rng(std::uint64_t(200 + d));
        PrimitiveSceneSpec spec;
        spec.points = 500;
        spec.inlier_share = 1.0;
        spec.noise_sigma = 0.002;
        spec.visible = 2 * kPi;
        const auto s = shapesac::testing::make_cone_scene(rng, truth, Eigen::Vector3d(1, 0, 0.5), spec);
        const auto f = Cone<double>::fit(Points3d(s.points.cast<double>()), truth.unbounded());
        REQUIRE(f);
        angles.push_back(f->cone.half_angle());
        predicted += f->half_angle_stddev() / draws;
    }
    double mean = 0, var = 0;
    for (double a : angles) mean += a / draws;
    for (double a : angles) var += (a - mean) * (a - mean) / (draws - 1);
    CHECK(std::abs(mean - truth.half_angle()) < 4.0 * predicted / std::sqrt(double(draws)) + 1e-5);
    CHECK(std::sqrt(var) == doctest::Approx(predicted).epsilon(0.4));
}
