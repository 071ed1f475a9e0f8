// shapesac/consensus/estimators.hpp — the estimators by name.
//
// Compile-time aliases for code that knows what it wants, and a runtime
// facade (an enum or a string such as "msac") for command lines and config
// files. All share ConsensusOptions, constraints and Result. The facade's
// second form also picks the sampler (uniform, PROSAC, NAPSAC, P-NAPSAC) and
// the verification (none, the bail-out test, SPRT) at run time.
#pragma once

#include <shapesac/consensus/registry.hpp>
#include <shapesac/consensus/scoring/inlier_count.hpp>
#include <shapesac/consensus/scoring/least_median.hpp>
#include <shapesac/consensus/scoring/magsac_score.hpp>
#include <shapesac/consensus/scoring/mixture_likelihood.hpp>
#include <shapesac/consensus/samplers/napsac_sampler.hpp>
#include <shapesac/consensus/samplers/progressive_napsac_sampler.hpp>
#include <shapesac/consensus/samplers/progressive_sampler.hpp>
#include <shapesac/consensus/stopping/prosac_stopping.hpp>
#include <shapesac/consensus/sample_consensus.hpp>
#include <shapesac/consensus/refinement/sigma_consensus_refiner.hpp>
#include <shapesac/consensus/verification/sprt_verification.hpp>
#include <shapesac/consensus/scoring/truncated_quadratic.hpp>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace shapesac {

template <class M, class Refiner = LeastSquares>
using Ransac = SampleConsensus<M, UniformSampler, InlierCount, AdaptiveStopping, Refiner>;
template <class M, class Refiner = LeastSquares>
using Msac = SampleConsensus<M, UniformSampler, TruncatedQuadratic, AdaptiveStopping, Refiner>;
template <class M, class Refiner = LeastSquares>
using Mlesac = SampleConsensus<M, UniformSampler, MixtureLikelihood, AdaptiveStopping, Refiner>;
template <class M, class Refiner = LeastSquares>
using Lmeds = SampleConsensus<M, UniformSampler, LeastMedian, AdaptiveStopping, Refiner>;
template <class M, class Refiner = LeastSquares>
using Prosac = SampleConsensus<M, ProgressiveSampler, InlierCount, ProsacStopping, Refiner>;
/// RANSAC with LO-RANSAC's local optimisation on every new best.
template <class M>
using LoRansac = SampleConsensus<M, UniformSampler, InlierCount, AdaptiveStopping, LocalOptimization>;
/// MAGSAC++: the score marginalised over sigma <= threshold, refined by sigma-consensus++.
template <class M, class Refiner = SigmaConsensus>
using Magsac = SampleConsensus<M, UniformSampler, MagsacScore, AdaptiveStopping, Refiner>;
/// MAGSAC++ with P-NAPSAC's samples and SPRT's verification (the combination of Barath et al. 2020).
template <class M, class Refiner = SigmaConsensus>
using MagsacPlusPlus = SampleConsensus<M, ProgressiveNapsacSampler, MagsacScore, AdaptiveStopping, Refiner, SprtVerification>;
/// RANSAC whose hypotheses first meet Wald's SPRT (Chum & Matas 2008's optimal R-RANSAC).
template <class M, class Refiner = LeastSquares>
using SprtRansac = SampleConsensus<M, UniformSampler, InlierCount, AdaptiveStopping, Refiner, SprtVerification>;
/// MSAC with NAPSAC's local samples.
template <class M, class Refiner = LeastSquares>
using Napsac = SampleConsensus<M, NapsacSampler, TruncatedQuadratic, AdaptiveStopping, Refiner>;
/// MSAC with Progressive NAPSAC's samples.
template <class M, class Refiner = LeastSquares>
using ProgressiveNapsac = SampleConsensus<M, ProgressiveNapsacSampler, TruncatedQuadratic, AdaptiveStopping, Refiner>;

enum class Estimator { Ransac, Msac, Mlesac, Lmeds, Prosac };

inline const char* to_string(Estimator e) noexcept {
    switch (e) {
        case Estimator::Ransac: return "ransac";
        case Estimator::Msac: return "msac";
        case Estimator::Mlesac: return "mlesac";
        case Estimator::Lmeds: return "lmeds";
        case Estimator::Prosac: return "prosac";
    }
    return "unknown";
}

inline const std::vector<Estimator>& all_estimators() {
    static const std::vector<Estimator> all{Estimator::Ransac, Estimator::Msac, Estimator::Mlesac, Estimator::Lmeds, Estimator::Prosac};
    return all;
}

/// "ransac", "MSAC", ... → Estimator; anything else throws naming the choices.
inline Estimator estimator_from_string(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const Estimator e : all_estimators())
        if (name == to_string(e)) return e;
    detail::throw_invalid("unknown estimator '" + name + "' (choose " + BuiltinEstimators::choices() + ")");
}

/// The five and MAGSAC++, for the facade with policies below. (Estimator
/// keeps the five, so switches over it elsewhere stay exhaustive.)
enum class RobustEstimator { Ransac, Msac, Mlesac, Lmeds, Prosac, Magsac };

inline const char* to_string(RobustEstimator e) noexcept {
    return e == RobustEstimator::Magsac ? "magsac" : to_string(Estimator(int(e)));
}

