// shapesac/kernels/height_band.hpp — points in a height band above a plane
// and inside an axis-aligned box of the plane's frame, four at a time.
//
// The tabletop pipeline (pipelines/tabletop/object_points.hpp) keeps the
// points floor < h < ceiling with h > gain z^2 (the band grows with the depth
// noise), h = hz . p + t_z their height, whose in-plane position
// (hx . p + t_x, hy . p + t_y) lies in the table outline's box. Most points
// leave at the height test, so the in-plane position is computed only for a
// step with a point in the band. The scalar reference, the SSE2 version
// (four points a step) and the AVX2 one (eight, chosen at run time,
// kernels/target.hpp) do the same float operations in the same order. The
// AVX2 version writes the points it keeps to a small buffer and the
// caller's visitor runs outside it, so the visitor inlines where it is
// written (a function under a `target` attribute does not inline its caller's
// lambdas on g++).
#pragma once

#include <shapesac/kernels/target.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace shapesac::kernels {

/// The band and the box, in the plane's frame (rows hx, hy, hz of the
/// rotation, translation t).
struct HeightBand {
    float hx_x, hx_y, hx_z, t_x;
    float hy_x, hy_y, hy_z, t_y;
    float hz_x, hz_y, hz_z, t_z;
    float ceiling, floor, gain;
    float lo_x, hi_x, lo_y, hi_y;
};

namespace scalar {

/// For each point i of [0, n - n % 4) in the band and the box, in ascending
/// order: visit(i, x_in_plane, y_in_plane). Returns n - n % 4, where a
/// caller's own loop takes over.
template <class Visit>
std::size_t for_each_in_band4(const float* X, const float* Y, const float* Z, std::size_t n, const HeightBand& b, Visit&& visit) {
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4)
        for (std::size_t i = k; i < k + 4; ++i) {
            const float x = X[i], y = Y[i], z = Z[i];
            const float height = b.hz_x * x + b.hz_y * y + b.hz_z * z + b.t_z;
            if (!((height < b.ceiling) & (height > b.floor) & (height > b.gain * z * z))) continue;
            const float tx = b.hx_x * x + b.hx_y * y + b.hx_z * z + b.t_x, ty = b.hy_x * x + b.hy_y * y + b.hy_z * z + b.t_y;
            if ((tx >= b.lo_x) & (tx <= b.hi_x) & (ty >= b.lo_y) & (ty <= b.hi_y)) visit(i, tx, ty);
        }
    return k;
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace sse2 {

/// scalar::for_each_in_band4() in SSE2.
template <class Visit>
std::size_t for_each_in_band4(const float* X, const float* Y, const float* Z, std::size_t n, const HeightBand& b, Visit&& visit) {
    const __m128 hz_x = _mm_set1_ps(b.hz_x), hz_y = _mm_set1_ps(b.hz_y), hz_z = _mm_set1_ps(b.hz_z), t_z = _mm_set1_ps(b.t_z);
    const __m128 hx_x = _mm_set1_ps(b.hx_x), hx_y = _mm_set1_ps(b.hx_y), hx_z = _mm_set1_ps(b.hx_z), t_x = _mm_set1_ps(b.t_x);
    const __m128 hy_x = _mm_set1_ps(b.hy_x), hy_y = _mm_set1_ps(b.hy_y), hy_z = _mm_set1_ps(b.hy_z), t_y = _mm_set1_ps(b.t_y);
    const __m128 v_ceiling = _mm_set1_ps(b.ceiling), v_floor = _mm_set1_ps(b.floor), v_gain = _mm_set1_ps(b.gain);
    const __m128 lo_x = _mm_set1_ps(b.lo_x), hi_x = _mm_set1_ps(b.hi_x), lo_y = _mm_set1_ps(b.lo_y), hi_y = _mm_set1_ps(b.hi_y);
    alignas(16) float txs[4], tys[4];
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        const __m128 x = _mm_loadu_ps(X + k), y = _mm_loadu_ps(Y + k), z = _mm_loadu_ps(Z + k);
        const __m128 height = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(hz_x, x), _mm_mul_ps(hz_y, y)), _mm_mul_ps(hz_z, z)), t_z);
        const __m128 in = _mm_and_ps(_mm_and_ps(_mm_cmplt_ps(height, v_ceiling), _mm_cmpgt_ps(height, v_floor)),
                                     _mm_cmpgt_ps(height, _mm_mul_ps(_mm_mul_ps(v_gain, z), z)));
        int bits = _mm_movemask_ps(in);
        if (bits == 0) continue;
        const __m128 tx = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(hx_x, x), _mm_mul_ps(hx_y, y)), _mm_mul_ps(hx_z, z)), t_x);
        const __m128 ty = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(hy_x, x), _mm_mul_ps(hy_y, y)), _mm_mul_ps(hy_z, z)), t_y);
        bits &= _mm_movemask_ps(_mm_and_ps(_mm_and_ps(_mm_cmpge_ps(tx, lo_x), _mm_cmple_ps(tx, hi_x)),
                                           _mm_and_ps(_mm_cmpge_ps(ty, lo_y), _mm_cmple_ps(ty, hi_y))));
        if (bits == 0) continue;
        _mm_store_ps(txs, tx);
        _mm_store_ps(tys, ty);
        for (; bits != 0; bits &= bits - 1) {
            const std::size_t lane = std::size_t(__builtin_ctz(unsigned(bits)));
            visit(k + lane, txs[lane], tys[lane]);
        }
    }
    return k;
}

}  // namespace sse2

