// Cylinder<T> and UprightCylinder<T>: the 2-point solver with normals and its
// scale-free degeneracy tests, residuals against brute force (with and without
// the normal-angle term), recovery with all five estimators on full and
// half-visible cylinders, rigid-motion invariance, constraints after refit,
// the radius's unbiasedness and the refit's covariance against the spread
// over noise draws, and the known-axis (table-frame) variant.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/table_frame.hpp>
#include <shapesac/models/upright_cylinder.hpp>
#include <shapesac/testing/shape_generators.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::testing::CylinderScene;
using shapesac::testing::CylinderSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

/// Axis angle, axis offset at the truth's centre, radius error.
struct CylinderError {
    double angle, offset, radius;
};
template <class C>
CylinderError error_of(const C& est, const Cylinder<double>& truth) {
    const Cylinder<double> e = est.template cast<double, IgnoreNormals>();
    const Eigen::Vector3d centre = truth.point() + 0.5 * (truth.extent_min() + truth.extent_max()) * truth.axis();
    return {line_angle(e.axis(), truth.axis()), e.distance_to_axis(centre), std::abs(e.radius() - truth.radius())};
}

CylinderScene mug_scene(Random& rng, double arc, double share, double sigma, std::size_t points = 3000) {
    CylinderSceneSpec spec;
    spec.points = points;
    spec.inlier_share = share;
    spec.noise_sigma = sigma;
    spec.visible_arc = arc;
    const auto truth = Cylinder<double>(Eigen::Vector3d(0.05, 0.09, 0.79), Eigen::Vector3d(0.2, -0.72, -0.66), 0.04).with_extents(-0.05, 0.05);
    return shapesac::testing::make_cylinder_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
}

}  // namespace

TEST_CASE("cylinder from two points with normals is exact and scale-free") {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        CAPTURE(scale);
        const Eigen::Vector3d p0 = Eigen::Vector3d(0.1, -0.4, 2.0) * scale, a = Eigen::Vector3d(1, 2, -1).normalized();
        const double r = 0.05 * scale;
        const auto basis = shapesac::testing::orthonormal_basis(a);
        const Eigen::Vector3d u = basis.first, v = basis.second;
        const auto surface = [&](double th, double t) { return Eigen::Vector3d(p0 + t * a + r * (std::cos(th) * u + std::sin(th) * v)); };
        const auto normal = [&](double th) { return Eigen::Vector3d(std::cos(th) * u + std::sin(th) * v); };
        const auto c = Cylinder<double>::from_points_normals(surface(0.2, 0.0), normal(0.2), surface(1.9, 0.07 * scale), normal(1.9));
        REQUIRE(c);
        CHECK(line_angle(c->axis(), a) < 1e-9);
        CHECK(c->radius() == doctest::Approx(r).epsilon(1e-9));
        CHECK(c->distance_to_axis(p0) < 1e-9 * scale);
        // Inward normals give the same cylinder.
        CHECK(Cylinder<double>::from_points_normals(surface(0.2, 0.0), -normal(0.2), surface(1.9, 0.0), normal(1.9)));
        // Degenerate: parallel normals, antiparallel normals, coincident points.
        CHECK_FALSE(Cylinder<double>::from_points_normals(surface(0.2, 0.0), normal(0.2), surface(0.2, 0.05 * scale), normal(0.2)));
        CHECK_FALSE(Cylinder<double>::from_points_normals(surface(0.2, 0.0), normal(0.2), surface(0.2 + kPi, 0.0), normal(0.2 + kPi)));
        CHECK_FALSE(Cylinder<double>::from_points_normals(surface(0.2, 0.0), normal(0.2), surface(0.2, 0.0), normal(1.0)));
        CHECK_FALSE(Cylinder<double>::from_points_normals(surface(0.2, 0.0), normal(0.2), surface(0.2 + 1e-3, 0.0), normal(0.2 + 1e-3)));
        // Normals that cannot belong to one circle (radii 1:10).
        CHECK_FALSE(Cylinder<double>::from_points_normals(surface(0.0, 0.0), normal(0.0), p0 + 10 * r * normal(1.5), normal(1.5)));
    }
    const double nan = std::nan("");
    CHECK_FALSE(Cylinder<double>::from_points_normals(Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                                       Eigen::Vector3d::UnitY()));
    CHECK_FALSE(Cylinder<double>::from_points_normals(Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                                                       Eigen::Vector3d::UnitY()));
    CHECK_THROWS_AS(Cylinder<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0), InvalidArgument);
    CHECK_THROWS_AS(Cylinder<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1.0), InvalidArgument);
    CHECK_THROWS_AS(Cylinder<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), -1.0), InvalidArgument);
    CHECK_THROWS_AS(Cylinder<double>(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.0).with_extents(1.0, 0.0), InvalidArgument);
}

