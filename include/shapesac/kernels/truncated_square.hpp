// shapesac/kernels/truncated_square.hpp — MSAC's cost of a block of points
// (Torr & Zisserman 2000, Eq. 6): the sum of min(r^2, t^2) and the count of
// r < t, over a buffer of residuals or fused with the plane distance over
// coordinate columns (one pass, no buffer).
//
// The float sum has one fixed order on every target: point i of the block
// goes to lane i mod 16, each lane adds in point order, and the 16 lanes are
// then folded pairwise (lane l += lane l + 8, then + 4, + 2, + 1). The scalar
// reference, AVX2 (two 8-lane registers) and AVX-512 (one 16-lane register)
// all add the same numbers in the same order, so the cost, and with it the
// chosen hypothesis, is bit-identical whichever runs, and the buffer and
// fused forms agree: the fused distance is rounded exactly as
// plane_residuals rounds it (kernels/plane_distance.hpp). Compilers may not
// reorder a float sum themselves; the lanes are what lets it vectorise.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/plane_distance.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

/// One block's truncated-quadratic cost and its inliers (r strictly below t).
struct TruncatedSquares {
    float cost = 0.f;
    std::size_t inliers = 0;
};

inline constexpr int kTruncatedLanes = 16;

namespace scalar {

/// The fixed pairwise fold of the 16 lanes (the order every target uses).
SHAPESAC_KERNEL_SCALAR inline float fold_lanes(float* lane) noexcept {
    SHAPESAC_NO_CONTRACT
    for (int half = kTruncatedLanes / 2; half >= 1; half /= 2)
        for (int l = 0; l < half; ++l) lane[l] += lane[l + half];
    return lane[0];
}

/// Points [from, count) of the block added into their lanes (i mod 16).
SHAPESAC_KERNEL_SCALAR inline std::uint32_t add_tail(const float* r, Index from, Index count, float t, float t2, float* lane) noexcept {
    SHAPESAC_NO_CONTRACT
    std::uint32_t inside = 0;
    for (Index i = from; i < count; ++i) {
        const float q = r[i] * r[i];
        lane[i % kTruncatedLanes] += q < t2 ? q : t2;
        inside += r[i] < t ? 1u : 0u;
    }
    return inside;
}

/// One whole step of 16 residuals into the 16 lanes; the count of r < t returned.
SHAPESAC_KERNEL_SCALAR inline std::uint32_t add_step(const float* r, float t, float t2, float* lane) noexcept {
    SHAPESAC_NO_CONTRACT
    std::uint32_t inside = 0;
    for (int l = 0; l < kTruncatedLanes; ++l) {
        const float q = r[l] * r[l];
        lane[l] += q < t2 ? q : t2;
        inside += r[l] < t ? 1u : 0u;
    }
    return inside;
}

/// sum of min(r_i^2, t2) and #(r_i < t) over residuals r[0, count).
SHAPESAC_KERNEL_SCALAR inline TruncatedSquares truncated_squares(const float* r, Index count, float t, float t2) noexcept {
    float lane[kTruncatedLanes] = {};
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes) inside += add_step(r + i, t, t2, lane);
    inside += add_tail(r, i, count, t, t2, lane);
    return {fold_lanes(lane), inside};
}

/// truncated_squares of the distances |nx x + ny y + nz z + d| of points
/// [0, count) of the columns, without storing them.
SHAPESAC_KERNEL_SCALAR inline TruncatedSquares plane_truncated_squares(const float* x, const float* y, const float* z, Index count,
                                                                       float nx, float ny, float nz, float d, float t, float t2) noexcept {
    float lane[kTruncatedLanes] = {};
    std::uint32_t inside = 0;
    float r[kTruncatedLanes];
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes) {
        plane_residuals(x + i, y + i, z + i, kTruncatedLanes, nx, ny, nz, d, r);
        inside += add_step(r, t, t2, lane);
    }
    const Index rest = count - i;
    plane_residuals(x + i, y + i, z + i, rest, nx, ny, nz, d, r);
    // The tail's points keep their block positions' lanes: i is a multiple of 16.
    inside += add_tail(r, 0, rest, t, t2, lane);
    return {fold_lanes(lane), inside};
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// Lanes [8k, 8k + 8) of one step: min(r^2, t2) added, the count of r < t returned.
SHAPESAC_KERNEL_AVX2 inline unsigned add_squares8(__m256 r, __m256 t, __m256 t2, __m256& lane) noexcept {
    lane = _mm256_add_ps(lane, _mm256_min_ps(_mm256_mul_ps(r, r), t2));
    return unsigned(_mm_popcnt_u32(unsigned(_mm256_movemask_ps(_mm256_cmp_ps(r, t, _CMP_LT_OQ)))));
}

SHAPESAC_KERNEL_AVX2 inline TruncatedSquares finish(__m256 lo, __m256 hi, std::uint32_t inside, const float* r, Index from, Index count,
                                                    float t, float t2) noexcept {
    alignas(32) float lane[kTruncatedLanes];
    _mm256_store_ps(lane, lo);
    _mm256_store_ps(lane + 8, hi);
    inside += scalar::add_tail(r, from, count, t, t2, lane);
    return {scalar::fold_lanes(lane), inside};
}

