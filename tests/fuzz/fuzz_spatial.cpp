// libFuzzer target for the spatial toolkit: voxel grid, kd-tree queries,
// Euclidean clustering (kd-tree and organized), k-nearest and organized
// normals, crops and the plane hull, on arbitrary point arrays
// (fuzz_input.hpp: NaN, +-Inf, 1e30, denormals, duplicates, all points
// equal, collinear, and real shapes) with parameters the bytes choose.
//
// Contract checked: a result or shapesac::InvalidArgument, nothing else; and
// what each call promises (voxel counts sum to the kept points, kd-tree
// neighbours sorted by distance, clusters disjoint and within their size
// bounds, unit or NaN normals, hull vertices in range).
// Per input: at most 512 points, k <= 32.
//
//   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DSHAPESAC_BUILD_FUZZERS=ON
//   cmake --build build/fuzz --target fuzz_spatial
//   mkdir -p /tmp/fuzz_spatial && build/fuzz/tests/fuzz_spatial -max_total_time=60 /tmp/fuzz_spatial tests/fuzz/corpus/spatial
#include "fuzz_input.hpp"

#include <shapesac/spatial/crops.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/kd_tree.hpp>
#include <shapesac/spatial/normal_estimation.hpp>
#include <shapesac/spatial/plane_hull.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

using namespace shapesac;

