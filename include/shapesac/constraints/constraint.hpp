// shapesac/constraints/constraint.hpp — constraint predicates and their algebra.
//
// A constraint judges a candidate at the earliest stage it can:
//   accept_sample(view, sample, m)      the minimal sample (points too close, outside a region)
//   accept_hypothesis(model)            before scoring: the cheapest rejection (angle to an axis)
//   accept_consensus(model, consensus)  after scoring and refit (inlier share, centroid height)
// Each stage is optional; a missing stage accepts. The engine calls the first
// two as filters and `accepts(model, consensus)` — hypothesis and consensus
// stages together — on every candidate it would return, before and after a
// refit, so a refit never returns a model that breaks a constraint its
// hypothesis passed.
//
// Composition with &&, || and ! stays sound: an early stage of a composite
// rejects only when the whole composite must fail (so `!c` filters nothing
// early and is decided at the end).
#pragma once

#include <shapesac/core/types.hpp>

#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

/// What a consensus-stage predicate sees: the cloud and the candidate's inliers.
template <class View>
struct Consensus {
    const View& view;
    const std::vector<Index>& inliers;
    Index cloud_size() const noexcept { return view.size(); }
    double inlier_share() const noexcept { return view.size() ? double(inliers.size()) / double(view.size()) : 0.0; }
    /// Mean of the inlier points (zero for no inliers).
    Eigen::Vector3d centroid() const {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (const Index i : inliers) sum += view.point(i).template cast<double>();
        return inliers.empty() ? sum : Eigen::Vector3d(sum / double(inliers.size()));
    }
};

/// CRTP tag: only types deriving from Constraint take part in &&, ||, !.
template <class Derived>
struct Constraint {};

namespace detail {

template <class C, class View, class = void>
struct has_sample_stage : std::false_type {};
template <class C, class View>
struct has_sample_stage<C, View,
                        std::void_t<decltype(std::declval<const C&>().accept_sample(std::declval<const View&>(),
                                                                                    std::declval<const Index*>(), std::size_t{}))>>
    : std::true_type {};

template <class C, class M, class = void>
struct has_hypothesis_stage : std::false_type {};
template <class C, class M>
struct has_hypothesis_stage<C, M, std::void_t<decltype(std::declval<const C&>().accept_hypothesis(std::declval<const M&>()))>>
    : std::true_type {};

template <class C, class M, class View, class = void>
struct has_consensus_stage : std::false_type {};
template <class C, class M, class View>
struct has_consensus_stage<C, M, View,
                           std::void_t<decltype(std::declval<const C&>().accept_consensus(
                               std::declval<const M&>(), std::declval<const Consensus<View>&>()))>> : std::true_type {};

}  // namespace detail

/// Stage dispatch with do-nothing defaults; the engine calls only these.
template <class C, class View>
bool check_sample(const C& c, const View& view, const Index* sample, std::size_t m) {
    if constexpr (detail::has_sample_stage<C, View>::value) return c.accept_sample(view, sample, m);
    else return true;
}
template <class C, class M>
bool check_hypothesis(const C& c, const M& model) {
    if constexpr (detail::has_hypothesis_stage<C, M>::value) return c.accept_hypothesis(model);
    else return true;
}
template <class C, class M, class View>
bool check_consensus(const C& c, const M& model, const Consensus<View>& consensus) {
    if constexpr (detail::has_consensus_stage<C, M, View>::value) return c.accept_consensus(model, consensus);
    else return true;
}
/// The full verdict on a candidate the engine would return.
template <class C, class M, class View>
bool accepts(const C& c, const M& model, const Consensus<View>& consensus) {
    return check_hypothesis(c, model) && check_consensus(c, model, consensus);
}

/// Accepts everything; the engine's default (costs nothing).
struct NoConstraint : Constraint<NoConstraint> {};

