// shapesac/region/span_growing.hpp — region growing over the pixel grid by
// spans (scanline flood fill).
//
// When the region predicate compares each candidate with the seed only
// (paper 001, Eq. 4 as written: n_ref . n_k ~ 1 and rho_ref ~ rho_k, with
// the reference fixed at the seed), a region is exactly the connected set of
// acceptable pixels around the seed, whatever the visiting order. Filling it
// a row span at a time reads the frame's rows left to right — the SPD
// records, labels and pixel map stream through the cache — instead of the
// point-by-point jumps of a depth-first walk, and it tests each pixel's
// neighbours in the rows above and below once per span rather than eight
// times per point. Same regions as grow_regions with GridNeighbours; the
// members come in span order (grow_planes sorts them).
//
// A predicate that refits its reference from the points added so far
// (PlaneGrowingOptions::refit_reference) depends on the visiting order and
// must use grow_regions instead.
#pragma once

#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/region_growing.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace shapesac::region {

/// grow_regions over `query`'s pixel grid, for a predicate whose accept(from,
/// k) depends on neither `from` nor the points added so far.
template <class Predicate, class Order>
Regions grow_regions_by_spans(const GridNeighbours& query, Predicate& predicate, Order& order, const GrowingOptions& options = {}) {
    const PixelGrid& grid = query.grid();
    const int width = grid.width(), height = grid.height();
    const bool eight = query.connectivity() == Connectivity::Eight;
    std::vector<std::pair<int, int>> pending;  // (row, col) of taken pixels whose spans are not yet filled
    const auto flood = [&](Index seed, std::int32_t label, std::vector<std::int32_t>& labels, std::vector<Index>& region) {
        // The point at (row, col) when it may join the region, else -1.
        const auto joinable = [&](int row, int col) -> std::int32_t {
            const std::int32_t j = grid.at_unchecked(std::size_t(row) * std::size_t(width) + std::size_t(col));
            if (j < 0 || labels[std::size_t(j)] != kUnassigned || !predicate.accept(seed, Index(j))) return -1;
            return j;
        };
        const auto take = [&](std::int32_t j) {
            labels[std::size_t(j)] = label;
            region.push_back(Index(j));
            if constexpr (detail::has_added<Predicate>::value) predicate.added(Index(j));
        };
        pending.assign(1, {grid.row_of(seed), grid.col_of(seed)});
        while (!pending.empty()) {
            const auto [row, col] = pending.back();
            pending.pop_back();
            // The span through (row, col): extend both ways while pixels join.
            int left = col, right = col;
            for (std::int32_t j; left > 0 && (j = joinable(row, left - 1)) >= 0; --left) take(j);
            for (std::int32_t j; right + 1 < width && (j = joinable(row, right + 1)) >= 0; ++right) take(j);
            // Rows above and below: one pending pixel per run of joinable
            // pixels touching the span (diagonally too with 8-connectivity);
            // the rest of each run joins when that pixel's span is filled.
            const int lo = eight ? std::max(0, left - 1) : left;
            const int hi = eight ? std::min(width - 1, right + 1) : right;
            for (const int next_row : {row - 1, row + 1}) {
                if (next_row < 0 || next_row >= height) continue;
                bool in_run = false;
                for (int c = lo; c <= hi; ++c) {
                    const std::int32_t j = joinable(next_row, c);
                    if (j < 0) {
                        in_run = false;
                    } else if (!in_run) {
                        take(j);
                        pending.emplace_back(next_row, c);
                        in_run = true;
                    }
                }
            }
        }
    };
    return detail::grow_regions_with(query.size(), predicate, order, options, flood);
}

}  // namespace shapesac::region