TEST_CASE("cylinder residuals equal per-point distances; the normal term rejects by angle only") {
    Random rng(4);
    const auto scene = mug_scene(rng, 2 * kPi, 0.5, 0.002, 5000);
    const Cylinder<float> cyl = scene.truth.unbounded().cast<float>(), bounded = scene.truth.cast<float>();
    const auto view = view_of(scene.points, scene.normals);
    std::vector<float> r(5000), rn(5000), rb(5000), rbn(5000);
    cyl.residuals(view, 0, 5000, r.data());
    bounded.residuals(view, 0, 5000, rb.data());
    const auto with_normals = scene.truth.unbounded().cast<float, NormalAngleWithinDeg<15>>();
    with_normals.residuals(view, 0, 5000, rn.data());
    scene.truth.cast<float, NormalAngleWithinDeg<15>>().residuals(view, 0, 5000, rbn.data());
    std::size_t rejected = 0;
    for (int i = 0; i < 5000; ++i) {
        const Eigen::Vector3d p = scene.points.row(i).transpose().cast<double>();
        REQUIRE(std::abs(double(r[std::size_t(i)]) - scene.truth.distance(p)) < 2e-6);
        REQUIRE(std::abs(double(rb[std::size_t(i)]) - scene.truth.bounded_distance(p)) < 2e-6);
        // Brute-force angle between the normal and the radial direction.
        const Eigen::Vector3d q = p - scene.truth.point();
        const Eigen::Vector3d radial = (q - q.dot(scene.truth.axis()) * scene.truth.axis()).normalized();
        const double angle = line_angle(scene.normals.row(i).transpose().cast<double>(), radial);
        if (std::abs(angle - kPi / 12) < 1e-4) continue;  // too close to call in float
        if (angle > kPi / 12) {
            CHECK(std::isinf(rn[std::size_t(i)]));
            CHECK(std::isinf(rbn[std::size_t(i)]));
            ++rejected;
        } else {
            CHECK(rn[std::size_t(i)] == r[std::size_t(i)]);
            CHECK(rbn[std::size_t(i)] == rb[std::size_t(i)]);
        }
    }
    CHECK(rejected > 1000);  // most outliers have random normals
    // Non-finite normals are outliers, never NaN residuals.
    PointMatrix pts = scene.points.topRows(10), nrm = scene.normals.topRows(10);
    nrm.row(3).setConstant(std::nanf(""));
    std::vector<float> r10(10);
    with_normals.residuals(view_of(pts, nrm), 0, 10, r10.data());
    CHECK(std::isinf(r10[3]));
    // MSAC truncates the squares of these residuals: +inf, never NaN (a
    // kernel that stored +inf as the squared distance got NaN from Eigen's
    // fast packed sqrt, and every MSAC cost became NaN).
    const auto [cost, inside] = with_normals.truncated_sum(view_of(pts, nrm), 0, 10, 0.005f);
    CHECK(std::isfinite(cost));
    CHECK(inside < 10);
}

TEST_CASE("cylinder with every estimator, half visible, with outliers") {
    Random rng(31);
    const auto scene = mug_scene(rng, kPi, 0.65, 0.001);
    std::vector<float> quality(scene.points.rows());
    for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = float(scene.is_inlier[i] ? rng.uniform(0.3, 1.0) : rng.uniform(0.0, 0.7));
    const auto view = view_of(scene.points, scene.normals);
    const ConsensusOptions opt(0.004);
    for (const Estimator e : all_estimators()) {
        const std::string name = to_string(e);
        CAPTURE(name);
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<Cylinder<float, NormalAngleWithinDeg<20>>>(e, view, opt, 9, RadiusRange(0.01, 0.2), in);
        REQUIRE(res.found());
        const auto err = error_of(*res.model, scene.truth);
        CHECK(err.angle < 0.02);
        CHECK(err.offset < 1.5e-3);
        CHECK(err.radius < 1.5e-3);
        REQUIRE(res.model->bounded());
        CHECK(res.model->length() == doctest::Approx(0.1).epsilon(0.05));
    }
}

