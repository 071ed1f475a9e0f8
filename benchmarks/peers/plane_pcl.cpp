// PCL 1.13's SACSegmentation on the same inputs with the same threshold,
// confidence and iteration cap, one row per method: RANSAC, PROSAC, MSAC,
// MLESAC, LMedS, and RRANSAC / RMSAC (randomized pre-test, Chum & Matas 2002)
// which never stop when no hypothesis passes the pre-test. Each call runs in a
// child under peer_time_limit_s(); a call past it is reported as timed out.
#include "pcl_convert.hpp"
#include "plane_common.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <map>
#include <memory>

namespace shapesac::peers {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_cloud(const std::string& key) {
    static std::map<std::string, pcl::PointCloud<pcl::PointXYZ>::Ptr> cache;
    auto& slot = cache[key];
    if (!slot) slot = to_pcl_xyz(frame(key, data_dir()));
    return slot;
}

pcl::IndicesPtr quality_order(const std::string& key) {
    static std::map<std::string, pcl::IndicesPtr> cache;
    auto& slot = cache[key];
    if (!slot) slot.reset(new pcl::Indices(indices_by_quality(frame(key, data_dir()))));
    return slot;
}

struct Method {
    const char* name;
    int type;
};

void register_pcl() {
    const Method methods[] = {{"ransac", pcl::SAC_RANSAC}, {"prosac", pcl::SAC_PROSAC},   {"msac", pcl::SAC_MSAC},
                              {"mlesac", pcl::SAC_MLESAC}, {"lmeds", pcl::SAC_LMEDS},     {"rransac", pcl::SAC_RRANSAC},
                              {"rmsac", pcl::SAC_RMSAC}};
    for (const Method m : methods)
        for (const std::string& key : plane_inputs(data_dir()))
            benchmark::RegisterBenchmark(("Plane/pcl_" + std::string(m.name) + "/" + key).c_str(),
                                         [m, key](benchmark::State& state) {
                                             const auto cloud = pcl_cloud(key);
                                             const auto order = m.type == pcl::SAC_PROSAC ? quality_order(key) : pcl::IndicesPtr{};
                                             reference_plane(key);
                                             // RRANSAC / RMSAC loop for ever once no hypothesis passes the
                                             // pre-test; 10 s proves it as well as the full limit would.
                                             const bool randomized = m.type == pcl::SAC_RRANSAC || m.type == pcl::SAC_RMSAC;
                                             const double limit = randomized ? std::min(10.0, peer_time_limit_s()) : peer_time_limit_s();
                                             measure(
                                                 state,
                                                 [&] {
                                                     return run_limited(limit, [&](auto& v) {
                                                         pcl::SACSegmentation<pcl::PointXYZ> seg;
                                                         seg.setOptimizeCoefficients(true);
                                                         seg.setModelType(pcl::SACMODEL_PLANE);
                                                         seg.setMethodType(m.type);
                                                         seg.setDistanceThreshold(kPlaneThreshold);
                                                         seg.setProbability(kPlaneConfidence);
                                                         seg.setMaxIterations(kPlaneMaxIterations);
                                                         seg.setInputCloud(cloud);
                                                         if (order) seg.setIndices(order);
                                                         pcl::PointIndices inliers;
                                                         pcl::ModelCoefficients coefficients;
                                                         seg.segment(inliers, coefficients);
                                                         v[0] = double(inliers.indices.size());
                                                         for (std::size_t k = 0; k < 4 && k < coefficients.values.size(); ++k)
                                                             v[k + 1] = coefficients.values[k];
                                                         v[5] = -1;
                                                     });
                                                 },
                                                 [&](benchmark::State& s, const Outcome& o) { plane_counters(s, o, key); });
                                         })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond)
                ->Iterations(iterations_for(nominal_points(key)));
}

const int registered = (register_pcl(), 0);

}  // namespace

}  // namespace shapesac::peers
