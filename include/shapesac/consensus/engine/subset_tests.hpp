// shapesac/consensus/engine/subset_tests.hpp — the engine's early rejections:
// hypotheses judged on a small random subset before the whole cloud.
//
//  * The bail-out test (Capel 2005; verification/bail_out_test.hpp) refuses a
//    hypothesis whose statistic on 2048 points is implausibly worse than the
//    best's share (false rejection < 1e-6 per hypothesis).
//  * Wald's SPRT (Matas & Chum 2005; verification/sprt_verification.hpp)
//    walks the subset point by point and stops at the likelihood-ratio bound.
// Both run serially and in sample order, so their outcome never depends on
// threads, and both draw their subset from a generator of their own, so the
// hypotheses' samples are those of a run without the test.
#pragma once

#include <shapesac/consensus/engine/batch_scoring.hpp>
#include <shapesac/consensus/scoring/contract.hpp>
#include <shapesac/consensus/verification/bail_out_test.hpp>
#include <shapesac/consensus/verification/sprt_verification.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace shapesac::detail {

/// The subsets' generators: the fit's seed mixed with a constant of each
/// test's own (any fixed odd-looking words do; these only need to differ from
/// each other and from the samples' stream), and a stream increment each.
inline constexpr std::uint64_t kBailOutSeedMix = 0xb5ad4eceda1ce2a9ULL, kBailOutStream = 0x2545f4914f6cdd1dULL;
inline constexpr std::uint64_t kSprtSeedMix = 0x5b7e4d3c2a1f0e9dULL, kSprtStream = 0x9e3779b97f4a7c15ULL;

/// s points of `view` drawn with replacement by `pick`, as a small contiguous
/// cloud (with the normals when the view has them) that stays in L1.
template <class View>
PointCloud draw_subset(const View& view, std::size_t s, Random pick) {
    const Index n = view.size();
    PointMatrix pts(Eigen::Index(s), 3);
    PointMatrix normals;
    const bool with_normals = view.has_normals();
    if (with_normals) normals.resize(Eigen::Index(s), 3);
    for (std::size_t i = 0; i < s; ++i) {
        const Index k = Index(pick.uniform_index(std::uint32_t(n)));
        pts.row(Eigen::Index(i)) = view.points().row(k);
        if (with_normals) normals.row(Eigen::Index(i)) = view.normals().row(k);
    }
    return with_normals ? PointCloud(std::move(pts), std::move(normals)) : PointCloud(std::move(pts));
}

/// The bail-out test for a scorer that offers a statistic (scoring/contract.hpp).
template <class Model, class Scorer>
class BailOutSubset {
public:
    static constexpr BailOutStatistic kStatistic = bail_out_statistic_v<Scorer>;

    /// Draws the subset; the test stays off on clouds too small for it to pay.
    template <class View>
    void prepare(const View& view, std::uint64_t seed) {
        constexpr std::size_t s = BailOutTest::kSubset;
        if (std::size_t(view.size()) < s * BailOutTest::kMinCloudFactor) return;
        subset_ = draw_subset(view, s, Random(seed ^ kBailOutSeedMix, kBailOutStream));
        margin_ = BailOutTest::margin(s);
        active_ = subset_.size() == s;
    }

