// shapesac/pipelines/scene_shapes/cell_grid.hpp — the occupied cells of the
// connectivity grid over the scene detector's working points, built once per
// cloud: each point's cell and each cell's 26 neighbours. The connected
// components of a support (Schnabel et al. 2007, Sec. 4.4, on a voxel grid in
// space) and the final assignment's "touches the shape" test then read
// arrays instead of hashing every point's cell on every verification.
#pragma once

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
    static constexpr int kNeighbours = 26;

    CellGrid() = default;

    /// The cells of `cell` metres (integer coordinates floor(p / cell), as
    /// every cell of the detector) occupied by the points `rows` of `points`.
    CellGrid(const PointMatrix& points, const std::vector<Index>& rows, double cell) : cell_of_(std::size_t(points.rows()), -1) {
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

    int cells() const noexcept { return int(coords_.size()); }
    /// The cell of point `i` of the cloud, -1 for a point not in the grid.
    int cell_of(Index i) const noexcept { return cell_of_[std::size_t(i)]; }
    /// The 26 cells around `c` (-1 where a neighbour holds no point); the
    /// first 13 are the ones after `c` in (x, y, z) order.
    const int* neighbours(int c) const noexcept { return neighbours_.data() + std::size_t(c) * kNeighbours; }

    /// The points of `support` (rows of the working matrix; `global[row]` is
    /// the point's index in the cloud) in their largest 26-connected
    /// component, in `support`'s order. Cells are numbered in the order the
    /// support first reaches them and a tie goes to the component reached
    /// first (union by smaller number keeps that number as the root).
    std::vector<Index> largest_component(const std::vector<Index>& support, const std::vector<Index>& global) const {
        if (support.empty()) return {};
        std::vector<int> local(coords_.size(), -1), occupied, point_local(support.size());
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
            for (int o = 0; o < kNeighbours / 2; ++o) {  // each pair once: the union is symmetric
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

    /// Per cell: 1 where the cell or one of its 26 neighbours holds one of
    /// `points` (indices into the cloud, all in the grid).
    std::vector<std::uint8_t> dilated(const std::vector<Index>& points) const {
        std::vector<std::uint8_t> occupied(coords_.size(), 0), out(coords_.size(), 0);
        for (const Index i : points) {
            const int c = cell_of(i);
            if (occupied[std::size_t(c)]) continue;
            occupied[std::size_t(c)] = 1;
            out[std::size_t(c)] = 1;
            const int* nb = neighbours(c);
            for (int o = 0; o < kNeighbours; ++o)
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
        neighbours_.assign(coords_.size() * kNeighbours, -1);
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
                            if (coords_[j] == t) neighbours_[c * kNeighbours + std::size_t(o)] = int(j);
                        }
                        ++o;
                    }
    }

    std::vector<int> cell_of_;       ///< per cloud point
    std::vector<Coord> coords_;      ///< per cell, ascending
    std::vector<int> neighbours_;    ///< kNeighbours per cell
};

}  // namespace shapesac::scene_shapes_detail
