// shapesac/kernels/exact_sqrt.hpp — correctly rounded square roots of a float
// array, in place.
//
// The models' residuals take square roots of whole blocks. Eigen's packed
// float sqrt (under its default EIGEN_FAST_MATH) is a reciprocal-square-root
// estimate and one Newton step, whose last bits depend on the CPU's estimate
// table (and differ on NEON), and Eigen applies it only from the first
// 16-byte aligned output element, the head and tail going through std::sqrt:
// a residual then depended on where the output buffer lay. IEEE-754 square
// roots are correctly rounded on every target (SSE2 sqrtps, std::sqrt), so
// this kernel gives the same bits everywhere.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>

namespace shapesac::kernels {

namespace scalar {

/// v[k] = sqrt(v[k]) for k < n (NaN stays NaN, +inf stays +inf, -x gives NaN).
inline void sqrt_in_place(float* v, Index n) noexcept {
    for (Index k = 0; k < n; ++k) v[k] = std::sqrt(v[k]);
}

}  // namespace scalar

/// scalar::sqrt_in_place(), four lanes a step on x86-64 (sqrtps is exact).
inline void sqrt_in_place(float* v, Index n) noexcept {
#if SHAPESAC_KERNELS_X86
    Index k = 0;
    for (; k + 4 <= n; k += 4) _mm_storeu_ps(v + k, _mm_sqrt_ps(_mm_loadu_ps(v + k)));
    scalar::sqrt_in_place(v + k, n - k);
#else
    scalar::sqrt_in_place(v, n);
#endif
}

}  // namespace shapesac::kernels
