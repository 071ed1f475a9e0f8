// shapesac/eval/scene_metrics.hpp — the metrics applied to a simulated scene's ground truth.
//
// Thin glue between shapesac::sim's GroundTruth (sensor-frame planes, the
// table, the LiDAR frame's pose) and the metrics of plane_metrics.hpp and
// ground_normal_metrics.hpp, so an evaluation loop reads like the papers.
#pragma once

#include <shapesac/eval/ground_normal_metrics.hpp>
#include <shapesac/eval/plane_metrics.hpp>
#include <shapesac/sim/ground_truth.hpp>

#include <optional>

namespace shapesac::eval {

/// Paper 000's rule against the scene's table (false when the scene has none).
inline bool is_true_table_detection(const Eigen::Vector3d& n_est, double d_est, const sim::GroundTruth& gt,
                                    const TableDetectionRule& rule = {}) {
    if (!gt.table_plane) return false;
    return is_true_table_detection(n_est, d_est, gt.table_plane->normal, gt.table_centre, rule);
}

/// Paper 000 Eq. 4 against the scene's table plane; throws when the scene has no table.
inline double paper000_table_error(const Eigen::Vector3d& n_est, const sim::GroundTruth& gt) {
    if (!gt.table_plane) shapesac::detail::throw_invalid("paper000_table_error: the ground truth has no table");
    return paper000_error(n_est, gt.table_plane->normal);
}

/// Paper 002: a sensor-frame ground normal estimate against the frame's truth,
/// both taken to the world frame by the frame's pose (the IMU's role in the paper).
inline double ground_inclination_error(const Eigen::Vector3d& n_est_sensor, const sim::GroundTruth& gt) {
    if (!gt.ground_normal) shapesac::detail::throw_invalid("ground_inclination_error: the ground truth has no ground normal");
    return inclination_error(to_world(n_est_sensor, gt.world_from_sensor), to_world(*gt.ground_normal, gt.world_from_sensor));
}

/// Index into gt.planes of the truth plane closest in angle to (n, d) among
/// those within max_angle_deg and max_offset (offset_error); nullopt if none.
inline std::optional<std::size_t> nearest_truth_plane(const Eigen::Vector3d& n, double d, const sim::GroundTruth& gt,
                                                      double max_angle_deg = 5.0, double max_offset = 0.05) {
    std::optional<std::size_t> best;
    double best_angle = rad(max_angle_deg);
    for (std::size_t k = 0; k < gt.planes.size(); ++k) {
        const double a = angle_between_normals(n, gt.planes[k].normal);
        if (a <= best_angle && offset_error(n, d, gt.planes[k].normal, gt.planes[k].offset) <= max_offset) {
            best = k;
            best_angle = a;
        }
    }
    return best;
}

}  // namespace shapesac::eval
