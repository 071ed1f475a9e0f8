// shapesac/consensus/scoring/contract.hpp — what the engine asks of a scorer.
//
// A Scorer turns a hypothesis' residuals into a Score (lower cost wins). The
// engine copies it once per fit() and calls
//   void  prepare(const ScoringContext&)   once, before any scoring
//   bool  accumulate(Accumulator&, const float* r, size_t count, size_t remaining, const Score& best) const
//                                          adds one block of absolute residuals; returns false as soon
//                                          as the hypothesis can no longer beat `best` (the engine stops
//                                          scoring it: RANSAC's and MSAC's early exit)
//   Score finish(const Accumulator&, float* all, size_t n) const
// with a default-constructible `Accumulator` per hypothesis and
//   static constexpr bool kNeedsAllResiduals
// (true: `all` holds every residual at finish, as LMedS's median needs; the
// engine then keeps an n-float buffer and does not stream block-major).
//
// Capabilities, each optional and off when absent:
//   kExactMerge + static merge(Accumulator&, const Accumulator&)
//       accumulators add exactly in any order: threads split the cloud;
//   accumulate_model(acc, model, view, begin, count, remaining, best)
//       fused scoring straight from the points (no residual buffer);
//   accumulate_models4(acc[4], model[4], view, begin, count, remaining, best, more[4])
//       the same for four hypotheses in one pass (the engine's batches);
//   kBailOut (BailOutStatistic) + cost_bound()
//       the bail-out test (verification/bail_out_test.hpp) may judge it on a
//       subset: its statistic is the inlier count, or a cost that is a sum of
//       per-point terms in [0, cost_bound()];
//   band(), sigma_max()
//       its own inlier band (MAGSAC++), used by SPRT and the final inliers.
#pragma once

#include <shapesac/consensus/scoring/score.hpp>
#include <shapesac/core/types.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>

namespace shapesac {

/// What the bail-out test may read from a scorer's accumulator.
enum class BailOutStatistic {
    None,         ///< nothing: the test does not apply (MLESAC, LMedS)
    InlierCount,  ///< Accumulator::inliers, the points within the threshold (RANSAC)
    BoundedCost   ///< Accumulator::cost, a sum of per-point terms in [0, cost_bound()] (MSAC, MAGSAC++)
};

namespace detail {

template <class S, class = void>
struct scorer_has_accumulator : std::false_type {};
template <class S>
struct scorer_has_accumulator<S, std::void_t<typename S::Accumulator, decltype(S::kNeedsAllResiduals)>> : std::true_type {};

template <class S, class = void>
struct scorer_prepares : std::false_type {};
template <class S>
struct scorer_prepares<S, std::void_t<decltype(std::declval<S&>().prepare(std::declval<const ScoringContext&>()))>> : std::true_type {};

template <class S, class = void>
struct scorer_accumulates : std::false_type {};
template <class S>
struct scorer_accumulates<
    S, std::enable_if_t<std::is_convertible_v<decltype(std::declval<const S&>().accumulate(
                                                  std::declval<typename S::Accumulator&>(), std::declval<const float*>(), std::size_t{},
                                                  std::size_t{}, std::declval<const Score&>())),
                                              bool>>> : std::true_type {};

template <class S, class = void>
struct scorer_finishes : std::false_type {};
template <class S>
struct scorer_finishes<S, std::enable_if_t<std::is_same_v<decltype(std::declval<const S&>().finish(
                                                              std::declval<const typename S::Accumulator&>(), std::declval<float*>(),
                                                              std::size_t{})),
                                                          Score>>> : std::true_type {};

/// Optional: accumulators add exactly (Scorer::kExactMerge, Scorer::merge).
template <class S, class = void>
struct scorer_merges_exactly : std::false_type {};
template <class S>
struct scorer_merges_exactly<S, std::enable_if_t<S::kExactMerge>> : std::true_type {};

/// Optional fused hook: scorer.accumulate_model(acc, model, view, begin, count, remaining, best).
template <class Scorer, class Model, class View, class = void>
struct has_fused_scoring : std::false_type {};
template <class Scorer, class Model, class View>
struct has_fused_scoring<Scorer, Model, View,
                         std::void_t<decltype(std::declval<const Scorer&>().accumulate_model(
                             std::declval<typename Scorer::Accumulator&>(), std::declval<const Model&>(), std::declval<const View&>(),
                             Index{}, Index{}, std::size_t{}, std::declval<const Score&>()))>> : std::true_type {};

/// Optional fused hook for four hypotheses: scorer.accumulate_models4(acc, models, view, begin, count, remaining, best, more).
template <class Scorer, class Model, class View, class = void>
struct has_fused_scoring4 : std::false_type {};
template <class Scorer, class Model, class View>
struct has_fused_scoring4<Scorer, Model, View,
                          std::void_t<decltype(std::declval<const Scorer&>().accumulate_models4(
                              std::declval<typename Scorer::Accumulator* const*>(), std::declval<const Model* const*>(),
                              std::declval<const View&>(), Index{}, Index{}, std::size_t{}, std::declval<const Score&>(),
                              std::declval<bool*>()))>> : std::true_type {};

/// Optional: the scorer's own inlier band where it has one (MAGSAC++: k sigma_max), else the threshold.
template <class S, class = void>
struct scorer_has_band : std::false_type {};
template <class S>
struct scorer_has_band<S, std::void_t<decltype(std::declval<const S&>().band()), decltype(std::declval<const S&>().sigma_max())>>
    : std::true_type {};

template <class S, class = void>
struct bail_out_statistic_of : std::integral_constant<BailOutStatistic, BailOutStatistic::None> {};
template <class S>
struct bail_out_statistic_of<S, std::void_t<decltype(S::kBailOut)>> : std::integral_constant<BailOutStatistic, S::kBailOut> {};

}  // namespace detail

/// The statistic a scorer offers the bail-out test (None when it declares none).
template <class S>
inline constexpr BailOutStatistic bail_out_statistic_v = detail::bail_out_statistic_of<S>::value;

template <class S>
inline constexpr bool is_scorer_v = detail::scorer_has_accumulator<S>::value && detail::scorer_prepares<S>::value &&
                                    detail::scorer_accumulates<S>::value && detail::scorer_finishes<S>::value;

template <class S>
constexpr bool check_scorer() {
    static_assert(detail::scorer_has_accumulator<S>::value,
                  "shapesac: a Scorer needs a nested type `Accumulator` and `static constexpr bool kNeedsAllResiduals` "
                  "(consensus/scoring/contract.hpp)");
    static_assert(detail::scorer_prepares<S>::value, "shapesac: a Scorer needs `void prepare(const ScoringContext&)` (consensus/scoring/contract.hpp)");
    static_assert(detail::scorer_accumulates<S>::value,
                  "shapesac: a Scorer needs `bool accumulate(Accumulator&, const float* residuals, std::size_t count, "
                  "std::size_t remaining, const Score& best) const` (consensus/scoring/contract.hpp)");
    static_assert(detail::scorer_finishes<S>::value,
                  "shapesac: a Scorer needs `Score finish(const Accumulator&, float* all_residuals, std::size_t n) const` "
                  "(consensus/scoring/contract.hpp)");
    return true;
}

}  // namespace shapesac
