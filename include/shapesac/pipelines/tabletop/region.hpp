// shapesac/pipelines/tabletop/region.hpp — small helpers on one region (a
// cluster of object points in the table frame, N x 3).
#pragma once

#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The value at quantile `p` in [0, 1] of `v` (non-empty; reorders v).
inline double quantile(std::vector<double>& v, double p) {
    const std::size_t k = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

/// The k-th value (1-based) of `v` in the order `before` (std::less: the
/// k-th smallest), k <= v.size(), leaving v as it is. For the small k of a
/// 1 % quantile: a bar from a strided sample of about 128 values, set where
/// about 2k of the n values should reach it; one pass keeps the values at or
/// before the bar, and when k of them are kept the k-th of them is the k-th
/// of all (every value before it is at or before the bar too). Otherwise (the
/// sample misled) the selection runs over all values. The pass costs one
/// compare per value whatever the input order: a region's points come in
/// pixel order, nearly sorted along the table.
template <class Before>
double kth_value(const std::vector<double>& v, std::size_t k, Before before) {
    const std::size_t n = v.size();
    constexpr std::size_t kSample = 128;
    const std::size_t stride = std::max<std::size_t>(1, n / kSample);
    std::vector<double> sample;
    sample.reserve(n / stride + 1);
    for (std::size_t i = 0; i < n; i += stride) sample.push_back(v[i]);
    const std::size_t m = sample.size();
    const std::size_t rank = std::min(m - 1, (2 * k * m + n - 1) / n + 1);  // 0-based, in the sample
    std::nth_element(sample.begin(), sample.begin() + std::ptrdiff_t(rank), sample.end(), before);
    const double bar = sample[rank];
    std::vector<double> kept;
    kept.reserve(4 * k + 16);
    for (const double x : v)
        if (!before(bar, x)) kept.push_back(x);
    if (kept.size() < k) kept = v;
    std::nth_element(kept.begin(), kept.begin() + std::ptrdiff_t(k - 1), kept.end(), before);
    return kept[k - 1];
}

/// The values at quantiles p_lo and p_hi of `v` (non-empty), exactly as
/// quantile() gives them, leaving v as it is: the 1 % and 99 % of a region
/// from a few dozen candidates each (kth_value), against two selections over
/// all of it.
inline std::pair<double, double> quantile_pair(const std::vector<double>& v, double p_lo, double p_hi) {
    const std::size_t n = v.size();
    const auto rank = [n](double p) { return std::min(n - 1, std::size_t(p * double(n - 1) + 0.5)); };
    const std::size_t keep_lo = rank(p_lo) + 1, keep_hi = n - rank(p_hi);
    if (keep_lo + keep_hi > n / 4) {  // central quantiles: selection is cheaper
        std::vector<double> w = v;
        const double lo = quantile(w, p_lo);
        return {lo, quantile(w, p_hi)};
    }
    return {kth_value(v, keep_lo, std::less<double>()), kth_value(v, keep_hi, std::greater<double>())};
}

/// quantile_pair(v, 0, p).second alone: the value at a high quantile p.
inline double upper_quantile(const std::vector<double>& v, double p) {
    const std::size_t n = v.size();
    const std::size_t keep = n - std::min(n - 1, std::size_t(p * double(n - 1) + 0.5));
    if (keep > n / 8) {
        std::vector<double> w = v;
        return quantile(w, p);
    }
    return kth_value(v, keep, std::greater<double>());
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
