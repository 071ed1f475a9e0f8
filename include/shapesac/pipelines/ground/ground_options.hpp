// shapesac/pipelines/ground/ground_options.hpp — the choices and parameters of
// paper 002's ground-normal pipeline ("Real-Time LiDAR based Calculation of
// the Ground Plane's Normal Vector on Spherical Mobile Mapping Systems").
//
// Sec. IV-B compares three filters (none, geometrical, kd-tree; the filter
// also down-samples at leaf d_ds), two sub-clouds (the geometrical height-
// limited sphere of Eq. 2, or the k nearest neighbours of p_q) and four plane
// identifiers (LSF, PCA, RANSAC + PCA refit, RHT). Defaults are Table I.
//
// Normal convention: the ground normal points away from the ground, toward
// the sensor (as sim::GroundTruth::ground_normal does). Paper 002's n points
// down, so its Eq. 1 p_q = r_s n is p_q = -r_s n here.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/hough/randomized_hough.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace shapesac::pipelines {

/// Paper 002 Sec. IV-B1: how points of the shell, the robot and the hands
/// (within r_fil of the LiDAR) are removed. Geometric and KdTree also
/// voxel-down-sample at d_ds ("filtered" in the paper); None does neither.
enum class GroundFilter { None, Geometric, KdTree };
/// Paper 002 Sec. IV-B2: the height-limited sphere of Eq. 2, or the k nearest neighbours of p_q.
enum class GroundSubCloud { Geometric, Knn };
/// Paper 002 Sec. IV-A/C: plane fitting (LSF, PCA) or detection (RANSAC + PCA refit, RHT).
enum class GroundMethod { Lsf, Pca, Ransac, Rht };
/// What a plane's inclination is measured against for the alpha_max check.
/// Gravity: paper 002's Eq. 6 (the IMU's gravity in the sensor frame).
/// PreviousNormal: the previous frame's normal, for a sensor without an IMU
/// (a rolling sphere's sensor frame has no fixed "down"; its ground normal
/// moves only by the roll of one frame and the ground's own change).
enum class InclinationReference { Gravity, PreviousNormal };

inline const char* to_string(GroundFilter f) noexcept {
    switch (f) {
        case GroundFilter::None: return "none";
        case GroundFilter::Geometric: return "geo";
        case GroundFilter::KdTree: return "kdtree";
    }
    return "none";
}

/// "gravity" | "previous_normal" (the CLI's JSON "reference" values).
inline const char* to_string(InclinationReference r) noexcept { return r == InclinationReference::Gravity ? "gravity" : "previous_normal"; }

inline const char* to_string(GroundSubCloud s) noexcept { return s == GroundSubCloud::Geometric ? "geo" : "knn"; }

inline const char* to_string(GroundMethod m) noexcept {
    switch (m) {
        case GroundMethod::Lsf: return "lsf";
        case GroundMethod::Pca: return "pca";
        case GroundMethod::Ransac: return "ransac";
        case GroundMethod::Rht: return "rht";
    }
    return "lsf";
}

namespace detail {
inline std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}
}  // namespace detail

/// "none" | "geo" | "kdtree" (also "kdt", as the paper abbreviates it).
inline GroundFilter ground_filter_from_string(const std::string& name) {
    const std::string s = detail::lower(name);
    if (s == "none") return GroundFilter::None;
    if (s == "geo") return GroundFilter::Geometric;
    if (s == "kdtree" || s == "kdt") return GroundFilter::KdTree;
    shapesac::detail::throw_invalid("unknown ground filter '" + name + "' (choose none, geo or kdtree)");
}

/// "geo" | "knn" (also "kdt", the paper's name for the kd-tree sub-cloud).
inline GroundSubCloud ground_subcloud_from_string(const std::string& name) {
    const std::string s = detail::lower(name);
    if (s == "geo") return GroundSubCloud::Geometric;
    if (s == "knn" || s == "kdt" || s == "kdtree") return GroundSubCloud::Knn;
    shapesac::detail::throw_invalid("unknown ground sub-cloud '" + name + "' (choose geo or knn)");
}

/// "lsf" | "pca" | "ransac" | "rht" (also "ran", Table III's column name).
inline GroundMethod ground_method_from_string(const std::string& name) {
    const std::string s = detail::lower(name);
    if (s == "lsf") return GroundMethod::Lsf;
    if (s == "pca") return GroundMethod::Pca;
    if (s == "ransac" || s == "ran") return GroundMethod::Ransac;
    if (s == "rht") return GroundMethod::Rht;
    shapesac::detail::throw_invalid("unknown ground method '" + name + "' (choose lsf, pca, ransac or rht)");
}

/// from_string<GroundFilter>("geo") etc., for generic command-line code.
template <class E>
E from_string(const std::string& name);
template <>
inline GroundFilter from_string<GroundFilter>(const std::string& name) {
    return ground_filter_from_string(name);
}
template <>
inline GroundSubCloud from_string<GroundSubCloud>(const std::string& name) {
    return ground_subcloud_from_string(name);
}
template <>
inline GroundMethod from_string<GroundMethod>(const std::string& name) {
    return ground_method_from_string(name);
}

