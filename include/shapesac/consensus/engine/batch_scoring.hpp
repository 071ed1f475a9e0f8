// shapesac/consensus/engine/batch_scoring.hpp — scoring hypotheses over the cloud.
//
// One hypothesis is scored block by block (SampleConsensus::kBlock points),
// stopping as soon as it cannot beat the best (the scorer says when). A batch
// of hypotheses can instead be scored block-major: every block of points
// against all live hypotheses while it is in L1, so a cloud larger than the
// cache is streamed once per batch instead of once per hypothesis. Early exits
// then use the best known at the batch start, as the threaded path does, so
// the result is the same either way; only the statistics count fewer exits.
// With threads, each worker takes a contiguous share of the batch, or, for an
// exactly merging scorer, of the cloud; per-hypothesis scores do not change.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>
#include <shapesac/core/task_pool.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace shapesac::detail {

/// Points scored per block: small enough for L1, large enough to vectorise;
/// a multiple of 64, so a block's inlier marks are whole 64-bit words.
inline constexpr Index kConsensusBlock = 2048;

/// One hypothesis of a batch, in sample order.
template <class Model>
struct Candidate {
    Model model;
    std::size_t iteration = 0;
    Score score{};
    bool bailed = false;    ///< stopped early or refused before scoring: not the best
    bool skipped = false;   ///< not scored: the deadline had passed (threaded path)
    bool rejected = false;  ///< refused by the bail-out test or SPRT: never scored, counts as an early exit
};

/// The cloud and the scorer of one fit, with the scoring passes over them.
template <class Model, class View, class Scorer>
class BatchScorer {
public:
    using Accumulator = typename Scorer::Accumulator;
    /// Block-major scoring works for every scorer that streams (not MLESAC or LMedS).
    static constexpr bool kBlockMajor = !Scorer::kNeedsAllResiduals;
    static constexpr bool kFused = has_fused_scoring<Scorer, Model, View>::value;
    static constexpr bool kFused4 = kFused && has_fused_scoring4<Scorer, Model, View>::value;

    BatchScorer(const View& view, const Scorer& scorer) : view_(view), scorer_(scorer) {}

    /// Scores one hypothesis block by block; stops once it cannot beat `best`.
    /// `buffer` holds a block (all n residuals for kNeedsAllResiduals scorers).
    Score score(const Model& h, const Score& best, float* buffer, bool& bailed) const {
        Accumulator acc{};
        const Index n = view_.size();
        bailed = false;
        for (Index begin = 0; begin < n; begin += block_) {
            const Index count = std::min(block_, n - begin);
            bool more;
            if constexpr (kFused) {
                more = scorer_.accumulate_model(acc, h, view_, begin, count, std::size_t(n - begin - count), best);
            } else {
                float* out = Scorer::kNeedsAllResiduals ? buffer + begin : buffer;
                h.residuals(view_, begin, count, out);
                more = scorer_.accumulate(acc, out, count, std::size_t(n - begin - count), best);
            }
            if (!more) {
                bailed = true;
                return Score{};
            }
        }
        return scorer_.finish(acc, buffer, n);
    }

    /// The whole batch on this thread, block-major, against `best`.
    template <class Batch>
    void block_major(Batch& batch, const Score& best, float* buf) {
        accumulators_.assign(batch.size(), Accumulator{});
        range_block_major(batch, 0, batch.size(), best, buf);
    }

    /// The batch split into one contiguous share per worker, each scored
    /// block-major against the best known at the batch start.
    template <class Batch>
    void block_major_parallel(Batch& batch, TaskPool& pool, std::vector<std::vector<float>>& buffers, const Score& start_best) {
        accumulators_.assign(batch.size(), Accumulator{});
        const std::size_t shares = std::min(buffers.size(), batch.size());
        pool.parallel_for(shares, [&](std::size_t c, unsigned worker) {
            range_block_major(batch, batch.size() * c / shares, batch.size() * (c + 1) / shares, start_best, buffers[worker].data());
        });
    }

