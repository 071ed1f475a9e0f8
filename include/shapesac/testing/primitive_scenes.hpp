// shapesac/testing/primitive_scenes.hpp — noisy spheres, cones, 3-D lines and
// 3-D circles with outliers, partial visibility and exact ground truth, for
// tests, benchmarks and users' own property tests (shape_scenes.hpp does the
// same for cylinders and boxes). Needs no RapidCheck; primitive_generators.hpp
// wraps these as RapidCheck generators.
//
// Partial visibility as a sensor sees it: a sphere shows the cap facing the
// viewpoint, a cone the arc of its circumference facing it; a circle (a rim)
// may be seen over an arc only. Lines and circles carry random normals (a
// curve has no surface normal).
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/circle3.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/models/line3.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/testing/shape_scenes.hpp>

#include <cmath>
#include <vector>

namespace shapesac::testing {

/// What every primitive scene is drawn with.
struct PrimitiveSceneSpec {
    std::size_t points = 2000;
    double inlier_share = 0.6;
    double noise_sigma = 0.001;     ///< Gaussian noise along the surface normal (across the curve), metres
    double normal_noise_deg = 3.0;  ///< Gaussian angular noise of the inliers' normals
    /// Visible part: the cap's half-angle (sphere), the arc (cone, circle), radians.
    double visible = 3.14159265358979323846;
    double outlier_extent = 0.3;    ///< outliers fill a cube of this half-size around the shape
};

struct SphereScene : SurfaceSample {
    Sphere<double> truth;
    Eigen::Vector3d viewpoint;
};
struct ConeScene : SurfaceSample {
    Cone<double> truth;  ///< bounded: the sampled range along the axis
    Eigen::Vector3d viewpoint;
};
struct LineScene : SurfaceSample {
    Line3<double> truth;  ///< bounded: the sampled segment
};
struct Circle3Scene : SurfaceSample {
    Circle3<double> truth;
};

/// The cap of `truth` within spec.visible of the direction to `viewpoint`,
/// uniform by area.
inline SphereScene make_sphere_scene(Random& rng, const Sphere<double>& truth, const Eigen::Vector3d& viewpoint,
                                     const PrimitiveSceneSpec& spec) {
    SphereScene s;
    s.truth = truth;
    s.viewpoint = viewpoint;
    Eigen::Vector3d toward = viewpoint - truth.center();
    if (!(toward.norm() > 1e-12)) toward = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d w = toward.normalized();
    const auto [u, v] = orthonormal_basis(w);
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    const double cos_cap = std::cos(std::min(spec.visible, 3.14159265358979323846));
    const double sigma_n = spec.normal_noise_deg * 3.14159265358979323846 / 180.0;
    std::vector<Eigen::Vector3d> pts, nrm;
    for (std::size_t i = 0; i < inliers; ++i) {
        const double z = rng.uniform(cos_cap, 1.0), phi = rng.uniform(0.0, 2.0 * 3.14159265358979323846);
        const double rxy = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Eigen::Vector3d dir = z * w + rxy * (std::cos(phi) * u + std::sin(phi) * v);
        pts.push_back(truth.center() + (truth.radius() + rng.normal(0.0, spec.noise_sigma)) * dir);
        nrm.push_back(detail::perturb_direction(rng, dir, sigma_n));
    }
    static_cast<SurfaceSample&>(s) = detail::finish_sample(rng, pts, nrm, spec.points, truth.center(), spec.outlier_extent);
    return s;
}

/// A random sphere (radius in [r_min, r_max], centre in the unit cube) seen from 1 m.
inline SphereScene make_random_sphere_scene(Random& rng, const PrimitiveSceneSpec& spec, double r_min = 0.03, double r_max = 0.3) {
    const Eigen::Vector3d c(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Sphere<double> truth(c, rng.uniform(r_min, r_max));
    return make_sphere_scene(rng, truth, c + random_unit_vector(rng), spec);
}

/// The lateral surface of the bounded `truth` over the arc spec.visible facing `viewpoint`.
inline ConeScene make_cone_scene(Random& rng, const Cone<double>& truth, const Eigen::Vector3d& viewpoint, const PrimitiveSceneSpec& spec) {
    ConeScene s;
    s.truth = truth;
    s.viewpoint = viewpoint;
    const Eigen::Vector3d a = truth.axis(), apex = truth.apex();
    Eigen::Vector3d toward = viewpoint - apex;
    toward -= toward.dot(a) * a;
    if (!(toward.norm() > 1e-12)) toward = orthonormal_basis(a).first;
    const Eigen::Vector3d u = toward.normalized(), v = a.cross(u);
    const double t0 = truth.bounded() ? truth.extent_min() : 0.05, t1 = truth.bounded() ? truth.extent_max() : 0.3;
    const double c = std::cos(truth.half_angle()), sn = std::sin(truth.half_angle()), tn = std::tan(truth.half_angle());
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    const double sigma_n = spec.normal_noise_deg * 3.14159265358979323846 / 180.0;
    std::vector<Eigen::Vector3d> pts, nrm;
    for (std::size_t i = 0; i < inliers; ++i) {
        const double theta = rng.uniform(-0.5, 0.5) * spec.visible;
        const Eigen::Vector3d e = std::cos(theta) * u + std::sin(theta) * v;
        // Uniform by area: the circumference grows with t, so t^2 is uniform.
        const double t = std::sqrt(rng.uniform(t0 * t0, t1 * t1));
        const Eigen::Vector3d normal = c * e - sn * a;
        pts.push_back(apex + t * a + t * tn * e + rng.normal(0.0, spec.noise_sigma) * normal);
        nrm.push_back(detail::perturb_direction(rng, normal, sigma_n));
    }
    const Eigen::Vector3d centre = apex + 0.5 * (t0 + t1) * a;
    static_cast<SurfaceSample&>(s) = detail::finish_sample(rng, pts, nrm, spec.points, centre, spec.outlier_extent);
    return s;
}

/// A random cone: half-angle in [a_min, a_max] radians, sampled from t_near
/// to t_near + length along its axis, random pose, seen from 1 m.
inline ConeScene make_random_cone_scene(Random& rng, const PrimitiveSceneSpec& spec, double a_min = 0.15, double a_max = 0.7) {
    const Eigen::Vector3d apex(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Eigen::Vector3d a = random_unit_vector(rng);
    const double near = rng.uniform(0.03, 0.1), length = rng.uniform(0.15, 0.4);
    const auto truth = Cone<double>(apex, a, rng.uniform(a_min, a_max)).with_extents(near, near + length);
    return make_cone_scene(rng, truth, apex + (near + 0.5 * length) * a + random_unit_vector(rng), spec);
}

/// Points along the bounded `truth` with isotropic noise across it.
inline LineScene make_line_scene(Random& rng, const Line3<double>& truth, const PrimitiveSceneSpec& spec) {
    LineScene s;
    s.truth = truth;
    const auto [u, v] = orthonormal_basis(truth.axis());
    const double t0 = truth.bounded() ? truth.extent_min() : -0.5, t1 = truth.bounded() ? truth.extent_max() : 0.5;
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    std::vector<Eigen::Vector3d> pts, nrm;
    for (std::size_t i = 0; i < inliers; ++i) {
        pts.push_back(truth.point() + rng.uniform(t0, t1) * truth.axis() + rng.normal(0.0, spec.noise_sigma) * u +
                      rng.normal(0.0, spec.noise_sigma) * v);
        nrm.push_back(random_unit_vector(rng));
    }
    static_cast<SurfaceSample&>(s) =
        detail::finish_sample(rng, pts, nrm, spec.points, truth.point() + 0.5 * (t0 + t1) * truth.axis(), spec.outlier_extent);
    return s;
}

/// A random segment 0.3-1.5 m long through the unit cube.
inline LineScene make_random_line_scene(Random& rng, const PrimitiveSceneSpec& spec) {
    const Eigen::Vector3d p(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double half = 0.5 * rng.uniform(0.3, 1.5);
    return make_line_scene(rng, Line3<double>(p, random_unit_vector(rng)).with_extents(-half, half), spec);
}

/// Points on the arc spec.visible of `truth` with isotropic noise across it.
inline Circle3Scene make_circle3_scene(Random& rng, const Circle3<double>& truth, const PrimitiveSceneSpec& spec) {
    Circle3Scene s;
    s.truth = truth;
    const Eigen::Vector3d n = truth.normal();
    const auto [u, v] = orthonormal_basis(n);
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    const double arc = std::min(spec.visible, 2.0 * 3.14159265358979323846);
    std::vector<Eigen::Vector3d> pts, nrm;
    for (std::size_t i = 0; i < inliers; ++i) {
        const double th = rng.uniform(-0.5, 0.5) * arc;
        const Eigen::Vector3d e = std::cos(th) * u + std::sin(th) * v;
        pts.push_back(truth.center() + (truth.radius() + rng.normal(0.0, spec.noise_sigma)) * e + rng.normal(0.0, spec.noise_sigma) * n);
        nrm.push_back(random_unit_vector(rng));
    }
    static_cast<SurfaceSample&>(s) = detail::finish_sample(rng, pts, nrm, spec.points, truth.center(), spec.outlier_extent);
    return s;
}

/// A random circle (radius in [r_min, r_max], random pose in the unit cube).
inline Circle3Scene make_random_circle3_scene(Random& rng, const PrimitiveSceneSpec& spec, double r_min = 0.03, double r_max = 0.4) {
    const Eigen::Vector3d c(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    return make_circle3_scene(rng, Circle3<double>(c, random_unit_vector(rng), rng.uniform(r_min, r_max)), spec);
}

}  // namespace shapesac::testing
