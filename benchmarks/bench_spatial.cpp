// Benchmarks of shapesac/spatial on a synthetic VGA depth frame (pinhole
// fx = fy = 525, a table with four objects in front of a wall, ~298k valid
// points; the renderer is tests/unit/spatial_synthetic_frame.hpp). Targets
// (one core): voxel grid 1 cm <= 3 ms, clustering after table removal
// <= 5 ms, organized normals <= 5 ms, kd-tree build on 300k points <= 30 ms.
// The plane hull is timed on the frame's table top (the tabletop pipeline's
// outline of the table, paper 001's hull of a plane's inliers).
#include <shapesac/core/random.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/kd_tree.hpp>
#include <shapesac/spatial/normal_estimation.hpp>
#include <shapesac/spatial/plane_hull.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include "../tests/unit/spatial_synthetic_frame.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

using namespace shapesac;
using namespace shapesac::spatial;

struct Frame {
    test::SynthFrame synth;
    PointCloud cloud;    // the full frame
    PointCloud objects;  // after table (and floor and wall) removal, still organized
    Frame() : synth(test::render_frame(test::table_scene(), 8.f, 0.001, 42)) {
        cloud = synth.cloud();
        std::vector<Index> keep;
        for (Index i = 0; i < cloud.size(); ++i)
            if (synth.label[std::size_t(cloud.source_index(i))] >= test::kFirstObject) keep.push_back(i);
        objects = cloud.select(keep);
    }
};

const Frame& frame() {
    static const Frame f;
    return f;
}

void BM_VoxelGrid1cm(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Constant(0.01f);
    std::size_t out = 0;
    for (auto _ : state) {
        auto r = voxel_grid(cloud, opt);
        out = r.cloud.size();
        benchmark::DoNotOptimize(r);
    }
    state.counters["points"] = double(cloud.size());
    state.counters["voxels"] = double(out);
}
BENCHMARK(BM_VoxelGrid1cm)->Unit(benchmark::kMillisecond);

/// The per-frame path: one VoxelGrid at 1 cm, its scratch reused.
void run_reused_grid(benchmark::State& state, const PointCloud& cloud) {
    VoxelGrid grid(0.01f);
    for (auto _ : state) {
        auto r = grid.apply(cloud);
        benchmark::DoNotOptimize(r);
    }
    state.counters["points"] = double(cloud.size());
}

void BM_VoxelGrid1cmReused(benchmark::State& state) { run_reused_grid(state, frame().cloud); }
BENCHMARK(BM_VoxelGrid1cmReused)->Unit(benchmark::kMillisecond);

/// The per-frame loop that also keeps its result (VoxelGrid::apply(cloud,
/// out)): no fresh output vectors per frame.
void BM_VoxelGrid1cmReusedResult(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    VoxelGrid grid(0.01f);
    VoxelGridResult out;
    for (auto _ : state) {
        grid.apply(cloud, out);
        benchmark::DoNotOptimize(out);
    }
    state.counters["points"] = double(cloud.size());
    state.counters["voxels"] = double(out.cloud.size());
}
BENCHMARK(BM_VoxelGrid1cmReusedResult)->Unit(benchmark::kMillisecond);

void BM_VoxelGrid1cmReusedShuffled(benchmark::State& state) {
    // The same points in a seeded random order: no scan-order locality for
    // the caches (an unorganized cloud from a merged or filtered source).
    static const PointCloud shuffled = [] {
        const PointCloud& cloud = frame().cloud;
        std::vector<Index> order(std::size_t(cloud.size()));
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = Index(i);
        Random rng(7);
        for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.uniform_index(std::uint32_t(i + 1))]);
        PointMatrix p(cloud.size(), 3);
        for (std::size_t i = 0; i < order.size(); ++i) p.row(Eigen::Index(i)) = cloud.points().row(Eigen::Index(order[i]));
        return PointCloud(std::move(p));
    }();
    run_reused_grid(state, shuffled);
}
BENCHMARK(BM_VoxelGrid1cmReusedShuffled)->Unit(benchmark::kMillisecond);

