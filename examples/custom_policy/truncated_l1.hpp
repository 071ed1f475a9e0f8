// truncated_l1.hpp — a user-defined scorer in one file, with its entry in the
// run-time registry.
//
// The truncated L1 loss sum min(|r|, t): like MSAC's truncated quadratic
// (Torr & Zisserman 2000) a point counts by how well it fits, but a point's
// pull grows linearly, not quadratically, with its distance, which weights
// the inliers of a noisy depth sensor more evenly. Each term lies in [0, t],
// so it declares the bail-out test's BoundedCost statistic with bound t. The
// members are the scorer contract (include/shapesac/consensus/scoring/contract.hpp).
#pragma once

#include <shapesac/consensus/registry.hpp>
#include <shapesac/consensus/samplers/uniform_sampler.hpp>
#include <shapesac/consensus/scoring/contract.hpp>

#include <algorithm>
#include <cstddef>

namespace custom {

struct TruncatedL1 {
    static constexpr bool kNeedsAllResiduals = false;
    static constexpr shapesac::BailOutStatistic kBailOut = shapesac::BailOutStatistic::BoundedCost;

    struct Accumulator {
        double cost = 0.0;
        std::size_t inliers = 0;
    };

    void prepare(const shapesac::ScoringContext& ctx) { threshold_ = float(ctx.threshold); }

    /// Costs only grow, so a partial sum at or above the best cost cannot win.
    bool accumulate(Accumulator& acc, const float* r, std::size_t count, std::size_t /*remaining*/, const shapesac::Score& best) const {
        float sum = 0.f;
        std::size_t in = 0;
        for (std::size_t i = 0; i < count; ++i) {
            sum += std::min(r[i], threshold_);
            in += r[i] < threshold_ ? 1 : 0;
        }
        acc.cost += double(sum);
        acc.inliers += in;
        return acc.cost < best.cost;
    }

    shapesac::Score finish(const Accumulator& acc, float*, std::size_t) const {
        return shapesac::Score{acc.cost, acc.inliers, double(threshold_), acc.inliers};
    }

    /// The largest per-point term (the bail-out test's unit).
    double cost_bound() const noexcept { return double(threshold_); }

private:
    float threshold_ = 0.f;
};

/// Its name in the run-time facade: uniform samples, the adaptive stopping rule.
struct L1sacEntry : shapesac::EngineComposition<shapesac::UniformSampler, TruncatedL1> {
    static constexpr const char* kName = "l1sac";
};

/// The library's estimators and this one, by name.
using Estimators = shapesac::BuiltinEstimators::With<L1sacEntry>;

}  // namespace custom
