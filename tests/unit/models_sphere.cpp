// Sphere<T>: the 4-point and the 2-point-with-normals solvers, their
// degenerate samples and the reason given, residuals against brute force,
// recovery from the generators with every estimator, invariance under rigid
// motion and point order, the radius constraint after the refit, and the
// refit's covariance against the spread over noise draws.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/testing/primitive_generators.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::testing::PrimitiveSceneSpec;
using shapesac::testing::SphereScene;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Ball = Sphere<float, SphereFromPointsNormals, NormalAngleWithinDeg<20>>;

double centre_error(const Eigen::Vector3d& c, const Sphere<double>& truth) { return (c - truth.center()).norm(); }

PointMatrix moved_points(const PointMatrix& p, const Eigen::Isometry3d& m) {
    return ((p.cast<double>() * m.linear().transpose()).rowwise() + m.translation().transpose()).cast<float>();
}
PointMatrix moved_normals(const PointMatrix& n, const Eigen::Isometry3d& m) { return (n.cast<double>() * m.linear().transpose()).cast<float>(); }

}  // namespace

TEST_CASE("sphere through four points is exact at every scale") {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        const Eigen::Vector3d c = Eigen::Vector3d(0.3, -0.2, 1.1) * scale;
        const double r = 0.7 * scale;
        const Eigen::Vector3d d[4] = {{1, 0, 0}, {0, 1, 0}, {-0.6, 0, 0.8}, {0, -0.6, -0.8}};
        SampleDefect why = SampleDefect::Inconsistent;
        const auto s = Sphere<double>::from_points(c + r * d[0], c + r * d[1], c + r * d[2], c + r * d[3], &why);
        REQUIRE(s);
        CHECK(why == SampleDefect::None);
        CHECK(centre_error(s->center(), Sphere<double>(c, r)) < 1e-9 * scale);
        CHECK(s->radius() == doctest::Approx(r).epsilon(1e-9));
    }
}

TEST_CASE("sphere samples that define no sphere are refused with the reason") {
    const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
    SampleDefect why = SampleDefect::None;
    CHECK_FALSE(Sphere<double>::from_points(a, a, c, d, &why));
    CHECK(why == SampleDefect::Coincident);
    CHECK_FALSE(Sphere<double>::from_points(a, b, Eigen::Vector3d(2, 0, 0), d, &why));
    CHECK(why == SampleDefect::Collinear);
    CHECK_FALSE(Sphere<double>::from_points(a, b, c, Eigen::Vector3d(1, 1, 0), &why));
    CHECK(why == SampleDefect::Coplanar);
    CHECK(std::string(to_string(why)) == "coplanar points");
    CHECK_FALSE(Sphere<double>::from_points(a, b, c, Eigen::Vector3d(0, 0, std::nan("")), &why));
    CHECK(why == SampleDefect::NonFinite);
    // Two points with normals: parallel normals, coincident points, radii that disagree.
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    CHECK_FALSE(Sphere<double>::from_points_normals(a, z, b, z, &why));
    CHECK(why == SampleDefect::ParallelNormals);
    CHECK_FALSE(Sphere<double>::from_points_normals(a, z, a, Eigen::Vector3d::UnitX(), &why));
    CHECK(why == SampleDefect::Coincident);
    // Normal lines meet at (0, 0, 0.1) from (0, 0, 1) and (5, 0, 0.1): radii 0.9 and 5.
    CHECK_FALSE(Sphere<double>::from_points_normals(Eigen::Vector3d(0, 0, 1), z, Eigen::Vector3d(5, 0, 0.1), Eigen::Vector3d::UnitX(), &why));
    CHECK(why == SampleDefect::Inconsistent);
}

