// shapesac/consensus/scoring/truncated_quadratic.hpp — MSAC's score (Torr & Zisserman
// 2000, Eq. 6): sum of min(r^2, t^2). Inliers count by how well they fit, not
// only by being inside the band.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>

#include <shapesac/core/types.hpp>

#include <Eigen/Core>

namespace shapesac {

struct TruncatedQuadratic {
    static constexpr bool kNeedsAllResiduals = false;
    static constexpr const char* kName = "msac";
    /// Each point adds min(r^2, t^2), a term in [0, t^2]: the bail-out test applies.
    static constexpr BailOutStatistic kBailOut = BailOutStatistic::BoundedCost;

    struct Accumulator {
        double cost = 0.0;
        std::size_t inliers = 0;
    };

    void prepare(const ScoringContext& ctx) {
        threshold_ = float(ctx.threshold);
        threshold2_ = threshold_ * threshold_;
    }

    /// Costs only grow, so a partial sum at or above the best cost cannot win.
    /// (Deliberately no fused kernel: Eigen's vectorised reduction over the
    /// residual block beats a scalar float sum, which compilers may not reorder.)
    bool accumulate(Accumulator& acc, const float* residuals, std::size_t count, std::size_t /*remaining*/, const Score& best) const {
        const Eigen::Map<const Eigen::ArrayXf> r(residuals, Eigen::Index(count));
        acc.cost += double(r.square().min(threshold2_).sum());
        acc.inliers += std::size_t((r < threshold_).count());
        return acc.cost < best.cost;
    }

    Score finish(const Accumulator& acc, float*, std::size_t) const { return Score{acc.cost, acc.inliers, double(threshold_), acc.inliers}; }

    /// The largest per-point term, t^2 (after prepare).
    double cost_bound() const noexcept { return double(threshold_) * double(threshold_); }

private:
    float threshold_ = 0.f;
    float threshold2_ = 0.f;
};

}  // namespace shapesac
