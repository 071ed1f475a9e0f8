// shapesac/pipelines/scene_shapes/cell_grid.hpp — what is next to what for
// the scene detector's connectivity (Schnabel et al. 2007, Sec. 4.4), built
// once per cloud: each working point's cell and each cell's neighbours. The
// connected components of a support and the final assignment's "touches the
// shape" test then read arrays instead of hashing every point's cell on every
// verification. Two kinds of cell:
//  - a voxel grid in space (any cloud): cells of the connectivity size, 26
//    neighbours each;
//  - the pixels of an organized frame: every point is its own cell and its
//    neighbours are the points within `radius` pixels in the image. A depth
//    camera samples a surface on its pixel grid, so a surface it sees whole
//    is connected there at every range, where a fixed voxel size splits the
//    far floor of a structured-light frame into the bands of its disparity
//    steps (q z^2: 2 cm at 2.6 m) and the rows of its grazing view.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace shapesac::scene_shapes_detail {

class CellGrid {
public:
    CellGrid() = default;

    /// The cells of `cell` metres (integer coordinates floor(p / cell), as
    /// every cell of the detector) occupied by the points `rows` of `points`.
    CellGrid(const PointMatrix& points, const std::vector<Index>& rows, double cell) : cell_of_(std::size_t(points.rows()), -1), stride_(26) {
        const std::size_t n = rows.size();
        std::vector<Coord> coord(n);
        for (std::size_t k = 0; k < n; ++k)
            for (int a = 0; a < 3; ++a) coord[k][std::size_t(a)] = std::int64_t(std::floor(double(points(rows[k], a)) / cell));
        const std::vector<Index> order = lexicographic_order(coord);
        for (std::size_t j = 0; j < n; ++j) {
            const Coord& c = coord[std::size_t(order[j])];
            if (coords_.empty() || coords_.back() != c) coords_.push_back(c);
            cell_of_[std::size_t(rows[std::size_t(order[j])])] = int(coords_.size()) - 1;
        }
        link_neighbours();
    }

    /// The pixels of the organized `cloud`: the points `rows` (indices into
    /// it), each its own cell, neighbours within `radius` pixels.
    static CellGrid image(const PointCloud& cloud, const std::vector<Index>& rows, int radius) {
        if (!cloud.is_organized()) detail::throw_invalid("CellGrid::image: the cloud is not organized");
        CellGrid g;
        g.cells_ = int(rows.size());
        g.cell_of_.assign(std::size_t(cloud.size()), -1);
        for (std::size_t k = 0; k < rows.size(); ++k) g.cell_of_[std::size_t(rows[k])] = int(k);
        const int side = 2 * radius + 1;
        g.stride_ = side * side - 1;
        g.neighbours_.assign(rows.size() * std::size_t(g.stride_), -1);
        const int w = cloud.width(), h = cloud.height();
        for (std::size_t k = 0; k < rows.size(); ++k) {
            const std::int64_t pixel = cloud.source_index(rows[k]);
            const int v = int(pixel / w), u = int(pixel % w);
            int* nb = g.neighbours_.data() + k * std::size_t(g.stride_);
            int o = 0;
            // The half after the pixel in raster order first, then the half before.
            for (const int sign : {1, -1})
                for (int dv = -radius; dv <= radius; ++dv)
                    for (int du = -radius; du <= radius; ++du) {
                        if ((dv > 0 || (dv == 0 && du > 0)) != (sign > 0) || (dv == 0 && du == 0)) continue;
                        const int r = v + dv, c = u + du;
                        if (r >= 0 && r < h && c >= 0 && c < w) {
                            const std::int64_t at = cloud.index_at_pixel(r, c);
                            if (at >= 0) nb[o] = g.cell_of_[std::size_t(at)];
                        }
                        ++o;
                    }
        }
        return g;
    }

    int cells() const noexcept { return cells_ >= 0 ? cells_ : int(coords_.size()); }
    /// Neighbours per cell: 26 (voxels) or (2 radius + 1)^2 - 1 (pixels).
    int stride() const noexcept { return stride_; }
    /// The cell of point `i` of the cloud, -1 for a point not in the grid.
    int cell_of(Index i) const noexcept { return cell_of_[std::size_t(i)]; }
    /// The cells around `c` (-1 where a neighbour holds no point); the first
    /// half are the ones after `c` in (x, y, z) or raster order.
    const int* neighbours(int c) const noexcept { return neighbours_.data() + std::size_t(c) * std::size_t(stride_); }

