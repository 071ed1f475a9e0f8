// shapesac/consensus/verification/contract.hpp — what the engine asks of a verification policy.
//
// Verification decides what may reject a hypothesis on a few points before
// it is scored on the whole cloud:
//   static constexpr bool kMayBailOut   the engine compiles the bail-out test (bail_out_test.hpp),
//                                       used when the scorer offers a BailOutStatistic
//   static constexpr bool kMaySprt      the engine compiles Wald's SPRT (sprt_verification.hpp);
//                                       then `const SprtVerification& sprt() const` gives its options
//   VerificationKind kind() const       which of them this fit runs (None, BailOut or Sprt)
// Rejections happen serially and in sample order, so results never depend on
// threads. Optional: kName.
#pragma once

#include <type_traits>
#include <utility>

namespace shapesac {

enum class VerificationKind { None, BailOut, Sprt };

namespace detail {

template <class V, class = void>
struct verification_has_flags : std::false_type {};
template <class V>
struct verification_has_flags<V, std::void_t<decltype(bool(V::kMayBailOut)), decltype(bool(V::kMaySprt)),
                                             decltype(VerificationKind(std::declval<const V&>().kind()))>> : std::true_type {};

}  // namespace detail

template <class V>
inline constexpr bool is_verification_v = detail::verification_has_flags<V>::value;

template <class V>
constexpr bool check_verification() {
    static_assert(detail::verification_has_flags<V>::value,
                  "shapesac: a Verification needs `static constexpr bool kMayBailOut`, `static constexpr bool kMaySprt` and "
                  "`VerificationKind kind() const` (consensus/verification/contract.hpp)");
    return true;
}

}  // namespace shapesac
