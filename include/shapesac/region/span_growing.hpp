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
    // Filled spans whose rows above and below are still to be scanned. Every
    // span is a maximal run of taken pixels, so a pixel is tested once from
    // each neighbouring span (twice at most) instead of once more by its own
    // span's extension.
    struct Span {
        int row, left, right;
    };
    std::vector<Span> pending;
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
        // Takes the joinable pixels left of `left` (when `leftwards`) and right
        // of `right` in `row`; (row, left..right) is taken already.
        const auto extend = [&](int row, int left, int right, bool leftwards) -> Span {
            std::int32_t j;
            if (leftwards)
                for (; left > 0 && (j = joinable(row, left - 1)) >= 0; --left) take(j);
            for (; right + 1 < width && (j = joinable(row, right + 1)) >= 0; ++right) take(j);
            return {row, left, right};
        };
        const int seed_row = grid.row_of(seed), seed_col = grid.col_of(seed);
        pending.assign(1, extend(seed_row, seed_col, seed_col, true));
        while (!pending.empty()) {
            const Span span = pending.back();
            pending.pop_back();
            // Rows above and below: each run of joinable pixels touching the
            // span (diagonally too with 8-connectivity) is filled at once and
            // becomes a span. Inside [lo, hi] the pixel before a run was
            // tested and refused, so only a run starting at lo extends leftwards.
            const int lo = eight ? std::max(0, span.left - 1) : span.left;
            const int hi = eight ? std::min(width - 1, span.right + 1) : span.right;
            for (const int next_row : {span.row - 1, span.row + 1}) {
                if (next_row < 0 || next_row >= height) continue;
                for (int c = lo; c <= hi; ++c) {
                    const std::int32_t j = joinable(next_row, c);
                    if (j < 0) continue;
                    take(j);
                    const Span run = extend(next_row, c, c, c == lo);
                    pending.push_back(run);
                    c = run.right + 1;  // refused (or past the image): the loop's ++c skips it
                }
            }
        }
    };
    return detail::grow_regions_with(query.size(), predicate, order, options, flood);
}

}  // namespace shapesac::region
