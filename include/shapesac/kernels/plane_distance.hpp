// shapesac/kernels/plane_distance.hpp — |n . p + d| over coordinate columns:
// the count of points strictly within a threshold (RANSAC's score, fused
// without a buffer) and the residuals themselves (MLESAC, LMedS, refits).
//
// Each point's distance is ((x nx + y ny) + z nz) + d, rounded after every
// operation, on every target; the count compares that rounded |distance|.
// `scalar` is the reference loop (a baseline build vectorises it with SSE2);
// AVX2 and AVX-512 versions are chosen at run time (kernels/target.hpp).
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

namespace scalar {

/// How many of points [0, count) satisfy |nx x + ny y + nz z + d| < t.
SHAPESAC_KERNEL_SCALAR inline std::size_t count_near_plane(const float* x, const float* y, const float* z, Index count, float nx,
                                                           float ny, float nz, float d, float t) noexcept {
    SHAPESAC_NO_CONTRACT
    std::uint32_t inside = 0;
    for (Index i = 0; i < count; ++i) inside += std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d) < t ? 1u : 0u;
    return inside;
}

/// out[i] = |nx x + ny y + nz z + d| for i in [0, count).
SHAPESAC_KERNEL_SCALAR inline void plane_residuals(const float* x, const float* y, const float* z, Index count, float nx, float ny,
                                                   float nz, float d, float* out) noexcept {
    SHAPESAC_NO_CONTRACT
    for (Index i = 0; i < count; ++i) out[i] = std::abs(x[i] * nx + y[i] * ny + z[i] * nz + d);
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

SHAPESAC_KERNEL_AVX2 inline __m256 plane_distance8(const float* x, const float* y, const float* z, __m256 nx, __m256 ny, __m256 nz,
                                                   __m256 d) noexcept {
    const __m256 xy = _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(x), nx), _mm256_mul_ps(_mm256_loadu_ps(y), ny));
    const __m256 s = _mm256_add_ps(_mm256_add_ps(xy, _mm256_mul_ps(_mm256_loadu_ps(z), nz)), d);
    return _mm256_andnot_ps(_mm256_set1_ps(-0.f), s);
}

SHAPESAC_KERNEL_AVX2 inline std::size_t count_near_plane(const float* x, const float* y, const float* z, Index count, float nx,
                                                         float ny, float nz, float d, float t) noexcept {
    const __m256 vx = _mm256_set1_ps(nx), vy = _mm256_set1_ps(ny), vz = _mm256_set1_ps(nz), vd = _mm256_set1_ps(d), vt = _mm256_set1_ps(t);
    // Two accumulators of lane counts (a true compare is -1, subtracted).
    __m256i a0 = _mm256_setzero_si256(), a1 = _mm256_setzero_si256();
    Index i = 0;
    for (; i + 16 <= count; i += 16) {
        const __m256 r0 = plane_distance8(x + i, y + i, z + i, vx, vy, vz, vd);
        const __m256 r1 = plane_distance8(x + i + 8, y + i + 8, z + i + 8, vx, vy, vz, vd);
        a0 = _mm256_sub_epi32(a0, _mm256_castps_si256(_mm256_cmp_ps(r0, vt, _CMP_LT_OQ)));
        a1 = _mm256_sub_epi32(a1, _mm256_castps_si256(_mm256_cmp_ps(r1, vt, _CMP_LT_OQ)));
    }
    for (; i + 8 <= count; i += 8)
        a0 = _mm256_sub_epi32(a0, _mm256_castps_si256(_mm256_cmp_ps(plane_distance8(x + i, y + i, z + i, vx, vy, vz, vd), vt, _CMP_LT_OQ)));
    const __m256i a = _mm256_add_epi32(a0, a1);
    __m128i s = _mm_add_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(1, 0, 3, 2)));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(2, 3, 0, 1)));
    return std::size_t(std::uint32_t(_mm_cvtsi128_si32(s))) + scalar::count_near_plane(x + i, y + i, z + i, count - i, nx, ny, nz, d, t);
}

