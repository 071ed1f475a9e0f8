// shapesac/consensus/registry.hpp — the estimators that run-time facades offer by name.
//
// An entry names one composition of the engine's slots:
//
//   struct MyEntry : EngineComposition<UniformSampler, MyScorer> {
//       static constexpr const char* kName = "mysac";
//   };
//   using MyEstimators = BuiltinEstimators::With<MyEntry>;
//   auto r = MyEstimators::fit<Plane<float>>("mysac", cloud, options, seed);
//
// so a new scorer (or sampler, or stopping rule) is one file: the policy, its
// entry, and the registry that adds it. The facades (fit_with, the command
// line, the bindings) enumerate a registry instead of switching over names.
// A sampler with set_quality() (PROSAC's) gets EstimatorInputs::quality.
#pragma once

#include <shapesac/consensus/refinement/refiners.hpp>
#include <shapesac/consensus/refinement/sigma_consensus_refiner.hpp>
#include <shapesac/consensus/sample_consensus.hpp>
#include <shapesac/consensus/samplers/progressive_sampler.hpp>
#include <shapesac/consensus/samplers/uniform_sampler.hpp>
#include <shapesac/consensus/scoring/inlier_count.hpp>
#include <shapesac/consensus/scoring/least_median.hpp>
#include <shapesac/consensus/scoring/magsac_score.hpp>
#include <shapesac/consensus/scoring/mixture_likelihood.hpp>
#include <shapesac/consensus/scoring/truncated_quadratic.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/consensus/stopping/prosac_stopping.hpp>
#include <shapesac/consensus/verification/verification.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

/// Extra inputs of the runtime facade.
struct EstimatorInputs {
    /// PROSAC's per-point quality (higher first). Required by a sampler with set_quality().
    const std::vector<float>* quality = nullptr;
};

/// The slots of one registry entry. `RefinerFor<R>` is the refiner the
/// facade's `Refiner` argument becomes (itself, unless the estimator brings
/// its own, as MAGSAC++ brings sigma-consensus++).
template <class SamplerT, class ScorerT, class StoppingT = AdaptiveStopping, class VerificationT = DefaultVerification>
struct EngineComposition {
    using Sampler = SamplerT;
    using Scorer = ScorerT;
    using Stopping = StoppingT;
    using Verification = VerificationT;
    template <class R>
    using RefinerFor = R;
    template <class Model, class R>
    using Engine = SampleConsensus<Model, Sampler, Scorer, Stopping, R, Verification>;
};

struct RansacEntry : EngineComposition<UniformSampler, InlierCount> {
    static constexpr const char* kName = "ransac";
};
struct MsacEntry : EngineComposition<UniformSampler, TruncatedQuadratic> {
    static constexpr const char* kName = "msac";
};
struct MlesacEntry : EngineComposition<UniformSampler, MixtureLikelihood> {
    static constexpr const char* kName = "mlesac";
};
struct LmedsEntry : EngineComposition<UniformSampler, LeastMedian> {
    static constexpr const char* kName = "lmeds";
};
struct ProsacEntry : EngineComposition<ProgressiveSampler, InlierCount, ProsacStopping> {
    static constexpr const char* kName = "prosac";
};
/// MAGSAC++'s score, always refined by sigma-consensus++ (part of the estimator).
struct MagsacEntry : EngineComposition<UniformSampler, MagsacScore> {
    static constexpr const char* kName = "magsac";
    template <class R>
    using RefinerFor = SigmaConsensus;
    template <class Model, class R>
    using Engine = SampleConsensus<Model, Sampler, Scorer, Stopping, SigmaConsensus, Verification>;
};

namespace detail {

template <class S, class = void>
struct sampler_takes_quality : std::false_type {};
template <class S>
struct sampler_takes_quality<S, std::void_t<decltype(std::declval<S&>().set_quality(std::declval<const std::vector<float>&>()))>>
    : std::true_type {};

inline std::string lower_case(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

}  // namespace detail

/// The estimators a facade offers, in order; `With<...>` appends a user's.
template <class... Entries>
struct EstimatorRegistry {
    static_assert(sizeof...(Entries) > 0, "shapesac: an EstimatorRegistry needs at least one entry");

    template <class... More>
    using With = EstimatorRegistry<Entries..., More...>;

    static std::vector<std::string> names() { return {Entries::kName...}; }

    static bool contains(const std::string& name) {
        const std::string n = detail::lower_case(name);
        return ((n == Entries::kName) || ...);
    }

    /// "ransac, msac or prosac": the names for an error message.
    static std::string choices() {
        const auto all = names();
        std::string out;
        for (std::size_t i = 0; i < all.size(); ++i) out += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + all[i];
        return out;
    }

    /// f(Entry{}) for the entry named `name` (any case); anything else throws naming the choices.
    template <class F>
    static auto visit(const std::string& name, F&& f) {
        using First = std::tuple_element_t<0, std::tuple<Entries...>>;
        using R = decltype(f(First{}));
        const std::string n = detail::lower_case(name);
        std::optional<R> out;
        const bool found = ((n == Entries::kName ? (out.emplace(f(Entries{})), true) : false) || ...);
        if (!found) detail::throw_invalid("unknown estimator '" + name + "' (choose " + choices() + ")");
        return std::move(*out);
    }

    /// Runs the named estimator with the given options and constraint.
    template <class Model, class Refiner = LeastSquares, class View, class C = NoConstraint>
    static Result<Model> fit(const std::string& name, const View& cloud, const ConsensusOptions& options, std::uint64_t seed,
                             const C& constraint = C{}, const EstimatorInputs& inputs = {}) {
        return visit(name, [&](auto entry) {
            using Entry = decltype(entry);
            typename Entry::template Engine<Model, Refiner> engine(options);
            if constexpr (detail::sampler_takes_quality<typename Entry::Sampler>::value) {
                if (!inputs.quality)
                    detail::throw_invalid(std::string(Entry::kName) + " needs a per-point quality (EstimatorInputs::quality)");
                engine.sampler().set_quality(*inputs.quality);
            }
            return engine.fit(cloud, seed, constraint);
        });
    }
};

/// The five estimators of fit_with(Estimator, ...) (papers 000 and 002).
using BuiltinEstimators = EstimatorRegistry<RansacEntry, MsacEntry, MlesacEntry, LmedsEntry, ProsacEntry>;
/// With MAGSAC++ (fit_with(RobustEstimator, ...)).
using RobustEstimators = BuiltinEstimators::With<MagsacEntry>;

}  // namespace shapesac
