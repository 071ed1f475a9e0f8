// shapesac/consensus/stopping.hpp — when the loop may stop.
//
// A stopping policy is asked, after each new best model, how many hypotheses
// the loop needs in total; the engine stops at that count, at the iteration
// cap, or at the deadline, and always reports which.
#pragma once

#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace shapesac {

/// What a stopping policy sees after a new best.
template <class SamplerState>
struct StoppingContext {
    std::size_t points = 0;
    std::size_t sample_size = 0;
    double confidence = 0.99;
    std::size_t iteration = 0;               ///< hypotheses generated so far
    std::size_t best_inliers = 0;
    const std::vector<Index>* inliers = nullptr;  ///< the best model's inliers, ascending
    SamplerState* sampler = nullptr;
};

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
