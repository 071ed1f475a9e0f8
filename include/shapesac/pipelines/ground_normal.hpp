// shapesac/pipelines/ground_normal.hpp — the ground plane's normal from one
// LiDAR frame of a rolling spherical robot, after paper 002 ("Real-Time LiDAR
// based Calculation of the Ground Plane's Normal Vector on Spherical Mobile
// Mapping Systems", Sec. IV):
//
//   1. pre-process: filter (none / geo / kd-tree, with voxel down-sampling)
//      and the sub-cloud around p_q (Eqs. 1-2, or k-NN), from the previous
//      frame's normal (ground/ground_subcloud.hpp);
//   2. identify the ground plane: LSF, PCA, RANSAC + PCA, or RHT
//      (ground/ground_plane_identification.hpp);
//   3. the normal, oriented away from the ground (toward the sensor);
//   4. the inclination against gravity (Eq. 6) must not exceed alpha_max;
//      without an IMU (reference PreviousNormal) the angle to the previous
//      frame's normal is bounded instead.
//      Detection methods retry up to max_attempts times, deleting a rejected
//      plane's inliers first; plane fitting makes one attempt. A frame whose
//      attempts all fail is labelled failed.
//
// GroundNormalTracker carries the normal from frame to frame; given the IMU
// orientation it keeps it in the world frame, so the sphere's roll between
// frames does not move the next sub-cloud off the ground.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/pipelines/ground/ground_options.hpp>
#include <shapesac/pipelines/ground/ground_plane_identification.hpp>
#include <shapesac/pipelines/ground/ground_subcloud.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

struct GroundNormalResult {
    /// Unit, sensor frame, pointing away from the ground; on failure the prior.
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    /// Angle between the normal and the reference direction, degrees: -gravity
    /// (Eq. 6) or, with reference PreviousNormal, the previous normal.
    double inclination_deg = 0.0;
    InclinationReference reference = InclinationReference::Gravity;  ///< what inclination_deg is measured against
    bool failed = true;
    std::size_t inliers = 0;        ///< sub-cloud points supporting the plane
    std::string message;            ///< why the frame failed; empty on success
    double elapsed_ms = 0.0;        ///< whole frame
    double preprocess_ms = 0.0;     ///< step 1 (Table II's "Pre-Proc.")
    std::size_t subcloud_points = 0;
    std::size_t attempts = 0;       ///< plane identifications run
    /// The plane n . p + d = 0 (n = normal, d >= 0 for a sensor above the ground).
    double offset = 0.0;
};

namespace detail {

/// The normal of `plane` pointing to the origin's side (the sensor), or along
/// `prior` when the plane passes through the sensor.
inline Plane<double> toward_sensor(const Plane<double>& plane, const Eigen::Vector3d& prior) {
    const double d = plane.offset();
    if (std::abs(d) > 1e-6) return d > 0 ? plane : plane.flipped();
    return plane.normal().dot(prior) >= 0 ? plane : plane.flipped();
}

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

/// A copy of `cloud` without the points at the ascending `remove` indices.
inline PointCloud without(const PointCloud& cloud, const std::vector<Index>& remove) {
    PointMatrix pts(Eigen::Index(cloud.size()) - Eigen::Index(remove.size()), 3);
    Eigen::Index row = 0;
    std::size_t r = 0;
    for (Index i = 0; i < cloud.size(); ++i) {
        if (r < remove.size() && remove[r] == i) {
            ++r;
            continue;
        }
        pts.row(row++) = cloud.points().row(i);
    }
    pts.conservativeResize(row, 3);
    return PointCloud(std::move(pts));
}

}  // namespace detail

