// shapesac/consensus/stopping/contract.hpp — what the engine asks of a stopping rule.
//
// After each new best hypothesis the engine asks
//   size_t required(const StoppingContext<Sampler::State>&) const
// for the number of hypotheses after which it may stop (it stops at the
// smaller of that and ConsensusOptions::max_iterations; 1 at least). The
// context holds the cloud's and the sample's sizes, the confidence, the
// iteration, the best model's support and, when the rule declares
//   static constexpr bool kNeedsInliers = true
// (PROSAC's non-randomness test), the best model's inlier list, which the
// engine then collects on every new best. Optional: kName.
#pragma once

#include <shapesac/core/types.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

/// What a stopping policy sees after a new best.
template <class SamplerState>
struct StoppingContext {
    std::size_t points = 0;
    std::size_t sample_size = 0;
    double confidence = 0.99;
    std::size_t iteration = 0;               ///< hypotheses generated so far
    std::size_t best_inliers = 0;
    const std::vector<Index>* inliers = nullptr;  ///< the best model's inliers, ascending (kNeedsInliers rules only)
    SamplerState* sampler = nullptr;
};

namespace detail {

template <class S, class SamplerState, class = void>
struct stopping_has_required : std::false_type {};
template <class S, class SamplerState>
struct stopping_has_required<
    S, SamplerState,
    std::enable_if_t<std::is_convertible_v<decltype(std::declval<const S&>().required(std::declval<const StoppingContext<SamplerState>&>())),
                                           std::size_t>>> : std::true_type {};

template <class S, class = void>
struct stopping_needs_inliers : std::false_type {};
template <class S>
struct stopping_needs_inliers<S, std::enable_if_t<S::kNeedsInliers>> : std::true_type {};

/// The classic adaptive rule (Stopping::kAdaptive), which SPRT's corrected
/// rule (Chum & Matas 2008, Eq. 13) replaces when SPRT verifies the hypotheses.
template <class S, class = void>
struct stopping_is_adaptive : std::false_type {};
template <class S>
struct stopping_is_adaptive<S, std::enable_if_t<S::kAdaptive>> : std::true_type {};

}  // namespace detail

template <class S, class SamplerState>
inline constexpr bool is_stopping_v = detail::stopping_has_required<S, SamplerState>::value;

template <class S, class SamplerState>
constexpr bool check_stopping() {
    static_assert(detail::stopping_has_required<S, SamplerState>::value,
                  "shapesac: a Stopping rule needs `std::size_t required(const StoppingContext<Sampler::State>&) const` "
                  "(consensus/stopping/contract.hpp)");
    return true;
}

}  // namespace shapesac
