// Inputs and shared answers of the spatial rows (voxel grid, Euclidean
// clustering, k-nearest normals), ours against PCL's.
#pragma once

#include "plane_common.hpp"

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <string>
#include <vector>

namespace shapesac::peers {

inline constexpr float kVoxelLeaf = 0.01f;          ///< metres
inline constexpr float kClusterTolerance = 0.02f;   ///< metres
inline constexpr Index kClusterMinSize = 50;        ///< points
inline constexpr Index kNormalNeighbours = 16;      ///< k, including the point itself

/// Inputs: the real mug scene (when present) and simulated frames of 300k and 1M points.
inline std::vector<std::string> spatial_inputs(const std::string& dir) {
    std::vector<std::string> keys{"camera/300000", "camera/1000000", "lidar/300000"};
    for (const auto& f : real_plane_frames(dir))
        if (f.find("table_scene_mug") != std::string::npos) keys.push_back("real/" + f);
    return keys;
}

/// The input without its dominant plane (our reference RANSAC's inliers):
/// what clustering runs on, as after table removal in a pipeline.
const PointCloud& objects_cloud(const std::string& key);

/// Our k-nearest normals on an input (the reference the PCL normals are compared with).
const PointMatrix& our_normals(const std::string& key);

/// Median angle (degrees, orientation ignored) between two normal sets, over rows finite in both.
inline double median_normal_angle_deg(const PointMatrix& a, const PointMatrix& b) {
    std::vector<double> angles;
    angles.reserve(std::size_t(a.rows()));
    for (Eigen::Index i = 0; i < a.rows() && i < b.rows(); ++i) {
        const Eigen::Vector3d u = a.row(i).transpose().cast<double>(), v = b.row(i).transpose().cast<double>();
        if (u.allFinite() && v.allFinite() && u.norm() > 0.5 && v.norm() > 0.5) angles.push_back(line_angle_deg(u, v));
    }
    if (angles.empty()) return 90.0;
    std::nth_element(angles.begin(), angles.begin() + std::ptrdiff_t(angles.size() / 2), angles.end());
    return angles[angles.size() / 2];
}

}  // namespace shapesac::peers
