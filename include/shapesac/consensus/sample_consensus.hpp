// shapesac/consensus/sample_consensus.hpp — one loop, five policy slots.
//
//   SampleConsensus<Model, Sampler, Scorer, Stopping, Refiner>
//
// The loop (Fischler & Bolles 1981, with the refinements named per policy):
//   draw a minimal sample (Sampler) -> sample constraints -> minimal solver
//   -> hypothesis constraints -> score over the cloud in blocks, stopping as
//   soon as the hypothesis cannot beat the best (Scorer) -> on a new best:
//   inliers, consensus constraints, local optimisation (Refiner), a new
//   required iteration count (Stopping) -> final refit, checked again.
//
// Determinism: samples are drawn serially from one seeded generator in
// batches; with several threads the batch's hypotheses are scored in parallel
// against the best known at the batch start and reduced in sample order. A
// hypothesis that stops early cannot have been the winner either way, so the
// result is the same for every thread count (and equals the serial loop).
// No allocation per hypothesis: residual buffers live for the whole call.
#pragma once

#include <shapesac/consensus/inlier_count.hpp>
#include <shapesac/consensus/options.hpp>
#include <shapesac/consensus/refiners.hpp>
#include <shapesac/consensus/score.hpp>
#include <shapesac/consensus/stopping.hpp>
#include <shapesac/consensus/uniform_sampler.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/task_pool.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

template <class Model, class Sampler = UniformSampler, class Scorer = InlierCount, class Stopping = AdaptiveStopping,
          class Refiner = LeastSquares>
class SampleConsensus {
public:
    using ModelType = Model;
    using SamplerType = Sampler;
    using ScorerType = Scorer;
    using StoppingType = Stopping;
    using RefinerType = Refiner;

    /// Points scored per block: small enough for L1, large enough to vectorise.
    static constexpr Index kBlock = 2048;
    explicit SampleConsensus(ConsensusOptions options = {}, Sampler sampler = {}, Scorer scorer = {}, Stopping stopping = {},
                             Refiner refiner = {})
        : options_(options), sampler_(std::move(sampler)), scorer_(std::move(scorer)), stopping_(std::move(stopping)),
          refiner_(std::move(refiner)) {}

    ConsensusOptions& options() noexcept { return options_; }
    const ConsensusOptions& options() const noexcept { return options_; }
    Sampler& sampler() noexcept { return sampler_; }
    Scorer& scorer() noexcept { return scorer_; }
    Stopping& stopping() noexcept { return stopping_; }

    /// Fits one model. `seed` fixes every random choice.
    template <class Map, class C = NoConstraint>
    Result<Model> fit(const BasicCloudView<Map>& view, std::uint64_t seed = 0, const C& constraint = C{}) const;

    template <class C = NoConstraint>
    Result<Model> fit(const PointCloud& cloud, std::uint64_t seed = 0, const C& constraint = C{}) const {
        return fit(cloud.view(), seed, constraint);
    }

private:
    ConsensusOptions options_;
    Sampler sampler_;
    Scorer scorer_;
    Stopping stopping_;
    Refiner refiner_;
};

namespace detail {

/// Hypotheses drawn ahead per batch (fixed, so results never depend on threads).
inline constexpr std::size_t kConsensusBatch = 16;

/// Optional fused hook: scorer.accumulate_model(acc, model, view, begin, count, remaining, best).
template <class Scorer, class Model, class View, class = void>
struct has_fused_scoring : std::false_type {};
template <class Scorer, class Model, class View>
struct has_fused_scoring<Scorer, Model, View,
                         std::void_t<decltype(std::declval<const Scorer&>().accumulate_model(
                             std::declval<typename Scorer::Accumulator&>(), std::declval<const Model&>(), std::declval<const View&>(),
                             Index{}, Index{}, std::size_t{}, std::declval<const Score&>()))>> : std::true_type {};

template <class S, class = void>
struct stopping_needs_inliers : std::false_type {};
template <class S>
struct stopping_needs_inliers<S, std::enable_if_t<S::kNeedsInliers>> : std::true_type {};

/// The cloud's bounding-box diagonal (MLESAC's outlier range).
template <class Map>
double bounding_diagonal(const Map& points) {
    if (points.rows() == 0) return 0.0;
    const Eigen::Vector3f lo = points.colwise().minCoeff().transpose(), hi = points.colwise().maxCoeff().transpose();
    return double((hi - lo).norm());
}

/// Everything one fit() call owns; kept out of the class so fit() stays const
/// and thread-safe on a shared estimator.
template <class Model, class View, class Sampler, class Scorer, class Stopping, class Refiner, class C>
class ConsensusRun {
public:
    using Block = Index;
    static constexpr std::size_t m = Model::kSampleSize;