TEST_CASE("sphere from two points with normals; residuals equal per-point distances") {
    const Sphere<double> truth(Eigen::Vector3d(1, 2, 3), 0.25);
    const Eigen::Vector3d d1 = Eigen::Vector3d(1, 1, 0).normalized(), d2 = Eigen::Vector3d(0, -1, 1).normalized();
    const auto s = Sphere<double>::from_points_normals(truth.center() + 0.25 * d1, d1, truth.center() + 0.25 * d2, -d2);
    REQUIRE(s);
    CHECK(centre_error(s->center(), truth) < 1e-12);
    CHECK(s->radius() == doctest::Approx(0.25));
    Random rng(3);
    PointMatrix pts(50, 3), nrm(50, 3);
    for (int i = 0; i < 50; ++i) {
        pts.row(i) = Eigen::Vector3f(float(rng.uniform(0.5, 1.5)), float(rng.uniform(1.5, 2.5)), float(rng.uniform(2.5, 3.5))).transpose();
        nrm.row(i) = shapesac::testing::random_unit_vector(rng).cast<float>().transpose();
    }
    const auto model = truth.cast<float>();
    std::vector<float> r(50);
    model.residuals(view_of(pts), 0, 50, r.data());
    for (int i = 0; i < 50; ++i) CHECK(r[std::size_t(i)] == doctest::Approx(model.distance(pts.row(i).transpose())).epsilon(1e-5));
    // The normal term: a point whose normal is 30 degrees off radial is an outlier.
    const Ball ball = truth.cast<float, SphereFromPointsNormals, NormalAngleWithinDeg<20>>();
    const Eigen::Vector3d radial = Eigen::Vector3d::UnitX();
    PointMatrix p1(2, 3), n1(2, 3);
    p1.row(0) = (truth.center() + 0.25 * radial).cast<float>().transpose();
    p1.row(1) = p1.row(0);
    n1.row(0) = radial.cast<float>().transpose();
    n1.row(1) = Eigen::Vector3d(std::cos(kPi / 6), std::sin(kPi / 6), 0).cast<float>().transpose();
    float out[2];
    ball.residuals(view_of(p1, n1), 0, 2, out);
    CHECK(out[0] < 1e-5f);
    CHECK(std::isinf(out[1]));
}

TEST_CASE("sphere with every estimator, a cap seen from one side, with outliers") {
    Random rng(17);
    PrimitiveSceneSpec spec;
    spec.inlier_share = 0.6;
    spec.visible = 1.4;
    const auto scene = shapesac::testing::make_random_sphere_scene(rng, spec, 0.05, 0.2);
    std::vector<float> quality(std::size_t(scene.points.rows()), 1.0f);
    const auto view = view_of(scene.points, scene.normals);
    for (const Estimator e : all_estimators()) {
        CAPTURE(std::string(to_string(e)));
        EstimatorInputs in;
        in.quality = &quality;
        const auto four = fit_with<Sphere<float>>(e, view, ConsensusOptions(0.004), 3, NoConstraint{}, in);
        const auto two = fit_with<Ball>(e, view, ConsensusOptions(0.004), 3, NoConstraint{}, in);
        const auto check = [&](const auto& res) {
            REQUIRE(res.found());
            CHECK(centre_error(res.model->center().template cast<double>(), scene.truth) < 2e-3);
            CHECK(double(res.model->radius()) == doctest::Approx(scene.truth.radius()).epsilon(0.02));
        };
        check(four);
        check(two);
    }
}

TEST_CASE("property: MSAC recovers random spheres from the generator") {
    SHAPESAC_PROPERTY("sphere recovered", [] {
        const SphereScene s = *shapesac::testing::gen::sphere_scene(1500, 0.5, 0.9, 0.002, 1.2, kPi);
        const auto res = Msac<Ball>(ConsensusOptions(0.006)).fit(view_of(s.points, s.normals), 5);
        RC_ASSERT(res.found());
        RC_ASSERT(centre_error(res.model->center().cast<double>(), s.truth) < 0.1 * s.truth.radius() + 2e-3);
        RC_ASSERT(std::abs(double(res.model->radius()) - s.truth.radius()) < 0.05 * s.truth.radius() + 2e-3);
    });
}

