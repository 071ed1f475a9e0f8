// shapesac/consensus/sample_consensus.hpp — one loop, five policy slots.
//
//   SampleConsensus<Model, Sampler, Scorer, Stopping, Refiner, Verification>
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
//
// Optional hooks, detected at compile time and free when absent: a sampler
// with start(view, m) (NAPSAC's neighbourhoods) gets the cloud; a refiner with
// refine() (sigma-consensus++) replaces the final least-squares refit; a
// verification policy (verification.hpp) picks the bail-out test below, none,
// or SPRT (sprt_verification.hpp), whose corrected stopping rule then replaces
// the adaptive one.
//
// Two shortcuts keep that result exact up to a stated probability:
//  * the bail-out test (bail_out_test.hpp) rejects, for the inlier count,
//    hypotheses whose count on a fixed random subset of 2048 points is
//    implausibly below the best (false rejection < 1e-6 per hypothesis), so
//    most bad hypotheses never touch the whole cloud;
//  * the final refit streams the cloud once for the moments of the best
//    model's inliers (Model::inlier_moments, when the model has it) and once
//    more to score the refit and mark its inliers as bits, instead of
//    collecting, gathering, rescoring and collecting again.
// With threads, scoring for the inlier count splits the cloud (each worker a
// contiguous share of the blocks, counts added exactly), the passes above run
// block-parallel with per-block results combined in block order, so every
// thread count gives the serial result bit for bit. The pool persists: the
// estimator keeps one (or ConsensusOptions::pool supplies one).
#pragma once

#include <shapesac/consensus/bail_out_test.hpp>
#include <shapesac/consensus/inlier_count.hpp>
#include <shapesac/consensus/inlier_mask.hpp>
#include <shapesac/consensus/options.hpp>
#include <shapesac/consensus/refiners.hpp>
#include <shapesac/consensus/score.hpp>
#include <shapesac/consensus/sprt_verification.hpp>
#include <shapesac/consensus/stopping.hpp>
#include <shapesac/consensus/truncated_quadratic.hpp>
#include <shapesac/consensus/uniform_sampler.hpp>
#include <shapesac/consensus/verification.hpp>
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
          class Refiner = LeastSquares, class Verification = DefaultVerification>
class SampleConsensus {
public:
    using ModelType = Model;
    using SamplerType = Sampler;
    using ScorerType = Scorer;
    using StoppingType = Stopping;
    using RefinerType = Refiner;
    using VerificationType = Verification;

    /// Points scored per block: small enough for L1, large enough to vectorise.
    static constexpr Index kBlock = 2048;
    explicit SampleConsensus(ConsensusOptions options = {}, Sampler sampler = {}, Scorer scorer = {}, Stopping stopping = {},
                             Refiner refiner = {}, Verification verification = {})
        : options_(options), sampler_(std::move(sampler)), scorer_(std::move(scorer)), stopping_(std::move(stopping)),
          refiner_(std::move(refiner)), verification_(std::move(verification)) {}

    ConsensusOptions& options() noexcept { return options_; }
    const ConsensusOptions& options() const noexcept { return options_; }
    Sampler& sampler() noexcept { return sampler_; }
    Scorer& scorer() noexcept { return scorer_; }
    Stopping& stopping() noexcept { return stopping_; }
    Refiner& refiner() noexcept { return refiner_; }
    Verification& verification() noexcept { return verification_; }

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
    Verification verification_;
    PoolSlot pool_;  ///< threads kept between fits (started on the first threaded fit)
};

