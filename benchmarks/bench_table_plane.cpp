// Paper 000's table plane per simulated Kinect VGA frame (sim::make_sample,
// tabletop: table, chairs, walls, cups and boxes; ~300k valid points), one
// core. Target: <= 3 ms end to end with the defaults; paper 000:
// 344 ms per frame (275 s for 800 frames, Core i5). Also each row of its
// Table 1, and the stages: pixel stride + voxel grid of the whole frame (arg:
// the stride; 1 = the full VGA voxel grid), Algorithm 1 on the voxels (kd-tree).
#include <benchmark/benchmark.h>

#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/sim/dataset.hpp>

#include <vector>

using namespace shapesac;

namespace {

/// Four frames of the default tabletop dataset (near a wall and free-standing).
const std::vector<PointCloud>& frames() {
    static const std::vector<PointCloud> all = [] {
        std::vector<PointCloud> f;
        for (std::uint64_t i = 0; i < 4; ++i) f.push_back(sim::make_sample(sim::DatasetKind::Tabletop, 2026, i, 200).cloud);
        return f;
    }();
    return all;
}

void BM_TablePlaneVGA(benchmark::State& state) {
    pipelines::TablePlaneOptions o;
    if (state.range(0) >= 0) o.approach = pipelines::all_table_approaches()[std::size_t(state.range(0))];
    state.SetLabel(pipelines::to_string(o.effective_approach()));
    std::size_t k = 0, found = 0;
    for (auto _ : state) {
        const auto r = pipelines::detect_table_plane(frames()[k++ % frames().size()], o);
        found += r.found();
        benchmark::DoNotOptimize(r.plane);
    }
    state.counters["found"] = benchmark::Counter(double(found), benchmark::Counter::kAvgIterations);
}
// -1: the defaults (constraints inside MSAC); 0..7: Table 1's rows in order.
BENCHMARK(BM_TablePlaneVGA)->Arg(-1)->DenseRange(0, 7)->Unit(benchmark::kMillisecond);

void BM_TablePlaneStrideVoxelGrid(benchmark::State& state) {
    const PointCloud& f = frames()[0];
    for (auto _ : state) {
        const auto s = pipelines::detail::sample_table_scene(f, int(state.range(0)));
        auto g = spatial::voxel_grid(s.cloud, spatial::VoxelGridOptions{Eigen::Vector3f::Constant(0.015f), 1});
        benchmark::DoNotOptimize(g.cloud);
    }
}
BENCHMARK(BM_TablePlaneStrideVoxelGrid)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_TablePlaneClustering(benchmark::State& state) {
    const auto s = pipelines::detail::sample_table_scene(frames()[0], 2);
    const auto g = spatial::voxel_grid(s.cloud, spatial::VoxelGridOptions{Eigen::Vector3f::Constant(0.015f), 1});
    spatial::ClusteringOptions co;
    co.tolerance = 0.04f;
    co.min_size = 3;
    for (auto _ : state) benchmark::DoNotOptimize(spatial::euclidean_clusters(g.cloud, co));
    state.counters["voxels"] = double(g.cloud.size());
}
BENCHMARK(BM_TablePlaneClustering)->Unit(benchmark::kMillisecond);

}  // namespace
