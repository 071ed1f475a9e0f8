// shapesac/region/neighbour_query.hpp — the NeighbourQuery concept's two models.
//
// Paper 001 grows over the image grid of the ToF camera ("the surrounding
// points"); for unorganized clouds the same loop runs over a kd-tree
// neighbourhood. Both answer for_each_neighbour(i, f) in a fixed order, so
// growing is deterministic.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/region/pixel_grid.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <cmath>
#include <cstddef>
#include <string>

namespace shapesac::region {

enum class Connectivity { Four = 4, Eight = 8 };

/// The 4- or 8-neighbours of a point's pixel that hold valid points.
class GridNeighbours {
public:
    GridNeighbours(const PixelGrid& grid, Connectivity connectivity = Connectivity::Eight)
        : grid_(&grid), eight_(connectivity == Connectivity::Eight) {}

    Index size() const noexcept { return grid_->points(); }
    const PixelGrid& grid() const noexcept { return *grid_; }
    Connectivity connectivity() const noexcept { return eight_ ? Connectivity::Eight : Connectivity::Four; }

    /// The neighbours' (row, col) offsets in visiting order: the 4-neighbours first.
    static constexpr int kOffsets[8][2] = {{0, 1}, {1, 0}, {0, -1}, {-1, 0}, {1, 1}, {1, -1}, {-1, -1}, {-1, 1}};

    template <class F>
    void for_each_neighbour(Index i, F&& f) const {
        const int row = grid_->row_of(i), col = grid_->col_of(i);
        const int count = eight_ ? 8 : 4;
        if (grid_->interior(row, col, 1)) {  // the common case: no border checks
            const auto w = std::ptrdiff_t(grid_->width());
            const std::ptrdiff_t pixel = std::ptrdiff_t(grid_->pixel_of(i));
            for (int k = 0; k < count; ++k) {
                const std::int32_t j = grid_->at_unchecked(std::size_t(pixel + kOffsets[k][0] * w + kOffsets[k][1]));
                if (j >= 0) f(Index(j));
            }
            return;
        }
        for (int k = 0; k < count; ++k) {
            const std::int32_t j = grid_->at(row + kOffsets[k][0], col + kOffsets[k][1]);
            if (j >= 0) f(Index(j));
        }
    }

private:
    const PixelGrid* grid_;
    bool eight_;
};

/// The points within `radius` of a point (radius > 0), or its `k` nearest
/// neighbours (radius = 0), from a spatial::KdTree. The point itself is skipped.
class KdTreeNeighbours {
public:
    KdTreeNeighbours(const spatial::KdTree& tree, float radius, Index k = 0) : tree_(&tree), radius_(radius), k_(k) {
        if (radius > 0.f) {
            if (!std::isfinite(radius)) shapesac::detail::require(false, "KdTreeNeighbours radius", "finite", radius);
        } else if (!(radius == 0.f) || k == 0) {
            shapesac::detail::throw_invalid("KdTreeNeighbours: give a radius > 0 or k >= 1 nearest neighbours (got radius " +
                                            std::to_string(radius) + ", k " + std::to_string(k) + ")");
        }
    }

    Index size() const noexcept { return tree_->size(); }

    template <class F>
    void for_each_neighbour(Index i, F&& f) const {
        const Eigen::Vector3f q = tree_->point(i);
        if (radius_ > 0.f) {
            tree_->for_each_in_radius(q, radius_, [&](Index j, float) {
                if (j != i) f(j);
            });
        } else {
            tree_->knn(q, k_ + 1, buffer_);
            for (const Index j : buffer_.indices)
                if (j != i) f(j);
        }
    }

private:
    const spatial::KdTree* tree_;
    float radius_;
    Index k_;
    mutable spatial::Neighbours buffer_;  // one query at a time: not shared between threads
};

}  // namespace shapesac::region