void BM_ClusterOrganizedAfterTableRemoval(benchmark::State& state) {
    const PointCloud& cloud = frame().objects;
    ClusteringOptions opt;
    opt.tolerance = 0.02f;
    opt.min_size = 50;
    opt.search = ClusterSearch::Organized;
    std::size_t n = 0;
    for (auto _ : state) {
        auto c = euclidean_clusters(cloud, opt);
        n = c.size();
        benchmark::DoNotOptimize(c);
    }
    state.counters["points"] = double(cloud.size());
    state.counters["clusters"] = double(n);
}
BENCHMARK(BM_ClusterOrganizedAfterTableRemoval)->Unit(benchmark::kMillisecond);

void BM_ClusterKdTreeAfterTableRemoval(benchmark::State& state) {
    const PointCloud& cloud = frame().objects;
    ClusteringOptions opt;
    opt.tolerance = 0.02f;
    opt.min_size = 50;
    opt.search = ClusterSearch::KdTree;
    for (auto _ : state) {
        auto c = euclidean_clusters(cloud, opt);  // includes the tree build
        benchmark::DoNotOptimize(c);
    }
    state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_ClusterKdTreeAfterTableRemoval)->Unit(benchmark::kMillisecond);

void BM_NormalsOrganizedVGA(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    for (auto _ : state) {
        auto n = estimate_normals_organized(cloud);
        benchmark::DoNotOptimize(n);
    }
    state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_NormalsOrganizedVGA)->Unit(benchmark::kMillisecond);

void BM_NormalsOrganizedVGAReused(benchmark::State& state) {
    // The per-frame path: one estimator, its buffers reused.
    const PointCloud& cloud = frame().cloud;
    OrganizedNormalEstimator estimator;
    PointMatrix normals;
    for (auto _ : state) {
        estimator.compute(cloud, normals);
        benchmark::DoNotOptimize(normals.data());
    }
    state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_NormalsOrganizedVGAReused)->Unit(benchmark::kMillisecond);

void BM_KdTreeBuild300k(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    const int leaf = int(state.range(0));
    for (auto _ : state) {
        KdTree tree(cloud, leaf);
        benchmark::DoNotOptimize(tree);
    }
    state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_KdTreeBuild300k)->Arg(10)->Arg(24)->Arg(32)->Unit(benchmark::kMillisecond);

void BM_KdTreeKnn16(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    const KdTree tree(cloud, int(state.range(0)));
    Neighbours nb;
    Index i = 0;
    for (auto _ : state) {
        tree.knn(cloud.point(i), 16, nb);
        benchmark::DoNotOptimize(nb.indices.data());
        i = (i + 7919) % cloud.size();
    }
}
BENCHMARK(BM_KdTreeKnn16)->Arg(10)->Arg(24);

void BM_NormalsKnn16_30k(benchmark::State& state) {
    // k-nearest PCA normals on the voxel-grid (1 cm) frame.
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Constant(0.01f);
    static const PointCloud cloud = voxel_grid(frame().cloud, opt).cloud;
    const KdTree tree(cloud);
    for (auto _ : state) {
        auto n = estimate_normals(cloud, tree);
        benchmark::DoNotOptimize(n);
    }
    state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_NormalsKnn16_30k)->Unit(benchmark::kMillisecond);

/// Convex hull of the table top's points (y = 0.3 m in the camera frame, the
/// camera above it) projected onto its plane: every point of the top, as a
/// plane's inlier list gives them.
void BM_PlaneHullTableTop(benchmark::State& state) {
    const PointCloud& cloud = frame().cloud;
    std::vector<Index> top;
    for (Index i = 0; i < cloud.size(); ++i)
        if (frame().synth.label[std::size_t(cloud.source_index(i))] == test::kTable && std::abs(cloud.point(i).y() - 0.3f) < 0.005f)
            top.push_back(i);
    const Eigen::Vector3f n(0.f, 1.f, 0.f);
    std::size_t vertices = 0;
    double area = 0;
    for (auto _ : state) {
        const PlaneHull h = plane_hull(cloud, top, n, -0.3f);
        vertices = h.vertices.size();
        area = h.area;
        benchmark::DoNotOptimize(h.vertices.data());
    }
    state.counters["points"] = double(top.size());
    state.counters["vertices"] = double(vertices);
    state.counters["area_m2"] = area;
}
BENCHMARK(BM_PlaneHullTableTop)->Unit(benchmark::kMillisecond);

}  // namespace
