// shapesac/models/detail/fused_scoring.hpp — RANSAC's and MSAC's fused scoring
// hooks (count_within, truncated_sum) for models whose residual kernel is an
// Eigen expression: residuals go through a small stack buffer (L1-resident)
// in chunks, so the engine needs no block-sized residual buffer for them.
#pragma once

#include <shapesac/core/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <utility>

namespace shapesac::detail {

inline constexpr Index kFusedChunk = 512;

template <class Model, class View>
std::size_t count_within_by_residuals(const Model& m, const View& view, Index begin, Index count, float threshold) {
    float buf[kFusedChunk];
    std::size_t inside = 0;
    for (Index off = 0; off < count; off += kFusedChunk) {
        const Index c = std::min(kFusedChunk, count - off);
        m.residuals(view, begin + off, c, buf);
        inside += std::size_t((Eigen::Map<const Eigen::ArrayXf>(buf, Eigen::Index(c)) < threshold).count());
    }
    return inside;
}

template <class Model, class View>
std::pair<double, std::size_t> truncated_sum_by_residuals(const Model& m, const View& view, Index begin, Index count, float threshold) {
    float buf[kFusedChunk];
    double sum = 0.0;
    std::size_t inside = 0;
    const float t2 = threshold * threshold;
    for (Index off = 0; off < count; off += kFusedChunk) {
        const Index c = std::min(kFusedChunk, count - off);
        m.residuals(view, begin + off, c, buf);
        const Eigen::Map<const Eigen::ArrayXf> r(buf, Eigen::Index(c));
        sum += double(r.square().min(t2).sum());
        inside += std::size_t((r < threshold).count());
    }
    return {sum, inside};
}

}  // namespace shapesac::detail

/// Declares the two fused hooks in a model class in terms of its residuals().
#define SHAPESAC_FUSED_SCORING_FROM_RESIDUALS                                                                           \
    template <class View>                                                                                               \
    std::size_t count_within(const View& view, ::shapesac::Index begin, ::shapesac::Index count, float threshold) const { \
        return ::shapesac::detail::count_within_by_residuals(*this, view, begin, count, threshold);                     \
    }                                                                                                                   \
    template <class View>                                                                                               \
    std::pair<double, std::size_t> truncated_sum(const View& view, ::shapesac::Index begin, ::shapesac::Index count,    \
                                                 float threshold) const {                                               \
        return ::shapesac::detail::truncated_sum_by_residuals(*this, view, begin, count, threshold);                    \
    }
