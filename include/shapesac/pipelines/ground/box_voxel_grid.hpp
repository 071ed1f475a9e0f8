// shapesac/pipelines/ground/box_voxel_grid.hpp — voxel-grid down-sampling of
// points known to lie in a small axis-aligned box (paper 002's sub-cloud
// sphere: r = 2 m at d_ds = 0.1 m is 41^3 cells).
//
// A dense cell table replaces spatial::VoxelGrid's radix sort: one lookup per
// point, and only the touched cells are reset for the next frame. The voxels
// are the same as spatial::VoxelGrid's (anchored at the origin, voxel =
// floor(x / leaf) per axis) and centroids are summed in double; the output is
// in the order voxels are first met, not (k, j, i) order.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace shapesac::pipelines {

class BoxVoxelGrid {
public:
    /// Table size beyond which begin() refuses (the caller then sorts instead).
    static constexpr std::uint64_t kMaxCells = std::uint64_t(1) << 22;

    /// Prepares the table for points in [lo, hi]; false when the box needs
    /// more than kMaxCells cells (or is not finite).
    bool begin(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, float leaf) {
        if (!(leaf > 0.f) || !lo.allFinite() || !hi.allFinite()) return false;
        inv_ = 1.0 / double(leaf);
        std::uint64_t cells = 1;
        for (int a = 0; a < 3; ++a) {
            const double flo = std::floor(double(lo[a]) * inv_) - 1.0, fhi = std::floor(double(hi[a]) * inv_) + 1.0;
            if (!(std::abs(flo) < 1e15 && std::abs(fhi) < 1e15)) return false;
            i0_[a] = std::int64_t(flo);
            n_[a] = std::int64_t(fhi - flo) + 1;
            cells *= std::uint64_t(n_[a]);
            if (cells > kMaxCells) return false;
        }
        if (slot_.size() < cells) slot_.assign(std::size_t(cells), kEmpty);
        sums_.clear();
        touched_.clear();
        return true;
    }

    /// Adds one point; it must lie in the box given to begin() (clamped if a
    /// rounding puts it one cell outside).
    void add(float x, float y, float z) {
        const std::int64_t c = cell(x, 0) + n_[0] * (cell(y, 1) + n_[1] * cell(z, 2));
        std::uint32_t& s = slot_[std::size_t(c)];
        if (s == kEmpty) {
            s = std::uint32_t(touched_.size());
            touched_.push_back(std::uint32_t(c));
            sums_.insert(sums_.end(), {0.0, 0.0, 0.0, 0.0});
        }
        double* acc = sums_.data() + 4 * std::size_t(s);
        acc[0] += x;
        acc[1] += y;
        acc[2] += z;
        acc[3] += 1.0;
    }

    /// The centroids of the occupied voxels; resets the touched cells.
    PointCloud finish() {
        const std::size_t m = touched_.size();
        PointMatrix pts(Eigen::Index(m), 3);
        for (std::size_t k = 0; k < m; ++k) {
            const double* acc = sums_.data() + 4 * k;
            const double inv_count = 1.0 / acc[3];
            for (int a = 0; a < 3; ++a) pts(Eigen::Index(k), a) = float(acc[a] * inv_count);
            slot_[touched_[k]] = kEmpty;
        }
        touched_.clear();
        return PointCloud(std::move(pts));
    }

private:
    static constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();

    std::int64_t cell(float v, int a) const noexcept {
        const std::int64_t i = spatial::detail::floor_to_int(double(v) * inv_) - i0_[a];
        return i < 0 ? 0 : (i >= n_[a] ? n_[a] - 1 : i);
    }

    double inv_ = 1.0;
    std::int64_t i0_[3] = {0, 0, 0};
    std::int64_t n_[3] = {1, 1, 1};
    std::vector<std::uint32_t> slot_;    // cell -> output slot, kEmpty when unused
    std::vector<std::uint32_t> touched_; // cells in first-touch order
    std::vector<double> sums_;           // x, y, z, count per slot
};

}  // namespace shapesac::pipelines
