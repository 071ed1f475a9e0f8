// shapesac/testing/shape_scenes.hpp — noisy cylinder and box surfaces with
// outliers, partial visibility and exact ground truth, for tests, benchmarks
// and users' own property tests. Needs no RapidCheck (see
// shape_generators.hpp for the RapidCheck wrappers).
//
// Partial visibility as a sensor sees it: a cylinder shows only the arc of its
// circumference facing the viewpoint (half of it or less for a cup seen from
// one side); a box shows one, two or three faces (paper 003, Fig. 6).
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <utility>
#include <vector>

namespace shapesac::testing {

/// Points and normals with per-row ground truth, shuffled.
struct SurfaceSample {
    PointMatrix points;
    PointMatrix normals;          ///< unit; random directions for outliers
    std::vector<bool> is_inlier;
    std::size_t inlier_count = 0;
};

namespace detail {

/// A unit vector rotated away from `n` by a Gaussian angle of `sigma` radians.
inline Eigen::Vector3d perturb_direction(Random& rng, const Eigen::Vector3d& n, double sigma) {
    if (!(sigma > 0)) return n;
    const auto [u, v] = orthonormal_basis(n);
    return (n + u * rng.normal(0.0, sigma) + v * rng.normal(0.0, sigma)).normalized();
}

/// Adds uniform outliers in a cube around `center` and shuffles (Fisher-Yates with our generator).
inline SurfaceSample finish_sample(Random& rng, std::vector<Eigen::Vector3d>& pts, std::vector<Eigen::Vector3d>& nrm, std::size_t total,
                                   const Eigen::Vector3d& center, double outlier_extent) {
    const std::size_t inliers = pts.size();
    std::vector<bool> inlier(total, false);
    for (std::size_t i = 0; i < inliers; ++i) inlier[i] = true;
    while (pts.size() < total) {
        pts.push_back(center + Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * outlier_extent);
        nrm.push_back(random_unit_vector(rng));
    }
    for (std::size_t i = total; i > 1; --i) {
        const std::size_t j = rng.uniform_index(std::uint32_t(i));
        std::swap(pts[i - 1], pts[j]);
        std::swap(nrm[i - 1], nrm[j]);
        const bool t = inlier[i - 1];
        inlier[i - 1] = inlier[j];
        inlier[j] = t;
    }
    SurfaceSample s;
    s.points.resize(Eigen::Index(total), 3);
    s.normals.resize(Eigen::Index(total), 3);
    for (std::size_t i = 0; i < total; ++i) {
        s.points.row(Eigen::Index(i)) = pts[i].cast<float>().transpose();
        s.normals.row(Eigen::Index(i)) = nrm[i].cast<float>().transpose();
    }
    s.is_inlier = std::move(inlier);
    s.inlier_count = inliers;
    return s;
}

}  // namespace detail

// ---- cylinders ------------------------------------------------------------

struct CylinderSceneSpec {
    std::size_t points = 3000;
    double inlier_share = 0.6;
    double noise_sigma = 0.001;      ///< Gaussian noise along the surface normal, metres
    double normal_noise_deg = 3.0;   ///< Gaussian angular noise of the inliers' normals
    /// Arc of the circumference that is sampled, radians, centred on the
    /// direction from the axis to the viewpoint: 2 pi = all around, pi = the
    /// half facing the viewpoint.
    double visible_arc = 2.0 * 3.14159265358979323846;
    double outlier_extent = 0.3;     ///< outliers fill a cube of this half-size around the cylinder's centre
};

struct CylinderScene : SurfaceSample {
    Cylinder<double> truth;          ///< bounded: the sampled height range
    Eigen::Vector3d viewpoint;
};

/// Samples the lateral surface of the bounded `truth` (its extents give the height range).
inline CylinderScene make_cylinder_scene(Random& rng, const Cylinder<double>& truth, const Eigen::Vector3d& viewpoint,
                                         const CylinderSceneSpec& spec) {
    CylinderScene scene;
    scene.truth = truth;
    scene.viewpoint = viewpoint;
    const Eigen::Vector3d a = truth.axis(), p0 = truth.point();
    Eigen::Vector3d toward = viewpoint - p0;
    toward -= toward.dot(a) * a;
    if (!(toward.norm() > 1e-12)) toward = orthonormal_basis(a).first;
    const Eigen::Vector3d u = toward.normalized(), v = a.cross(u);
    const double t0 = truth.bounded() ? truth.extent_min() : -0.1, t1 = truth.bounded() ? truth.extent_max() : 0.1;
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    std::vector<Eigen::Vector3d> pts, nrm;
    pts.reserve(spec.points);
    nrm.reserve(spec.points);
    const double sigma_n = spec.normal_noise_deg * 3.14159265358979323846 / 180.0;
    for (std::size_t i = 0; i < inliers; ++i) {
        const double theta = rng.uniform(-0.5, 0.5) * spec.visible_arc;
        const Eigen::Vector3d radial = std::cos(theta) * u + std::sin(theta) * v;
        const double t = rng.uniform(t0, t1);
        pts.push_back(p0 + t * a + (truth.radius() + rng.normal(0.0, spec.noise_sigma)) * radial);
        nrm.push_back(detail::perturb_direction(rng, radial, sigma_n));
    }
    const Eigen::Vector3d centre = p0 + 0.5 * (t0 + t1) * a;
    static_cast<SurfaceSample&>(scene) = detail::finish_sample(rng, pts, nrm, spec.points, centre, spec.outlier_extent);
    return scene;
}

/// A random cylinder (radius in [r_min, r_max], height in [h_min, h_max], random
/// pose in the unit cube), seen from a random viewpoint 1 m away.
inline CylinderScene make_random_cylinder_scene(Random& rng, const CylinderSceneSpec& spec, double r_min = 0.02, double r_max = 0.15,
                                                double h_min = 0.08, double h_max = 0.3) {
    const Eigen::Vector3d a = random_unit_vector(rng);
    const Eigen::Vector3d p(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double r = rng.uniform(r_min, r_max), h = rng.uniform(h_min, h_max);
    const auto truth = Cylinder<double>(p, a, r).with_extents(-0.5 * h, 0.5 * h);
    const Eigen::Vector3d viewpoint = p + random_unit_vector(rng);
    return make_cylinder_scene(rng, truth, viewpoint, spec);
}

// ---- boxes ------------------------------------------------------------------

struct BoxSceneSpec {
    std::size_t points = 3000;
    double inlier_share = 0.6;
    double noise_sigma = 0.001;
    double normal_noise_deg = 3.0;
    /// Faces sampled: 1 (+z of the box), 2 (+z, +x), 3 (+z, +x, +y: one
    /// view's worth, paper 003 Fig. 6) or 6 (a full scan).
    int faces = 3;
    double outlier_extent = 0.4;
};

struct BoxScene : SurfaceSample {
    Cuboid<double> truth;
    std::vector<int> face_of;  ///< per row: 0..5 = (axis k, sign) as 2 k + (sign > 0), -1 for outliers
};

/// Samples the chosen faces of `truth` uniformly by area.
inline BoxScene make_box_scene(Random& rng, const Cuboid<double>& truth, const BoxSceneSpec& spec) {
    if (!(spec.faces == 1 || spec.faces == 2 || spec.faces == 3 || spec.faces == 6))
        shapesac::detail::throw_invalid("BoxSceneSpec: faces must be 1, 2, 3 or 6 (got " + std::to_string(spec.faces) + ")");
    BoxScene scene;
    scene.truth = truth;
    std::vector<std::pair<int, double>> faces;  // (axis, sign)
    const std::pair<int, double> order[6] = {{2, 1.0}, {0, 1.0}, {1, 1.0}, {2, -1.0}, {0, -1.0}, {1, -1.0}};
    for (int f = 0; f < spec.faces; ++f) faces.push_back(order[f]);
    const Eigen::Vector3d h = truth.half_extents();
    std::vector<double> area;
    double total_area = 0.0;
    for (const auto& f : faces) {
        const int k = f.first;
        area.push_back(4.0 * h((k + 1) % 3) * h((k + 2) % 3));
        total_area += area.back();
    }
    const std::size_t inliers = std::size_t(std::llround(double(spec.points) * spec.inlier_share));
    std::vector<Eigen::Vector3d> pts, nrm;
    const double sigma_n = spec.normal_noise_deg * 3.14159265358979323846 / 180.0;
    const Eigen::Matrix3d r = truth.rotation();
    for (std::size_t i = 0; i < inliers; ++i) {
        double pick = rng.uniform(0.0, total_area);
        std::size_t f = 0;
        while (f + 1 < faces.size() && pick >= area[f]) pick -= area[f++];
        const int k = faces[f].first;
        const double s = faces[f].second;
        Eigen::Vector3d q;
        q(k) = s * h(k) + rng.normal(0.0, spec.noise_sigma);
        q((k + 1) % 3) = rng.uniform(-h((k + 1) % 3), h((k + 1) % 3));
        q((k + 2) % 3) = rng.uniform(-h((k + 2) % 3), h((k + 2) % 3));
        pts.push_back(truth.center() + r * q);
        nrm.push_back(detail::perturb_direction(rng, s * r.col(k), sigma_n));
    }
    static_cast<SurfaceSample&>(scene) = detail::finish_sample(rng, pts, nrm, spec.points, truth.center(), spec.outlier_extent);
    // finish_sample shuffled rows; recover each row's face from its position.
    scene.face_of.assign(spec.points, -1);
    for (std::size_t i = 0; i < spec.points; ++i) {
        if (!scene.is_inlier[i]) continue;
        const Eigen::Vector3d q = r.transpose() * (scene.points.row(Eigen::Index(i)).transpose().cast<double>() - truth.center());
        const Eigen::Vector3d depth = (h - q.cwiseAbs()).cwiseAbs();
        Eigen::Index k = 0;
        depth.minCoeff(&k);
        scene.face_of[i] = int(2 * k + (q(k) > 0 ? 1 : 0));
    }
    return scene;
}

/// A random box (extents in [e_min, e_max]) with a random pose in the unit cube.
inline BoxScene make_random_box_scene(Random& rng, const BoxSceneSpec& spec, double e_min = 0.08, double e_max = 0.4) {
    const Eigen::Vector3d e(rng.uniform(e_min, e_max), rng.uniform(e_min, e_max), rng.uniform(e_min, e_max));
    const Eigen::Vector3d c(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    return make_box_scene(rng, Cuboid<double>(c, random_rotation(rng), e), spec);
}

/// A box standing on the table z = 0 with a random yaw (the table frame of
/// RestingCuboid); the faces are the top and the sides +x, +y of the box.
inline BoxScene make_resting_box_scene(Random& rng, const BoxSceneSpec& spec, double e_min = 0.08, double e_max = 0.4) {
    const Eigen::Vector3d e(rng.uniform(e_min, e_max), rng.uniform(e_min, e_max), rng.uniform(e_min, e_max));
    const double yaw = rng.uniform(-3.14159265358979323846, 3.14159265358979323846);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d c(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.5 * e.z());
    return make_box_scene(rng, Cuboid<double>(c, r, e), spec);
}

}  // namespace shapesac::testing