namespace avx2 {

/// The points of [0, n - n % 8) in the band and the box, eight a step: their
/// indices and in-plane positions to index, txs, tys in ascending order;
/// returns how many (at most n).
SHAPESAC_KERNEL_AVX2 inline std::size_t in_band8(const float* X, const float* Y, const float* Z, std::size_t n, const HeightBand& b,
                                                 std::uint32_t* index, float* txs, float* tys) noexcept {
    const __m256 hz_x = _mm256_set1_ps(b.hz_x), hz_y = _mm256_set1_ps(b.hz_y), hz_z = _mm256_set1_ps(b.hz_z), t_z = _mm256_set1_ps(b.t_z);
    const __m256 hx_x = _mm256_set1_ps(b.hx_x), hx_y = _mm256_set1_ps(b.hx_y), hx_z = _mm256_set1_ps(b.hx_z), t_x = _mm256_set1_ps(b.t_x);
    const __m256 hy_x = _mm256_set1_ps(b.hy_x), hy_y = _mm256_set1_ps(b.hy_y), hy_z = _mm256_set1_ps(b.hy_z), t_y = _mm256_set1_ps(b.t_y);
    const __m256 v_ceiling = _mm256_set1_ps(b.ceiling), v_floor = _mm256_set1_ps(b.floor), v_gain = _mm256_set1_ps(b.gain);
    const __m256 lo_x = _mm256_set1_ps(b.lo_x), hi_x = _mm256_set1_ps(b.hi_x), lo_y = _mm256_set1_ps(b.lo_y), hi_y = _mm256_set1_ps(b.hi_y);
    alignas(32) float tx8[8], ty8[8];
    std::size_t found = 0;
    for (std::size_t k = 0; k + 8 <= n; k += 8) {
        const __m256 x = _mm256_loadu_ps(X + k), y = _mm256_loadu_ps(Y + k), z = _mm256_loadu_ps(Z + k);
        const __m256 height =
            _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(hz_x, x), _mm256_mul_ps(hz_y, y)), _mm256_mul_ps(hz_z, z)), t_z);
        // The SSE2 compares' predicates (cmplt/cmpgt/cmpge/cmple: ordered, signalling).
        const __m256 in = _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(height, v_ceiling, _CMP_LT_OS), _mm256_cmp_ps(height, v_floor, _CMP_GT_OS)),
                                        _mm256_cmp_ps(height, _mm256_mul_ps(_mm256_mul_ps(v_gain, z), z), _CMP_GT_OS));
        int bits = _mm256_movemask_ps(in);
        if (bits == 0) continue;
        const __m256 tx =
            _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(hx_x, x), _mm256_mul_ps(hx_y, y)), _mm256_mul_ps(hx_z, z)), t_x);
        const __m256 ty =
            _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(hy_x, x), _mm256_mul_ps(hy_y, y)), _mm256_mul_ps(hy_z, z)), t_y);
        bits &= _mm256_movemask_ps(_mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(tx, lo_x, _CMP_GE_OS), _mm256_cmp_ps(tx, hi_x, _CMP_LE_OS)),
                                                 _mm256_and_ps(_mm256_cmp_ps(ty, lo_y, _CMP_GE_OS), _mm256_cmp_ps(ty, hi_y, _CMP_LE_OS))));
        if (bits == 0) continue;
        _mm256_store_ps(tx8, tx);
        _mm256_store_ps(ty8, ty);
        for (; bits != 0; bits &= bits - 1) {
            const int lane = __builtin_ctz(unsigned(bits));
            index[found] = std::uint32_t(k) + std::uint32_t(lane);
            txs[found] = tx8[lane];
            tys[found] = ty8[lane];
            ++found;
        }
    }
    return found;
}

}  // namespace avx2
#endif

/// For each point i of [0, n - n % 4) in the band and the box, in ascending
/// order: visit(i, x_in_plane, y_in_plane), on the active target. Returns
/// n - n % 4, where a caller's own loop takes over.
template <class Visit>
std::size_t for_each_in_band4(const float* X, const float* Y, const float* Z, std::size_t n, const HeightBand& b, Visit&& visit) {
#if SHAPESAC_KERNELS_X86
    const Target target = active_target();
    if (target >= Target::Avx2) {
        constexpr std::size_t kChunk = 256;  // the buffer of kept points stays in L1
        std::uint32_t index[kChunk];
        float txs[kChunk], tys[kChunk];
        const std::size_t whole = n - n % 8;
        std::size_t k = 0;
        while (k < whole) {
            const std::size_t m = std::min(kChunk, whole - k);
            const std::size_t found = avx2::in_band8(X + k, Y + k, Z + k, m, b, index, txs, tys);
            for (std::size_t j = 0; j < found; ++j) visit(k + index[j], txs[j], tys[j]);
            k += m;
        }
        return k + sse2::for_each_in_band4(X + k, Y + k, Z + k, n - k, b, [&](std::size_t i, float tx, float ty) { visit(k + i, tx, ty); });
    }
    if (target == Target::Sse2) return sse2::for_each_in_band4(X, Y, Z, n, b, visit);
#endif
    return scalar::for_each_in_band4(X, Y, Z, n, b, visit);
}

}  // namespace shapesac::kernels