    ConsensusRun(const View& view, const ConsensusOptions& options, const Sampler& sampler, const Scorer& scorer,
                 const Stopping& stopping, const C& constraint, std::uint64_t seed)
        : view_(view), options_(options), sampler_(sampler), scorer_(scorer), stopping_(stopping), constraint_(constraint),
          rng_(seed) {}

    Result<Model> run(Index block) {
        Stopwatch clock;
        Result<Model> result;
        const Index n = view_.size();
        block_ = block;
        if (n < m) {
            result.stop_reason = StopReason::TooFewPoints;
            result.message = "the cloud has " + std::to_string(n) + " points; a minimal sample needs " + std::to_string(m);
            result.elapsed_ms = clock.elapsed_ms();
            return result;
        }
        ScoringContext ctx{n, m, options_.threshold, 0.0};
        if constexpr (Scorer::kNeedsAllResiduals) ctx.bounding_diagonal = bounding_diagonal(view_.points());
        scorer_.prepare(ctx);
        sampler_state_ = sampler_.start(n, m);

        const unsigned threads = std::max(1u, options_.threads);
        const std::size_t buffer = Scorer::kNeedsAllResiduals ? std::size_t(n) : std::size_t(std::min(block_, n));
        buffers_.assign(threads, std::vector<float>(buffer));
        std::unique_ptr<TaskPool> pool;
        if (threads > 1) pool = std::make_unique<TaskPool>(threads);

        struct Candidate {
            Model model;
            std::size_t iteration;
            Score score;
            bool bailed;
            bool skipped;  // not scored: the deadline had passed (threaded path)
        };
        std::vector<Candidate> batch;
        batch.reserve(kConsensusBatch * Model::kMaxSolutions);
        std::array<Index, m> sample{};
        std::array<Model, Model::kMaxSolutions> solutions{};

        const auto deadline_passed = [&] { return options_.time_budget_ms && clock.elapsed_ms() >= *options_.time_budget_ms; };
        std::size_t t = 0;
        bool stop = false;
        StopReason reason = StopReason::MaxIterations;
        while (!stop) {
            if (t >= required_) {
                reason = StopReason::Converged;
                break;
            }
            if (t >= options_.max_iterations) {
                reason = StopReason::MaxIterations;
                break;
            }
            if (deadline_passed()) {
                reason = StopReason::Deadline;
                break;
            }
            // 1. Draw a batch of hypotheses serially (deterministic).
            batch.clear();
            const std::size_t end = std::min({t + kConsensusBatch, options_.max_iterations, required_});
            for (std::size_t it = t; it < end; ++it) {
                sampler_.draw(sampler_state_, rng_, it, sample.data());
                ++stats_.samples_drawn;
                if (!check_sample(constraint_, view_, sample.data(), m)) {
                    ++stats_.degenerate_samples;
                    continue;
                }
                const std::size_t k = Model::solve(view_, sample.data(), solutions.data());
                if (k == 0) {
                    ++stats_.degenerate_samples;
                    continue;
                }
                for (std::size_t s = 0; s < k; ++s) {
                    if (!check_hypothesis(constraint_, solutions[s])) {
                        ++stats_.rejected_hypotheses;
                        continue;
                    }
                    batch.push_back(Candidate{solutions[s], it, Score{}, false, false});
                }
            }
            const std::size_t batch_end = end;
            // 2. Score, 3. reduce in sample order.
            if (kBlockMajor && !options_.time_budget_ms && batch.size() > 1) {
                // One pass over memory for the whole batch: every block of
                // points is scored against all live hypotheses while it is in
                // L1, so a cloud larger than the cache is streamed once per
                // batch instead of once per hypothesis. Early exits use the best
                // known at the batch start, as the threaded path does, so the
                // result is unchanged. With threads, each worker takes a
                // contiguous share of the batch and streams the cloud for it
                // (per-hypothesis scores are the same, so is the result).
                if (pool) score_batch_block_major_parallel(batch, *pool);
                else score_batch_block_major(batch);
                for (auto& cand : batch) {
                    if (cand.iteration >= required_) break;
                    account(cand.bailed);
                    if (cand.score.better_than(best_score_)) consider(cand.model, cand.score, cand.iteration);
                }
            } else if (!pool) {
                for (auto& cand : batch) {
                    if (cand.iteration >= required_) break;
                    if (deadline_passed()) {
                        t = cand.iteration;
                        reason = StopReason::Deadline;
                        stop = true;
                        break;
                    }
                    cand.score = score(cand.model, best_score_, buffers_[0].data(), cand.bailed);
                    account(cand.bailed);
                    if (cand.score.better_than(best_score_)) consider(cand.model, cand.score, cand.iteration);
                }
            } else {
                const Score start_best = best_score_;
                // With a budget every worker reads the clock before each
                // hypothesis, so a batch ends within one hypothesis of it too.
                const bool budget = options_.time_budget_ms.has_value();
                pool->parallel_for(batch.size(), [&](std::size_t i, unsigned worker) {
                    if (budget && deadline_passed()) {
                        batch[i].skipped = true;
                        return;
                    }
                    batch[i].score = score(batch[i].model, start_best, buffers_[worker].data(), batch[i].bailed);
                });
                for (auto& cand : batch) {
                    if (cand.iteration >= required_) break;
                    if (cand.skipped) {  // the first unscored hypothesis in sample order ends the loop
                        t = cand.iteration;
                        reason = StopReason::Deadline;
                        stop = true;
                        break;
                    }
                    account(cand.bailed);
                    if (cand.score.better_than(best_score_)) consider(cand.model, cand.score, cand.iteration);
                }
            }
            if (!stop) t = std::min(batch_end, required_);
        }
        iterations_ = std::min(t, options_.max_iterations);

        if (best_) {
            finalize();
            result.model = *best_;
            result.inliers = std::move(best_inliers_);
            result.score = best_score_.cost;
            result.stop_reason = reason;
        } else {
            result.stop_reason = reason == StopReason::Deadline ? StopReason::Deadline : StopReason::NoValidModel;
            result.message = "no model found in " + std::to_string(iterations_) + " hypotheses: " +
                             std::to_string(stats_.degenerate_samples) + " degenerate samples, " +
                             std::to_string(stats_.rejected_hypotheses) + " rejected before scoring, " +
                             std::to_string(stats_.rejected_consensus) + " refused after scoring";
            if (reason == StopReason::Deadline) result.message = "deadline reached before any model was accepted; " + result.message;
        }
        result.iterations = iterations_;
        result.statistics = stats_;
        result.elapsed_ms = clock.elapsed_ms();
        return result;
    }

private:
    /// Block-major scoring works for every scorer that streams (not MLESAC or LMedS).
    static constexpr bool kBlockMajor = !Scorer::kNeedsAllResiduals;

