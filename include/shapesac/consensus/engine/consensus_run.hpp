// shapesac/consensus/engine/consensus_run.hpp — one fit() call of the engine.
//
// The loop (Fischler & Bolles 1981, with the refinements named per policy):
// draw a batch of minimal samples serially (Sampler), solve and check them
// against the constraint's sample and hypothesis stages, reject early on a
// subset (Verification: the bail-out test or SPRT), score over the cloud
// (Scorer, engine/batch_scoring.hpp), reduce in sample order: on a new best
// its consensus constraint, local optimisation (Refiner) and a new required
// iteration count (Stopping). At the end the final refit, checked again.
// Everything one call owns lives here, so fit() stays const and thread-safe
// on a shared estimator; no allocation per hypothesis.
#pragma once

#include <shapesac/consensus/engine/batch_scoring.hpp>
#include <shapesac/consensus/engine/block_passes.hpp>
#include <shapesac/consensus/engine/subset_tests.hpp>
#include <shapesac/consensus/options.hpp>
#include <shapesac/consensus/refinement/contract.hpp>
#include <shapesac/consensus/samplers/contract.hpp>
#include <shapesac/consensus/scoring/contract.hpp>
#include <shapesac/consensus/stopping/contract.hpp>
#include <shapesac/consensus/verification/contract.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/task_pool.hpp>
#include <shapesac/models/contract.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::detail {

/// Hypotheses drawn ahead per batch (fixed, so results never depend on threads).
inline constexpr std::size_t kConsensusBatch = 16;

/// One thread scores a batch block-major (every block against all of the
/// batch's hypotheses) only on clouds of at least this many points, the
/// size from which the bail-out subset pays too. A smaller cloud stays in
/// L2 between hypotheses, so streaming it once per batch saves nothing,
/// while scoring one hypothesis at a time lets each exit early against the
/// best found so far in the batch, not only the best at its start. The
/// result is the same either way; the statistics count more early exits.
inline constexpr std::size_t kBlockMajorMinPoints = BailOutTest::kSubset * BailOutTest::kMinCloudFactor;

/// LO-RANSAC's first reselection takes the inliers within this many
/// thresholds, the next ones one threshold less each, down to the threshold
/// itself (the shrinking band of Lebeda, Matas & Chum 2012, whose inner
/// iterated least squares starts from a multiple of the threshold): wide
/// enough to pull a hypothesis tilted by sample noise onto the whole surface.
inline constexpr double kLocalBandWidening = 3.0;

/// The cloud's bounding-box diagonal (MLESAC's outlier range).
template <class Map>
double bounding_diagonal(const Map& points) {
    if (points.rows() == 0) return 0.0;
    const Eigen::Vector3f lo = points.colwise().minCoeff().transpose(), hi = points.colwise().maxCoeff().transpose();
    return double((hi - lo).norm());
}

template <class Model, class View, class Sampler, class Scorer, class Stopping, class Refiner, class C, class Verification>
class ConsensusRun {
public:
    static constexpr std::size_t m = Model::kSampleSize;

    ConsensusRun(const View& view, const ConsensusOptions& options, const Sampler& sampler, const Scorer& scorer,
                 const Stopping& stopping, const C& constraint, std::uint64_t seed, std::shared_ptr<TaskPool> pool, const Refiner& refiner,
                 const Verification& verification)
        : view_(view), options_(options), sampler_(sampler), scorer_(scorer), stopping_(stopping), constraint_(constraint),
          rng_(seed), seed_(seed), pool_(pool && pool->size() > 1 ? std::move(pool) : nullptr),
          grid_(view.size(), kConsensusBlock, pool_.get()), batch_scorer_(view, scorer_), refiner_(refiner), verification_(verification) {}

    Result<Model> run() {
        Stopwatch clock;
        if (view_.size() < Index(m)) return too_few_points(clock);
        start();
        const StopReason reason = search(clock);
        return outcome(reason, clock);
    }

private:
    using Hypothesis = Candidate<Model>;

