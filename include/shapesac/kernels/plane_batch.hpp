// shapesac/kernels/plane_batch.hpp — RANSAC's score for several planes in one
// pass over the points: each point's coordinates are loaded once and tested
// against four planes, so a batch of hypotheses costs a quarter of the loads
// of scoring them one by one (the engine forms batches; batch_scoring.hpp).
//
// Every count equals count_near_plane's (kernels/plane_distance.hpp) for the
// same plane, on every target: each distance is ((x nx + y ny) + z nz) + d,
// rounded after every operation, without FMA contraction, and only the order
// in which the points' verdicts are added differs (integer sums are exact).
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/plane_distance.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

/// The plane n . p + d = 0, with |n| = 1 for the distances to be metric.
struct PlaneCoefficients {
    float nx = 0.f, ny = 0.f, nz = 1.f, d = 0.f;
};

namespace scalar {

/// counts[k] = how many of points [0, count) satisfy |n_k . p + d_k| < t, k in [0, 4).
SHAPESAC_KERNEL_SCALAR inline void count_near_planes4(const float* x, const float* y, const float* z, Index count,
                                                      const PlaneCoefficients* planes, float t, std::size_t* counts) noexcept {
    SHAPESAC_NO_CONTRACT
    std::uint32_t inside[4] = {0, 0, 0, 0};
    for (Index i = 0; i < count; ++i)
        for (int k = 0; k < 4; ++k) {
            const PlaneCoefficients& p = planes[k];
            inside[k] += std::abs(x[i] * p.nx + y[i] * p.ny + z[i] * p.nz + p.d) < t ? 1u : 0u;
        }
    for (int k = 0; k < 4; ++k) counts[k] = inside[k];
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// One plane's broadcast coefficients.
struct Plane8 {
    __m256 nx, ny, nz, d;
};

SHAPESAC_KERNEL_AVX2 inline void count_near_planes4(const float* x, const float* y, const float* z, Index count,
                                                    const PlaneCoefficients* planes, float t, std::size_t* counts) noexcept {
    Plane8 p[4];
    for (int k = 0; k < 4; ++k)
        p[k] = {_mm256_set1_ps(planes[k].nx), _mm256_set1_ps(planes[k].ny), _mm256_set1_ps(planes[k].nz), _mm256_set1_ps(planes[k].d)};
    const __m256 vt = _mm256_set1_ps(t);
    // Lane counts per plane (a true compare is -1, subtracted).
    __m256i acc[4] = {_mm256_setzero_si256(), _mm256_setzero_si256(), _mm256_setzero_si256(), _mm256_setzero_si256()};
    Index i = 0;
    for (; i + 8 <= count; i += 8) {
        for (int k = 0; k < 4; ++k) {
            const __m256 r = plane_distance8(x + i, y + i, z + i, p[k].nx, p[k].ny, p[k].nz, p[k].d);
            acc[k] = _mm256_sub_epi32(acc[k], _mm256_castps_si256(_mm256_cmp_ps(r, vt, _CMP_LT_OQ)));
        }
    }
    std::size_t tail[4];
    scalar::count_near_planes4(x + i, y + i, z + i, count - i, planes, t, tail);
    for (int k = 0; k < 4; ++k) {
        __m128i s = _mm_add_epi32(_mm256_castsi256_si128(acc[k]), _mm256_extracti128_si256(acc[k], 1));
        s = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(1, 0, 3, 2)));
        s = _mm_add_epi32(s, _mm_shuffle_epi32(s, _MM_SHUFFLE(2, 3, 0, 1)));
        counts[k] = std::size_t(std::uint32_t(_mm_cvtsi128_si32(s))) + tail[k];
    }
}

}  // namespace avx2

namespace avx512 {

SHAPESAC_KERNEL_AVX512 inline void count_near_planes4(const float* x, const float* y, const float* z, Index count,
                                                      const PlaneCoefficients* planes, float t, std::size_t* counts) noexcept {
    __m512 nx[4], ny[4], nz[4], d[4];
    for (int k = 0; k < 4; ++k) {
        nx[k] = _mm512_set1_ps(planes[k].nx);
        ny[k] = _mm512_set1_ps(planes[k].ny);
        nz[k] = _mm512_set1_ps(planes[k].nz);
        d[k] = _mm512_set1_ps(planes[k].d);
    }
    const __m512 vt = _mm512_set1_ps(t);
    std::uint32_t inside[4] = {0, 0, 0, 0};
    Index i = 0;
    for (; i + 16 <= count; i += 16) {
        const __m512 vx = _mm512_loadu_ps(x + i), vy = _mm512_loadu_ps(y + i), vz = _mm512_loadu_ps(z + i);
        for (int k = 0; k < 4; ++k) {
            const __m512 xy = _mm512_add_ps(_mm512_mul_ps(vx, nx[k]), _mm512_mul_ps(vy, ny[k]));
            const __m512 r = _mm512_abs_ps(_mm512_add_ps(_mm512_add_ps(xy, _mm512_mul_ps(vz, nz[k])), d[k]));
            inside[k] += std::uint32_t(_mm_popcnt_u32(_mm512_cmp_ps_mask(r, vt, _CMP_LT_OQ)));
        }
    }
    std::size_t tail[4];
    scalar::count_near_planes4(x + i, y + i, z + i, count - i, planes, t, tail);
    for (int k = 0; k < 4; ++k) counts[k] = std::size_t(inside[k]) + tail[k];
}

}  // namespace avx512
#endif

/// counts[k] = how many of points [0, count) of the columns x, y, z lie
/// strictly within t of planes[k], for k in [0, 4), on the active target.
inline void count_near_planes4(const float* x, const float* y, const float* z, Index count, const PlaneCoefficients* planes, float t,
                               std::size_t* counts) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::count_near_planes4(x, y, z, count, planes, t, counts);
        case Target::Avx2: return avx2::count_near_planes4(x, y, z, count, planes, t, counts);
        default: break;
    }
#endif
    scalar::count_near_planes4(x, y, z, count, planes, t, counts);
}

/// counts[k] for each of `m` planes: four per pass, the rest one by one
/// (count_near_plane); the same counts as scoring each plane alone.
inline void count_near_planes(const float* x, const float* y, const float* z, Index count, const PlaneCoefficients* planes,
                              std::size_t m, float t, std::size_t* counts) noexcept {
    const std::size_t whole = m - m % 4;
    for (std::size_t k = 0; k < whole; k += 4) count_near_planes4(x, y, z, count, planes + k, t, counts + k);
    for (std::size_t k = whole; k < m; ++k)
        counts[k] = count_near_plane(x, y, z, count, planes[k].nx, planes[k].ny, planes[k].nz, planes[k].d, t);
}

}  // namespace shapesac::kernels