/// One frame with reusable buffers (`builder`); see the file comment.
inline GroundNormalResult estimate_ground_normal(const PointCloud& cloud, const GroundNormalOptions& options,
                                                 GroundSubCloudBuilder& builder) {
    options.validate();
    const Stopwatch clock;
    GroundNormalResult out;
    const Eigen::Vector3d prior = options.prev_normal.normalized();
    const Eigen::Vector3d up = options.reference == InclinationReference::Gravity ? Eigen::Vector3d(-options.gravity.normalized()) : prior;
    out.reference = options.reference;
    out.normal = prior;
    out.inclination_deg = detail::angle_deg(prior, up);
    const auto finish = [&](std::string message) {
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    };
    if (cloud.empty()) {
        out.elapsed_ms = clock.elapsed_ms();
        return finish("the frame has no valid points");
    }
    PointCloud sub = builder.build(cloud, options, prior);
    out.preprocess_ms = clock.elapsed_ms();
    out.subcloud_points = sub.size();
    if (sub.size() < 3)
        return finish("the sub-cloud around p_q has " + std::to_string(sub.size()) + " points (r = " +
                      std::to_string(options.subcloud_radius) + " m, h = " + std::to_string(options.subcloud_height) +
                      " m); a plane needs 3");

    const bool detection = options.method == GroundMethod::Ransac || options.method == GroundMethod::Rht;
    const std::size_t attempts = detection ? options.max_attempts : 1;
    std::string why;
    for (std::size_t a = 0; a < attempts; ++a) {
        ++out.attempts;
        GroundPlaneAttempt att = identify_ground_plane(sub, options, prior, options.seed + 0x9e3779b9u * a);
        if (!att.plane) {
            why += (why.empty() ? "" : "; ") + att.message;
            break;
        }
        const Plane<double> plane = detail::toward_sensor(*att.plane, prior);
        const double incl = detail::angle_deg(plane.normal(), up);
        if (incl <= options.max_inclination_deg) {
            out.normal = plane.normal();
            out.offset = plane.offset();
            out.inclination_deg = incl;
            out.inliers = att.inliers.size();
            out.failed = false;
            out.elapsed_ms = clock.elapsed_ms();
            return out;
        }
        why += (why.empty() ? "" : "; ") + std::string("attempt ") + std::to_string(a + 1) + ": plane inclined " +
               std::to_string(incl) + " deg > alpha_max " + std::to_string(options.max_inclination_deg);
        if (a + 1 < attempts) {  // paper 002: delete the false plane's inliers and retry
            sub = detail::without(sub, att.inliers);
            if (sub.size() < 3) {
                why += "; fewer than 3 points left";
                break;
            }
        }
    }
    return finish(why);
}

/// One frame (allocates its buffers; use GroundNormalTracker for sequences).
inline GroundNormalResult estimate_ground_normal(const PointCloud& cloud, const GroundNormalOptions& options = {}) {
    GroundSubCloudBuilder builder;
    return estimate_ground_normal(cloud, options, builder);
}

/// Carries the previous normal across a sequence (paper 002 Sec. IV-B2: p_q
/// from the previous iteration's normal). Without an orientation the normal is
/// carried in the sensor frame; with the IMU's world_from_sensor rotation it is
/// carried in the world frame (rotated into each new sensor frame), and gravity
/// is taken from the same rotation (the reference is then gravity). Without it
/// the options' reference applies: PreviousNormal for a rolling sensor, Gravity
/// for one mounted level. A failed frame keeps the previous normal.
class GroundNormalTracker {
public:
    explicit GroundNormalTracker(GroundNormalOptions options = {}) : options_(std::move(options)) {
        options_.validate();
        reset();
    }

    const GroundNormalOptions& options() const noexcept { return options_; }

    /// Back to options().prev_normal (sensor frame) / world up.
    void reset() {
        normal_sensor_ = options_.prev_normal.normalized();
        normal_world_.reset();
        frames_ = 0;
    }

    /// Next frame, no orientation known.
    GroundNormalResult update(const PointCloud& cloud) {
        GroundNormalOptions o = options_;
        o.prev_normal = normal_sensor_;
        o.seed = options_.seed + frames_++;
        GroundNormalResult r = estimate_ground_normal(cloud, o, builder_);
        if (!r.failed) normal_sensor_ = r.normal;
        return r;
    }

    /// Next frame with the IMU orientation (world z up).
    GroundNormalResult update(const PointCloud& cloud, const Eigen::Matrix3d& world_from_sensor) {
        const Eigen::Matrix3d sensor_from_world = world_from_sensor.transpose();
        if (!world_from_sensor.allFinite() || (sensor_from_world * world_from_sensor - Eigen::Matrix3d::Identity()).norm() > 1e-6)
            shapesac::detail::throw_invalid("GroundNormalTracker::update: world_from_sensor must be a finite rotation matrix");
        GroundNormalOptions o = options_;
        const Eigen::Vector3d world_prior = normal_world_ ? *normal_world_ : Eigen::Vector3d::UnitZ();
        o.prev_normal = sensor_from_world * world_prior;
        o.gravity = sensor_from_world * -Eigen::Vector3d::UnitZ();
        o.reference = InclinationReference::Gravity;
        o.seed = options_.seed + frames_++;
        GroundNormalResult r = estimate_ground_normal(cloud, o, builder_);
        if (!r.failed) {
            normal_sensor_ = r.normal;
            normal_world_ = world_from_sensor * r.normal;
        }
        return r;
    }

    /// The normal the next frame starts from (sensor frame of the last frame).
    const Eigen::Vector3d& previous_normal() const noexcept { return normal_sensor_; }

private:
    GroundNormalOptions options_;
    GroundSubCloudBuilder builder_;
    Eigen::Vector3d normal_sensor_ = Eigen::Vector3d::UnitZ();
    std::optional<Eigen::Vector3d> normal_world_;
    std::uint64_t frames_ = 0;
};

}  // namespace shapesac::pipelines
