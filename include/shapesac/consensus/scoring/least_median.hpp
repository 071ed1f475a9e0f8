// shapesac/consensus/scoring/least_median.hpp — LMedS (Rousseeuw 1984): minimise the
// median of squared residuals. Needs no threshold; the final inliers are the
// points within 2.5 robust sigma, sigma = 1.4826 (1 + 5 / (n - p)) sqrt(median)
// (Rousseeuw & Leroy 1987, ch. 5). Breaks down beyond 50 % outliers. The
// user's threshold only drives the adaptive iteration count (Score::support).
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shapesac {

struct LeastMedian {
    static constexpr bool kNeedsAllResiduals = true;
    static constexpr const char* kName = "lmeds";

    struct Accumulator {
        std::size_t at_or_above = 0;
    };

    void prepare(const ScoringContext& ctx) {
        n_ = ctx.points;
        threshold_ = float(ctx.threshold);
        p_ = ctx.sample_size;
        median_rank_ = n_ ? (n_ - 1) / 2 : 0;  // lower median
    }

    /// The median can no longer beat the best once n - k residuals are at or
    /// above the best median (then at most k lie below it).
    bool accumulate(Accumulator& acc, const float* residuals, std::size_t count, std::size_t, const Score& best) const {
        if (!std::isfinite(best.cost)) return true;
        const float best_sq = float(best.cost);
        const Eigen::Map<const Eigen::ArrayXf> r(residuals, Eigen::Index(count));
        acc.at_or_above += std::size_t((r.square() >= best_sq).count());
        return acc.at_or_above < n_ - median_rank_;
    }

    Score finish(const Accumulator&, float* r, std::size_t n) const {
        std::nth_element(r, r + median_rank_, r + n);
        const float median_r = r[median_rank_];
        const double sigma = 1.4826 * (1.0 + 5.0 / double(n > p_ ? n - p_ : 1)) * double(median_r);
        // Strictly below the next float up, so the engine's "r < limit" keeps r == 2.5 sigma.
        const float limit = std::nextafter(float(2.5 * sigma), std::numeric_limits<float>::infinity());
        const Eigen::Map<const Eigen::ArrayXf> all(r, Eigen::Index(n));
        const auto inliers = std::size_t((all < limit).count());
        const auto support = std::size_t((all < threshold_).count());
        return Score{double(median_r * median_r), inliers, double(limit), support};
    }

private:
    std::size_t n_ = 0, p_ = 0, median_rank_ = 0;
    float threshold_ = 0.f;
};

}  // namespace shapesac