TEST_CASE("property: MSAC recovers random cylinders, full or partly visible, under noise and outliers") {
    SHAPESAC_PROPERTY("cylinder recovered", [] {
        const CylinderScene s = *shapesac::testing::gen::cylinder_scene(2000, 0.5, 0.9, 0.002, kPi, 2 * kPi);
        const auto res = Msac<Cylinder<float, NormalAngleWithinDeg<20>>>(ConsensusOptions(0.006)).fit(view_of(s.points, s.normals), 5);
        RC_ASSERT(res.found());
        const auto err = error_of(*res.model, s.truth);
        RC_ASSERT(err.angle < 0.03);
        RC_ASSERT(err.offset < 3e-3);
        RC_ASSERT(err.radius < 3e-3);
    });
}

TEST_CASE("cylinder fit is invariant under rigid motion") {
    SHAPESAC_PROPERTY("moved scene, moved cylinder", [](std::uint64_t seed) {
        Random rng(seed);
        const auto scene = mug_scene(rng, rng.uniform(kPi, 2 * kPi), 0.7, 0.001, 1500);
        const Eigen::Isometry3d motion = shapesac::testing::random_rigid_motion(rng, 2.0);
        const PointMatrix moved = ((scene.points.cast<double>() * motion.linear().transpose()).rowwise() + motion.translation().transpose()).cast<float>();
        const PointMatrix moved_n = (scene.normals.cast<double>() * motion.linear().transpose()).cast<float>();
        const ConsensusOptions opt(0.004);
        const auto a = Ransac<Cylinder<float>>(opt).fit(view_of(scene.points, scene.normals), 1);
        const auto b = Ransac<Cylinder<float>>(opt).fit(view_of(moved, moved_n), 1);
        RC_ASSERT(a.found() && b.found());
        const auto a_moved = a.model->cast<double>().transformed(motion);
        const auto e = error_of(*b.model, a_moved);
        RC_ASSERT(e.angle < 2e-3);
        RC_ASSERT(e.offset < 2e-4);
        RC_ASSERT(e.radius < 2e-4);
    });
}

TEST_CASE("radius and axis constraints hold after the refit") {
    Random rng(41);
    const auto scene = mug_scene(rng, 1.2 * kPi, 0.7, 0.002);
    const auto view = view_of(scene.points, scene.normals);
    const ConsensusOptions opt(0.006);
    // The unconstrained fit finds r ~ 0.040; a range that excludes it must still hold.
    for (const Estimator e : {Estimator::Ransac, Estimator::Msac}) {
        const auto res = fit_with<Cylinder<float>>(e, view, opt, 2, RadiusRange(0.02, 0.0385));
        REQUIRE(res.found());
        CHECK(res.model->radius() <= 0.0385f);
        CHECK(res.model->radius() >= 0.02f);
    }
    const auto free = Msac<Cylinder<float>>(opt).fit(view, 2);
    REQUIRE(free.found());
    CHECK(free.model->radius() > 0.0385f);
    // Axis within 1 degree of a direction 3 degrees from the truth.
    const Eigen::Vector3d a = scene.truth.axis(), tilted = Eigen::AngleAxisd(deg_to_rad(3.0), shapesac::testing::orthonormal_basis(a).first) * a;
    const auto near = DirectionNearAxis(tilted, deg_to_rad(1.0));
    const auto res = Msac<Cylinder<float>>(opt).fit(view, 2, near && RadiusRange(0.0, 1.0));
    if (res.found()) CHECK(line_angle(res.model->axis().cast<double>(), tilted) <= deg_to_rad(1.0) + 1e-6);
}

