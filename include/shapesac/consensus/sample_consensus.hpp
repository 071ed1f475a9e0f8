// shapesac/consensus/sample_consensus.hpp — one loop, six policy slots.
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
// Each slot has its folder and its contract, checked at compile time with one
// readable message per missing member: samplers/, scoring/, stopping/,
// refinement/, verification/ (each folder's contract.hpp), and the model's in
// models/contract.hpp. Optional hooks and capabilities are detected and free
// when absent: a sampler with start(view, m) (NAPSAC's neighbourhoods) gets
// the cloud; a refiner with refine() (sigma-consensus++) replaces the final
// least-squares refit; a scorer says whether the bail-out test may judge it
// (Scorer::kBailOut); a verification policy picks the bail-out test, none, or
// SPRT, whose corrected stopping rule then replaces the adaptive one. The loop
// itself is engine/consensus_run.hpp.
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

#include <shapesac/consensus/engine/consensus_run.hpp>
#include <shapesac/consensus/options.hpp>
#include <shapesac/consensus/refinement/refiners.hpp>
#include <shapesac/consensus/samplers/uniform_sampler.hpp>
#include <shapesac/consensus/scoring/inlier_count.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/consensus/verification/verification.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/task_pool.hpp>
#include <shapesac/models/contract.hpp>

#include <cstdint>
#include <memory>
#include <utility>

namespace shapesac {

template <class Model, class Sampler = UniformSampler, class Scorer = InlierCount, class Stopping = AdaptiveStopping,
          class Refiner = LeastSquares, class Verification = DefaultVerification>
class SampleConsensus {
    static_assert(check_scorer<Scorer>());
    static_assert(check_refiner<Refiner>());
    static_assert(check_verification<Verification>());
    static_assert(check_stopping<Stopping, typename Sampler::State>());

public:
    using ModelType = Model;
    using SamplerType = Sampler;
    using ScorerType = Scorer;
    using StoppingType = Stopping;
    using RefinerType = Refiner;
    using VerificationType = Verification;

    /// Points scored per block (engine/batch_scoring.hpp).
    static constexpr Index kBlock = detail::kConsensusBlock;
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

template <class Model, class Sampler, class Scorer, class Stopping, class Refiner, class Verification>
template <class Map, class C>
Result<Model> SampleConsensus<Model, Sampler, Scorer, Stopping, Refiner, Verification>::fit(const BasicCloudView<Map>& view,
                                                                                            std::uint64_t seed, const C& constraint) const {
    using View = BasicCloudView<Map>;
    static_assert(check_sampler<Sampler, View>());
    static_assert(check_consensus_model<Model, View>());
    options_.validate();
    if constexpr (Model::kNeedsNormals) {
        if (!view.has_normals()) detail::throw_invalid("this model needs normals; the cloud has none (estimate them with shapesac/spatial)");
    }
    detail::require_finite(view);
    std::shared_ptr<TaskPool> pool = options_.pool ? options_.pool : pool_.get(options_.threads);
    detail::ConsensusRun<Model, View, Sampler, Scorer, Stopping, Refiner, C, Verification> run(
        view, options_, sampler_, scorer_, stopping_, constraint, seed, std::move(pool), refiner_, verification_);
    return run.run();
}

}  // namespace shapesac
