// shapesac/kernels/finite_scan.hpp — does a contiguous run of floats hold a
// NaN or an infinity? The test before a cloud is taken as it is: a caller's
// points (an N x 3 block, in either order) are nearly always all finite, and
// one vectorised pass over the block says so; only when it does not are the
// rows with a bad coordinate counted one by one.
//
// The AVX2 version reads 32 floats per step (four independent lanes of
// exponent tests, or-ed together): a baseline x86-64 build of the scalar loop
// does a quarter of that per instruction.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/kernels/target.hpp>

#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

namespace scalar {

/// True when any of v[0, n) has an all-ones exponent (NaN or infinity).
inline bool any_non_finite(const float* v, std::ptrdiff_t n) noexcept {
    std::uint32_t seen = 0;
    for (std::ptrdiff_t i = 0; i < n; ++i) seen |= shapesac::detail::non_finite_bit(v[i]);
    return seen != 0;
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// All-ones lanes where the float's exponent is all ones.
SHAPESAC_KERNEL_AVX2 inline __m256i exponent_all_ones(const float* v) noexcept {
    const __m256i exponent = _mm256_set1_epi32(0x7f800000);
    const __m256i bits = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v));
    return _mm256_cmpeq_epi32(_mm256_and_si256(bits, exponent), exponent);
}

SHAPESAC_KERNEL_AVX2 inline bool any_non_finite(const float* v, std::ptrdiff_t n) noexcept {
    __m256i seen = _mm256_setzero_si256();
    std::ptrdiff_t i = 0;
    for (; i + 32 <= n; i += 32) {
        const __m256i a = _mm256_or_si256(exponent_all_ones(v + i), exponent_all_ones(v + i + 8));
        const __m256i b = _mm256_or_si256(exponent_all_ones(v + i + 16), exponent_all_ones(v + i + 24));
        seen = _mm256_or_si256(seen, _mm256_or_si256(a, b));
    }
    return !_mm256_testz_si256(seen, seen) || scalar::any_non_finite(v + i, n - i);
}

}  // namespace avx2
#endif

/// any_non_finite() on the active target.
inline bool any_non_finite(const float* v, std::ptrdiff_t n) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512:
        case Target::Avx2: return avx2::any_non_finite(v, n);
        default: break;
    }
#endif
    return scalar::any_non_finite(v, n);
}

}  // namespace shapesac::kernels
