// shapesac/consensus/scoring/inlier_count.hpp — RANSAC's score (Fischler & Bolles 1981):
// the number of points within the threshold.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>

#include <shapesac/core/types.hpp>

#include <Eigen/Core>

namespace shapesac {

struct InlierCount {
    static constexpr bool kNeedsAllResiduals = false;
    static constexpr const char* kName = "ransac";
    /// The bail-out test compares subset inlier counts (Capel 2005).
    static constexpr BailOutStatistic kBailOut = BailOutStatistic::InlierCount;

    struct Accumulator {
        std::size_t inliers = 0;
    };

    void prepare(const ScoringContext& ctx) { threshold_ = float(ctx.threshold); }

    /// Adds a block of absolute residuals; false once even all `remaining`
    /// points being inliers could not beat `best` (ties do not win).
    bool accumulate(Accumulator& acc, const float* residuals, std::size_t count, std::size_t remaining, const Score& best) const {
        const Eigen::Map<const Eigen::ArrayXf> r(residuals, Eigen::Index(count));
        acc.inliers += std::size_t((r < threshold_).count());
        return -double(acc.inliers + remaining) < best.cost;
    }

    /// Fused path, used when the model offers count_within (no residual
    /// buffer). The trailing return type keeps the engine's detection honest:
    /// for a model without count_within this overload does not exist.
    template <class Model, class View>
    auto accumulate_model(Accumulator& acc, const Model& h, const View& view, Index begin, Index count, std::size_t remaining,
                          const Score& best) const -> decltype(h.count_within(view, begin, count, 0.f), bool()) {
        acc.inliers += h.count_within(view, begin, count, threshold_);
        return -double(acc.inliers + remaining) < best.cost;
    }

    /// Fused path for four hypotheses at once, used when the model offers
    /// count_within4 (one pass over the block for all four): each accumulator
    /// gets the count, and more[q] the verdict, that accumulate_model gives.
    template <class Model, class View>
    auto accumulate_models4(Accumulator* const* acc, const Model* const* h, const View& view, Index begin, Index count,
                            std::size_t remaining, const Score& best, bool* more) const
        -> decltype(Model::count_within4(h, view, begin, count, 0.f, static_cast<std::size_t*>(nullptr)), void()) {
        std::size_t inside[4];
        Model::count_within4(h, view, begin, count, threshold_, inside);
        for (int q = 0; q < 4; ++q) {
            acc[q]->inliers += inside[q];
            more[q] = -double(acc[q]->inliers + remaining) < best.cost;
        }
    }

    /// Counts add exactly in any order, so the engine may split the cloud
    /// between threads and still get the serial score bit for bit.
    static constexpr bool kExactMerge = true;
    static void merge(Accumulator& into, const Accumulator& from) noexcept { into.inliers += from.inliers; }

    Score finish(const Accumulator& acc, float* /*all residuals*/, std::size_t /*n*/) const {
        return Score{-double(acc.inliers), acc.inliers, double(threshold_), acc.inliers};
    }

private:
    float threshold_ = 0.f;
};

}  // namespace shapesac
