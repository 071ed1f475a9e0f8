// shapesac/pipelines/scene_shapes/cells.hpp — the scene detector's spatial
// helpers: the multi-level voxel cells of localised sampling (Schnabel et al.
// 2007, Sec. 4.3, with voxel grids standing in for the octree's levels), the
// cloud's sampling spacing. The connectivity cell's grid is cell_grid.hpp.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace shapesac::scene_shapes_detail {

/// 21 bits per integer coordinate, offset so negative cells stay distinct.
inline std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) noexcept {
    constexpr std::int64_t kOffset = std::int64_t(1) << 20;
    const auto c = [](std::int64_t v) { return std::uint64_t(std::clamp<std::int64_t>(v + kOffset, 0, (kOffset << 1) - 1)); };
    return (c(x) << 42) | (c(y) << 21) | c(z);
}
inline std::uint64_t cell_key(const Eigen::Vector3f& p, const Eigen::Vector3f& origin, double size) noexcept {
    const Eigen::Vector3d q = (p - origin).cast<double>() / size;
    return cell_key(std::int64_t(std::floor(q.x())), std::int64_t(std::floor(q.y())), std::int64_t(std::floor(q.z())));
}

/// Points sorted by cell at several cell sizes (the bounding box's diagonal
/// over 4, 8, 16, 32 and 64: from a room's wall down to a cup's side).
class SampleCells {
public:
    static constexpr int kLevels = 5;

    SampleCells(const PointCloud& cloud, const std::vector<Index>& points) : cloud_(&cloud), points_(points) {
        Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
        for (const Index i : points) {
            lo = lo.cwiseMin(cloud.point(i));
            hi = hi.cwiseMax(cloud.point(i));
        }
        origin_ = lo;
        const double diagonal = std::max(double((hi - lo).norm()), 1e-6);
        // Sorted by (key, index): a stable radix sort of the keys of the
        // points in ascending index order (a comparison sort of 200k pairs
        // per level was a tenth of a frame).
        std::vector<Index> ascending = points, idx, tmp_idx;
        if (!std::is_sorted(ascending.begin(), ascending.end())) std::sort(ascending.begin(), ascending.end());
        std::vector<std::uint64_t> key(points.size()), tmp;
        for (int l = 0; l < kLevels; ++l) {
            size_[l] = diagonal / double(4 << l);
            idx = ascending;
            for (std::size_t k = 0; k < points.size(); ++k) key[k] = cell_key(cloud.point(idx[k]), origin_, size_[l]);
            detail::radix_sort_pairs(key, idx, tmp, tmp_idx, 63);
            auto& v = sorted_[l];
            v.resize(points.size());
            for (std::size_t k = 0; k < points.size(); ++k) v[k] = {key[k], idx[k]};
        }
    }
    int levels() const noexcept { return kLevels; }

    /// A localised minimal sample of 3 unassigned points: the first uniform
    /// over the unassigned ones, the others from its cell at a random level.
    /// False when no such sample was found in a few tries.
    bool draw(Random& rng, const std::vector<char>& assigned, Index* sample) const {
        if (points_.empty()) return false;
        for (int attempt = 0; attempt < 64; ++attempt) {
            const Index first = points_[rng.uniform_index(std::uint32_t(points_.size()))];
            if (assigned[std::size_t(first)]) continue;
            const int l = int(rng.uniform_index(std::uint32_t(kLevels)));
            const auto& v = sorted_[l];
            const std::uint64_t key = cell_key(cloud_->point(first), origin_, size_[l]);
            const auto lo = std::lower_bound(v.begin(), v.end(), std::make_pair(key, Index(0)));
            const auto hi = std::upper_bound(lo, v.end(), std::make_pair(key, std::numeric_limits<Index>::max()));
            const std::size_t n = std::size_t(hi - lo);
            if (n < 3) continue;
            sample[0] = first;
            int got = 1;
            for (int t = 0; t < 32 && got < 3; ++t) {
                const Index c = (lo + std::ptrdiff_t(rng.uniform_index(std::uint32_t(n))))->second;
                if (assigned[std::size_t(c)] || c == sample[0] || (got == 2 && c == sample[1])) continue;
                sample[got++] = c;
            }
            if (got == 3) return true;
        }
        return false;
    }

private:
    const PointCloud* cloud_;
    std::vector<Index> points_;
    Eigen::Vector3f origin_;
    double size_[kLevels];
    std::vector<std::pair<std::uint64_t, Index>> sorted_[kLevels];
};

/// Median distance from a point to its nearest neighbour, over up to 256
/// random points: the cloud's sampling spacing.
inline double median_spacing(const PointCloud& cloud, std::uint64_t seed) {
    if (cloud.size() < 2) return 0.0;
    const spatial::KdTree tree(cloud);
    Random rng(seed ^ 0x5eedULL);
    std::vector<double> d;
    spatial::Neighbours nb;
    for (int k = 0; k < 256; ++k) {
        tree.knn(cloud.point(Index(rng.uniform_index(std::uint32_t(cloud.size())))), 2, nb);
        if (nb.indices.size() == 2) d.push_back(std::sqrt(double(nb.squared_distances[1])));
    }
    if (d.empty()) return 0.0;
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
    return d[d.size() / 2];
}

}  // namespace shapesac::scene_shapes_detail
