// shapesac/kernels/narrow_columns.hpp — float64 x, y, z rows (the layout of a
// C-ordered N x 3 NumPy array, or of any double point buffer) into float32
// x, y, z columns, the layout the vectorised plane kernels read, counting on
// the way the rows that are not finite as float32 (a NaN or infinite
// coordinate, or a double beyond float's range).
//
// Each value is rounded to the nearest float (static_cast, as
// _mm256_cvtpd_ps under the default rounding mode), so every target writes
// the same bits. The AVX2 version converts 8 rows (24 doubles) per step and
// deinterleaves them with blends and one permutation per column; a baseline
// x86-64 build of the scalar loop cannot, because the compiler sees SSE2 only
// and does not vectorise the stride-3 reads.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/kernels/target.hpp>

#include <cstddef>

namespace shapesac::kernels {

namespace scalar {

/// Rows [0, n) of `rows` (x, y, z doubles, row after row) into the columns;
/// returns the number of rows with a coordinate that is not finite as float.
inline std::size_t narrow_columns(const double* rows, std::ptrdiff_t n, float* x, float* y, float* z) noexcept {
    std::size_t bad = 0;
    for (std::ptrdiff_t i = 0; i < n; ++i) {
        x[i] = static_cast<float>(rows[3 * i]);
        y[i] = static_cast<float>(rows[3 * i + 1]);
        z[i] = static_cast<float>(rows[3 * i + 2]);
        bad += shapesac::detail::non_finite_row(x[i], y[i], z[i]);
    }
    return bad;
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// One column of 8 interleaved rows held as a = rows 0-2 (x0 y0 z0 x1 y1 z1 x2 y2),
/// b = rows 2-5 (z2 x3 y3 z3 x4 y4 z4 x5), c = rows 5-7 (y5 z5 x6 y6 z6 x7 y7 z7):
/// blends pick the column's element at each position, then one permutation sorts them.
template <int FromB, int FromC>
SHAPESAC_KERNEL_AVX2 inline __m256 column_of(__m256 a, __m256 b, __m256 c, __m256i order) noexcept {
    return _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, FromB), c, FromC), order);
}

/// Doubles s[0, 8) as 8 floats.
SHAPESAC_KERNEL_AVX2 inline __m256 narrow8(const double* s) noexcept {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm256_cvtpd_ps(_mm256_loadu_pd(s))), _mm256_cvtpd_ps(_mm256_loadu_pd(s + 4)), 1);
}

/// All-ones where |v| <= FLT_MAX (finite), zero for NaN and infinities.
SHAPESAC_KERNEL_AVX2 inline __m256 finite_lanes(__m256 v) noexcept {
    const __m256 magnitude = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    return _mm256_cmp_ps(_mm256_and_ps(v, magnitude), _mm256_set1_ps(3.40282347e+38f), _CMP_LE_OQ);
}

SHAPESAC_KERNEL_AVX2 inline std::size_t narrow_columns(const double* rows, std::ptrdiff_t n, float* x, float* y, float* z) noexcept {
    // x sits at positions 0, 3, 6 of a; 1, 4, 7 of b; 2, 5 of c (y and z one
    // and two positions on): the blend masks, and the order that sorts each.
    const __m256i order_x = _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5);
    const __m256i order_y = _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6);
    const __m256i order_z = _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7);
    std::size_t bad = 0;
    std::ptrdiff_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const double* s = rows + 3 * i;
        const __m256 a = narrow8(s), b = narrow8(s + 8), c = narrow8(s + 16);
        const __m256 vx = column_of<0x92, 0x24>(a, b, c, order_x);
        const __m256 vy = column_of<0x24, 0x49>(a, b, c, order_y);
        const __m256 vz = column_of<0x49, 0x92>(a, b, c, order_z);
        _mm256_storeu_ps(x + i, vx);
        _mm256_storeu_ps(y + i, vy);
        _mm256_storeu_ps(z + i, vz);
        const __m256 all = _mm256_and_ps(_mm256_and_ps(finite_lanes(vx), finite_lanes(vy)), finite_lanes(vz));
        bad += std::size_t(_mm_popcnt_u32(~unsigned(_mm256_movemask_ps(all)) & 0xffu));
    }
    return bad + scalar::narrow_columns(rows + 3 * i, n - i, x + i, y + i, z + i);
}

}  // namespace avx2
#endif

/// The columns of rows [0, n) on the active target; the non-finite row count.
inline std::size_t narrow_columns(const double* rows, std::ptrdiff_t n, float* x, float* y, float* z) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512:
        case Target::Avx2: return avx2::narrow_columns(rows, n, x, y, z);
        default: break;
    }
#endif
    return scalar::narrow_columns(rows, n, x, y, z);
}

}  // namespace shapesac::kernels
