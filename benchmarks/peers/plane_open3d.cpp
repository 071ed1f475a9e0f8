// Open3D 0.16's PointCloud::SegmentPlane on the same inputs with the same
// threshold, confidence (its `probability`) and iteration cap. Open3D counts
// a point as an inlier at distance <= threshold and refits by least squares
// on the inliers, as we do. Its RANSAC loop is OpenMP-parallel: the row's
// time is the process CPU time of all its threads (scripts/bench-peers.sh
// also sets OMP_NUM_THREADS=1), so it is compared at one core like us.
#include "plane_common.hpp"

#include <open3d/geometry/PointCloud.h>

#include <map>
#include <memory>

namespace shapesac::peers {

namespace {

const open3d::geometry::PointCloud& open3d_cloud(const std::string& key) {
    static std::map<std::string, std::unique_ptr<open3d::geometry::PointCloud>> cache;
    auto& slot = cache[key];
    if (!slot) {
        const PointCloud& c = frame(key, data_dir());
        slot = std::make_unique<open3d::geometry::PointCloud>();
        slot->points_.resize(c.size());
        for (Index i = 0; i < c.size(); ++i) slot->points_[i] = c.point(i).cast<double>();
    }
    return *slot;
}

void register_open3d() {
    for (const std::string& key : plane_inputs(data_dir()))
        benchmark::RegisterBenchmark(("Plane/open3d_segment_plane/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const auto& cloud = open3d_cloud(key);
                                         reference_plane(key);
                                         measure(
                                             state,
                                             [&] {
                                                 return run_limited(peer_time_limit_s(), [&](auto& v) {
                                                     const auto [plane, inliers] =
                                                         cloud.SegmentPlane(kPlaneThreshold, 3, kPlaneMaxIterations, kPlaneConfidence);
                                                     v[0] = double(inliers.size());
                                                     const double norm = plane.head<3>().norm();
                                                     for (int k = 0; k < 4; ++k) v[std::size_t(k + 1)] = norm > 0 ? plane(k) / norm : 0.0;
                                                     v[5] = -1;
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) { plane_counters(s, o, key); });
                                     })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(iterations_for(nominal_points(key)));
}

const int registered = (register_open3d(), 0);

}  // namespace

}  // namespace shapesac::peers
