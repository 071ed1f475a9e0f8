// shapesac/consensus/scoring/truncated_quadratic.hpp — MSAC's score (Torr & Zisserman
// 2000, Eq. 6): sum of min(r^2, t^2). Inliers count by how well they fit, not
// only by being inside the band.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/truncated_square.hpp>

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
    /// The block's float sum has one fixed order on every target
    /// (kernels/truncated_square.hpp), the same as the fused path's below.
    bool accumulate(Accumulator& acc, const float* residuals, std::size_t count, std::size_t /*remaining*/, const Score& best) const {
        const auto block = kernels::truncated_squares(residuals, Index(count), threshold_, threshold2_);
        acc.cost += double(block.cost);
        acc.inliers += block.inliers;
        return acc.cost < best.cost;
    }

    /// Fused path, used when the model offers truncated_squares (planes over
    /// contiguous columns): the same sums as accumulate over its residuals,
    /// in one pass without the buffer.
    template <class Model, class View>
    auto accumulate_model(Accumulator& acc, const Model& h, const View& view, Index begin, Index count, std::size_t /*remaining*/,
                          const Score& best) const -> decltype(h.truncated_squares(view, begin, count, 0.f, 0.f), bool()) {
        const auto block = h.truncated_squares(view, begin, count, threshold_, threshold2_);
        acc.cost += double(block.cost);
        acc.inliers += block.inliers;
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