    /// With threads and an exactly merging scorer: every worker scores all
    /// live hypotheses of the batch on its own contiguous share of the blocks,
    /// without early exits (the shares' counts are only known at the end).
    /// A hypothesis that does not beat the best known at the batch start is
    /// marked as an early exit, exactly as the serial loop would have stopped
    /// it, so statistics agree too.
    template <class Batch>
    void split_cloud(Batch& batch, TaskPool& pool, std::vector<std::vector<float>>& buffers, const Score& start_best) {
        const Index n = view_.size();
        const std::size_t blocks = (std::size_t(n) + block_ - 1) / block_;
        const std::size_t shares = std::min<std::size_t>(pool.size(), blocks);
        const std::size_t h = batch.size();
        accumulators_.assign(shares * h, Accumulator{});
        pool.parallel_for(shares, [&](std::size_t c, unsigned worker) {
            const std::size_t b0 = blocks * c / shares, b1 = blocks * (c + 1) / shares;
            auto* acc = accumulators_.data() + c * h;
            for (std::size_t b = b0; b < b1; ++b) {
                const Index begin = Index(b) * block_, count = std::min(block_, n - begin);
                for (std::size_t k = 0; k < h; ++k) {
                    if (batch[k].rejected) continue;
                    if constexpr (kFused) {
                        scorer_.accumulate_model(acc[k], batch[k].model, view_, begin, count, 0, Score{});
                    } else {
                        float* buf = buffers[worker].data();
                        batch[k].model.residuals(view_, begin, count, buf);
                        scorer_.accumulate(acc[k], buf, count, 0, Score{});
                    }
                }
            }
        });
        for (std::size_t k = 0; k < h; ++k) {
            if (batch[k].rejected) continue;
            Accumulator total{};
            for (std::size_t c = 0; c < shares; ++c) Scorer::merge(total, accumulators_[c * h + k]);
            const Score sc = scorer_.finish(total, nullptr, n);
            batch[k].bailed = !sc.better_than(start_best);
            batch[k].score = batch[k].bailed ? Score{} : sc;
        }
    }

private:
    /// Hypotheses [lo, hi) of the batch, every block of points against all of
    /// them while it is in L1; `buf` is this worker's residual block.
    template <class Batch>
    void range_block_major(Batch& batch, std::size_t lo, std::size_t hi, const Score& start_best, float* buf) {
        const Index n = view_.size();
        std::size_t alive = 0;
        for (std::size_t k = lo; k < hi; ++k) {
            batch[k].bailed = batch[k].rejected;
            alive += batch[k].rejected ? 0 : 1;
        }
        for (Index begin = 0; begin < n && alive > 0; begin += block_) {
            const Index count = std::min(block_, n - begin);
            const std::size_t remaining = std::size_t(n - begin - count);
            if constexpr (kFused4) {
                alive -= block_fused4(batch, lo, hi, begin, count, remaining, start_best);
                continue;
            }
            for (std::size_t k = lo; k < hi; ++k) {
                if (batch[k].bailed) continue;
                bool more = true;
                if constexpr (kFused) {
                    more = scorer_.accumulate_model(accumulators_[k], batch[k].model, view_, begin, count, remaining, start_best);
                } else if constexpr (kBlockMajor) {
                    batch[k].model.residuals(view_, begin, count, buf);
                    more = scorer_.accumulate(accumulators_[k], buf, count, remaining, start_best);
                }
                if (!more) {
                    batch[k].bailed = true;
                    --alive;
                }
            }
        }
        for (std::size_t k = lo; k < hi; ++k) batch[k].score = batch[k].bailed ? Score{} : scorer_.finish(accumulators_[k], nullptr, n);
    }

    /// One block against the live hypotheses of [lo, hi), four per pass over
    /// the points (the model's count_within4), the last few one by one. Each
    /// hypothesis gets the count and the early exit it gets scored alone.
    /// Returns how many stopped.
    template <class Batch>
    std::size_t block_fused4(Batch& batch, std::size_t lo, std::size_t hi, Index begin, Index count, std::size_t remaining,
                             const Score& best) {
        std::size_t stopped = 0, group[4], g = 0;
        for (std::size_t k = lo; k < hi; ++k) {
            if (batch[k].bailed) continue;
            group[g++] = k;
            if (g < 4) continue;
            Accumulator* acc[4];
            const Model* h[4];
            bool more[4];
            for (std::size_t q = 0; q < 4; ++q) {
                acc[q] = &accumulators_[group[q]];
                h[q] = &batch[group[q]].model;
            }
            scorer_.accumulate_models4(acc, h, view_, begin, count, remaining, best, more);
            for (std::size_t q = 0; q < 4; ++q)
                if (!more[q]) {
                    batch[group[q]].bailed = true;
                    ++stopped;
                }
            g = 0;
        }
        for (std::size_t q = 0; q < g; ++q) {
            const std::size_t k = group[q];
            if (!scorer_.accumulate_model(accumulators_[k], batch[k].model, view_, begin, count, remaining, best)) {
                batch[k].bailed = true;
                ++stopped;
            }
        }
        return stopped;
    }

    const View& view_;
    const Scorer& scorer_;
    static constexpr Index block_ = kConsensusBlock;
    std::vector<Accumulator> accumulators_;
};

}  // namespace shapesac::detail