namespace detail {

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

/// Optional fused hook: scorer.accumulate_model(acc, model, view, begin, count, remaining, best).
template <class Scorer, class Model, class View, class = void>
struct has_fused_scoring : std::false_type {};
template <class Scorer, class Model, class View>
struct has_fused_scoring<Scorer, Model, View,
                         std::void_t<decltype(std::declval<const Scorer&>().accumulate_model(
                             std::declval<typename Scorer::Accumulator&>(), std::declval<const Model&>(), std::declval<const View&>(),
                             Index{}, Index{}, std::size_t{}, std::declval<const Score&>()))>> : std::true_type {};

/// Optional streamed refit: model.inlier_moments(view, begin, count, t) and
/// Model::refit_from_moments(moments, frame).
template <class Model, class View, class = void>
struct has_moment_refit : std::false_type {};
template <class Model, class View>
struct has_moment_refit<Model, View,
                        std::void_t<decltype(std::declval<const Model&>().inlier_moments(std::declval<const View&>(), Index{}, Index{}, 0.f)),
                                    decltype(Model::refit_from_moments(std::declval<const typename Model::InlierMoments&>(),
                                                                       std::declval<const Model&>()))>> : std::true_type {};

/// Model::InlierMoments, or an empty stand-in for models without a streamed refit.
template <class Model, class = void>
struct moments_of {
    struct type {};
};
template <class Model>
struct moments_of<Model, std::void_t<typename Model::InlierMoments>> {
    using type = typename Model::InlierMoments;
};

/// Scorers whose accumulators add exactly (Scorer::kExactMerge, Scorer::merge).
template <class S, class = void>
struct scorer_merges_exactly : std::false_type {};
template <class S>
struct scorer_merges_exactly<S, std::enable_if_t<S::kExactMerge>> : std::true_type {};

template <class S, class = void>
struct stopping_needs_inliers : std::false_type {};
template <class S>
struct stopping_needs_inliers<S, std::enable_if_t<S::kNeedsInliers>> : std::true_type {};

/// Optional sampler hook: sampler.start(view, m), for samplers that need the points.
template <class Sampler, class View, class = void>
struct sampler_reads_view : std::false_type {};
template <class Sampler, class View>
struct sampler_reads_view<Sampler, View, std::void_t<decltype(std::declval<const Sampler&>().start(std::declval<const View&>(), std::size_t{}))>>
    : std::true_type {};

/// Optional refiner hook: refiner.refine(view, model, sigma_max, block, buffer) (sigma_consensus_refiner.hpp).
template <class Refiner, class Model, class View, class = void>
struct refiner_refines : std::false_type {};
template <class Refiner, class Model, class View>
struct refiner_refines<Refiner, Model, View,
                       std::void_t<decltype(std::declval<const Refiner&>().refine(std::declval<const View&>(), std::declval<const Model&>(),
                                                                                  0.0, Index{}, std::declval<float*>()))>> : std::true_type {};

/// A scorer's inlier band where it has its own (MAGSAC++: k sigma_max), else the threshold.
template <class S, class = void>
struct scorer_has_band : std::false_type {};
template <class S>
struct scorer_has_band<S, std::void_t<decltype(std::declval<const S&>().band()), decltype(std::declval<const S&>().sigma_max())>>
    : std::true_type {};

/// The cloud's bounding-box diagonal (MLESAC's outlier range).
template <class Map>
double bounding_diagonal(const Map& points) {
    if (points.rows() == 0) return 0.0;
    const Eigen::Vector3f lo = points.colwise().minCoeff().transpose(), hi = points.colwise().maxCoeff().transpose();
    return double((hi - lo).norm());
}

/// Everything one fit() call owns; kept out of the class so fit() stays const
/// and thread-safe on a shared estimator.
template <class Model, class View, class Sampler, class Scorer, class Stopping, class Refiner, class C,
          class Verification = DefaultVerification>
class ConsensusRun {
public:
    using Block = Index;
    static constexpr std::size_t m = Model::kSampleSize;

    ConsensusRun(const View& view, const ConsensusOptions& options, const Sampler& sampler, const Scorer& scorer,
                 const Stopping& stopping, const C& constraint, std::uint64_t seed, std::shared_ptr<TaskPool> pool = nullptr,
                 const Refiner& refiner = Refiner{}, const Verification& verification = Verification{})
        : view_(view), options_(options), sampler_(sampler), scorer_(scorer), stopping_(stopping), constraint_(constraint),
          rng_(seed), seed_(seed), pool_(std::move(pool)), refiner_(refiner), verification_(verification) {}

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
        if constexpr (sampler_reads_view<Sampler, View>::value) sampler_state_ = sampler_.start(view_, m);
        else sampler_state_ = sampler_.start(n, m);