    static constexpr bool kBlockMajor = BatchScorer<Model, View, Scorer>::kBlockMajor;
    /// The bail-out test needs a statistic that is a sum of bounded per-point
    /// terms (the scorer declares it: scoring/contract.hpp).
    static constexpr bool kBailOut = Verification::kMayBailOut && bail_out_statistic_v<Scorer> != BailOutStatistic::None;
    /// SPRT (sprt_verification.hpp) works with every scorer: it only asks whether a point is within the band.
    static constexpr bool kSprt = Verification::kMaySprt;
    static constexpr bool kRefineHook = refiner_refines<Refiner, Model, View>::value;
    static constexpr bool kLocalRefineHook = refiner_refines_locally<Refiner, Model, View>::value;
    /// Whether the constraint can refuse a hypothesis after it is scored. One
    /// with sample and hypothesis stages only (a radius range, an axis angle)
    /// has judged every scored hypothesis already: the batch draw checks each
    /// solution before it is scored. (A conjunction or disjunction has a
    /// consensus stage when a branch has one; a negation always has one.)
    static constexpr bool kConsensusStage = has_consensus_stage<C, Model, View>::value;
    /// Whether an earlier hypothesis of a batch may stand in for the best: only
    /// when a new best is never refused afterwards (no consensus stage).
    static constexpr bool kBatchReference = !kConsensusStage;
    /// Threads split the cloud (not the batch) when counts add exactly.
    static constexpr bool kSplitCloud = kBlockMajor && scorer_merges_exactly<Scorer>::value;
    static constexpr bool kMomentRefit = has_moment_refit<Model, View>::value && Refiner::kFinalRefit;
    /// Whether a new best needs its inlier list at once (for a consensus
    /// stage, local optimisation or PROSAC's stopping rule); plain RANSAC and
    /// MSAC, also under hypothesis-stage constraints, collect inliers only
    /// once, for the final model (a pass over the cloud saved per new best).
    static constexpr bool kInliersOnNewBest = kConsensusStage || Refiner::kLocalIterations > 0 || stopping_needs_inliers<Stopping>::value;

    // --- the loop -------------------------------------------------------

    Result<Model> too_few_points(const Stopwatch& clock) const {
        Result<Model> result;
        result.stop_reason = StopReason::TooFewPoints;
        result.message = "the cloud has " + std::to_string(view_.size()) + " points; a minimal sample needs " + std::to_string(m);
        result.elapsed_ms = clock.elapsed_ms();
        return result;
    }

    /// Once per fit: the scorer and the sampler learn the cloud, buffers, the subsets.
    void start() {
        const Index n = view_.size();
        ScoringContext ctx{std::size_t(n), m, options_.threshold, 0.0};
        if constexpr (Scorer::kNeedsAllResiduals) ctx.bounding_diagonal = bounding_diagonal(view_.points());
        scorer_.prepare(ctx);
        if constexpr (sampler_reads_view<Sampler, View>::value) sampler_state_ = sampler_.start(view_, m);
        else sampler_state_ = sampler_.start(n, m);
        // The workers start spinning now; their wake-up overlaps the serial
        // start (buffers, the bail-out subset, the first batch's samples).
        if (pool_) pool_->prepare();
        const unsigned threads = pool_ ? pool_->size() : 1u;
        const std::size_t buffer = Scorer::kNeedsAllResiduals ? std::size_t(n) : std::size_t(std::min(block_, n));
        buffers_.assign(threads, std::vector<float>(buffer));
        if constexpr (kBailOut) {
            if (verification_.kind() == VerificationKind::BailOut) bail_out_.prepare(view_, seed_);
        }
        if constexpr (kSprt) {
            if (verification_.kind() == VerificationKind::Sprt) {
                float band = float(options_.threshold);
                if constexpr (scorer_has_band<Scorer>::value) band = float(scorer_.band());
                sprt_.prepare(view_, seed_, verification_.sprt(), band);
            }
        }
    }

