// Line3<T> and Circle3<T>: the minimal solvers and their degenerate samples
// with the reason given, residuals against brute force, recovery from the
// generators with every estimator, invariance under rigid motion and point
// order, the segment's extents, the circle's radius constraint, and both
// refits' covariance against the spread over noise draws.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/circle3.hpp>
#include <shapesac/models/line3.hpp>
#include <shapesac/testing/primitive_generators.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::testing::Circle3Scene;
using shapesac::testing::LineScene;
using shapesac::testing::PrimitiveSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }
template <class L>
double line_offset(const L& est, const Line3<double>& truth) {
    return truth.distance(est.point().template cast<double>());
}
PointMatrix moved(const PointMatrix& p, const Eigen::Isometry3d& m) {
    return ((p.cast<double>() * m.linear().transpose()).rowwise() + m.translation().transpose()).cast<float>();
}

}  // namespace

TEST_CASE("line through two points; coincident points are refused with the reason") {
    SampleDefect why = SampleDefect::Inconsistent;
    const auto l = Line3<double>::from_points(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 5), &why);
    REQUIRE(l);
    CHECK(why == SampleDefect::None);
    CHECK(line_angle(l->axis(), Eigen::Vector3d::UnitZ()) < 1e-12);
    CHECK(l->distance(Eigen::Vector3d(2, 2, 100)) == doctest::Approx(1.0));
    CHECK_FALSE(Line3<double>::from_points(Eigen::Vector3d(1e3, 0, 0), Eigen::Vector3d(1e3, 0, 1e-12), &why));
    CHECK(why == SampleDefect::Coincident);
    CHECK_FALSE(Line3<double>::from_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, std::nan(""), 0), &why));
    CHECK(why == SampleDefect::NonFinite);
    // Residuals: to the infinite line, and to the segment once bounded.
    PointMatrix p(2, 3);
    p << 1, 2, 4, 2, 2, 10;
    float r[2];
    l->cast<float>().residuals(view_of(p), 0, 2, r);
    CHECK(r[0] == doctest::Approx(0.0f));
    CHECK(r[1] == doctest::Approx(1.0f));
    l->cast<float>().with_extents(-1.f, 1.f).residuals(view_of(p), 0, 2, r);  // the segment z in [3, 5]
    CHECK(r[1] == doctest::Approx(std::sqrt(1.0f + 25.0f)));
}

TEST_CASE("line with every estimator, a pole among outliers, bounded to its segment") {
    Random rng(7);
    PrimitiveSceneSpec spec;
    spec.inlier_share = 0.6;  // LMedS breaks down below a half
    spec.noise_sigma = 0.003;
    spec.outlier_extent = 1.0;
    const auto truth = Line3<double>(Eigen::Vector3d(0.2, 0.1, 1.0), Eigen::Vector3d(0.05, 0.02, 1.0)).with_extents(-0.8, 0.8);
    const auto scene = shapesac::testing::make_line_scene(rng, truth, spec);
    std::vector<float> quality(std::size_t(scene.points.rows()), 1.0f);
    for (const Estimator e : all_estimators()) {
        CAPTURE(std::string(to_string(e)));
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<Line3<float>>(e, view_of(scene.points), ConsensusOptions(0.01), 3, DirectionNearAxis(Eigen::Vector3d::UnitZ(), 0.3), in);
        REQUIRE(res.found());
        CHECK(line_angle(res.model->axis().cast<double>(), truth.axis()) < 0.01);
        CHECK(line_offset(*res.model, truth) < 3e-3);
        REQUIRE(res.model->bounded());
        CHECK(double(res.model->length()) == doctest::Approx(1.6).epsilon(0.05));
    }
}

