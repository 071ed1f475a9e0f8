// shapesac/consensus/estimators.hpp — the five estimators by name.
//
// Compile-time aliases for code that knows what it wants, and a runtime
// facade (an enum or a string such as "msac") for command lines and config
// files. All share ConsensusOptions, constraints and Result.
#pragma once

#include <shapesac/consensus/inlier_count.hpp>
#include <shapesac/consensus/least_median.hpp>
#include <shapesac/consensus/mixture_likelihood.hpp>
#include <shapesac/consensus/progressive_sampler.hpp>
#include <shapesac/consensus/prosac_stopping.hpp>
#include <shapesac/consensus/sample_consensus.hpp>
#include <shapesac/consensus/truncated_quadratic.hpp>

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
    detail::throw_invalid("unknown estimator '" + name + "' (choose ransac, msac, mlesac, lmeds or prosac)");
}

/// Extra inputs of the runtime facade.
struct EstimatorInputs {
    /// PROSAC's per-point quality (higher first). Required for Estimator::Prosac.
    const std::vector<float>* quality = nullptr;
};

/// Runs the named estimator with the given options and constraint.
template <class Model, class Refiner = LeastSquares, class View, class C = NoConstraint>
Result<Model> fit_with(Estimator estimator, const View& cloud, const ConsensusOptions& options, std::uint64_t seed,
                       const C& constraint = C{}, const EstimatorInputs& inputs = {}) {
    switch (estimator) {
        case Estimator::Ransac: return Ransac<Model, Refiner>(options).fit(cloud, seed, constraint);
        case Estimator::Msac: return Msac<Model, Refiner>(options).fit(cloud, seed, constraint);
        case Estimator::Mlesac: return Mlesac<Model, Refiner>(options).fit(cloud, seed, constraint);
        case Estimator::Lmeds: return Lmeds<Model, Refiner>(options).fit(cloud, seed, constraint);
        case Estimator::Prosac: {
            if (!inputs.quality) detail::throw_invalid("prosac needs a per-point quality (EstimatorInputs::quality)");
            Prosac<Model, Refiner> prosac(options);
            prosac.sampler().set_quality(*inputs.quality);
            return prosac.fit(cloud, seed, constraint);
        }
    }
    detail::throw_invalid("unknown estimator");
}

}  // namespace shapesac