    /// Batches of hypotheses until the stopping rule, the cap or the deadline.
    StopReason search(const Stopwatch& clock) {
        std::vector<Hypothesis> batch;
        batch.reserve(kConsensusBatch * Model::kMaxSolutions);
        const auto deadline_passed = [&] { return options_.time_budget_ms && clock.elapsed_ms() >= *options_.time_budget_ms; };
        std::size_t t = 0;
        StopReason reason = StopReason::MaxIterations;
        for (;;) {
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
            const std::size_t end = std::min({t + kConsensusBatch, options_.max_iterations, required_});
            draw_batch(batch, t, end);
            reject_early(batch);
            if (const auto stopped_at = score_and_reduce(batch, deadline_passed)) {
                t = *stopped_at;
                reason = StopReason::Deadline;
                break;
            }
            t = std::min(end, required_);
        }
        iterations_ = std::min(t, options_.max_iterations);
        return reason;
    }

    /// Samples [t, end) drawn serially (deterministic), solved, and checked by
    /// the constraint's sample and hypothesis stages.
    void draw_batch(std::vector<Hypothesis>& batch, std::size_t t, std::size_t end) {
        batch.clear();
        std::array<Index, m> sample{};
        std::array<Model, Model::kMaxSolutions> solutions{};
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
                batch.push_back(Hypothesis{solutions[s], it});
            }
        }
    }

    /// The verification policy's tests on the subsets, serially in sample order.
    void reject_early(std::vector<Hypothesis>& batch) {
        if constexpr (kBailOut)
            bail_out_.template judge<kBatchReference>(batch, scorer_, best_.has_value(), best_score_, view_.size(), buffers_[0].data());
        if constexpr (kSprt) {
            if (sprt_.active() && sprt_.judge(batch, buffers_[0].data(), stats_) && best_) update_required(last_best_iteration_);
        }
    }

    /// Scores the batch and takes its new bests in sample order. Returns the
    /// iteration at which the deadline stopped it, if it did.
    template <class Deadline>
    std::optional<std::size_t> score_and_reduce(std::vector<Hypothesis>& batch, const Deadline& deadline_passed) {
        TaskPool* pool = pool_.get();
        if (kBlockMajor && !options_.time_budget_ms && batch.size() > 1 && (pool || std::size_t(view_.size()) >= kBlockMajorMinPoints)) {
            score_block_major(batch, pool);
            for (auto& cand : batch) {
                if (cand.iteration >= required_) break;
                take(cand);
            }
            return std::nullopt;
        }
        if (!pool) {
            for (auto& cand : batch) {
                if (cand.iteration >= required_) break;
                if (deadline_passed()) return cand.iteration;
                if (!cand.rejected) cand.score = batch_scorer_.score(cand.model, best_score_, buffers_[0].data(), cand.bailed);
                take(cand);
            }
            return std::nullopt;
        }
        return score_threaded(batch, *pool, deadline_passed);
    }

    /// One pass over memory for the whole batch (engine/batch_scoring.hpp).
    void score_block_major(std::vector<Hypothesis>& batch, TaskPool* pool) {
        if constexpr (kSplitCloud) {
            if (pool) batch_scorer_.split_cloud(batch, *pool, buffers_, best_score_);
            else batch_scorer_.block_major(batch, best_score_, buffers_[0].data());
        } else {
            if (pool) batch_scorer_.block_major_parallel(batch, *pool, buffers_, best_score_);
            else batch_scorer_.block_major(batch, best_score_, buffers_[0].data());
        }
    }

    /// Each hypothesis on a worker, against the best at the batch start. With a
    /// budget every worker reads the clock before each hypothesis, so a batch
    /// ends within one hypothesis of it too.
    template <class Deadline>
    std::optional<std::size_t> score_threaded(std::vector<Hypothesis>& batch, TaskPool& pool, const Deadline& deadline_passed) {
        const Score start_best = best_score_;
        const bool budget = options_.time_budget_ms.has_value();
        pool.parallel_for(batch.size(), [&](std::size_t i, unsigned worker) {
            if (batch[i].rejected) return;
            if (budget && deadline_passed()) {
                batch[i].skipped = true;
                return;
            }
            batch[i].score = batch_scorer_.score(batch[i].model, start_best, buffers_[worker].data(), batch[i].bailed);
        });
        for (auto& cand : batch) {
            if (cand.iteration >= required_) break;
            if (cand.skipped) return cand.iteration;  // the first unscored hypothesis in sample order ends the loop
            take(cand);
        }
        return std::nullopt;
    }

    /// A scored hypothesis counted, and considered when it beats the best.
    void take(const Hypothesis& cand) {
        ++stats_.scored_hypotheses;
        if (cand.bailed) ++stats_.early_exits;
        if (cand.score.better_than(best_score_)) consider(cand.model, cand.score, cand.iteration);
    }

    Result<Model> outcome(StopReason reason, const Stopwatch& clock) {
        Result<Model> result;
        if (best_) {
            finalize();
            result.model = *best_;
            result.inliers = std::move(best_inliers_);
            result.score = best_score_.cost;
            result.sigma = sigma_;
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

    // --- a new best -----------------------------------------------------

    /// A hypothesis that beat the best: constraints on its consensus, LO, stopping.
    void consider(const Model& h, const Score& s, std::size_t iteration) {
        if constexpr (!kInliersOnNewBest) {
            best_ = h;
            best_score_ = s;
            refine_new_best(*best_, best_score_);
            inliers_stale_ = true;
            update_required(iteration);
            return;
        }
        collect(h, s.inlier_threshold, candidate_inliers_);
        if (!accepts(constraint_, h, Consensus<View>{view_, candidate_inliers_})) {
            ++stats_.rejected_consensus;
            return;
        }
        Model model = h;
        Score model_score = s;
        optimise_locally(model, model_score);
        if (refine_new_best(model, model_score)) {
            collect(model, model_score.inlier_threshold, scratch_inliers_);
            if (accepts(constraint_, model, Consensus<View>{view_, scratch_inliers_})) {
                std::swap(candidate_inliers_, scratch_inliers_);
            } else {
                // The refinement's consensus is refused: the unrefined winner stands.
                model = h;
                model_score = s;
                optimise_locally(model, model_score);
            }
        }
        best_ = model;
        best_score_ = model_score;
        std::swap(best_inliers_, candidate_inliers_);
        inliers_stale_ = false;
        update_required(iteration);
    }

    /// LO-RANSAC with a shrinking band (Lebeda, Matas & Chum 2012): the first
    /// refits take inliers within kLocalBandWidening t, then one t less, down
    /// to t, so a hypothesis tilted by sample noise is pulled onto the whole
    /// surface instead of onto the strip its own band happens to cut.
    /// `candidate_inliers_` holds the model's inliers throughout.
    void optimise_locally(Model& model, Score& model_score) {
        for (std::size_t i = 0; i < Refiner::kLocalIterations; ++i) {
            const double widen = i + 1 < Refiner::kLocalIterations ? std::max(1.0, kLocalBandWidening - double(i)) : 1.0;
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
    }

    /// The refiner's local refinement of a new best (its refine_locally hook),
    /// kept when it meets the hypothesis constraints and scores better.
    /// Returns whether `model` changed.
    bool refine_new_best(Model& model, Score& model_score) {
        if constexpr (kLocalRefineHook) {
            double sigma_max = options_.threshold;
            if constexpr (scorer_has_band<Scorer>::value) sigma_max = scorer_.sigma_max();
            const auto refined = refiner_.refine_locally(view_, model, sigma_max, block_, buffers_[0].data());
            stats_.refits += refined.refits;
            if (!refined.model || !check_hypothesis(constraint_, *refined.model)) return false;
            const Score rs = full_score(*refined.model);
            if (!rs.better_than(model_score)) return false;
            model = *refined.model;
            model_score = rs;
            return true;
        } else {
            (void)model;
            (void)model_score;
            return false;
        }
    }

    void update_required(std::size_t iteration) {
        last_best_iteration_ = iteration;
        if constexpr (kSprt) {
            if (sprt_.active()) {
                sprt_.state().set_epsilon(double(best_score_.support) / double(std::max<Index>(view_.size(), 1)));
                // SPRT's corrected rule (PAMI Eq. 13) replaces the adaptive one.
                if constexpr (stopping_is_adaptive<Stopping>::value) {
                    required_ = std::max<std::size_t>(sprt_.state().required(m, options_.confidence, iteration + 1), 1);
                    return;
                }
            }
        }
        StoppingContext<typename Sampler::State> ctx;
        ctx.points = std::size_t(view_.size());
        ctx.sample_size = m;
        ctx.confidence = options_.confidence;
        ctx.iteration = iteration + 1;
        ctx.best_inliers = best_score_.support;
        ctx.inliers = &best_inliers_;
        ctx.sampler = &sampler_state_;
        required_ = std::max<std::size_t>(stopping_.required(ctx), 1);
    }

    // --- passes over the whole cloud ------------------------------------

    Score full_score(const Model& h) {
        bool bailed = false;
        return batch_scorer_.score(h, Score{}, buffers_[0].data(), bailed);
    }

    /// Indices with residual below `threshold`, ascending: block-parallel
    /// marks, then an ordered expansion.
    void collect(const Model& h, double threshold, std::vector<Index>& out) {
        marks_.prepare(grid_);
        const float t = float(threshold);
        grid_.for_blocks([&](std::size_t b, Index begin, Index count, unsigned worker) {
            float* buf = buffers_[worker].data();
            h.residuals(view_, begin, count, buf);
            marks_.mark(grid_, b, buf, count, t);
        });
        marks_.expand(grid_, out);
    }

    /// The score of h on the whole cloud (as full_score) and its inliers (as
    /// collect), in one pass over the points for scorers that stream.
    Score score_and_collect(const Model& h, std::vector<Index>& out) {
        if constexpr (!kBlockMajor) {
            const Score rs = full_score(h);
            collect(h, rs.inlier_threshold, out);
            return rs;
        } else {
            marks_.prepare(grid_);
            const float t = float(options_.threshold);
            const Score rs = score_and_mark(h, t);
            if (float(rs.inlier_threshold) != t) {
                collect(h, rs.inlier_threshold, out);
                return rs;
            }
            marks_.expand(grid_, out);
            return rs;
        }
    }

    /// h's score over the whole cloud, its points within t marked on the way.
    Score score_and_mark(const Model& h, float t) {
        if constexpr (scorer_merges_exactly<Scorer>::value) {
            // Per-block accumulators, merged in block order: exactly the serial sum.
            block_accumulators_.assign(grid_.blocks(), typename Scorer::Accumulator{});
            grid_.for_blocks([&](std::size_t b, Index begin, Index count, unsigned worker) {
                float* buf = buffers_[worker].data();
                h.residuals(view_, begin, count, buf);
                scorer_.accumulate(block_accumulators_[b], buf, count, 0, Score{});
                marks_.mark(grid_, b, buf, count, t);
            });
            typename Scorer::Accumulator total{};
            for (const auto& a : block_accumulators_) Scorer::merge(total, a);
            return scorer_.finish(total, nullptr, std::size_t(view_.size()));
        } else {
            // A floating-point cost is summed in block order, on this thread.
            typename Scorer::Accumulator acc{};
            float* buf = buffers_[0].data();
            const Index n = view_.size();
            for (Index begin = 0; begin < n; begin += block_) {
                const Index count = std::min(block_, n - begin);
                h.residuals(view_, begin, count, buf);
                scorer_.accumulate(acc, buf, count, std::size_t(n - begin - count), Score{});
                marks_.mark(grid_, std::size_t(begin / block_), buf, count, t);
            }
            return scorer_.finish(acc, nullptr, std::size_t(n));
        }
    }

    /// The least-squares refit of h's inliers from streamed moments (one pass,
    /// no inlier list): per-block moments merged in block order.
    std::optional<Model> refit_streamed(const Model& h, double threshold) {
        std::vector<typename moments_of<Model>::type> block_moments(grid_.blocks());
        const float t = float(threshold);
        grid_.for_blocks([&](std::size_t b, Index begin, Index count, unsigned) { block_moments[b] = h.inlier_moments(view_, begin, count, t); });
        typename Model::InlierMoments total{};
        for (const auto& mo : block_moments) total.merge(mo);
        return Model::refit_from_moments(total, h);
    }

    // --- the final refit ------------------------------------------------

    /// The final non-minimal refit (from streamed moments where the model has
    /// them, else from the inlier list); kept only if every constraint still
    /// holds, and then with the inliers it scores.
    void finalize() {
        if constexpr (kRefineHook) {
            finalize_refined();
        } else {
            if constexpr (Refiner::kFinalRefit) {
                std::optional<Model> refined;
                if constexpr (kMomentRefit) {
                    refined = refit_streamed(*best_, best_score_.inlier_threshold);
                } else {
                    collect_best_if_stale();
                    refined = Model::refit(view_, best_inliers_, *best_);
                }
                ++stats_.refits;
                if (refined && check_hypothesis(constraint_, *refined)) adopt_refit(*refined);
            }
            collect_best_if_stale();
        }
    }

    /// Takes `refined` when its own inliers still meet the consensus
    /// constraint; otherwise the best's list is stale and collected again.
    /// The old list is freed first so two never coexist (peak memory).
    void adopt_refit(const Model& refined) {
        std::vector<Index>().swap(best_inliers_);
        inliers_stale_ = true;
        const Score rs = score_and_collect(refined, scratch_inliers_);
        if (!scratch_inliers_.empty() && accepts(constraint_, refined, Consensus<View>{view_, scratch_inliers_})) {
            best_ = refined;
            best_score_ = rs;
            std::swap(best_inliers_, scratch_inliers_);
            inliers_stale_ = false;
        }
        std::vector<Index>().swap(scratch_inliers_);
    }

    void collect_best_if_stale() {
        if (inliers_stale_) collect(*best_, best_score_.inlier_threshold, best_inliers_);
        inliers_stale_ = false;
    }

    /// A refiner's own refinement (sigma-consensus++) in place of the final
    /// refit: kept when every constraint holds and it scores no worse (or it
    /// maximises the refiner's own objective: RefinedFit::own_objective); the
    /// inliers are then those within the refiner's distance.
    void finalize_refined() {
        double sigma_max = options_.threshold;
        if constexpr (scorer_has_band<Scorer>::value) sigma_max = scorer_.sigma_max();
        auto refined = refiner_.refine(view_, *best_, sigma_max, block_, buffers_[0].data());
        stats_.refits += refined.refits;
        sigma_ = refined.sigma;
        if (refined.model && check_hypothesis(constraint_, *refined.model)) {
            const Score rs = full_score(*refined.model);
            if (refined.own_objective || !best_score_.better_than(rs)) {
                std::vector<Index>().swap(best_inliers_);
                collect(*refined.model, refined.inlier_threshold, scratch_inliers_);
                if (!scratch_inliers_.empty() && accepts(constraint_, *refined.model, Consensus<View>{view_, scratch_inliers_})) {
                    best_ = *refined.model;
                    best_score_ = rs;
                    std::swap(best_inliers_, scratch_inliers_);
                    inliers_stale_ = false;
                    return;
                }
            }
        }
        // The hypothesis stays (the refinement broke a constraint or scored
        // worse); its inliers within the refinement's distance.
        collect(*best_, refined.inlier_threshold > 0.0 ? refined.inlier_threshold : best_score_.inlier_threshold, best_inliers_);
        inliers_stale_ = false;
    }

    const View& view_;
    const ConsensusOptions& options_;
    const Sampler& sampler_;
    Scorer scorer_;
    const Stopping& stopping_;
    const C& constraint_;
    Random rng_;
    std::uint64_t seed_ = 0;
    std::shared_ptr<TaskPool> pool_;  ///< null when serial
    static constexpr Index block_ = kConsensusBlock;
    BlockGrid grid_;
    BatchScorer<Model, View, Scorer> batch_scorer_;  ///< reads scorer_, so declared after it
    InlierMarks marks_;
    std::vector<typename Scorer::Accumulator> block_accumulators_;
    typename Sampler::State sampler_state_;
    std::vector<std::vector<float>> buffers_;  ///< one residual block per thread
    std::optional<Model> best_;
    Score best_score_;
    std::vector<Index> best_inliers_, candidate_inliers_, scratch_inliers_;
    std::size_t required_ = std::numeric_limits<std::size_t>::max();
    std::size_t iterations_ = 0;
    bool inliers_stale_ = false;  ///< best_inliers_ not yet collected for best_
    Statistics stats_;
    Refiner refiner_;
    Verification verification_;
    BailOutSubset<Model, Scorer> bail_out_;
    SprtSubset<Model> sprt_;
    std::optional<double> sigma_;  ///< the refiner's noise estimate, when it makes one
    std::size_t last_best_iteration_ = 0;
};

}  // namespace shapesac::detail