    /// The points of `support` (rows of the working matrix; `global[row]` is
    /// the point's index in the cloud) in their largest 26-connected
    /// component, in `support`'s order. Cells are numbered in the order the
    /// support first reaches them and a tie goes to the component reached
    /// first (union by smaller number keeps that number as the root).
    std::vector<Index> largest_component(const std::vector<Index>& support, const std::vector<Index>& global) const {
        if (support.empty()) return {};
        std::vector<int> local(std::size_t(cells()), -1), occupied, point_local(support.size());
        for (std::size_t k = 0; k < support.size(); ++k) {
            const int c = cell_of(global[std::size_t(support[k])]);
            if (local[std::size_t(c)] < 0) {
                local[std::size_t(c)] = int(occupied.size());
                occupied.push_back(c);
            }
            point_local[k] = local[std::size_t(c)];
        }
        std::vector<int> parent(occupied.size());
        std::iota(parent.begin(), parent.end(), 0);
        const auto find = [&](int a) {
            while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
            return a;
        };
        for (std::size_t l = 0; l < occupied.size(); ++l) {
            const int* nb = neighbours(occupied[l]);
            for (int o = 0; o < stride_ / 2; ++o) {  // each pair once: the union is symmetric
                if (nb[o] < 0 || local[std::size_t(nb[o])] < 0) continue;
                const int a = find(int(l)), b = find(local[std::size_t(nb[o])]);
                if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
            }
        }
        for (std::size_t l = 0; l < occupied.size(); ++l) parent[l] = find(int(l));  // every cell straight to its root
        std::vector<std::size_t> size(occupied.size(), 0);
        for (const int l : point_local) ++size[std::size_t(parent[std::size_t(l)])];
        const int best = int(std::max_element(size.begin(), size.end()) - size.begin());  // the first of the largest
        std::vector<Index> out;
        out.reserve(size[std::size_t(best)]);
        for (std::size_t k = 0; k < support.size(); ++k)
            if (parent[std::size_t(point_local[k])] == best) out.push_back(support[k]);
        return out;
    }

    /// Per cell: 1 where the cell or one of its neighbours holds one of
    /// `points` (indices into the cloud, all in the grid).
    std::vector<std::uint8_t> dilated(const std::vector<Index>& points) const {
        std::vector<std::uint8_t> occupied(std::size_t(cells()), 0), out(std::size_t(cells()), 0);
        for (const Index i : points) {
            const int c = cell_of(i);
            if (occupied[std::size_t(c)]) continue;
            occupied[std::size_t(c)] = 1;
            out[std::size_t(c)] = 1;
            const int* nb = neighbours(c);
            for (int o = 0; o < stride_; ++o)
                if (nb[o] >= 0) out[std::size_t(nb[o])] = 1;
        }
        return out;
    }

private:
    using Coord = std::array<std::int64_t, 3>;  // compared as (x, y, z), x first

    /// The points' order by cell, (x, y, z) lexicographic: a radix sort of
    /// the coordinates packed into one word when they fit (a room at 3 mm
    /// cells needs about 33 bits), std::sort otherwise.
    static std::vector<Index> lexicographic_order(const std::vector<Coord>& coord) {
        std::vector<Index> order(coord.size());
        std::iota(order.begin(), order.end(), Index(0));
        if (coord.empty()) return order;
        Coord lo = coord[0], hi = coord[0];
        for (const Coord& c : coord)
            for (std::size_t a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], c[a]);
                hi[a] = std::max(hi[a], c[a]);
            }
        int bits[3];
        for (std::size_t a = 0; a < 3; ++a) bits[a] = detail::bit_width(std::uint64_t(hi[a] - lo[a]));
        const int total = bits[0] + bits[1] + bits[2];
        if (total > 64 || bits[0] > 62 || bits[1] > 62 || bits[2] > 62) {
            std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return coord[std::size_t(a)] < coord[std::size_t(b)]; });
            return order;
        }
        std::vector<std::uint64_t> key(coord.size()), tmp;
        std::vector<Index> tmp_idx;
        for (std::size_t k = 0; k < coord.size(); ++k)
            key[k] = (std::uint64_t(coord[k][0] - lo[0]) << (bits[1] + bits[2])) | (std::uint64_t(coord[k][1] - lo[1]) << bits[2]) |
                     std::uint64_t(coord[k][2] - lo[2]);
        detail::radix_sort_pairs(key, order, tmp, tmp_idx, total);
        return order;
    }

    /// The 26 neighbours of every cell: for each offset, one merge walk over
    /// the sorted cells (adding a fixed offset keeps the lexicographic order).
    void link_neighbours() {
        neighbours_.assign(coords_.size() * std::size_t(stride_), -1);
        int o = 0;
        for (const int sign : {1, -1})
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const Coord d{dx, dy, dz};
                        if ((d > Coord{0, 0, 0}) != (sign > 0) || d == Coord{0, 0, 0}) continue;
                        std::size_t j = 0;
                        for (std::size_t c = 0; c < coords_.size(); ++c) {
                            const Coord t{coords_[c][0] + dx, coords_[c][1] + dy, coords_[c][2] + dz};
                            while (j < coords_.size() && coords_[j] < t) ++j;
                            if (j == coords_.size()) break;
                            if (coords_[j] == t) neighbours_[c * std::size_t(stride_) + std::size_t(o)] = int(j);
                        }
                        ++o;
                    }
    }

    std::vector<int> cell_of_;       ///< per cloud point
    std::vector<Coord> coords_;      ///< per voxel cell, ascending (empty for pixels)
    std::vector<int> neighbours_;    ///< stride_ per cell
    int stride_ = 26;
    int cells_ = -1;                 ///< the pixel grid's cell count (voxels: coords_.size())
};

}  // namespace shapesac::scene_shapes_detail
