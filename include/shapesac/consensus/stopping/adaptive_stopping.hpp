// shapesac/consensus/stopping/adaptive_stopping.hpp — the classic adaptive
// rule and a fixed iteration count (the slot's contract: contract.hpp).
#pragma once

#include <shapesac/consensus/stopping/contract.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace shapesac {

namespace detail {
/// k = log(1 - p) / log(1 - w^m), the number of samples after which an
/// all-inlier sample was drawn with probability p (Fischler & Bolles 1981).
/// Guards: w = 0 needs infinitely many; w = 1 needs one.
inline std::size_t required_samples(double inlier_share, std::size_t m, double confidence) {
    const double w = std::clamp(inlier_share, 0.0, 1.0);
    const double good = std::pow(w, double(m));
    if (good <= 0.0) return std::numeric_limits<std::size_t>::max();
    if (good >= 1.0) return 1;
    const double k = std::log1p(-confidence) / std::log1p(-good);
    if (!(k < 1e18)) return std::numeric_limits<std::size_t>::max();
    return std::max<std::size_t>(1, std::size_t(std::ceil(k)));
}
}  // namespace detail

/// Confidence-based k from the best inlier share (the classic adaptive rule).
struct AdaptiveStopping {
    static constexpr const char* kName = "adaptive";
    /// SPRT's corrected rule replaces this one where SPRT runs (stopping/contract.hpp).
    static constexpr bool kAdaptive = true;
    template <class Ctx>
    std::size_t required(const Ctx& ctx) const {
        return detail::required_samples(double(ctx.best_inliers) / double(std::max<std::size_t>(ctx.points, 1)), ctx.sample_size,
                                        ctx.confidence);
    }
};

/// Exactly the iteration cap (ConsensusOptions::max_iterations), as paper 000 runs PROSAC with K = 70.
struct FixedIterations {
    static constexpr const char* kName = "fixed";
    template <class Ctx>
    std::size_t required(const Ctx&) const { return std::numeric_limits<std::size_t>::max(); }
};

}  // namespace shapesac