SHAPESAC_KERNEL_AVX2 inline void plane_residuals(const float* x, const float* y, const float* z, Index count, float nx, float ny,
                                                 float nz, float d, float* out) noexcept {
    const __m256 vx = _mm256_set1_ps(nx), vy = _mm256_set1_ps(ny), vz = _mm256_set1_ps(nz), vd = _mm256_set1_ps(d);
    Index i = 0;
    for (; i + 8 <= count; i += 8) _mm256_storeu_ps(out + i, plane_distance8(x + i, y + i, z + i, vx, vy, vz, vd));
    scalar::plane_residuals(x + i, y + i, z + i, count - i, nx, ny, nz, d, out + i);
}

}  // namespace avx2

namespace avx512 {

SHAPESAC_KERNEL_AVX512 inline __m512 plane_distance16(const float* x, const float* y, const float* z, __m512 nx, __m512 ny, __m512 nz,
                                                      __m512 d) noexcept {
    const __m512 xy = _mm512_add_ps(_mm512_mul_ps(_mm512_loadu_ps(x), nx), _mm512_mul_ps(_mm512_loadu_ps(y), ny));
    const __m512 s = _mm512_add_ps(_mm512_add_ps(xy, _mm512_mul_ps(_mm512_loadu_ps(z), nz)), d);
    return _mm512_abs_ps(s);
}

SHAPESAC_KERNEL_AVX512 inline std::size_t count_near_plane(const float* x, const float* y, const float* z, Index count, float nx,
                                                           float ny, float nz, float d, float t) noexcept {
    const __m512 vx = _mm512_set1_ps(nx), vy = _mm512_set1_ps(ny), vz = _mm512_set1_ps(nz), vd = _mm512_set1_ps(d), vt = _mm512_set1_ps(t);
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + 32 <= count; i += 32) {
        const __mmask16 m0 = _mm512_cmp_ps_mask(plane_distance16(x + i, y + i, z + i, vx, vy, vz, vd), vt, _CMP_LT_OQ);
        const __mmask16 m1 = _mm512_cmp_ps_mask(plane_distance16(x + i + 16, y + i + 16, z + i + 16, vx, vy, vz, vd), vt, _CMP_LT_OQ);
        inside += std::uint32_t(_mm_popcnt_u32(unsigned(m0) | (unsigned(m1) << 16)));
    }
    for (; i + 16 <= count; i += 16)
        inside += std::uint32_t(_mm_popcnt_u32(_mm512_cmp_ps_mask(plane_distance16(x + i, y + i, z + i, vx, vy, vz, vd), vt, _CMP_LT_OQ)));
    return std::size_t(inside) + scalar::count_near_plane(x + i, y + i, z + i, count - i, nx, ny, nz, d, t);
}

SHAPESAC_KERNEL_AVX512 inline void plane_residuals(const float* x, const float* y, const float* z, Index count, float nx, float ny,
                                                   float nz, float d, float* out) noexcept {
    const __m512 vx = _mm512_set1_ps(nx), vy = _mm512_set1_ps(ny), vz = _mm512_set1_ps(nz), vd = _mm512_set1_ps(d);
    Index i = 0;
    for (; i + 16 <= count; i += 16) _mm512_storeu_ps(out + i, plane_distance16(x + i, y + i, z + i, vx, vy, vz, vd));
    scalar::plane_residuals(x + i, y + i, z + i, count - i, nx, ny, nz, d, out + i);
}

}  // namespace avx512
#endif

/// How many of points [0, count) of the columns x, y, z lie strictly within
/// t of the plane n . p + d = 0, on the active target.
inline std::size_t count_near_plane(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d,
                                    float t) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::count_near_plane(x, y, z, count, nx, ny, nz, d, t);
        case Target::Avx2: return avx2::count_near_plane(x, y, z, count, nx, ny, nz, d, t);
        default: break;
    }
#endif
    return scalar::count_near_plane(x, y, z, count, nx, ny, nz, d, t);
}

/// out[i] = |n . p_i + d| for i in [0, count), on the active target.
inline void plane_residuals(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz, float d,
                            float* out) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::plane_residuals(x, y, z, count, nx, ny, nz, d, out);
        case Target::Avx2: return avx2::plane_residuals(x, y, z, count, nx, ny, nz, d, out);
        default: break;
    }
#endif
    scalar::plane_residuals(x, y, z, count, nx, ny, nz, d, out);
}

}  // namespace shapesac::kernels