TEST_CASE("property: MSAC recovers random segments; the fit moves with the cloud and ignores point order") {
    SHAPESAC_PROPERTY("line recovered, invariant", [] {
        const LineScene s = *shapesac::testing::gen::line_scene(1000, 0.3, 0.9, 0.005);
        const auto a = Msac<Line3<float>>(ConsensusOptions(0.015)).fit(view_of(s.points), 5);
        RC_ASSERT(a.found());
        RC_ASSERT(line_angle(a.model->axis().cast<double>(), s.truth.axis()) < 0.03);
        RC_ASSERT(line_offset(*a.model, s.truth) < 0.01);
        Random rng(11);
        const Eigen::Isometry3d m = shapesac::testing::random_rigid_motion(rng, 3.0);
        const auto b = Msac<Line3<float>>(ConsensusOptions(0.015)).fit(view_of(moved(s.points, m)), 5);
        const PointMatrix rev = s.points.colwise().reverse();
        const auto c = Msac<Line3<float>>(ConsensusOptions(0.015)).fit(view_of(rev), 5);
        RC_ASSERT(b.found() && c.found());
        const auto am = a.model->cast<double>().transformed(m);
        RC_ASSERT(line_angle(b.model->axis().cast<double>(), am.axis()) < 3e-3);
        RC_ASSERT(am.distance(b.model->point().cast<double>()) < 2e-3);
        // Reversed rows draw other samples: the same line within the fit's accuracy.
        RC_ASSERT(line_angle(c.model->axis().cast<double>(), s.truth.axis()) < 0.03);
    });
}

TEST_CASE("line refit covariance matches the spread over noise draws") {
    const auto truth = Line3<double>(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0)).with_extents(-0.5, 0.5);
    std::vector<double> tilts;
    double predicted = 0.0;
    const int draws = 40;
    for (int d = 0; d < draws; ++d) {
        Random rng(std::uint64_t(300 + d));
        PrimitiveSceneSpec spec;
        spec.points = 300;
        spec.inlier_share = 1.0;
        spec.noise_sigma = 0.004;
        const auto s = shapesac::testing::make_line_scene(rng, truth, spec);
        const auto f = Line3<double>::fit(Points3d(s.points.cast<double>()));
        REQUIRE(f);
        const Eigen::Vector3d a = f->line.axis() * (f->line.axis().x() < 0 ? -1.0 : 1.0);
        tilts.push_back(a.y());  // the tilt towards y, radians for small tilts
        predicted += std::sqrt(0.5 * (f->covariance(2, 2) + f->covariance(3, 3))) / draws;
        CHECK(f->sigma == doctest::Approx(0.004).epsilon(0.15));
    }
    double var = 0;
    for (double t : tilts) var += t * t / draws;
    CHECK(std::sqrt(var) == doctest::Approx(predicted).epsilon(0.35));
}

TEST_CASE("circle through three points in space; collinear and coincident points are refused with the reason") {
    const Circle3<double> truth(Eigen::Vector3d(1, -2, 0.5), Eigen::Vector3d(1, 1, 1), 0.3);
    const auto basis = shapesac::testing::orthonormal_basis(truth.normal());
    const Eigen::Vector3d u = basis.first, v = basis.second;  // not a structured binding: C++17 lambdas cannot capture one
    const auto at = [&](double th) { return Eigen::Vector3d(truth.center() + 0.3 * (std::cos(th) * u + std::sin(th) * v)); };
    SampleDefect why = SampleDefect::Inconsistent;
    const auto k = Circle3<double>::from_points(at(0.1), at(1.7), at(4.0), &why);
    REQUIRE(k);
    CHECK(why == SampleDefect::None);
    CHECK((k->center() - truth.center()).norm() < 1e-12);
    CHECK(k->radius() == doctest::Approx(0.3));
    CHECK(line_angle(k->normal(), truth.normal()) < 1e-12);
    CHECK_FALSE(Circle3<double>::from_points(at(0.1), at(0.1), at(2.0), &why));
    CHECK(why == SampleDefect::Coincident);
    CHECK_FALSE(Circle3<double>::from_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 2, 2.000001), &why));
    CHECK(why == SampleDefect::Collinear);
    // Residual: the distance to the circle (brute force over its points).
    Random rng(4);
    PointMatrix p(30, 3);
    for (int i = 0; i < 30; ++i) p.row(i) = (truth.center() + 0.5 * shapesac::testing::random_unit_vector(rng) * rng.uniform01()).cast<float>().transpose();
    std::vector<float> r(30);
    truth.cast<float>().residuals(view_of(p), 0, 30, r.data());
    for (int i = 0; i < 30; ++i) {
        double brute = 1e9;
        for (int s = 0; s < 20000; ++s) brute = std::min(brute, (at(2 * kPi * s / 20000.0) - p.row(i).transpose().cast<double>()).norm());
        CHECK(double(r[std::size_t(i)]) == doctest::Approx(brute).epsilon(1e-3).scale(1.0));
    }
}