/// Paper 002, Table I (the names in comments), plus what the table leaves open.
struct GroundNormalOptions {
    GroundFilter filter = GroundFilter::Geometric;
    GroundSubCloud subcloud = GroundSubCloud::Geometric;
    GroundMethod method = GroundMethod::Ransac;

    double filter_radius = 0.35;    ///< r_fil [m]: shell, robot and hands lie inside it
    double leaf_size = 0.10;        ///< d_ds [m]: voxel leaf of the filter step
    double sphere_radius = 0.145;   ///< r_s [m]: centre (sensor) to ground (Eq. 1)
    double subcloud_radius = 2.0;   ///< r [m] of the height-limited sphere (Eq. 2)
    double subcloud_height = 0.2;   ///< h [m] of the height-limited sphere (Eq. 2)
    std::size_t knn = 150;          ///< k of the k-NN sub-cloud
    std::size_t max_attempts = 3;   ///< "max_iterations": detection attempts per frame
    double max_inclination_deg = 45.0;  ///< alpha_max

    double ransac_threshold = 0.01;     ///< RANSAC dist_thresh [m]
    double ransac_confidence = 0.99;    ///< RANSAC probability_
    /// Not in Table I (PCL's SACSegmentation caps at 50 unless told); the
    /// adaptive rule stops far earlier on a ground sub-cloud.
    std::size_t ransac_max_iterations = 1000;
    hough::RhtOptions rht{};            ///< RHT column of Table I (the defaults)
    /// Not in paper 002: the detection methods accept only planes whose
    /// distance from the sensor is r_s within this tolerance [m] (the sphere
    /// touches the ground). Unset: the paper's pipeline.
    std::optional<double> contact_tolerance;

    /// The previous frame's normal in the sensor frame, pointing away from the
    /// ground; places p_q = -r_s n and orients Eq. 2's slab.
    Eigen::Vector3d prev_normal = Eigen::Vector3d::UnitZ();
    /// Gravity in the sensor frame (from the IMU); with reference Gravity the
    /// inclination is the angle between the normal and -gravity. Default: the
    /// sensor is level (a car's or a tripod's LiDAR).
    Eigen::Vector3d gravity = -Eigen::Vector3d::UnitZ();
    /// The direction alpha_max bounds the plane against: -gravity (paper 002)
    /// or prev_normal (no IMU). Against the previous normal, alpha_max bounds
    /// how far the ground normal turns in the sensor frame between two frames:
    /// the sphere's roll in one frame (0.1 rad at 2 rad/s, 0.25 rad at 5 rad/s
    /// and 20 Hz: 6-14 deg) plus the change of the ground's slope, far below
    /// the 90 deg of a wall, so paper 002's 45 deg still separates ground and walls.
    InclinationReference reference = InclinationReference::Gravity;
    /// Apply the (point-wise) crops before the voxel grid for the geometric
    /// sub-cloud: the grid then sees a few thousand points instead of ~30k.
    /// Only voxels cut by the sub-cloud's boundary change their centroid.
    /// false: the paper's order (filter + down-sample everything, then crop).
    bool crop_before_downsampling = true;
    std::uint64_t seed = 1;

    void validate() const {
        using shapesac::detail::require;
        const auto finite_pos = [](double v) { return v > 0 && std::isfinite(v); };
        require(finite_pos(filter_radius), "filter_radius (r_fil)", "finite and > 0", filter_radius);
        require(finite_pos(leaf_size), "leaf_size (d_ds)", "finite and > 0", leaf_size);
        require(finite_pos(sphere_radius), "sphere_radius (r_s)", "finite and > 0", sphere_radius);
        require(finite_pos(subcloud_radius), "subcloud_radius (r)", "finite and > 0", subcloud_radius);
        require(finite_pos(subcloud_height), "subcloud_height (h)", "finite and > 0", subcloud_height);
        require(knn >= 3 && knn <= 100000000, "knn (k)", "in [3, 1e8]", knn);
        require(max_attempts >= 1 && max_attempts <= 1000, "max_attempts", "in [1, 1000]", max_attempts);
        require(max_inclination_deg >= 0 && max_inclination_deg <= 180, "max_inclination_deg (alpha_max)", "in [0, 180]",
                max_inclination_deg);
        require(finite_pos(ransac_threshold), "ransac_threshold", "finite and > 0", ransac_threshold);
        require(ransac_confidence > 0 && ransac_confidence < 1, "ransac_confidence", "in (0, 1)", ransac_confidence);
        require(ransac_max_iterations >= 1, "ransac_max_iterations", ">= 1", ransac_max_iterations);
        rht.validate();
        if (contact_tolerance)
            require(*contact_tolerance > 0 && std::isfinite(*contact_tolerance), "contact_tolerance", "finite and > 0", *contact_tolerance);
        const auto unit_ok = [](const Eigen::Vector3d& v) { return v.allFinite() && v.norm() > 1e-12; };
        if (!unit_ok(prev_normal)) shapesac::detail::throw_invalid("prev_normal must be a finite non-zero vector");
        if (!unit_ok(gravity)) shapesac::detail::throw_invalid("gravity must be a finite non-zero vector");
    }
};

}  // namespace shapesac::pipelines