        if (pool_ && pool_->size() <= 1) pool_.reset();
        TaskPool* pool = pool_.get();
        // The workers start spinning now; their wake-up overlaps the serial
        // start (buffers, the bail-out subset, the first batch's samples).
        if (pool) pool->prepare();
        const unsigned threads = pool ? pool->size() : 1u;
        const std::size_t buffer = Scorer::kNeedsAllResiduals ? std::size_t(n) : std::size_t(std::min(block_, n));
        buffers_.assign(threads, std::vector<float>(buffer));
        if constexpr (kBailOut) {
            if (verification_.kind() == VerificationKind::BailOut) prepare_bail_out();
        }
        if constexpr (kSprt) {
            if (verification_.kind() == VerificationKind::Sprt) prepare_sprt();
        }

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
                    batch.push_back(Candidate{solutions[s], it, Score{}, false, false, false});
                }
            }
            if constexpr (kBailOut) bail_out(batch);
            if constexpr (kSprt) {
                if (use_sprt_) sprt(batch);
            }
            const std::size_t batch_end = end;
            // 2. Score, 3. reduce in sample order.
            if (kBlockMajor && !options_.time_budget_ms && batch.size() > 1 &&
                (pool || std::size_t(view_.size()) >= kBlockMajorMinPoints)) {
                // One pass over memory for the whole batch: every block of
                // points is scored against all live hypotheses while it is in
                // L1, so a cloud larger than the cache is streamed once per
                // batch instead of once per hypothesis. Early exits use the best
                // known at the batch start, as the threaded path does, so the
                // result is unchanged. With threads, each worker takes a
                // contiguous share of the batch and streams the cloud for it
                // (per-hypothesis scores are the same, so is the result).
                if constexpr (kSplitCloud) {
                    if (pool) score_batch_split_cloud(batch, *pool);
                    else score_batch_block_major(batch);
                } else {
                    if (pool) score_batch_block_major_parallel(batch, *pool);
                    else score_batch_block_major(batch);
                }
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
                    if (!cand.rejected) cand.score = score(cand.model, best_score_, buffers_[0].data(), cand.bailed);
                    account(cand.bailed);
                    if (cand.score.better_than(best_score_)) consider(cand.model, cand.score, cand.iteration);
                }
            } else {
                const Score start_best = best_score_;
                // With a budget every worker reads the clock before each
                // hypothesis, so a batch ends within one hypothesis of it too.
                const bool budget = options_.time_budget_ms.has_value();
                pool->parallel_for(batch.size(), [&](std::size_t i, unsigned worker) {
                    if (batch[i].rejected) return;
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

private:
    struct Candidate {
        Model model;
        std::size_t iteration;
        Score score;
        bool bailed;
        bool skipped;   // not scored: the deadline had passed (threaded path)
        bool rejected;  // refused by the bail-out test: never scored, counts as an early exit
    };

    /// Block-major scoring works for every scorer that streams (not MLESAC or LMedS).
    static constexpr bool kBlockMajor = !Scorer::kNeedsAllResiduals;
    /// The bail-out test needs a score that is a sum of bounded per-point
    /// terms: the inlier count, and MSAC's truncated quadratic (each term in
    /// [0, t^2]; bail_out_test.hpp). Not MLESAC's or LMedS's costs.
    static constexpr bool kCountBailOut = std::is_same_v<Scorer, InlierCount>;
    /// MAGSAC++'s normalised loss (each term in [0, 1], magsac_score.hpp) takes the same cost test with t^2 = 1.
    static constexpr bool kUnitCost = scorer_has_band<Scorer>::value;
    static constexpr bool kCostBailOut = std::is_same_v<Scorer, TruncatedQuadratic> || kUnitCost;
    static constexpr bool kBailOut = Verification::kMayBailOut && (kCountBailOut || kCostBailOut);
    /// SPRT (sprt_verification.hpp) works with every scorer: it only asks whether a point is within the band.
    static constexpr bool kSprt = Verification::kMaySprt;
    static constexpr bool kRefineHook = refiner_refines<Refiner, Model, View>::value;
    /// Whether the constraint can refuse a hypothesis after it is scored. One
    /// with sample and hypothesis stages only (a radius range, an axis angle)
    /// has judged every scored hypothesis already: the batch draw checks each
    /// solution before it is scored. (A conjunction or disjunction has a
    /// consensus stage when a branch has one; a negation always has one.)
    static constexpr bool kConsensusStage = detail::has_consensus_stage<C, Model, View>::value;
    /// Whether an earlier hypothesis of a batch may stand in for the best: only
    /// when a new best is never refused afterwards (no consensus stage).
    static constexpr bool kBatchReference = !kConsensusStage;
    /// Threads split the cloud (not the batch) when counts add exactly.
    static constexpr bool kSplitCloud = kBlockMajor && scorer_merges_exactly<Scorer>::value;
    static constexpr bool kMomentRefit = has_moment_refit<Model, View>::value && Refiner::kFinalRefit;

    /// The bail-out test's subset: kSubset points drawn with replacement from a
    /// generator of its own (so the hypotheses' samples are those of a run
    /// without the test), held as a small contiguous cloud that stays in L1.
    void prepare_bail_out() {
        const Index n = view_.size();
        constexpr std::size_t s = BailOutTest::kSubset;
        if (std::size_t(n) < s * BailOutTest::kMinCloudFactor) return;
        Random pick(seed_ ^ 0xb5ad4eceda1ce2a9ULL, 0x2545f4914f6cdd1dULL);
        PointMatrix pts(Eigen::Index(s), 3);
        PointMatrix normals;
        const bool with_normals = view_.has_normals();
        if (with_normals) normals.resize(Eigen::Index(s), 3);
        for (std::size_t i = 0; i < s; ++i) {
            const Index k = Index(pick.uniform_index(std::uint32_t(n)));
            pts.row(Eigen::Index(i)) = view_.points().row(k);
            if (with_normals) normals.row(Eigen::Index(i)) = view_.normals().row(k);
        }
        subset_ = with_normals ? PointCloud(std::move(pts), std::move(normals)) : PointCloud(std::move(pts));
        subset_margin_ = BailOutTest::margin(s);
        use_bail_out_ = subset_.size() == s;
    }

    /// h's score on the subset: its inliers (RANSAC), or its truncated
    /// quadratic cost in units of t^2 (MSAC), so each point adds a value in
    /// [0, 1] either way.
    double subset_statistic(const Model& h) {
        const auto sv = subset_.view();
        double inside = 0.0;
        const double t2 = kUnitCost ? 1.0 : double(float(options_.threshold)) * double(float(options_.threshold));
        for (Index begin = 0; begin < sv.size(); begin += block_) {
            const Index count = std::min(block_, sv.size() - begin);
            typename Scorer::Accumulator acc{};
            if constexpr (has_fused_scoring<Scorer, Model, CloudView>::value) {
                scorer_.accumulate_model(acc, h, sv, begin, count, 0, Score{});
            } else {
                h.residuals(sv, begin, count, buffers_[0].data());
                scorer_.accumulate(acc, buffers_[0].data(), count, 0, Score{});
            }
            if constexpr (kCountBailOut)
                inside += double(acc.inliers);
            else
                inside += acc.cost / t2;
        }
        return inside;
    }

    /// Marks the batch's hypotheses that the bail-out test refuses; serial and
    /// in sample order, so the outcome never depends on threads.
    void bail_out(std::vector<Candidate>& batch) {
        if (!use_bail_out_ || batch.empty()) return;
        const double s = double(BailOutTest::kSubset), delta = subset_margin_;
        if constexpr (kCountBailOut) {
            // The count a competitive hypothesis must at least reach (minus delta).
            double reference = best_ ? s * double(best_score_.support) / double(view_.size()) : -1.0;
            for (auto& cand : batch) {
                const double c = subset_statistic(cand.model);
                if (reference >= 0.0 && c < reference - delta) {
                    cand.rejected = cand.bailed = true;
                    continue;
                }
                if constexpr (kBatchReference) reference = std::max(reference, c - delta);
            }
        } else {
            // The mirror image for a cost: the most a competitive hypothesis
            // may cost on the subset (plus delta), in units of t^2.
            const double t2 = kUnitCost ? 1.0 : double(float(options_.threshold)) * double(float(options_.threshold));
            double reference = best_ ? s * best_score_.cost / (t2 * double(view_.size())) : std::numeric_limits<double>::infinity();
            for (auto& cand : batch) {
                const double c = subset_statistic(cand.model);
                if (c > reference + delta) {
                    cand.rejected = cand.bailed = true;
                    continue;
                }
                if constexpr (kBatchReference) reference = std::min(reference, c + delta);
            }
        }
    }

    /// SPRT's subset: `subset` points drawn with replacement from a generator
    /// of its own, so each check is an independent trial (sprt_verification.hpp).
    void prepare_sprt() {
        const SprtVerification& o = verification_.sprt();
        if (o.subset == 0) return;
        const Index n = view_.size();
        Random pick(seed_ ^ 0x5b7e4d3c2a1f0e9dULL, 0x9e3779b97f4a7c15ULL);
        const std::size_t s = o.subset;
        PointMatrix pts(Eigen::Index(s), 3);
        PointMatrix normals;
        const bool with_normals = view_.has_normals();
        if (with_normals) normals.resize(Eigen::Index(s), 3);
        for (std::size_t i = 0; i < s; ++i) {
            const Index k = Index(pick.uniform_index(std::uint32_t(n)));
            pts.row(Eigen::Index(i)) = view_.points().row(k);
            if (with_normals) normals.row(Eigen::Index(i)) = view_.normals().row(k);
        }
        sprt_subset_ = with_normals ? PointCloud(std::move(pts), std::move(normals)) : PointCloud(std::move(pts));
        if constexpr (scorer_has_band<Scorer>::value) sprt_band_ = float(scorer_.band());
        else sprt_band_ = float(options_.threshold);
        sprt_state_.start(o);
        use_sprt_ = true;
    }

    /// Runs the sequential test on the batch's hypotheses, serially and in
    /// sample order (the outcome never depends on threads). Residuals are
    /// computed 64 subset points at a time, so a rejection after a few dozen
    /// points costs a few dozen residuals.
    void sprt(std::vector<Candidate>& batch) {
        constexpr Index kChunk = 64;
        const auto sv = sprt_subset_.view();
        float* buf = buffers_[0].data();
        const std::size_t designs_before = sprt_designs_;
        for (auto& cand : batch) {
            if (cand.rejected) continue;
            sprt_state_.count_hypothesis();
            if (!sprt_state_.active()) continue;
            double log_lambda = 0.0;
            detail::SprtOutcome total;
            for (Index begin = 0; begin < sv.size(); begin += kChunk) {
                const Index count = std::min(kChunk, sv.size() - begin);
                cand.model.residuals(sv, begin, count, buf);
                const auto o = sprt_walk(sprt_state_, buf, std::size_t(count), sprt_band_, log_lambda);
                total.checked += o.checked;
                total.consistent += o.consistent;
                if (o.rejected) {
                    total.rejected = true;
                    break;
                }
            }
            if (total.rejected) {
                cand.rejected = cand.bailed = true;
                ++stats_.sprt_rejections;
                const double before = sprt_state_.threshold();
                sprt_state_.rejected(total.consistent, total.checked);
                if (sprt_state_.threshold() != before) ++sprt_designs_;
            }
        }
        if (sprt_designs_ != designs_before && best_) update_required(last_best_iteration_);
    }

    /// With threads and an exactly merging scorer: every worker scores all
    /// live hypotheses of the batch on its own contiguous share of the blocks,
    /// without early exits (the shares' counts are only known at the end).
    /// A hypothesis that does not beat the best known at the batch start is
    /// marked as an early exit, exactly as the serial loop would have stopped
    /// it, so statistics agree too.
    void score_batch_split_cloud(std::vector<Candidate>& batch, TaskPool& pool) {
        const Index n = view_.size();
        const std::size_t blocks = (std::size_t(n) + block_ - 1) / block_;
        const std::size_t shares = std::min<std::size_t>(pool.size(), blocks);
        const std::size_t h = batch.size();
        accumulators_.assign(shares * h, typename Scorer::Accumulator{});
        const Score start_best = best_score_;
        pool.parallel_for(shares, [&](std::size_t c, unsigned worker) {
            const std::size_t b0 = blocks * c / shares, b1 = blocks * (c + 1) / shares;
            auto* acc = accumulators_.data() + c * h;
            for (std::size_t b = b0; b < b1; ++b) {
                const Index begin = Index(b) * block_, count = std::min(block_, n - begin);
                for (std::size_t k = 0; k < h; ++k) {
                    if (batch[k].rejected) continue;
                    if constexpr (has_fused_scoring<Scorer, Model, View>::value) {
                        scorer_.accumulate_model(acc[k], batch[k].model, view_, begin, count, 0, Score{});
                    } else {
                        float* buf = buffers_[worker].data();
                        batch[k].model.residuals(view_, begin, count, buf);
                        scorer_.accumulate(acc[k], buf, count, 0, Score{});
                    }
                }
            }
        });
        for (std::size_t k = 0; k < h; ++k) {
            if (batch[k].rejected) continue;
            typename Scorer::Accumulator total{};
            for (std::size_t c = 0; c < shares; ++c) Scorer::merge(total, accumulators_[c * h + k]);
            const Score sc = scorer_.finish(total, nullptr, n);
            batch[k].bailed = !sc.better_than(start_best);
            batch[k].score = batch[k].bailed ? Score{} : sc;
        }
    }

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
        std::size_t alive = 0;
        for (std::size_t k = lo; k < hi; ++k) {
            batch[k].bailed = batch[k].rejected;
            alive += batch[k].rejected ? 0 : 1;
        }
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

    /// Runs f(block, begin, count, worker) for every block of the cloud, in
    /// groups of blocks claimed by the pool's threads (serially without one).
    /// Whatever f computes per block must not depend on the worker.
    template <class F>
    void for_blocks(F&& f) {
        constexpr std::size_t kGroup = 8;
        const Index n = view_.size();
        const std::size_t blocks = (std::size_t(n) + block_ - 1) / block_;
        const std::size_t groups = (blocks + kGroup - 1) / kGroup;
        const auto run_group = [&](std::size_t g, unsigned worker) {
            for (std::size_t b = g * kGroup; b < std::min(blocks, (g + 1) * kGroup); ++b) {
                const Index begin = Index(b) * block_;
                f(b, begin, std::min(block_, n - begin), worker);
            }
        };
        if (pool_) pool_->parallel_for(groups, run_group);
        else
            for (std::size_t g = 0; g < groups; ++g) run_group(g, 0);
    }

    std::size_t block_count() const { return (std::size_t(view_.size()) + block_ - 1) / block_; }
    std::size_t words_per_block() const { return std::size_t(block_) / 64; }

    /// Marks block b's points with residual (in buf) below t; stores the count.
    void mark_block(std::size_t b, const float* buf, Index count, float t) {
        block_counts_[b] = mark_below(buf, count, t, marks_.data() + b * words_per_block());
    }

    /// block_ (SampleConsensus::kBlock) is a multiple of 64: blocks hold whole mask words.
    void prepare_marks() {
        marks_.resize(block_count() * words_per_block());
        block_counts_.resize(block_count());
    }

    /// The marked points as ascending indices (block offsets from the counts).
    void expand_marks(std::vector<Index>& out) {
        const std::size_t blocks = block_count();
        block_offsets_.resize(blocks);
        std::size_t total = 0;
        for (std::size_t b = 0; b < blocks; ++b) {
            block_offsets_[b] = total;
            total += block_counts_[b];
        }
        out.resize(total);
        for_blocks([&](std::size_t b, Index begin, Index count, unsigned) {
            if (block_counts_[b]) expand_mask(marks_.data() + b * words_per_block(), count, begin, out.data() + block_offsets_[b]);
        });
    }

    /// Indices with residual below `threshold`, ascending: block-parallel
    /// marks, then an ordered expansion (the list is allocated once, at its
    /// final size, which keeps the peak memory of a large fit at one list).
    void collect(const Model& h, double threshold, std::vector<Index>& out, std::size_t /*expected*/ = 0) {
        prepare_marks();
        const float t = float(threshold);
        for_blocks([&](std::size_t b, Index begin, Index count, unsigned worker) {
            float* buf = buffers_[worker].data();
            h.residuals(view_, begin, count, buf);
            mark_block(b, buf, count, t);
        });
        expand_marks(out);
    }

    /// The score of h on the whole cloud (as full_score) and its inliers (as
    /// collect), in one pass over the points for scorers that stream.
    Score score_and_collect(const Model& h, std::vector<Index>& out) {
        if constexpr (!kBlockMajor) {
            const Score rs = full_score(h);
            collect(h, rs.inlier_threshold, out, rs.inliers);
            return rs;
        } else {
            prepare_marks();
            const float t = float(options_.threshold);
            Score rs;
            if constexpr (scorer_merges_exactly<Scorer>::value) {
                // Per-block accumulators, merged in block order: exactly the serial sum.
                block_accumulators_.assign(block_count(), typename Scorer::Accumulator{});
                for_blocks([&](std::size_t b, Index begin, Index count, unsigned worker) {
                    float* buf = buffers_[worker].data();
                    h.residuals(view_, begin, count, buf);
                    scorer_.accumulate(block_accumulators_[b], buf, count, 0, Score{});
                    mark_block(b, buf, count, t);
                });
                typename Scorer::Accumulator total{};
                for (const auto& a : block_accumulators_) Scorer::merge(total, a);
                rs = scorer_.finish(total, nullptr, view_.size());
            } else {
                // A floating-point cost is summed in block order, on this thread.
                typename Scorer::Accumulator acc{};
                float* buf = buffers_[0].data();
                const Index n = view_.size();
                for (Index begin = 0; begin < n; begin += block_) {
                    const Index count = std::min(block_, n - begin);
                    h.residuals(view_, begin, count, buf);
                    scorer_.accumulate(acc, buf, count, std::size_t(n - begin - count), Score{});
                    mark_block(std::size_t(begin / block_), buf, count, t);
                }
                rs = scorer_.finish(acc, nullptr, n);
            }
            if (float(rs.inlier_threshold) != t) {
                collect(h, rs.inlier_threshold, out, rs.inliers);
                return rs;
            }
            expand_marks(out);
            return rs;
        }
    }

    /// The least-squares refit of h's inliers from streamed moments (one pass,
    /// no inlier list): per-block moments merged in block order.
    std::optional<Model> refit_streamed(const Model& h, double threshold) {
        block_moments_.assign(block_count(), typename Model::InlierMoments{});
        const float t = float(threshold);
        for_blocks([&](std::size_t b, Index begin, Index count, unsigned) {
            block_moments_[b] = h.inlier_moments(view_, begin, count, t);
        });
        typename Model::InlierMoments total{};
        for (const auto& m : block_moments_) total.merge(m);
        std::vector<typename Model::InlierMoments>().swap(block_moments_);
        return Model::refit_from_moments(total, h);
    }

    /// Whether a new best needs its inlier list at once (for a consensus
    /// stage, local optimisation or PROSAC's stopping rule); plain RANSAC and
    /// MSAC, also under hypothesis-stage constraints, collect inliers only
    /// once, for the final model (a pass over the cloud saved per new best).
    static constexpr bool kInliersOnNewBest =
        kConsensusStage || Refiner::kLocalIterations > 0 || stopping_needs_inliers<Stopping>::value;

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
        last_best_iteration_ = iteration;
        if constexpr (kSprt && std::is_same_v<Stopping, AdaptiveStopping>) {
            if (use_sprt_) {
                // The corrected rule (PAMI Eq. 13) with epsilon the best's share.
                sprt_state_.set_epsilon(double(best_score_.support) / double(std::max<Index>(view_.size(), 1)));
                required_ = std::max<std::size_t>(sprt_state_.required(m, options_.confidence, iteration + 1), 1);
                return;
            }
        }
        if constexpr (kSprt) {
            if (use_sprt_) sprt_state_.set_epsilon(double(best_score_.support) / double(std::max<Index>(view_.size(), 1)));
        }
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
        if constexpr (kRefineHook) {
            finalize_refined();
            return;
        }
        if constexpr (kMomentRefit) {
            // No list is needed for the refit itself; one is needed only if
            // the refit is refused (and is then collected).
            auto refined = refit_streamed(*best_, best_score_.inlier_threshold);
            ++stats_.refits;
            if (refined && check_hypothesis(constraint_, *refined)) {
                // Free the old list first so two never coexist (peak memory).
                std::vector<Index>().swap(best_inliers_);
                inliers_stale_ = true;
                const Score rs = score_and_collect(*refined, scratch_inliers_);
                if (!scratch_inliers_.empty() && accepts(constraint_, *refined, Consensus<View>{view_, scratch_inliers_})) {
                    best_ = *refined;
                    best_score_ = rs;
                    std::swap(best_inliers_, scratch_inliers_);
                    inliers_stale_ = false;
                }
                std::vector<Index>().swap(scratch_inliers_);
            }
            if (inliers_stale_) collect(*best_, best_score_.inlier_threshold, best_inliers_, best_score_.inliers);
            inliers_stale_ = false;
            return;
        }
        if (inliers_stale_) collect(*best_, best_score_.inlier_threshold, best_inliers_, best_score_.inliers);
        inliers_stale_ = false;
        if constexpr (Refiner::kFinalRefit && !kMomentRefit) {
            auto refined = Model::refit(view_, best_inliers_, *best_);
            ++stats_.refits;
            if (refined && check_hypothesis(constraint_, *refined)) {
                // The refit's list replaces the old one: free the old one first
                // so that the two never coexist (peak memory of a large fit),
                // and collect it again in the rare case the refit is refused.
                std::vector<Index>().swap(best_inliers_);
                const Score rs = score_and_collect(*refined, scratch_inliers_);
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

    /// A refiner's own refinement (sigma-consensus++) in place of the final
    /// refit: kept when every constraint holds and it scores no worse; the
    /// inliers are then those within the refiner's distance.
    void finalize_refined() {
        double sigma_max = options_.threshold;
        if constexpr (scorer_has_band<Scorer>::value) sigma_max = scorer_.sigma_max();
        auto refined = refiner_.refine(view_, *best_, sigma_max, block_, buffers_[0].data());
        stats_.refits += refined.refits;
        if (refined.model && check_hypothesis(constraint_, *refined.model)) {
            const Score rs = full_score(*refined.model);
            if (!best_score_.better_than(rs)) {
                std::vector<Index>().swap(best_inliers_);
                collect(*refined.model, refined.inlier_threshold, scratch_inliers_);
                if (!scratch_inliers_.empty() && accepts(constraint_, *refined.model, Consensus<View>{view_, scratch_inliers_})) {
                    best_ = *refined.model;
                    best_score_ = rs;
                    std::swap(best_inliers_, scratch_inliers_);
                    sigma_ = refined.sigma;
                    inliers_stale_ = false;
                    return;
                }
            }
        }
        // The hypothesis stays (the refinement broke a constraint or scored
        // worse); its inliers within the refinement's distance.
        sigma_ = refined.sigma;
        collect(*best_, refined.inlier_threshold > 0.0 ? refined.inlier_threshold : best_score_.inlier_threshold, best_inliers_);
        inliers_stale_ = false;
    }

public:
    std::optional<double> sigma() const { return sigma_ ? std::optional<double>(*sigma_) : std::nullopt; }

private:
    const View& view_;
    const ConsensusOptions& options_;
    const Sampler& sampler_;
    Scorer scorer_;
    const Stopping& stopping_;
    const C& constraint_;
    Random rng_;
    std::uint64_t seed_ = 0;
    std::shared_ptr<TaskPool> pool_;
    Index block_ = 2048;
    PointCloud subset_;             ///< the bail-out test's points
    double subset_margin_ = 0.0;    ///< its delta
    bool use_bail_out_ = false;
    std::vector<std::uint64_t> marks_;  ///< inlier bits, block_ / 64 words per block
    std::vector<Index> block_counts_;
    std::vector<std::size_t> block_offsets_;
    std::vector<typename Scorer::Accumulator> block_accumulators_;
    std::vector<typename moments_of<Model>::type> block_moments_;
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
    Refiner refiner_;
    Verification verification_;
    std::optional<double> sigma_;          ///< the refiner's noise estimate, when it makes one
    PointCloud sprt_subset_;               ///< SPRT's points
    float sprt_band_ = 0.f;
    bool use_sprt_ = false;
    detail::SprtState sprt_state_;
    std::size_t sprt_designs_ = 0;
    std::size_t last_best_iteration_ = 0;
};

}  // namespace detail

template <class Model, class Sampler, class Scorer, class Stopping, class Refiner, class Verification>
template <class Map, class C>
Result<Model> SampleConsensus<Model, Sampler, Scorer, Stopping, Refiner, Verification>::fit(const BasicCloudView<Map>& view,
                                                                                            std::uint64_t seed, const C& constraint) const {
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
    std::shared_ptr<TaskPool> pool = options_.pool ? options_.pool : pool_.get(options_.threads);
    detail::ConsensusRun<Model, View, Sampler, Scorer, Stopping, Refiner, C, Verification> run(
        view, options_, sampler_, scorer_, stopping_, constraint, seed, std::move(pool), refiner_, verification_);
    return run.run(kBlock);
}

}  // namespace shapesac