TEST_CASE("refit radius is unbiased under noise and its covariance matches the spread") {
    // Isotropic 3-D noise on a half cylinder, refit from a perturbed start.
    Random rng(51);
    const double r = 0.04, sigma = 0.002;
    const int trials = 200;
    std::vector<double> err_r, err_tilt_u;
    double sum_var_r = 0, sum_var_u = 0;
    const Cylinder<double> truth(Eigen::Vector3d(0.1, 0.2, 0.8), Eigen::Vector3d(0.3, -0.7, -0.6).normalized(), r);
    const auto [u, v] = shapesac::detail::complete_basis(truth.axis());
    for (int t = 0; t < trials; ++t) {
        Points3d p(400, 3);
        for (int i = 0; i < 400; ++i) {
            const double th = rng.uniform(-kPi / 2, kPi / 2), h = rng.uniform(-0.05, 0.05);
            const Eigen::Vector3d s = truth.point() + h * truth.axis() + r * (std::cos(th) * u + std::sin(th) * v);
            p.row(i) = (s + Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * sigma).transpose();
        }
        const auto start = Cylinder<double>::from_raw(truth.point() + 0.003 * u, (truth.axis() + 0.03 * v).normalized(), 0.045);
        const auto f = Cylinder<double>::fit(p, start);
        REQUIRE(f);
        CHECK(f->converged);
        err_r.push_back(f->cylinder.radius() - r);
        // Tilt of the axis along the fit's own u direction (the covariance's first coordinate).
        err_tilt_u.push_back(f->cylinder.axis().dot(f->u) - truth.axis().dot(f->u));
        sum_var_r += f->covariance(4, 4);
        sum_var_u += f->covariance(0, 0);
    }
    double mean = 0, var = 0, var_u = 0;
    for (double e : err_r) mean += e / trials;
    for (double e : err_r) var += (e - mean) * (e - mean) / (trials - 1);
    for (double e : err_tilt_u) var_u += e * e / trials;
    const double predicted = std::sqrt(sum_var_r / trials), predicted_u = std::sqrt(sum_var_u / trials);
    MESSAGE("radius: mean error " << mean * 1e6 << " um (sigma " << sigma * 1e6 << " um), stddev " << std::sqrt(var) * 1e6
                                  << " um, predicted " << predicted * 1e6 << " um; axis tilt stddev " << std::sqrt(var_u)
                                  << " rad, predicted " << predicted_u);
    // Unbiased to first order; what remains is the second-order term of the
    // noise tangential to the surface, sigma^2 / (2 r) (50 um here), not the
    // O(sigma) bias of a d^2 - r^2 residual.
    CHECK(std::abs(mean) < 0.05 * sigma);
    CHECK(std::abs(mean - sigma * sigma / (2 * r)) < 4.0 * predicted / std::sqrt(double(trials)));
    CHECK(std::sqrt(var) / predicted > 0.8);
    CHECK(std::sqrt(var) / predicted < 1.25);
    CHECK(std::sqrt(var_u) / predicted_u > 0.75);
    CHECK(std::sqrt(var_u) / predicted_u < 1.33);
}

TEST_CASE("the refit never returns a non-positive radius, even from a far start") {
    Random rng(61);
    const auto scene = mug_scene(rng, kPi / 2, 1.0, 0.003, 300);
    const Points3d p = scene.points.cast<double>();
    for (const double r0 : {1e-4, 0.5, 5.0}) {
        const auto f = Cylinder<double>::fit(p, Cylinder<double>::from_raw(scene.truth.point(), scene.truth.axis(), r0));
        if (!f) continue;
        CHECK(f->cylinder.radius() > 0.0);
        CHECK(std::abs(f->cylinder.axis().norm() - 1.0) < 1e-12);
    }
    CHECK_FALSE(Cylinder<double>::fit(p.topRows(4), scene.truth));
}

TEST_CASE("engine refuses a cylinder fit without normals") {
    PointMatrix pts = PointMatrix::Random(100, 3);
    CHECK_THROWS_AS(Ransac<Cylinder<float>>(ConsensusOptions(0.01)).fit(view_of(pts)), InvalidArgument);
}

TEST_CASE("upright cylinder in the table frame: a cup standing on a tilted table") {
    Random rng(71);
    // The table: a plane through (0, 0.3, 1) seen from the camera at the origin.
    const Plane<double> table = Plane<double>::through(Eigen::Vector3d(0, 0.3, 1.0), Eigen::Vector3d(0, -0.85, -0.5).normalized());
    const Eigen::Vector3d up = table.normal().dot(-Eigen::Vector3d(0, 0.3, 1.0)) > 0 ? table.normal() : Eigen::Vector3d(-table.normal());
    const Eigen::Vector3d foot = table.project(Eigen::Vector3d(0.05, 0.3, 1.0));
    const auto truth = Cylinder<double>(foot, up, 0.035).with_extents(0.0, 0.09);
    CylinderSceneSpec spec;
    spec.points = 2500;
    spec.inlier_share = 0.7;
    spec.noise_sigma = 0.0015;
    spec.visible_arc = kPi;
    const auto scene = shapesac::testing::make_cylinder_scene(rng, truth, Eigen::Vector3d::Zero(), spec);
    const TableFrame frame = TableFrame::from_plane(table, -foot, foot);
    const PointMatrix local = frame.to_table(scene.points);
    std::vector<float> quality(local.rows());
    for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = float(scene.is_inlier[i] ? rng.uniform(0.3, 1.0) : rng.uniform(0.0, 0.7));
    for (const Estimator e : all_estimators()) {
        const std::string name = to_string(e);
        CAPTURE(name);
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<UprightCylinder<float>>(e, view_of(local), ConsensusOptions(0.004), 3, RadiusRange(0.02, 0.05), in);
        REQUIRE(res.found());
        CHECK(std::abs(res.model->radius() - 0.035f) < 1e-3f);
        CHECK(res.model->location().norm() < 1.5e-3f);  // the cup stands at the frame origin
        CHECK(res.model->height() == doctest::Approx(0.09).epsilon(0.05));
        // Back in the sensor frame: the truth's axis, offset and radius.
        const auto err = error_of(res.model->to_cylinder(frame.sensor_from_table()), truth);
        CHECK(err.angle < 1e-5);
        CHECK(err.offset < 1.5e-3);
    }
}