TEST_CASE("circle with every estimator, a rim seen over half its arc, with a radius constraint") {
    Random rng(9);
    PrimitiveSceneSpec spec;
    spec.inlier_share = 0.5;
    spec.visible = kPi;
    const Circle3<double> truth(Eigen::Vector3d(0.1, 0.2, 0.8), Eigen::Vector3d(0.1, 0.3, 1.0), 0.045);
    const auto scene = shapesac::testing::make_circle3_scene(rng, truth, spec);
    std::vector<float> quality(std::size_t(scene.points.rows()), 1.0f);
    for (const Estimator e : all_estimators()) {
        CAPTURE(std::string(to_string(e)));
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<Circle3<float>>(e, view_of(scene.points), ConsensusOptions(0.004), 3, RadiusRange(0.02, 0.08), in);
        REQUIRE(res.found());
        CHECK((res.model->center().cast<double>() - truth.center()).norm() < 3e-3);
        CHECK(double(res.model->radius()) == doctest::Approx(0.045).epsilon(0.05));
        CHECK(line_angle(res.model->normal().cast<double>(), truth.normal()) < 0.08);
    }
}

TEST_CASE("property: MSAC recovers random circles; the fit moves with the cloud and ignores point order") {
    SHAPESAC_PROPERTY("circle recovered, invariant", [] {
        const Circle3Scene s = *shapesac::testing::gen::circle3_scene(1000, 0.5, 0.9, 0.002, kPi, 2 * kPi);
        const auto a = Msac<Circle3<float>>(ConsensusOptions(0.006)).fit(view_of(s.points), 5);
        RC_ASSERT(a.found());
        RC_ASSERT((a.model->center().cast<double>() - s.truth.center()).norm() < 0.05 * s.truth.radius() + 3e-3);
        RC_ASSERT(std::abs(double(a.model->radius()) - s.truth.radius()) < 0.05 * s.truth.radius() + 3e-3);
        Random rng(13);
        const Eigen::Isometry3d m = shapesac::testing::random_rigid_motion(rng, 3.0);
        const auto b = Msac<Circle3<float>>(ConsensusOptions(0.006)).fit(view_of(moved(s.points, m)), 5);
        const PointMatrix rev = s.points.colwise().reverse();
        const auto c = Msac<Circle3<float>>(ConsensusOptions(0.006)).fit(view_of(rev), 5);
        RC_ASSERT(b.found() && c.found());
        const auto am = a.model->cast<double>().transformed(m);
        RC_ASSERT((b.model->center().cast<double>() - am.center()).norm() < 2e-3);
        RC_ASSERT(std::abs(double(b.model->radius()) - am.radius()) < 2e-3);
        RC_ASSERT((c.model->center().cast<double>() - s.truth.center()).norm() < 0.05 * s.truth.radius() + 3e-3);
    });
}

TEST_CASE("circle refit covariance matches the spread over noise draws") {
    const Circle3<double> truth(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 1, 1), 0.1);
    std::vector<double> radii;
    double predicted = 0.0;
    const int draws = 40;
    for (int d = 0; d < draws; ++d) {
        Random rng(std::uint64_t(400 + d));
        PrimitiveSceneSpec spec;
        spec.points = 300;
        spec.inlier_share = 1.0;
        spec.noise_sigma = 0.002;
        spec.visible = 1.5 * kPi;
        const auto s = shapesac::testing::make_circle3_scene(rng, truth, spec);
        const auto f = Circle3<double>::fit(Points3d(s.points.cast<double>()));
        REQUIRE(f);
        radii.push_back(f->circle.radius());
        predicted += f->radius_stddev() / draws;
    }
    double mean = 0, var = 0;
    for (double r : radii) mean += r / draws;
    for (double r : radii) var += (r - mean) * (r - mean) / (draws - 1);
    CHECK(std::abs(mean - truth.radius()) < 4.0 * predicted / std::sqrt(double(draws)) + 1e-5);
    CHECK(std::sqrt(var) == doctest::Approx(predicted).epsilon(0.35));
}