    template <class Batch>
    void score_batch_block_major(Batch& batch) {
        accumulators_.assign(batch.size(), typename Scorer::Accumulator{});
        score_range_block_major(batch, 0, batch.size(), best_score_, buffers_[0].data());
    }

    /// The batch split into one contiguous share per worker, each scored
    /// block-major against the best known at the batch start.
    template <class Batch>
    void score_batch_block_major_parallel(Batch& batch, TaskPool& pool) {
        accumulators_.assign(batch.size(), typename Scorer::Accumulator{});
        const Score start_best = best_score_;
        const std::size_t shares = std::min(buffers_.size(), batch.size());
        pool.parallel_for(shares, [&](std::size_t c, unsigned worker) {
            score_range_block_major(batch, batch.size() * c / shares, batch.size() * (c + 1) / shares, start_best,
                                    buffers_[worker].data());
        });
    }

    /// Hypotheses [lo, hi) of the batch, every block of points against all of
    /// them while it is in L1; `buf` is this worker's residual block.
    template <class Batch>
    void score_range_block_major(Batch& batch, std::size_t lo, std::size_t hi, const Score& start_best, float* buf) {
        const Index n = view_.size();
        for (std::size_t k = lo; k < hi; ++k) batch[k].bailed = false;
        std::size_t alive = hi - lo;
        for (Index begin = 0; begin < n && alive > 0; begin += block_) {
            const Index count = std::min(block_, n - begin);
            const std::size_t remaining = std::size_t(n - begin - count);
            for (std::size_t k = lo; k < hi; ++k) {
                if (batch[k].bailed) continue;
                bool more = true;
                if constexpr (has_fused_scoring<Scorer, Model, View>::value) {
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
        for (std::size_t k = lo; k < hi; ++k)
            batch[k].score = batch[k].bailed ? Score{} : scorer_.finish(accumulators_[k], nullptr, n);
    }

    void account(bool bailed) {
        ++stats_.scored_hypotheses;
        if (bailed) ++stats_.early_exits;
    }

    /// Scores one hypothesis block by block; stops once it cannot beat `best`.
    Score score(const Model& h, const Score& best, float* buffer, bool& bailed) const {
        typename Scorer::Accumulator acc{};
        const Index n = view_.size();
        bailed = false;
        for (Index begin = 0; begin < n; begin += block_) {
            const Index count = std::min(block_, n - begin);
            bool more;
            if constexpr (has_fused_scoring<Scorer, Model, View>::value) {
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

    Score full_score(const Model& h) {
        bool bailed = false;
        return score(h, Score{}, buffers_[0].data(), bailed);
    }

    /// Indices with residual below `threshold`, ascending. Branch-free
    /// compaction into a block-sized slack at the end of `out`. `expected`
    /// (the score's inlier count, when known) sizes `out` once: growing it by
    /// doubling would hold the old and the new array at once, up to three
    /// times the list, which on a 10M-point cloud is most of the fit's memory.
    void collect(const Model& h, double threshold, std::vector<Index>& out, std::size_t expected = 0) {
        const Index n = view_.size();
        float* buf = buffers_[0].data();
        const float t = float(threshold);
        std::size_t k = 0;
        if (expected > 0 && out.size() < expected + std::size_t(block_))
            out.resize(std::min<std::size_t>(expected + std::size_t(block_), std::size_t(n)));
        for (Index begin = 0; begin < n; begin += block_) {
            const Index count = std::min(block_, n - begin);
            h.residuals(view_, begin, count, buf);
            if (out.size() < k + count) out.resize(std::max<std::size_t>(k + count, std::min<std::size_t>(2 * out.size() + count, n)));
            Index* dst = out.data() + k;
            std::size_t m = 0;
            for (Index i = 0; i < count; ++i) {
                dst[m] = begin + i;
                m += buf[i] < t ? 1 : 0;
            }
            k += m;
        }
        out.resize(k);
    }

    /// Whether a new best needs its inlier list at once (for a consensus
    /// constraint, local optimisation or PROSAC's stopping rule); plain RANSAC
    /// collects inliers only once, for the final model.
    static constexpr bool kInliersOnNewBest =
        !std::is_same_v<C, NoConstraint> || Refiner::kLocalIterations > 0 || stopping_needs_inliers<Stopping>::value;

    /// A hypothesis that beat the best: constraints on its consensus, LO, stopping.
    void consider(const Model& h, const Score& s, std::size_t iteration) {
        if constexpr (!kInliersOnNewBest) {
            best_ = h;
            best_score_ = s;
            inliers_stale_ = true;
            update_required(iteration);
            return;
        }
        collect(h, s.inlier_threshold, candidate_inliers_, s.inliers);
        if (!accepts(constraint_, h, Consensus<View>{view_, candidate_inliers_})) {
            ++stats_.rejected_consensus;
            return;
        }
        Model model = h;
        Score model_score = s;
        // LO-RANSAC with a shrinking band (Lebeda, Matas & Chum 2012): the
        // first refits take inliers within 3 t, then 2 t, then t, so a
        // hypothesis tilted by sample noise is pulled onto the whole surface
        // instead of onto the strip its own band happens to cut.
        for (std::size_t i = 0; i < Refiner::kLocalIterations; ++i) {
            const double widen = i + 1 < Refiner::kLocalIterations ? std::max(1.0, 3.0 - double(i)) : 1.0;
            if (widen > 1.0) collect(model, model_score.inlier_threshold * widen, scratch_inliers_);
            auto refined = Model::refit(view_, widen > 1.0 ? scratch_inliers_ : candidate_inliers_, model);
            ++stats_.refits;
            // A wide band that does not help is not the end: the narrower ones come next.
            const bool last_chance = widen <= 1.0;
            if (!refined || !check_hypothesis(constraint_, *refined)) {
                if (last_chance) break;
                continue;
            }
            const Score rs = full_score(*refined);
            if (!rs.better_than(model_score)) {
                if (last_chance) break;
                continue;
            }
            collect(*refined, rs.inlier_threshold, scratch_inliers_);
            if (!accepts(constraint_, *refined, Consensus<View>{view_, scratch_inliers_})) {
                if (last_chance) break;
                continue;
            }
            model = *refined;
            model_score = rs;
            std::swap(candidate_inliers_, scratch_inliers_);
        }
        best_ = model;
        best_score_ = model_score;
        std::swap(best_inliers_, candidate_inliers_);
        inliers_stale_ = false;
        update_required(iteration);
    }

    void update_required(std::size_t iteration) {
        StoppingContext<typename Sampler::State> ctx;
        ctx.points = view_.size();
        ctx.sample_size = m;
        ctx.confidence = options_.confidence;
        ctx.iteration = iteration + 1;
        ctx.best_inliers = best_score_.support;
        ctx.inliers = &best_inliers_;
        ctx.sampler = &sampler_state_;
        required_ = std::max<std::size_t>(stopping_.required(ctx), 1);
    }

    /// The final non-minimal refit; kept only if every constraint still holds.
    void finalize() {
        if (inliers_stale_) collect(*best_, best_score_.inlier_threshold, best_inliers_, best_score_.inliers);
        inliers_stale_ = false;
        if constexpr (Refiner::kFinalRefit) {
            auto refined = Model::refit(view_, best_inliers_, *best_);
            ++stats_.refits;
            if (refined && check_hypothesis(constraint_, *refined)) {
                const Score rs = full_score(*refined);
                // The refit's list replaces the old one: free the old one first
                // so that the two never coexist (peak memory of a large fit),
                // and collect it again in the rare case the refit is refused.
                std::vector<Index>().swap(best_inliers_);
                collect(*refined, rs.inlier_threshold, scratch_inliers_, rs.inliers);
                if (!scratch_inliers_.empty() && accepts(constraint_, *refined, Consensus<View>{view_, scratch_inliers_})) {
                    best_ = *refined;
                    best_score_ = rs;
                    std::swap(best_inliers_, scratch_inliers_);
                } else {
                    collect(*best_, best_score_.inlier_threshold, best_inliers_, best_score_.inliers);
                }
            }
        }
    }

    const View& view_;
    const ConsensusOptions& options_;
    const Sampler& sampler_;
    Scorer scorer_;
    const Stopping& stopping_;
    const C& constraint_;
    Random rng_;
    Index block_ = 2048;
    typename Sampler::State sampler_state_;
    std::vector<std::vector<float>> buffers_;
    std::optional<Model> best_;
    Score best_score_;
    std::vector<Index> best_inliers_, candidate_inliers_, scratch_inliers_;
    std::size_t required_ = std::numeric_limits<std::size_t>::max();
    std::size_t iterations_ = 0;
    bool inliers_stale_ = false;
    std::vector<typename Scorer::Accumulator> accumulators_;
    Statistics stats_;
};

}  // namespace detail

template <class Model, class Sampler, class Scorer, class Stopping, class Refiner>
template <class Map, class C>
Result<Model> SampleConsensus<Model, Sampler, Scorer, Stopping, Refiner>::fit(const BasicCloudView<Map>& view, std::uint64_t seed,
                                                                              const C& constraint) const {
    options_.validate();
    if constexpr (Model::kNeedsNormals) {
        if (!view.has_normals()) detail::throw_invalid("this model needs normals; the cloud has none (estimate them with shapesac/spatial)");
    }
    if (!view.known_finite()) {
        const auto [bad, first] = count_non_finite(view.points());
        if (bad)
            detail::throw_invalid("points contain " + std::to_string(bad) + " non-finite rows (first at index " + std::to_string(first) +
                                  "); build a PointCloud from them, which drops such rows");
    }
    using View = BasicCloudView<Map>;
    detail::ConsensusRun<Model, View, Sampler, Scorer, Stopping, Refiner, C> run(view, options_, sampler_, scorer_, stopping_,
                                                                                   constraint, seed);
    return run.run(kBlock);
}

}  // namespace shapesac