SHAPESAC_KERNEL_AVX2 inline TruncatedSquares truncated_squares(const float* r, Index count, float t, float t2) noexcept {
    const __m256 vt = _mm256_set1_ps(t), vt2 = _mm256_set1_ps(t2);
    __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes) {
        inside += add_squares8(_mm256_loadu_ps(r + i), vt, vt2, lo);
        inside += add_squares8(_mm256_loadu_ps(r + i + 8), vt, vt2, hi);
    }
    return finish(lo, hi, inside, r, i, count, t, t2);
}

SHAPESAC_KERNEL_AVX2 inline TruncatedSquares plane_truncated_squares(const float* x, const float* y, const float* z, Index count,
                                                                     float nx, float ny, float nz, float d, float t, float t2) noexcept {
    const __m256 vx = _mm256_set1_ps(nx), vy = _mm256_set1_ps(ny), vz = _mm256_set1_ps(nz), vd = _mm256_set1_ps(d);
    const __m256 vt = _mm256_set1_ps(t), vt2 = _mm256_set1_ps(t2);
    __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes) {
        inside += add_squares8(plane_distance8(x + i, y + i, z + i, vx, vy, vz, vd), vt, vt2, lo);
        inside += add_squares8(plane_distance8(x + i + 8, y + i + 8, z + i + 8, vx, vy, vz, vd), vt, vt2, hi);
    }
    float r[kTruncatedLanes];
    scalar::plane_residuals(x + i, y + i, z + i, count - i, nx, ny, nz, d, r);
    return finish(lo, hi, inside, r, 0, count - i, t, t2);
}

}  // namespace avx2

namespace avx512 {

SHAPESAC_KERNEL_AVX512 inline unsigned add_squares16(__m512 r, __m512 t, __m512 t2, __m512& lane) noexcept {
    // q < t2 ? q : t2, as the reference (a blend: g++ 12 warns on _mm512_min_ps's undefined source).
    const __m512 q = _mm512_mul_ps(r, r);
    lane = _mm512_add_ps(lane, _mm512_mask_blend_ps(_mm512_cmp_ps_mask(q, t2, _CMP_LT_OQ), t2, q));
    return unsigned(_mm_popcnt_u32(unsigned(_mm512_cmp_ps_mask(r, t, _CMP_LT_OQ))));
}

SHAPESAC_KERNEL_AVX512 inline TruncatedSquares finish(__m512 lanes, std::uint32_t inside, const float* r, Index from, Index count, float t,
                                                      float t2) noexcept {
    alignas(64) float lane[kTruncatedLanes];
    _mm512_store_ps(lane, lanes);
    inside += scalar::add_tail(r, from, count, t, t2, lane);
    return {scalar::fold_lanes(lane), inside};
}

SHAPESAC_KERNEL_AVX512 inline TruncatedSquares truncated_squares(const float* r, Index count, float t, float t2) noexcept {
    const __m512 vt = _mm512_set1_ps(t), vt2 = _mm512_set1_ps(t2);
    __m512 lanes = _mm512_setzero_ps();
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes) inside += add_squares16(_mm512_loadu_ps(r + i), vt, vt2, lanes);
    return finish(lanes, inside, r, i, count, t, t2);
}

SHAPESAC_KERNEL_AVX512 inline TruncatedSquares plane_truncated_squares(const float* x, const float* y, const float* z, Index count,
                                                                       float nx, float ny, float nz, float d, float t, float t2) noexcept {
    const __m512 vx = _mm512_set1_ps(nx), vy = _mm512_set1_ps(ny), vz = _mm512_set1_ps(nz), vd = _mm512_set1_ps(d);
    const __m512 vt = _mm512_set1_ps(t), vt2 = _mm512_set1_ps(t2);
    __m512 lanes = _mm512_setzero_ps();
    std::uint32_t inside = 0;
    Index i = 0;
    for (; i + kTruncatedLanes <= count; i += kTruncatedLanes)
        inside += add_squares16(plane_distance16(x + i, y + i, z + i, vx, vy, vz, vd), vt, vt2, lanes);
    float r[kTruncatedLanes];
    scalar::plane_residuals(x + i, y + i, z + i, count - i, nx, ny, nz, d, r);
    return finish(lanes, inside, r, 0, count - i, t, t2);
}

}  // namespace avx512
#endif

/// sum of min(r_i^2, t2) and #(r_i < t) over r[0, count), on the active target.
inline TruncatedSquares truncated_squares(const float* r, Index count, float t, float t2) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::truncated_squares(r, count, t, t2);
        case Target::Avx2: return avx2::truncated_squares(r, count, t, t2);
        default: break;
    }
#endif
    return scalar::truncated_squares(r, count, t, t2);
}

/// truncated_squares of the plane distances of points [0, count) of the
/// columns x, y, z, fused (no residual buffer), on the active target.
inline TruncatedSquares plane_truncated_squares(const float* x, const float* y, const float* z, Index count, float nx, float ny, float nz,
                                                float d, float t, float t2) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::plane_truncated_squares(x, y, z, count, nx, ny, nz, d, t, t2);
        case Target::Avx2: return avx2::plane_truncated_squares(x, y, z, count, nx, ny, nz, d, t, t2);
        default: break;
    }
#endif
    return scalar::plane_truncated_squares(x, y, z, count, nx, ny, nz, d, t, t2);
}

}  // namespace shapesac::kernels
