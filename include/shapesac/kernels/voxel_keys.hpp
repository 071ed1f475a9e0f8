// shapesac/kernels/voxel_keys.hpp — the voxel grid's sweeps over
// coordinates and sorted keys (spatial/voxel_grid.hpp): a column's range,
// the voxel index of every coordinate, and the number of distinct voxels in
// the sorted keys.
//
// The voxel index is floor(double(x) * inv), taken as truncation minus one
// where the truncation rounded up: SSE2 converts two doubles to int32 a step
// (cvttpd2dq), AVX2 four (chosen at run time, kernels/target.hpp). Every
// version gives the scalar reference's integers.
#pragma once

#include <shapesac/kernels/target.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

/// floor(v) for v in [-2^31, 2^31) without a libm call: truncation to int32
/// has a packed SSE2 instruction (cvttpd2dq), int64 has none before AVX-512.
inline std::int32_t floor_to_int32(double v) noexcept {
    const auto i = static_cast<std::int32_t>(v);
    return i - std::int32_t(v < double(i));
}

namespace scalar {

/// out[t] = floor(double(x[t]) * inv) - origin (mod 2^32) for t in [0, m),
/// every index within int32.
inline void voxel_offsets_int32(const float* x, std::size_t m, double inv, std::uint32_t origin, std::uint32_t* out) noexcept {
    for (std::size_t t = 0; t < m; ++t) out[t] = std::uint32_t(floor_to_int32(double(x[t]) * inv)) - origin;
}

/// Number of runs of equal (word >> lo) in n > 0 sorted words.
inline std::size_t count_runs(const std::uint64_t* v, std::size_t n, int lo) noexcept {
    std::size_t runs = 1;
    for (std::size_t r = 1; r < n; ++r) runs += std::size_t((v[r] >> lo) != (v[r - 1] >> lo));
    return runs;
}

/// Smallest and largest of n > 0 finite values.
inline void min_max(const float* x, std::size_t n, float& lo, float& hi) noexcept {
    float l = x[0], h = x[0];
    for (std::size_t i = 0; i < n; ++i) {
        l = std::min(l, x[i]);
        h = std::max(h, x[i]);
    }
    lo = l;
    hi = h;
}

}  // namespace scalar

/// scalar::voxel_offsets_int32() in SSE2, two coordinates a step.
inline void voxel_offsets_int32_sse2(const float* x, std::size_t m, double inv, std::uint32_t origin, std::uint32_t* out) noexcept {
    std::size_t t = 0;
#if SHAPESAC_KERNELS_X86
    const __m128d s = _mm_set1_pd(inv);
    const __m128i o = _mm_set1_epi32(static_cast<int>(origin));
    for (; t + 2 <= m; t += 2) {
        const __m128 f = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(x + t)));
        const __m128d v = _mm_mul_pd(_mm_cvtps_pd(f), s);
        const __m128i i = _mm_cvttpd_epi32(v);
        const __m128i up = _mm_shuffle_epi32(_mm_castpd_si128(_mm_cmplt_pd(v, _mm_cvtepi32_pd(i))), _MM_SHUFFLE(3, 3, 2, 0));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out + t), _mm_sub_epi32(_mm_add_epi32(i, up), o));
    }
#endif
    scalar::voxel_offsets_int32(x + t, m - t, inv, origin, out + t);
}

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// scalar::voxel_offsets_int32() in AVX2, four coordinates a step.
SHAPESAC_KERNEL_AVX2 inline void voxel_offsets_int32(const float* x, std::size_t m, double inv, std::uint32_t origin,
                                                     std::uint32_t* out) noexcept {
    const __m256d s = _mm256_set1_pd(inv);
    const __m128i o = _mm_set1_epi32(static_cast<int>(origin));
    const __m256i even = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
    std::size_t t = 0;
    for (; t + 4 <= m; t += 4) {
        const __m256d v = _mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(x + t)), s);
        const __m128i i = _mm256_cvttpd_epi32(v);
        const __m256d up64 = _mm256_cmp_pd(v, _mm256_cvtepi32_pd(i), _CMP_LT_OQ);
        const __m128i up = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(up64), even));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + t), _mm_sub_epi32(_mm_add_epi32(i, up), o));
    }
    scalar::voxel_offsets_int32(x + t, m - t, inv, origin, out + t);
}

}  // namespace avx2
#endif

/// scalar::voxel_offsets_int32() on the active target.
inline void voxel_offsets_int32(const float* x, std::size_t m, double inv, std::uint32_t origin, std::uint32_t* out) noexcept {
#if SHAPESAC_KERNELS_X86
    if (active_target() >= Target::Avx2) return avx2::voxel_offsets_int32(x, m, inv, origin, out);
    if (active_target() == Target::Scalar) return scalar::voxel_offsets_int32(x, m, inv, origin, out);
#endif
    voxel_offsets_int32_sse2(x, m, inv, origin, out);
}

/// scalar::count_runs() (SSE2: two words a
/// step; 64-bit lanes compare equal when both 32-bit halves do).
inline std::size_t count_runs(const std::uint64_t* v, std::size_t n, int lo) noexcept {
    std::size_t runs = 1, r = 1;
#if SHAPESAC_KERNELS_X86
    const __m128i high = _mm_set1_epi64x(static_cast<long long>(~((std::uint64_t(1) << lo) - 1)));
    const __m128i zero = _mm_setzero_si128();
    for (; r + 2 <= n; r += 2) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + r));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + r - 1));
        const __m128i eq = _mm_cmpeq_epi32(_mm_and_si128(_mm_xor_si128(a, b), high), zero);
        const __m128i eq64 = _mm_and_si128(eq, _mm_shuffle_epi32(eq, _MM_SHUFFLE(2, 3, 0, 1)));
        const int same = _mm_movemask_pd(_mm_castsi128_pd(eq64));
        runs += std::size_t(2 - (same & 1) - (same >> 1));
    }
#endif
    for (; r < n; ++r) runs += std::size_t((v[r] >> lo) != (v[r - 1] >> lo));
    return runs;
}

/// scalar::min_max() in one sweep, eight values a step (Eigen's minCoeff
/// and maxCoeff read the column twice).
inline void min_max(const float* x, std::size_t n, float& lo, float& hi) noexcept {
    std::size_t i = 0;
    float l = x[0], h = x[0];
#if SHAPESAC_KERNELS_X86
    if (n >= 8) {
        __m128 l0 = _mm_loadu_ps(x), h0 = l0, l1 = _mm_loadu_ps(x + 4), h1 = l1;
        for (i = 8; i + 8 <= n; i += 8) {
            const __m128 a = _mm_loadu_ps(x + i), b = _mm_loadu_ps(x + i + 4);
            l0 = _mm_min_ps(l0, a);
            h0 = _mm_max_ps(h0, a);
            l1 = _mm_min_ps(l1, b);
            h1 = _mm_max_ps(h1, b);
        }
        alignas(16) float lv[4], hv[4];
        _mm_store_ps(lv, _mm_min_ps(l0, l1));
        _mm_store_ps(hv, _mm_max_ps(h0, h1));
        for (int k = 0; k < 4; ++k) {
            l = std::min(l, lv[k]);
            h = std::max(h, hv[k]);
        }
    }
#endif
    for (; i < n; ++i) {
        l = std::min(l, x[i]);
        h = std::max(h, x[i]);
    }
    lo = l;
    hi = h;
}

}  // namespace shapesac::kernels
