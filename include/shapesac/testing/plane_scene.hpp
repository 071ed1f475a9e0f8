// shapesac/testing/plane_scene.hpp — noisy planes with outliers and exact
// ground truth, for tests, benchmarks and users' own property tests. Needs no
// RapidCheck (see generators.hpp for the RapidCheck wrappers).
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace shapesac::testing {

struct PlaneSceneSpec {
    std::size_t points = 10000;
    double inlier_share = 0.5;   ///< fraction of points on the plane
    double noise_sigma = 0.005;  ///< Gaussian noise along the normal, metres
    double extent = 1.0;         ///< the plane patch is a square of this half-size
    double outlier_extent = 1.0; ///< outliers fill a cube of this half-size around the patch centre
};

struct PlaneScene {
    Plane<double> truth;
    Eigen::Vector3d center;      ///< centre of the inlier patch (on the plane)
    PointMatrix points;          ///< inliers and outliers shuffled together
    std::vector<bool> is_inlier; ///< ground truth per row
    std::size_t inlier_count = 0;
};

/// A uniformly random unit vector.
inline Eigen::Vector3d random_unit_vector(Random& rng) {
    for (;;) {
        const Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
        const double n = v.norm();
        if (n > 1e-6) return v / n;
    }
}

/// Two unit vectors spanning the plane orthogonal to `n`.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> orthonormal_basis(const Eigen::Vector3d& n) {
    const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = n.cross(helper).normalized();
    return {u, n.cross(u)};
}

/// A uniformly random rotation (from a random unit quaternion).
inline Eigen::Matrix3d random_rotation(Random& rng) {
    Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    q.normalize();
    return q.toRotationMatrix();
}

/// A random rigid motion with translation in a cube of half-size `max_translation`.
inline Eigen::Isometry3d random_rigid_motion(Random& rng, double max_translation = 10.0) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = random_rotation(rng);
    m.translation() = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * max_translation;
    return m;
}

/// Inliers on `plane` around `center` plus uniform outliers, shuffled.
inline PlaneScene make_plane_scene(Random& rng, const Plane<double>& plane, const Eigen::Vector3d& center_hint,
                                   const PlaneSceneSpec& spec) {
    PlaneScene scene;
    scene.truth = plane;
    scene.center = plane.project(center_hint);
    const auto [u, v] = orthonormal_basis(plane.normal());
    const auto n = Eigen::Index(spec.points);
    scene.inlier_count = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    scene.points.resize(n, 3);
    scene.is_inlier.assign(spec.points, false);
    std::vector<Eigen::Vector3d> rows(spec.points);
    std::vector<bool> inlier(spec.points, false);
    for (std::size_t i = 0; i < spec.points; ++i) {
        if (i < scene.inlier_count) {
            rows[i] = scene.center + u * rng.uniform(-spec.extent, spec.extent) + v * rng.uniform(-spec.extent, spec.extent) +
                      plane.normal() * rng.normal(0.0, spec.noise_sigma);
            inlier[i] = true;
        } else {
            rows[i] = scene.center + Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * spec.outlier_extent;
        }
    }
    // Fisher-Yates with our own generator (std::shuffle is not portable).
    for (std::size_t i = spec.points; i > 1; --i) {
        const std::size_t j = rng.uniform_index(std::uint32_t(i));
        std::swap(rows[i - 1], rows[j]);
        const bool tmp = inlier[i - 1];
        inlier[i - 1] = inlier[j];
        inlier[j] = tmp;
    }
    for (std::size_t i = 0; i < spec.points; ++i) {
        scene.points.row(Eigen::Index(i)) = rows[i].cast<float>().transpose();
        scene.is_inlier[i] = inlier[i];
    }
    return scene;
}

/// A random plane through a random point of the unit cube, then the scene.
inline PlaneScene make_random_plane_scene(Random& rng, const PlaneSceneSpec& spec) {
    const Eigen::Vector3d normal = random_unit_vector(rng);
    const Eigen::Vector3d point(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    return make_plane_scene(rng, Plane<double>::through(point, normal), point, spec);
}

}  // namespace shapesac::testing
