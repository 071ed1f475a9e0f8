// shapesac/consensus/refinement/refiners.hpp — what happens to a winning hypothesis.
//
//   NoRefit            the minimal-sample model as it is
//   LeastSquares       one non-minimal refit on the final inliers (PCL's
//                      optimizeModelCoefficients), inliers then re-selected
//   LocalOptimization  LO-RANSAC (Chum, Matas & Kittler 2003): on every new
//                      best, iterated reselect-and-refit while the score
//                      improves; then the final refit as LeastSquares
// The engine checks the constraints on every refined model and keeps the
// unrefined one when a refit would break them.
#pragma once

#include <shapesac/consensus/refinement/contract.hpp>

#include <cstddef>

namespace shapesac {

struct NoRefit {
    static constexpr const char* kName = "none";
    static constexpr bool kFinalRefit = false;
    static constexpr std::size_t kLocalIterations = 0;
};

struct LeastSquares {
    static constexpr const char* kName = "least_squares";
    static constexpr bool kFinalRefit = true;
    static constexpr std::size_t kLocalIterations = 0;
};

template <std::size_t Iterations = 4>
struct LocalOptimizationT {
    static constexpr const char* kName = "local_optimization";
    static constexpr bool kFinalRefit = true;
    static constexpr std::size_t kLocalIterations = Iterations;
};
using LocalOptimization = LocalOptimizationT<4>;

}  // namespace shapesac
