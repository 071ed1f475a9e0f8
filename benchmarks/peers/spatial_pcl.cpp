// PCL 1.13's VoxelGrid, EuclideanClusterExtraction and NormalEstimation
// (single-threaded, k nearest) on the same inputs with the same parameters
// as spatial_ours.cpp. Agreement: voxel count, cluster count and largest
// cluster, median angle between PCL's normals and ours.
#include "pcl_convert.hpp"
#include "spatial_common.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <map>

namespace shapesac::peers {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_frame(const std::string& key) {
    static std::map<std::string, pcl::PointCloud<pcl::PointXYZ>::Ptr> cache;
    auto& slot = cache[key];
    if (!slot) slot = to_pcl_xyz(frame(key, data_dir()));
    return slot;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_objects(const std::string& key) {
    static std::map<std::string, pcl::PointCloud<pcl::PointXYZ>::Ptr> cache;
    auto& slot = cache[key];
    if (!slot) slot = to_pcl_xyz(objects_cloud(key));
    return slot;
}

void register_spatial_pcl() {
    for (const std::string& key : spatial_inputs(data_dir())) {
        const auto reps = iterations_for(nominal_points(key));
        benchmark::RegisterBenchmark(("Spatial/voxel_grid/pcl/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const auto cloud = pcl_frame(key);
                                         measure(
                                             state,
                                             [&] {
                                                 return run_limited(peer_time_limit_s(), [&](auto& v) {
                                                     pcl::VoxelGrid<pcl::PointXYZ> grid;
                                                     grid.setInputCloud(cloud);
                                                     grid.setLeafSize(kVoxelLeaf, kVoxelLeaf, kVoxelLeaf);
                                                     pcl::PointCloud<pcl::PointXYZ> out;
                                                     grid.filter(out);
                                                     v[0] = double(out.size());
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) {
                                                 s.counters["points"] = double(cloud->size());
                                                 s.counters["voxels"] = o.value[0];
                                             });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(reps);
        benchmark::RegisterBenchmark(("Spatial/euclidean_clusters/pcl/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const auto cloud = pcl_objects(key);
                                         measure(
                                             state,
                                             [&] {
                                                 return run_limited(peer_time_limit_s(), [&](auto& v) {
                                                     pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
                                                     tree->setInputCloud(cloud);
                                                     pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
                                                     ec.setClusterTolerance(kClusterTolerance);
                                                     ec.setMinClusterSize(int(kClusterMinSize));
                                                     ec.setMaxClusterSize(std::numeric_limits<int>::max());
                                                     ec.setSearchMethod(tree);
                                                     ec.setInputCloud(cloud);
                                                     std::vector<pcl::PointIndices> clusters;
                                                     ec.extract(clusters);
                                                     v[0] = double(clusters.size());
                                                     v[1] = clusters.empty() ? 0.0 : double(clusters.front().indices.size());
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) {
                                                 s.counters["points"] = double(cloud->size());
                                                 s.counters["clusters"] = o.value[0];
                                                 s.counters["largest"] = o.value[1];
                                             });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(reps);
        benchmark::RegisterBenchmark(("Spatial/knn_normals/pcl/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const auto cloud = pcl_frame(key);
                                         const PointMatrix& ours = our_normals(key);
                                         measure(
                                             state,
                                             [&] {
                                                 pcl::PointCloud<pcl::Normal> normals;
                                                 return run_limited(
                                                     peer_time_limit_s(),
                                                     [&](auto& v) {
                                                         pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
                                                         pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
                                                         ne.setInputCloud(cloud);
                                                         ne.setSearchMethod(tree);
                                                         ne.setKSearch(int(kNormalNeighbours));
                                                         ne.compute(normals);
                                                         v[0] = double(normals.size());
                                                     },
                                                     [&](auto& v) {
                                                         PointMatrix theirs(Eigen::Index(normals.size()), 3);
                                                         for (std::size_t i = 0; i < normals.size(); ++i)
                                                             theirs.row(Eigen::Index(i)) << normals[i].normal_x, normals[i].normal_y,
                                                                 normals[i].normal_z;
                                                         v[1] = median_normal_angle_deg(theirs, ours);
                                                     });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) {
                                                 s.counters["points"] = double(cloud->size());
                                                 s.counters["median_angle_to_ours_deg"] = o.value[1];
                                             });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(reps);
    }
}

const int registered = (register_spatial_pcl(), 0);

}  // namespace

}  // namespace shapesac::peers
