// Our voxel grid, Euclidean clustering and k-nearest normals on the spatial
// inputs (rows Spatial/<op>/ours/<input>; PCL's are in spatial_pcl.cpp).
#include "spatial_common.hpp"

#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/kd_tree.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <map>
#include <memory>

namespace shapesac::peers {

const PointCloud& objects_cloud(const std::string& key) {
    static std::map<std::string, std::unique_ptr<PointCloud>> cache;
    auto& slot = cache[key];
    if (!slot) {
        const PointCloud& c = frame(key, data_dir());
        const PlaneReference& ref = reference_plane(key);
        const Eigen::Vector3f n = ref.coefficients.head<3>().cast<float>();
        const float d = float(ref.coefficients(3));
        std::vector<Index> keep;
        for (Index i = 0; i < c.size(); ++i)
            if (!(std::abs(n.dot(c.point(i)) + d) < float(kPlaneThreshold))) keep.push_back(i);
        slot = std::make_unique<PointCloud>(PointMatrix(c.select(keep).points()));
    }
    return *slot;
}

const PointMatrix& our_normals(const std::string& key) {
    static std::map<std::string, PointMatrix> cache;
    auto it = cache.find(key);
    if (it == cache.end()) {
        spatial::KnnNormalOptions opt;
        opt.k = kNormalNeighbours;
        it = cache.emplace(key, spatial::estimate_normals(frame(key, data_dir()), opt).normals).first;
    }
    return it->second;
}

namespace {

void register_spatial_ours() {
    for (const std::string& key : spatial_inputs(data_dir())) {
        const auto reps = iterations_for(nominal_points(key));
        benchmark::RegisterBenchmark(("Spatial/voxel_grid/ours/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const PointCloud& cloud = frame(key, data_dir());
                                         measure(
                                             state,
                                             [&] {
                                                 return run_here([&](auto& v) {
                                                     spatial::VoxelGridOptions opt;
                                                     opt.leaf_size = Eigen::Vector3f::Constant(kVoxelLeaf);
                                                     v[0] = double(spatial::voxel_grid(cloud, opt).cloud.size());
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) {
                                                 s.counters["points"] = double(cloud.size());
                                                 s.counters["voxels"] = o.value[0];
                                             });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2 * reps);
        benchmark::RegisterBenchmark(("Spatial/euclidean_clusters/ours/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const PointCloud& cloud = objects_cloud(key);
                                         measure(
                                             state,
                                             [&] {
                                                 return run_here([&](auto& v) {
                                                     spatial::ClusteringOptions opt;
                                                     opt.tolerance = kClusterTolerance;
                                                     opt.min_size = kClusterMinSize;
                                                     opt.search = spatial::ClusterSearch::KdTree;
                                                     const auto c = spatial::euclidean_clusters(cloud, opt);
                                                     v[0] = double(c.size());
                                                     v[1] = c.empty() ? 0.0 : double(c.front().size());
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome& o) {
                                                 s.counters["points"] = double(cloud.size());
                                                 s.counters["clusters"] = o.value[0];
                                                 s.counters["largest"] = o.value[1];
                                             });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(reps);
        benchmark::RegisterBenchmark(("Spatial/knn_normals/ours/" + key).c_str(),
                                     [key](benchmark::State& state) {
                                         const PointCloud& cloud = frame(key, data_dir());
                                         measure(
                                             state,
                                             [&] {
                                                 return run_here([&](auto& v) {
                                                     spatial::KnnNormalOptions opt;
                                                     opt.k = kNormalNeighbours;
                                                     const auto est = spatial::estimate_normals(cloud, opt);
                                                     v[0] = double(est.normals.rows());
                                                 });
                                             },
                                             [&](benchmark::State& s, const Outcome&) { s.counters["points"] = double(cloud.size()); });
                                     })
            ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(reps);
    }
}

const int registered = (register_spatial_ours(), 0);

}  // namespace

}  // namespace shapesac::peers
