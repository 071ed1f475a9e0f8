// shapesac/consensus/refinement/contract.hpp — what the engine asks of a refiner.
//
// A Refiner says what happens to a winning hypothesis:
//   static constexpr std::size_t kLocalIterations
//       LO-RANSAC's inner refits on every new best (0: none); the engine
//       reselects the inliers within 3 t, 2 t, then t and refits by
//       Model::refit while the score improves (Lebeda, Matas & Chum 2012);
//   static constexpr bool kFinalRefit
//       one least-squares refit (Model::refit) of the final inliers.
// Optional: refine(view, model, sigma_max, block, buffer) returning a
// RefinedFit (refinement/sigma_consensus_refiner.hpp) replaces the final refit
// by the refiner's own (MAGSAC++'s sigma-consensus++). Optional:
// refine_locally(view, model, sigma_max, block, buffer), the same shape, runs
// on every new best before it is compared again (local optimisation by the
// refiner's own steps). Every refined model meets the constraints again or is
// dropped. Optional: kName.
#pragma once

#include <shapesac/core/types.hpp>

#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>

namespace shapesac {

/// What a refiner with a refine() hook returns to the engine.
template <class Model>
struct RefinedFit {
    std::optional<Model> model;     ///< empty: keep the hypothesis
    double sigma = 0.0;             ///< the estimated noise scale, metres
    double inlier_threshold = 0.0;  ///< distance of the final inliers
    std::size_t refits = 0;
    /// The model maximises the refiner's own objective, not the scorer's
    /// (the EM's likelihood at the estimated noise, mixture_em.hpp): the
    /// engine keeps it when the constraints hold, without comparing scores.
    bool own_objective = false;
};

namespace detail {

template <class R, class = void>
struct refiner_has_flags : std::false_type {};
template <class R>
struct refiner_has_flags<R, std::void_t<decltype(std::size_t(R::kLocalIterations)), decltype(bool(R::kFinalRefit))>> : std::true_type {};

/// Optional hook: refiner.refine(view, model, sigma_max, block, buffer).
template <class Refiner, class Model, class View, class = void>
struct refiner_refines : std::false_type {};
template <class Refiner, class Model, class View>
struct refiner_refines<Refiner, Model, View,
                       std::void_t<decltype(std::declval<const Refiner&>().refine(std::declval<const View&>(), std::declval<const Model&>(),
                                                                                  0.0, Index{}, std::declval<float*>()))>> : std::true_type {};

/// Optional hook: refiner.refine_locally(view, model, sigma_max, block, buffer).
template <class Refiner, class Model, class View, class = void>
struct refiner_refines_locally : std::false_type {};
template <class Refiner, class Model, class View>
struct refiner_refines_locally<
    Refiner, Model, View,
    std::void_t<decltype(std::declval<const Refiner&>().refine_locally(std::declval<const View&>(), std::declval<const Model&>(), 0.0,
                                                                       Index{}, std::declval<float*>()))>> : std::true_type {};

}  // namespace detail

template <class R>
inline constexpr bool is_refiner_v = detail::refiner_has_flags<R>::value;

template <class R>
constexpr bool check_refiner() {
    static_assert(detail::refiner_has_flags<R>::value,
                  "shapesac: a Refiner needs `static constexpr std::size_t kLocalIterations` and `static constexpr bool kFinalRefit` "
                  "(consensus/refinement/contract.hpp)");
    return true;
}

}  // namespace shapesac