    /// Marks the hypotheses of `batch` the test refuses. `best` is the best
    /// score so far (`have_best` false before the first), `n` the cloud's
    /// size. With `BatchReference`, an earlier hypothesis of the batch may
    /// raise the reference for the later ones (no consensus stage can refuse it).
    template <bool BatchReference, class Batch>
    void judge(Batch& batch, const Scorer& scorer, bool have_best, const Score& best, Index n, float* buf) const {
        if (!active_ || batch.empty()) return;
        const double s = double(BailOutTest::kSubset), delta = margin_;
        if constexpr (kStatistic == BailOutStatistic::InlierCount) {
            // The count a competitive hypothesis must at least reach (minus delta).
            double reference = have_best ? s * double(best.support) / double(n) : -1.0;
            for (auto& cand : batch) {
                const double c = statistic(scorer, cand.model, buf);
                if (reference >= 0.0 && c < reference - delta) {
                    cand.rejected = cand.bailed = true;
                    continue;
                }
                if constexpr (BatchReference) reference = std::max(reference, c - delta);
            }
        } else {
            // The mirror image for a cost: the most a competitive hypothesis
            // may cost on the subset (plus delta), in units of the per-point bound.
            const double bound = scorer.cost_bound();
            double reference = have_best ? s * best.cost / (bound * double(n)) : std::numeric_limits<double>::infinity();
            for (auto& cand : batch) {
                const double c = statistic(scorer, cand.model, buf);
                if (c > reference + delta) {
                    cand.rejected = cand.bailed = true;
                    continue;
                }
                if constexpr (BatchReference) reference = std::min(reference, c + delta);
            }
        }
    }

private:
    /// h's statistic on the subset: its inliers, or its cost in units of the
    /// per-point bound, so each point adds a value in [0, 1] either way.
    double statistic(const Scorer& scorer, const Model& h, float* buf) const {
        constexpr Index block = kConsensusBlock;
        const auto sv = subset_.view();
        double inside = 0.0;
        const double bound = kStatistic == BailOutStatistic::InlierCount ? 1.0 : cost_bound(scorer);
        for (Index begin = 0; begin < sv.size(); begin += block) {
            const Index count = std::min(block, sv.size() - begin);
            typename Scorer::Accumulator acc{};
            if constexpr (has_fused_scoring<Scorer, Model, CloudView>::value) {
                scorer.accumulate_model(acc, h, sv, begin, count, 0, Score{});
            } else {
                h.residuals(sv, begin, count, buf);
                scorer.accumulate(acc, buf, count, 0, Score{});
            }
            if constexpr (kStatistic == BailOutStatistic::InlierCount)
                inside += double(acc.inliers);
            else
                inside += acc.cost / bound;
        }
        return inside;
    }

    static double cost_bound(const Scorer& scorer) {
        if constexpr (kStatistic == BailOutStatistic::BoundedCost) return scorer.cost_bound();
        else return 1.0;
    }

    PointCloud subset_;
    double margin_ = 0.0;  ///< the test's delta
    bool active_ = false;
};

/// Wald's SPRT over a subset of its own.
template <class Model>
class SprtSubset {
public:
    /// Draws `options.subset` points; `band` is the inlier distance the test counts.
    template <class View>
    void prepare(const View& view, std::uint64_t seed, const SprtVerification& options, float band) {
        if (options.subset == 0) return;
        subset_ = draw_subset(view, options.subset, Random(seed ^ kSprtSeedMix, kSprtStream));
        band_ = band;
        state_.start(options);
        active_ = true;
    }

    bool active() const noexcept { return active_; }
    SprtState& state() noexcept { return state_; }

    /// Runs the test on the batch's live hypotheses. Residuals come 64 subset
    /// points at a time, so a rejection after a few dozen points costs a few
    /// dozen residuals. Returns whether the test was redesigned (its decision
    /// threshold moved), after which the required iterations change.
    template <class Batch>
    bool judge(Batch& batch, float* buf, Statistics& stats) {
        constexpr Index kChunk = 64;
        const auto sv = subset_.view();
        bool redesigned = false;
        for (auto& cand : batch) {
            if (cand.rejected) continue;
            state_.count_hypothesis();
            if (!state_.active()) continue;
            double log_lambda = 0.0;
            SprtOutcome total;
            for (Index begin = 0; begin < sv.size(); begin += kChunk) {
                const Index count = std::min(kChunk, sv.size() - begin);
                cand.model.residuals(sv, begin, count, buf);
                const auto o = sprt_walk(state_, buf, std::size_t(count), band_, log_lambda);
                total.checked += o.checked;
                total.consistent += o.consistent;
                if (o.rejected) {
                    total.rejected = true;
                    break;
                }
            }
            if (total.rejected) {
                cand.rejected = cand.bailed = true;
                ++stats.sprt_rejections;
                const double before = state_.threshold();
                state_.rejected(total.consistent, total.checked);
                if (state_.threshold() != before) redesigned = true;
            }
        }
        return redesigned;
    }

private:
    PointCloud subset_;
    float band_ = 0.f;
    bool active_ = false;
    SprtState state_;
};

}  // namespace shapesac::detail
