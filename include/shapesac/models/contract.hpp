// shapesac/models/contract.hpp — what the sample-consensus engine asks of a model.
//
//   static constexpr std::size_t kSampleSize    points in a minimal sample
//   static constexpr std::size_t kMaxSolutions  models one minimal sample may give
//   static constexpr bool kNeedsNormals         whether solve/residuals read normals
//   static std::size_t solve(const View&, const Index* sample, Model* out)
//                                   the minimal solver: writes up to kMaxSolutions
//                                   models, returns how many (0: degenerate sample)
//   void residuals(const View&, Index begin, Index count, float* out) const
//                                   absolute distances of points [begin, begin + count)
//   static std::optional<Model> refit(const View&, const std::vector<Index>& inliers, const Model& start)
//                                   the non-minimal least-squares fit (empty when degenerate)
// Optional, each used when present: count_within(view, begin, count, t) (fused
// RANSAC scoring), inlier_moments(view, begin, count, t) with
// refit_from_moments(moments, start) (the streamed final refit).
#pragma once

#include <shapesac/core/types.hpp>

#include <cstddef>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {
namespace detail {

template <class M, class = void>
struct model_has_sizes : std::false_type {};
template <class M>
struct model_has_sizes<M, std::void_t<decltype(std::size_t(M::kSampleSize)), decltype(std::size_t(M::kMaxSolutions)),
                                      decltype(bool(M::kNeedsNormals))>> : std::true_type {};

template <class M, class View, class = void>
struct model_solves : std::false_type {};
template <class M, class View>
struct model_solves<M, View, std::void_t<decltype(std::size_t(M::solve(std::declval<const View&>(), std::declval<const Index*>(),
                                                                         std::declval<M*>())))>> : std::true_type {};

template <class M, class View, class = void>
struct model_has_residuals : std::false_type {};
template <class M, class View>
struct model_has_residuals<M, View, std::void_t<decltype(std::declval<const M&>().residuals(std::declval<const View&>(), Index{}, Index{},
                                                                                             std::declval<float*>()))>> : std::true_type {};

template <class M, class View, class = void>
struct model_refits : std::false_type {};
template <class M, class View>
struct model_refits<M, View, std::enable_if_t<std::is_convertible_v<decltype(M::refit(std::declval<const View&>(),
                                                                                   std::declval<const std::vector<Index>&>(),
                                                                                   std::declval<const M&>())),
                                                                 std::optional<M>>>> : std::true_type {};

/// Optional streamed refit: model.inlier_moments(view, begin, count, t) and
/// Model::refit_from_moments(moments, start).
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

}  // namespace detail

template <class M, class View>
inline constexpr bool is_consensus_model_v = detail::model_has_sizes<M>::value && detail::model_solves<M, View>::value &&
                                             detail::model_has_residuals<M, View>::value && detail::model_refits<M, View>::value;

template <class M, class View>
constexpr bool check_consensus_model() {
    static_assert(detail::model_has_sizes<M>::value,
                  "shapesac: a Model needs `static constexpr std::size_t kSampleSize`, `kMaxSolutions` and `static constexpr bool "
                  "kNeedsNormals` (models/contract.hpp)");
    static_assert(detail::model_solves<M, View>::value,
                  "shapesac: a Model needs `static std::size_t solve(const View&, const Index* sample, Model* out)` (models/contract.hpp)");
    static_assert(detail::model_has_residuals<M, View>::value,
                  "shapesac: a Model needs `void residuals(const View&, Index begin, Index count, float* out) const` (models/contract.hpp)");
    static_assert(detail::model_refits<M, View>::value,
                  "shapesac: a Model needs `static std::optional<Model> refit(const View&, const std::vector<Index>& inliers, const Model&)` "
                  "(models/contract.hpp)");
    return true;
}

}  // namespace shapesac
