// shapesac/consensus/samplers/contract.hpp — what the engine asks of a sampler.
//
// A Sampler is a copyable value that the engine holds const. Per fit():
//   typename S::State                      what one fit's draws need
//   State start(Index points, size_t m)    once, before the first draw; or, when
//   State start(const View&, size_t m)     the sampler reads the points (NAPSAC's grid)
//   void  draw(State&, Random&, size_t iteration, Index* out)
//                                          m distinct indices below `points` into out[0..m)
// The engine draws serially, in iteration order, from one seeded generator, so
// a sampler that takes its randomness only from `rng` is reproducible for every
// thread count. Optional: kName, its name in the runtime facade.
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>

namespace shapesac {
namespace detail {

template <class S, class = void>
struct sampler_has_state : std::false_type {};
template <class S>
struct sampler_has_state<S, std::void_t<typename S::State>> : std::true_type {};

template <class S, class = void>
struct sampler_starts_on_size : std::false_type {};
template <class S>
struct sampler_starts_on_size<S, std::void_t<decltype(std::declval<const S&>().start(Index{}, std::size_t{}))>> : std::true_type {};

/// Optional hook: start(view, m), for samplers that need the points.
template <class S, class View, class = void>
struct sampler_reads_view : std::false_type {};
template <class S, class View>
struct sampler_reads_view<S, View, std::void_t<decltype(std::declval<const S&>().start(std::declval<const View&>(), std::size_t{}))>>
    : std::true_type {};

template <class S, class = void>
struct sampler_draws : std::false_type {};
template <class S>
struct sampler_draws<S, std::void_t<decltype(std::declval<const S&>().draw(std::declval<typename S::State&>(), std::declval<Random&>(),
                                                                            std::size_t{}, std::declval<Index*>()))>> : std::true_type {};

}  // namespace detail

/// Whether S meets the sampler contract for clouds seen through View.
template <class S, class View>
inline constexpr bool is_sampler_v = detail::sampler_has_state<S>::value &&
                                     (detail::sampler_starts_on_size<S>::value || detail::sampler_reads_view<S, View>::value) &&
                                     detail::sampler_draws<S>::value;

/// One readable error per missing member (called where the engine is instantiated).
template <class S, class View>
constexpr bool check_sampler() {
    static_assert(detail::sampler_has_state<S>::value, "shapesac: a Sampler needs a nested type `State` (consensus/samplers/contract.hpp)");
    static_assert(detail::sampler_starts_on_size<S>::value || detail::sampler_reads_view<S, View>::value,
                  "shapesac: a Sampler needs `State start(Index points, std::size_t m) const` or "
                  "`State start(const View&, std::size_t m) const` (consensus/samplers/contract.hpp)");
    static_assert(detail::sampler_draws<S>::value,
                  "shapesac: a Sampler needs `void draw(State&, Random&, std::size_t iteration, Index* out) const` "
                  "(consensus/samplers/contract.hpp)");
    return true;
}

}  // namespace shapesac