template <class A, class B>
struct AllOf : Constraint<AllOf<A, B>> {
    A a;
    B b;
    AllOf(A a_, B b_) : a(std::move(a_)), b(std::move(b_)) {}
    template <class View>
    bool accept_sample(const View& v, const Index* s, std::size_t m) const {
        return check_sample(a, v, s, m) && check_sample(b, v, s, m);
    }
    template <class M>
    bool accept_hypothesis(const M& model) const {
        return check_hypothesis(a, model) && check_hypothesis(b, model);
    }
    // Only when a branch has one: otherwise the hypothesis stage has said
    // everything, and the engine skips the inlier list a consensus stage needs.
    template <class M, class View,
              std::enable_if_t<detail::has_consensus_stage<A, M, View>::value || detail::has_consensus_stage<B, M, View>::value, int> = 0>
    bool accept_consensus(const M& model, const Consensus<View>& c) const {
        return check_consensus(a, model, c) && check_consensus(b, model, c);
    }
};

template <class A, class B>
struct AnyOf : Constraint<AnyOf<A, B>> {
    A a;
    B b;
    AnyOf(A a_, B b_) : a(std::move(a_)), b(std::move(b_)) {}
    // Early stages reject only when both branches reject.
    template <class View>
    bool accept_sample(const View& v, const Index* s, std::size_t m) const {
        return check_sample(a, v, s, m) || check_sample(b, v, s, m);
    }
    template <class M>
    bool accept_hypothesis(const M& model) const {
        return check_hypothesis(a, model) || check_hypothesis(b, model);
    }
    // The final verdict: one branch must accept on all of its stages. Without
    // a consensus stage in either branch that is the hypothesis stage's verdict.
    template <class M, class View,
              std::enable_if_t<detail::has_consensus_stage<A, M, View>::value || detail::has_consensus_stage<B, M, View>::value, int> = 0>
    bool accept_consensus(const M& model, const Consensus<View>& c) const {
        return accepts(a, model, c) || accepts(b, model, c);
    }
};

template <class A>
struct NoneOf : Constraint<NoneOf<A>> {
    A a;
    explicit NoneOf(A a_) : a(std::move(a_)) {}
    // No early rejection is sound for a negation; decide on the whole candidate.
    template <class M, class View>
    bool accept_consensus(const M& model, const Consensus<View>& c) const {
        return !accepts(a, model, c);
    }
};

template <class A, class B>
AllOf<A, B> operator&&(const Constraint<A>& a, const Constraint<B>& b) {
    return {static_cast<const A&>(a), static_cast<const B&>(b)};
}
template <class A, class B>
AnyOf<A, B> operator||(const Constraint<A>& a, const Constraint<B>& b) {
    return {static_cast<const A&>(a), static_cast<const B&>(b)};
}
template <class A>
NoneOf<A> operator!(const Constraint<A>& a) {
    return NoneOf<A>(static_cast<const A&>(a));
}

// ---- user predicates as lambdas ----------------------------------------

template <class F>
struct SamplePredicate : Constraint<SamplePredicate<F>> {
    F f;
    explicit SamplePredicate(F f_) : f(std::move(f_)) {}
    template <class View>
    bool accept_sample(const View& v, const Index* s, std::size_t m) const { return f(v, s, m); }
};
template <class F>
struct HypothesisPredicate : Constraint<HypothesisPredicate<F>> {
    F f;
    explicit HypothesisPredicate(F f_) : f(std::move(f_)) {}
    template <class M>
    bool accept_hypothesis(const M& model) const { return f(model); }
};
template <class F>
struct ConsensusPredicate : Constraint<ConsensusPredicate<F>> {
    F f;
    explicit ConsensusPredicate(F f_) : f(std::move(f_)) {}
    template <class M, class View>
    bool accept_consensus(const M& model, const Consensus<View>& c) const { return f(model, c); }
};

/// `f(view, const Index* sample, size_t m) -> bool`
template <class F>
SamplePredicate<F> sample_constraint(F f) { return SamplePredicate<F>(std::move(f)); }
/// `f(const Model&) -> bool`, checked before scoring.
template <class F>
HypothesisPredicate<F> hypothesis_constraint(F f) { return HypothesisPredicate<F>(std::move(f)); }
/// `f(const Model&, const Consensus<View>&) -> bool`, checked after scoring and refit.
template <class F>
ConsensusPredicate<F> consensus_constraint(F f) { return ConsensusPredicate<F>(std::move(f)); }

}  // namespace shapesac