TEST_CASE_TEMPLATE("cylinder extents: the radix sort of positions equals std::sort", F, double, float) {
    // detail::sort_finite sorts the positions along the axis for dense_range
    // (in float for Cylinder<float>): negatives, zeros of both signs,
    // subnormals, repeats and wide exponents.
    Random rng(88);
    for (const std::size_t n : {std::size_t(0), std::size_t(3), std::size_t(255), std::size_t(256), std::size_t(257), std::size_t(5000)}) {
        CAPTURE(n);
        std::vector<F> v(n);
        // Exponents over most of F's normal range (+-125 for float, +-300 for double).
        const int exponents = std::numeric_limits<F>::max_exponent < 1000 ? 250 : 600;
        for (std::size_t i = 0; i < n; ++i) {
            switch (i % 6) {
                case 0: v[i] = F(rng.uniform(-0.2, 0.2)); break;
                case 1: v[i] = (i % 12 == 1) ? F(-0.0) : F(0.0); break;
                case 2: v[i] = F(std::ldexp(rng.uniform(-1.0, 1.0), int(rng.uniform_index(std::uint32_t(exponents))) - exponents / 2)); break;
                case 3: v[i] = std::numeric_limits<F>::denorm_min() * F(int(rng.uniform_index(5)) - 2); break;
                case 4: v[i] = v[i - 4]; break;
                default: v[i] = F(rng.uniform(-1e6, 1e6)); break;
            }
        }
        std::vector<F> expected = v;
        std::sort(expected.begin(), expected.end());
        detail::sort_finite(v);
        REQUIRE(v.size() == expected.size());
        for (std::size_t i = 0; i < n; ++i) REQUIRE(v[i] == expected[i]);  // -0.0 == 0.0: their order is free
        CHECK(std::is_sorted(v.begin(), v.end()));
    }
}

TEST_CASE("Levenberg-Marquardt: a loose tolerance with the unevaluated last step lands where full convergence does") {
    // y = A exp(-k x) + noise: a small nonlinear least-squares problem whose
    // minimum is known to the loop only through its evaluations.
    Random rng(19);
    std::vector<double> xs, ys;
    for (int i = 0; i < 400; ++i) {
        const double x = 0.01 * i;
        xs.push_back(x);
        ys.push_back(2.5 * std::exp(-1.3 * x) + rng.normal(0.0, 0.02));
    }
    int evaluations = 0;
    const auto evaluate = [&](const Eigen::Vector2d& s) {
        ++evaluations;
        detail::NormalEquations<2> ne;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            const double e = std::exp(-s(1) * xs[i]);
            ne.add(Eigen::Vector2d(e, -s(0) * xs[i] * e), s(0) * e - ys[i]);
        }
        return ne;
    };
    const auto retract = [](const Eigen::Vector2d& s, const Eigen::Vector2d& d) { return Eigen::Vector2d(s + d); };
    const Eigen::Vector2d start(1.0, 0.5);
    evaluations = 0;
    const auto tight = detail::levenberg_marquardt<2>(start, evaluate, retract, 100, 1e-15);
    const int tight_evaluations = evaluations;
    evaluations = 0;
    const auto loose = detail::levenberg_marquardt<2>(start, evaluate, retract, 100, 1e-6);
    const int loose_evaluations = evaluations;
    REQUIRE(tight.converged);
    REQUIRE(loose.converged);
    CHECK(loose_evaluations < tight_evaluations);
    // Within a millionth of the optimum's cost, far inside the parameters'
    // standard errors (~1e-2 here).
    const double optimum = evaluate(tight.state).cost, reached = evaluate(loose.state).cost;
    CHECK(reached >= optimum * (1.0 - 1e-12));
    CHECK(reached <= optimum * (1.0 + 1e-6));
    CHECK((loose.state - tight.state).norm() < 1e-4);
    CHECK(reached < evaluate(start).cost);
    // The last step was taken unevaluated: at_solution is the state before it.
    CHECK(reached < loose.at_solution.cost);
    CHECK(tight.state(0) == doctest::Approx(2.5).epsilon(0.02));
    CHECK(tight.state(1) == doctest::Approx(1.3).epsilon(0.03));
}