TEST_CASE("sphere fit is invariant under rigid motion and point order") {
    SHAPESAC_PROPERTY("moved or shuffled scene, same sphere", [](std::uint64_t seed) {
        Random rng(seed);
        PrimitiveSceneSpec spec;
        spec.points = 1000;
        spec.inlier_share = 0.8;
        const auto scene = shapesac::testing::make_random_sphere_scene(rng, spec);
        const Eigen::Isometry3d motion = shapesac::testing::random_rigid_motion(rng, 2.0);
        const PointMatrix moved = moved_points(scene.points, motion), moved_n = moved_normals(scene.normals, motion);
        const ConsensusOptions opt(0.004);
        const auto a = Ransac<Ball>(opt).fit(view_of(scene.points, scene.normals), 1);
        const auto b = Ransac<Ball>(opt).fit(view_of(moved, moved_n), 1);
        // Reversed row order.
        const PointMatrix rev = scene.points.colwise().reverse(), rev_n = scene.normals.colwise().reverse();
        const auto c = Ransac<Ball>(opt).fit(view_of(rev, rev_n), 1);
        RC_ASSERT(a.found() && b.found() && c.found());
        const auto a_moved = a.model->cast<double>().transformed(motion);
        RC_ASSERT((b.model->center().cast<double>() - a_moved.center()).norm() < 1e-3);
        RC_ASSERT(std::abs(double(b.model->radius()) - a_moved.radius()) < 1e-3);
        // Reversed rows draw other samples: the same sphere within the fit's accuracy.
        RC_ASSERT((c.model->center().cast<double>() - scene.truth.center()).norm() < 0.1 * scene.truth.radius() + 2e-3);
    });
}

TEST_CASE("sphere radius constraint holds after the refit") {
    Random rng(5);
    PrimitiveSceneSpec spec;
    const auto scene = shapesac::testing::make_sphere_scene(rng, Sphere<double>(Eigen::Vector3d(0, 0, 1), 0.1), Eigen::Vector3d::Zero(), spec);
    const auto view = view_of(scene.points, scene.normals);
    const auto free = Msac<Ball>(ConsensusOptions(0.004)).fit(view, 2);
    REQUIRE(free.found());
    CHECK(free.model->radius() == doctest::Approx(0.1f).epsilon(0.02));
    const auto outside = Msac<Ball>(ConsensusOptions(0.004)).fit(view, 2, RadiusRange(0.2, 0.5));
    if (outside.found()) CHECK(outside.model->radius() >= 0.2f);
}

TEST_CASE("sphere refit covariance matches the spread over noise draws") {
    const Sphere<double> truth(Eigen::Vector3d(0.1, 0.2, 0.9), 0.12);
    std::vector<double> radii;
    double predicted = 0.0;
    for (int draw = 0; draw < 40; ++draw) {
        Random rng(std::uint64_t(100 + draw));
        PrimitiveSceneSpec spec;
        spec.points = 400;
        spec.inlier_share = 1.0;
        spec.noise_sigma = 0.002;
        spec.visible = 1.3;
        const auto s = shapesac::testing::make_sphere_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
        Points3d p = s.points.cast<double>();
        const auto f = Sphere<double>::fit(p);
        REQUIRE(f);
        radii.push_back(f->sphere.radius());
        predicted += f->radius_stddev() / 40.0;
    }
    double mean = 0, var = 0;
    for (double r : radii) mean += r / double(radii.size());
    for (double r : radii) var += (r - mean) * (r - mean) / double(radii.size() - 1);
    CHECK(std::abs(mean - truth.radius()) < 3.0 * predicted / std::sqrt(40.0) + 1e-5);
    CHECK(std::sqrt(var) == doctest::Approx(predicted).epsilon(0.35));
}

TEST_CASE("sphere engine refuses the normals solver on a cloud without normals") {
    PointMatrix p(10, 3);
    p.setRandom();
    CHECK_THROWS(Msac<Ball>(ConsensusOptions(0.01)).fit(view_of(p), 1));
    CHECK_THROWS(Sphere<float>(Eigen::Vector3f::Zero(), -1.0f));
}
