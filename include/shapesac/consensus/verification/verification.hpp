// shapesac/consensus/verification/verification.hpp — the verification slot: what may reject
// a hypothesis on a few points before it is scored on the whole cloud.
//
//   DefaultVerification   the engine's bail-out test (bail_out_test.hpp) where
//                         the scorer allows it (RANSAC's count, MSAC's cost);
//                         the default of every estimator
//   NoVerification        every hypothesis is scored (its early exit against
//                         the best still applies)
//   SprtVerification      Wald's sequential test with adaptive epsilon and
//                         delta (sprt_verification.hpp), for any scorer
//   AnyVerification       one of the three chosen at run time (command lines)
//
// A policy says at compile time which tests it may run (kMayBailOut,
// kMaySprt) and at run time which one it runs (kind()); the default's kind()
// is a constant, so the default engine compiles to what it was.
#pragma once

#include <shapesac/consensus/verification/contract.hpp>
#include <shapesac/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <string>

namespace shapesac {

inline const char* to_string(VerificationKind k) noexcept {
    switch (k) {
        case VerificationKind::None: return "none";
        case VerificationKind::BailOut: return "bailout";
        case VerificationKind::Sprt: return "sprt";
    }
    return "unknown";
}

/// "none", "bailout", "sprt" (any case); anything else throws naming the choices.
inline VerificationKind verification_from_string(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const auto k : {VerificationKind::None, VerificationKind::BailOut, VerificationKind::Sprt})
        if (name == to_string(k)) return k;
    detail::throw_invalid("unknown verification '" + name + "' (choose none, bailout or sprt)");
}

struct DefaultVerification {
    static constexpr const char* kName = "bailout";
    static constexpr bool kMayBailOut = true;
    static constexpr bool kMaySprt = false;
    static constexpr VerificationKind kind() noexcept { return VerificationKind::BailOut; }
};
using BailOutVerification = DefaultVerification;

struct NoVerification {
    static constexpr const char* kName = "none";
    static constexpr bool kMayBailOut = false;
    static constexpr bool kMaySprt = false;
    static constexpr VerificationKind kind() noexcept { return VerificationKind::None; }
};

}  // namespace shapesac
