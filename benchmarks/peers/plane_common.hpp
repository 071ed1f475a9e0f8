// What every plane row shares: the options (the same threshold, confidence
// and iteration cap for every implementation), our RANSAC's answer on each
// input as the reference the peers are compared with, and the row counters.
#pragma once

#include "peer_frames.hpp"
#include "peer_runner.hpp"

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <vector>

namespace shapesac::peers {

inline constexpr double kPlaneThreshold = 0.02;  ///< metres, every implementation
inline constexpr double kPlaneConfidence = 0.99;
inline constexpr int kPlaneMaxIterations = 1000;

inline std::string data_dir() { return SHAPESAC_DATA_DIR; }

/// Our RANSAC's best plane over seeds 1-5 on an input: what the peer rows are compared with.
struct PlaneReference {
    Eigen::Vector4d coefficients = Eigen::Vector4d::Zero();  ///< unit normal, offset
    double inliers = 0.0;
};
const PlaneReference& reference_plane(const std::string& key);

/// PROSAC's quality, the same for us and PCL: nearer points first (depth and
/// LiDAR noise grow with range, so the near points are the better ones).
std::vector<float> nearness_quality(const PointCloud& cloud);
/// Indices sorted by that quality, best first (PCL's PROSAC reads them in order).
std::vector<int> indices_by_quality(const PointCloud& cloud);

inline double line_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}

/// Outcome values of a plane call: [0] inliers, [1..4] a b c d, [5] iterations (-1: not reported).
inline void plane_counters(benchmark::State& state, const Outcome& o, const std::string& key) {
    const PlaneReference& ref = reference_plane(key);
    const Eigen::Vector3d n(o.value[1], o.value[2], o.value[3]);
    state.counters["points"] = double(frame(key, data_dir()).size());
    state.counters["inliers"] = o.value[0];
    state.counters["ref_inliers"] = ref.inliers;
    state.counters["inlier_diff_pct"] = ref.inliers > 0 ? 100.0 * (o.value[0] - ref.inliers) / ref.inliers : 0.0;
    state.counters["angle_deg"] = n.norm() > 0 ? line_angle_deg(n, ref.coefficients.head<3>()) : 90.0;
    if (o.value[5] >= 0) state.counters["iterations"] = o.value[5];
}

}  // namespace shapesac::peers