namespace {

constexpr Index kMaxPoints = 512;

float length(fuzz::Input& in) {
    static const float kLengths[] = {0.01f, 0.05f, 0.2f, 1.f, 1e-6f, 1e-30f, 1e30f, std::numeric_limits<float>::denorm_min(),
                                     0.f, -0.1f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
    const std::uint8_t b = in.u8();
    return kLengths[b < 240 ? b % 8 : 8 + b % 4];
}

Eigen::Vector3f query_point(fuzz::Input& in, const PointCloud& cloud) {
    if (!cloud.empty() && in.flag()) return cloud.point(Index(in.pick(std::size_t(cloud.size()))));
    if (in.u8() == 255) return Eigen::Vector3f(in.special(), 0.f, 0.f);  // non-finite queries are refused
    return Eigen::Vector3f(in.unit(), in.unit(), in.unit()) * in.scale();
}

void expect_normals(const PointMatrix& normals, Index n) {
    fuzz::expect(normals.rows() == Eigen::Index(n), "a normal per point");
    for (Index i = 0; i < n; ++i) {
        const Eigen::Vector3f v = normals.row(i).transpose();
        if (v.hasNaN()) continue;  // unknown: a degenerate neighbourhood
        fuzz::expect(v.allFinite() && std::abs(v.norm() - 1.f) < 1e-3f, "a normal neither unit nor NaN");
    }
}

void run_voxel(fuzz::Input& in, const PointCloud& cloud) {
    spatial::VoxelGridOptions o;
    o.leaf_size = in.flag() ? Eigen::Vector3f::Constant(length(in)) : Eigen::Vector3f(length(in), length(in), length(in));
    o.min_points_per_voxel = in.u8() % 4;
    spatial::VoxelGrid grid(o);
    for (int k = 0; k < 2; ++k) {  // twice: the reused scratch buffers must give the same answer
        const auto r = grid.apply(cloud);
        fuzz::expect(r.counts.size() == std::size_t(r.cloud.size()), "a count per voxel");
        fuzz::expect(r.voxel_of.size() == std::size_t(cloud.size()), "a voxel per input point");
        std::size_t total = 0, kept = 0;
        for (const Index c : r.counts) total += c;
        for (const Index v : r.voxel_of) {
            if (v == spatial::VoxelGridResult::kDropped) continue;
            fuzz::expect(v < r.cloud.size(), "voxel index out of range");
            ++kept;
        }
        fuzz::expect(total == kept, "voxel counts do not sum to the kept points");
        fuzz::expect(r.cloud.points().allFinite(), "a non-finite centroid");
    }
}

void run_kdtree(fuzz::Input& in, const PointCloud& cloud) {
    const spatial::KdTree tree(cloud, int(in.u8() % 40));  // leaf size 0 is refused
    spatial::Neighbours nb;
    for (int q = 0; q < 4; ++q) {
        const Eigen::Vector3f p = query_point(in, cloud);
        if (in.flag()) {
            tree.knn(p, Index(in.u8() % 33), nb);
        } else {
            tree.radius(p, length(in), nb);
        }
        fuzz::expect(nb.indices.size() == nb.squared_distances.size(), "indices and distances differ in count");
        for (std::size_t k = 0; k < nb.size(); ++k) {
            fuzz::expect(nb.indices[k] < cloud.size(), "neighbour out of range");
            fuzz::expect(k == 0 || nb.squared_distances[k - 1] <= nb.squared_distances[k], "neighbours not sorted");
        }
    }
    const auto near = spatial::k_nearest(cloud, tree, query_point(in, cloud), Index(in.u8() % 33));
    fuzz::expect_ascending_below(near, cloud.size());
    const auto kept = spatial::remove_within_radius(cloud, tree, query_point(in, cloud), length(in));
    fuzz::expect_ascending_below(kept, cloud.size());
}

void run_clusters(fuzz::Input& in, const PointCloud& cloud) {
    spatial::ClusteringOptions o;
    o.tolerance = length(in);
    o.min_size = in.u8() % 8;
    o.max_size = in.u8() == 255 ? 0 : std::numeric_limits<Index>::max() - in.u8();
    o.search = static_cast<spatial::ClusterSearch>(in.u8() % 3);
    o.pixel_window = int(in.u8() % 4);
    const auto clusters = spatial::euclidean_clusters(cloud, o);
    std::vector<std::uint8_t> seen(cloud.size(), 0);
    for (const auto& c : clusters) {
        fuzz::expect(Index(c.size()) >= o.min_size && Index(c.size()) <= o.max_size, "cluster outside its size bounds");
        fuzz::expect_ascending_below(c, cloud.size());
        for (const Index i : c) {
            fuzz::expect(!seen[i], "a point in two clusters");
            seen[i] = 1;
        }
    }
}

void run_normals(fuzz::Input& in, const PointCloud& cloud) {
    if (cloud.is_organized() && in.flag()) {
        spatial::OrganizedNormalOptions o;
        o.half_window = int(in.u8() % 6);
        o.smoothing_radius = int(in.u8() % 4);
        o.max_depth_change_factor = length(in);
        spatial::OrganizedNormalEstimator estimator(o);
        expect_normals(estimator.compute(cloud), cloud.size());
        expect_normals(estimator.compute(cloud), cloud.size());  // reused buffers
        return;
    }
    spatial::KnnNormalOptions o;
    o.k = Index(in.u8() % 33);
    if (in.flag()) o.viewpoint = std::nullopt;
    const auto r = spatial::estimate_normals(cloud, o);
    expect_normals(r.normals, cloud.size());
}

void run_crops_hull(fuzz::Input& in, const PointCloud& cloud) {
    const float lo = in.unit() * in.scale(), hi = in.unit() * in.scale();
    const auto pass = spatial::pass_through(cloud, static_cast<spatial::Axis>(in.u8() % 3), lo, hi, in.flag());
    fuzz::expect_ascending_below(pass, cloud.size());
    const Eigen::Vector3f n(in.unit(), in.unit(), in.unit());
    const auto sphere = spatial::height_limited_sphere(cloud, query_point(in, cloud), n, length(in), length(in));
    fuzz::expect_ascending_below(sphere, cloud.size());
    // The hull of the points projected on a plane the bytes give (normalised here when non-zero).
    const Eigen::Vector3f normal = n.norm() > 0.f ? Eigen::Vector3f(n.normalized()) : n;
    const auto hull = spatial::plane_hull(cloud, normal, in.unit() * in.scale());
    for (const Index v : hull.vertices) fuzz::expect(v < cloud.size(), "hull vertex out of range");
    fuzz::expect(hull.vertices.size() == hull.polygon_2d.size(), "a 2-D vertex per hull vertex");
    fuzz::expect(!(hull.area < 0.0), "negative hull area");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const std::uint8_t tool = in.u8() % 5;
    const bool organized = in.flag();
    const fuzz::Points p = fuzz::read_points(in, kMaxPoints);
    try {
        PointCloud cloud;
        if (organized && p.width > 0) {
            cloud = PointCloud::organized(p.width, int(p.xyz.rows()) / p.width, p.xyz);
        } else {
            cloud = PointCloud(p.xyz);
        }
        switch (tool) {
            case 0: run_voxel(in, cloud); break;
            case 1: run_kdtree(in, cloud); break;
            case 2: run_clusters(in, cloud); break;
            case 3: run_normals(in, cloud); break;
            default: run_crops_hull(in, cloud); break;
        }
    } catch (const InvalidArgument&) {
    }
    return 0;
}
