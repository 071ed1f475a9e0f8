// shapesac/pipelines/tabletop/region.hpp — small helpers on one region (a
// cluster of object points in the table frame, N x 3).
#pragma once

#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The value at quantile `p` in [0, 1] of `v` (non-empty; reorders v).
inline double quantile(std::vector<double>& v, double p) {
    const std::size_t k = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

/// The values at quantiles p_lo and p_hi of `v` (non-empty), exactly as
/// quantile() gives them, in one pass that leaves v as it is: the k smallest
/// and the n - k' largest values are kept in small heaps (the 1 % and 99 % of
/// a region: a few dozen values each, against two selections over all of it).
inline std::pair<double, double> quantile_pair(const std::vector<double>& v, double p_lo, double p_hi) {
    const std::size_t n = v.size();
    const auto rank = [n](double p) { return std::min(n - 1, std::size_t(p * double(n - 1) + 0.5)); };
    const std::size_t keep_lo = rank(p_lo) + 1, keep_hi = n - rank(p_hi);
    if (keep_lo + keep_hi > n / 4) {  // central quantiles: selection is cheaper
        std::vector<double> w = v;
        const double lo = quantile(w, p_lo);
        return {lo, quantile(w, p_hi)};
    }
    std::vector<double> small, large;  // a max-heap of the keep_lo smallest, a min-heap of the keep_hi largest
    small.reserve(keep_lo);
    large.reserve(keep_hi);
    const auto greater = [](double a, double b) { return a > b; };
    for (const double x : v) {
        if (small.size() < keep_lo) {
            small.push_back(x);
            std::push_heap(small.begin(), small.end());
        } else if (x < small.front()) {
            std::pop_heap(small.begin(), small.end());
            small.back() = x;
            std::push_heap(small.begin(), small.end());
        }
        if (large.size() < keep_hi) {
            large.push_back(x);
            std::push_heap(large.begin(), large.end(), greater);
        } else if (x > large.front()) {
            std::pop_heap(large.begin(), large.end(), greater);
            large.back() = x;
            std::push_heap(large.begin(), large.end(), greater);
        }
    }
    return {small.front(), large.front()};
}

/// At most `limit` rows of `q`, an even stride through it (all rows when fewer):
/// hypotheses need a sample of the region, not all of it.
inline PointMatrix strided_rows(const PointMatrix& q, std::size_t limit) {
    const std::size_t n = std::size_t(q.rows());
    if (n <= limit) return q;
    PointMatrix out(Eigen::Index(limit), 3);
    for (std::size_t k = 0; k < limit; ++k) out.row(Eigen::Index(k)) = q.row(Eigen::Index(k * n / limit));
    return out;
}

}  // namespace shapesac::pipelines::tabletop