inline const std::vector<RobustEstimator>& robust_estimators() {
    static const std::vector<RobustEstimator> all{RobustEstimator::Ransac, RobustEstimator::Msac,   RobustEstimator::Mlesac,
                                                  RobustEstimator::Lmeds,  RobustEstimator::Prosac, RobustEstimator::Magsac};
    return all;
}

inline RobustEstimator robust_estimator(Estimator e) noexcept { return RobustEstimator(int(e)); }

/// "ransac", ..., "magsac" → RobustEstimator; anything else throws naming the choices.
inline RobustEstimator robust_estimator_from_string(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const RobustEstimator e : robust_estimators())
        if (name == to_string(e)) return e;
    detail::throw_invalid("unknown estimator '" + name + "' (choose " + RobustEstimators::choices() + ")");
}

/// A sampler by name for the facade: "uniform", "prosac", "napsac", "pnapsac".
enum class SamplerChoice { Default, Uniform, Prosac, Napsac, ProgressiveNapsac };

inline const char* to_string(SamplerChoice s) noexcept {
    switch (s) {
        case SamplerChoice::Default: return "default";
        case SamplerChoice::Uniform: return "uniform";
        case SamplerChoice::Prosac: return "prosac";
        case SamplerChoice::Napsac: return "napsac";
        case SamplerChoice::ProgressiveNapsac: return "pnapsac";
    }
    return "unknown";
}

inline SamplerChoice sampler_from_string(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const auto s : {SamplerChoice::Default, SamplerChoice::Uniform, SamplerChoice::Prosac, SamplerChoice::Napsac,
                         SamplerChoice::ProgressiveNapsac})
        if (name == to_string(s)) return s;
    detail::throw_invalid("unknown sampler '" + name + "' (choose uniform, prosac, napsac or pnapsac)");
}

/// Runs the named estimator with the given options and constraint.
template <class Model, class Refiner = LeastSquares, class View, class C = NoConstraint>
Result<Model> fit_with(Estimator estimator, const View& cloud, const ConsensusOptions& options, std::uint64_t seed,
                       const C& constraint = C{}, const EstimatorInputs& inputs = {}) {
    return BuiltinEstimators::fit<Model, Refiner>(to_string(estimator), cloud, options, seed, constraint, inputs);
}

/// The sampler and the verification of fit_with's second form.
struct PolicyChoice {
    /// Default: the estimator's own (PROSAC's for prosac, uniform otherwise).
    SamplerChoice sampler = SamplerChoice::Default;
    /// BailOut: the estimators' default (applies to ransac, prosac and msac; the others run none).
    VerificationKind verify = VerificationKind::BailOut;
};

/// fit_with with MAGSAC++ and the sampler and verification chosen at run
/// time. The PROSAC sampler goes with the inlier count (ransac, prosac): its
/// stopping rule is PROSAC's. MAGSAC++ always refines by sigma-consensus++
/// (part of the estimator; `Refiner` applies to the others). With the default
/// policies this equals fit_with (same samples, same result).
template <class Model, class Refiner = LeastSquares, class View, class C = NoConstraint>
Result<Model> fit_with(RobustEstimator estimator, const PolicyChoice& policies, const View& cloud, const ConsensusOptions& options,
                       std::uint64_t seed, const C& constraint = C{}, const EstimatorInputs& inputs = {}) {
    const bool prosac_sampler =
        policies.sampler == SamplerChoice::Prosac || (policies.sampler == SamplerChoice::Default && estimator == RobustEstimator::Prosac);
    AnyVerification verify;
    verify.mode = policies.verify;
    if (prosac_sampler) {
        if (estimator != RobustEstimator::Ransac && estimator != RobustEstimator::Prosac)
            detail::throw_invalid(std::string("the prosac sampler goes with the ransac or prosac estimator (its stopping rule counts inliers); got ") +
                                  to_string(estimator));
        if (!inputs.quality) detail::throw_invalid("the prosac sampler needs a per-point quality (EstimatorInputs::quality)");
        SampleConsensus<Model, ProgressiveSampler, InlierCount, ProsacStopping, Refiner, AnyVerification> e(options, {}, {}, {}, {}, verify);
        e.sampler().set_quality(*inputs.quality);
        return e.fit(cloud, seed, constraint);
    }
    AnySampler sampler;
    sampler.kind = policies.sampler == SamplerChoice::Napsac              ? SamplerKind::Napsac
                   : policies.sampler == SamplerChoice::ProgressiveNapsac ? SamplerKind::ProgressiveNapsac
                                                                          : SamplerKind::Uniform;
    // Every entry's scorer (and MAGSAC++'s own refiner) with the chosen sampler
    // and verification; PROSAC's entry keeps its scorer, the inlier count.
    return RobustEstimators::visit(to_string(estimator), [&](auto entry) {
        using Entry = decltype(entry);
        SampleConsensus<Model, AnySampler, typename Entry::Scorer, AdaptiveStopping, typename Entry::template RefinerFor<Refiner>,
                        AnyVerification>
            e(options, sampler, {}, {}, {}, verify);
        return e.fit(cloud, seed, constraint);
    });
}

}  // namespace shapesac
