// shapesac/pipelines/tabletop/region.hpp — small helpers on one region (a
// cluster of object points in the table frame, N x 3).
#pragma once

#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The value at quantile `p` in [0, 1] of `v` (non-empty; reorders v).
inline double quantile(std::vector<double>& v, double p) {
    const std::size_t k = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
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
