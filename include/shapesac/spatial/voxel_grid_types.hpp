// shapesac/spatial/voxel_grid_types.hpp — the voxel grid's options and result,
// the small exact arithmetic its sweeps share, and the min-points filter
// of its result (spatial/voxel_grid.hpp).
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace shapesac::spatial {

/// What voxel_grid returns besides the cloud, for users who need to carry
/// labels or weights through the down-sampling.
struct VoxelGridResult {
    PointCloud cloud;                 ///< one centroid per kept voxel, ordered by voxel (k, j, i)
    std::vector<Index> counts;        ///< input points averaged into each output point
    std::vector<Index> voxel_of;      ///< for each input point: its output point, or kDropped
    static constexpr Index kDropped = std::numeric_limits<Index>::max();
};

/// Options: the leaf size per axis (metres) and the fewest points a voxel
/// needs to be kept (PCL's setMinimumPointsNumberPerVoxel).
struct VoxelGridOptions {
    Eigen::Vector3f leaf_size = Eigen::Vector3f::Constant(0.01f);
    Index min_points_per_voxel = 1;
};

namespace detail {

/// floor(v) for |v| < 2^62 without a libm call (baseline x86-64 has no
/// vector floor instruction, and std::floor is a call per coordinate).
inline std::int64_t floor_to_int(double v) noexcept {
    const auto i = static_cast<std::int64_t>(v);  // truncates toward zero
    return i - std::int64_t(v < double(i));
}

/// 1 / c for small counts, the same double that 1.0 / double(c) gives (a
/// division per point would cost more than the rest of the fused sweep).
struct InverseCounts {
    static constexpr Index kSize = 64;
    std::array<double, kSize> inv{};
    InverseCounts() {
        for (Index c = 1; c < kSize; ++c) inv[c] = 1.0 / double(c);
    }
    double operator()(Index c) const noexcept { return c < kSize ? inv[c] : 1.0 / double(c); }
};

/// Removes the voxels with fewer than min_points points and renumbers
/// the rest (order kept); their points get kDropped.
inline void drop_small_voxels(VoxelGridResult& result, PointMatrix& pts, PointMatrix& nrm, bool normals, Index min_points) {
    const std::size_t runs = result.counts.size();
    std::vector<Index> renumber(runs);
    Index kept = 0;
    for (std::size_t u = 0; u < runs; ++u) {
        const bool keep = result.counts[u] >= min_points;
        renumber[u] = keep ? kept : VoxelGridResult::kDropped;
        if (!keep) continue;
        result.counts[kept] = result.counts[u];
        pts.row(Eigen::Index(kept)) = pts.row(Eigen::Index(u));
        if (normals) nrm.row(Eigen::Index(kept)) = nrm.row(Eigen::Index(u));
        ++kept;
    }
    if (kept == runs) return;
    result.counts.resize(kept);
    pts.conservativeResize(Eigen::Index(kept), 3);
    if (normals) nrm.conservativeResize(Eigen::Index(kept), 3);
    for (Index& l : result.voxel_of) l = renumber[l];
}

}  // namespace detail

}  // namespace shapesac::spatial
