// shapesac/kernels/plane_moments.hpp — the lane sums behind the plane's
// streamed least-squares refit (Plane::inlier_moments): for every point
// within t, its frame coordinates (a, b, u) relative to a reference point and
// their products, added into 8 lanes (point i into lane i mod 8).
//
// With p the point, q = p - reference and R the frame's rows (e1, e2, n):
//   a = ((qx R00 + qy R01) + qz R02) w,  b = ((qx R10 + qy R11) + qz R12) w,
//   u = (((qx R20 + qy R21) + qz R22) + ru) w,  w = 1 if r < t else 0,
// and each lane adds a, b, u, aa, ab, au, bb, bu, uu and w in point order,
// every operation rounded, no FMA. The scalar reference and the AVX2
// version (chosen at run time on AVX2 and AVX-512 machines: 8 lanes, so the
// sums are the reference's bit for bit) compute exactly that. The residuals r
// come from a buffer (moment_lanes) or, over contiguous columns, from the
// plane computed in the same pass (moment_lanes_fused), rounded as
// kernels/plane_distance.hpp rounds them: one read of the points, not two.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/plane_distance.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>
#include <cstring>

namespace shapesac::kernels {

inline constexpr int kMomentLanes = 8;
inline constexpr int kMomentSums = 10;  ///< a b u aa ab au bb bu uu, and the count

/// The frame and reference of one block: rows R (row-major), the reference
/// point and its signed distance ru.
struct MomentFrame {
    float r[9];
    float rx, ry, rz, ru;
};

/// The plane whose distances select the points: r = |n . p + d| < t.
struct PlaneOfMoments {
    float nx, ny, nz, d;
};

namespace scalar {

/// Point i of the columns (stride `step`) into lane `lane` of acc.
SHAPESAC_KERNEL_SCALAR inline void add_moment_point(const float* px, const float* py, const float* pz, std::ptrdiff_t at, float r, float t,
                                                    const MomentFrame& f, float (*acc)[kMomentLanes], int lane) noexcept {
    SHAPESAC_NO_CONTRACT
    const float w = r < t ? 1.f : 0.f;
    const float qx = px[at] - f.rx, qy = py[at] - f.ry, qz = pz[at] - f.rz;
    const float a = (qx * f.r[0] + qy * f.r[1] + qz * f.r[2]) * w;
    const float b = (qx * f.r[3] + qy * f.r[4] + qz * f.r[5]) * w;
    const float u = (qx * f.r[6] + qy * f.r[7] + qz * f.r[8] + f.ru) * w;
    acc[0][lane] += a;
    acc[1][lane] += b;
    acc[2][lane] += u;
    acc[3][lane] += a * a;
    acc[4][lane] += a * b;
    acc[5][lane] += a * u;
    acc[6][lane] += b * b;
    acc[7][lane] += b * u;
    acc[8][lane] += u * u;
    acc[9][lane] += w;
}

/// Points [0, count) of columns with stride `step` (count a multiple of 8),
/// residuals r, into the lanes of acc.
SHAPESAC_KERNEL_SCALAR inline void moment_lanes(const float* px, const float* py, const float* pz, std::ptrdiff_t step, const float* r,
                                                std::ptrdiff_t count, float t, const MomentFrame& f, float (*acc)[kMomentLanes]) noexcept {
    // The sums in a local array: `acc` might alias the points, which would
    // keep the compiler from holding the lanes in registers.
    float lanes[kMomentSums][kMomentLanes];
    std::memcpy(lanes, acc, sizeof lanes);
    for (std::ptrdiff_t i = 0; i + kMomentLanes <= count; i += kMomentLanes)
        for (int lane = 0; lane < kMomentLanes; ++lane) add_moment_point(px, py, pz, (i + lane) * step, r[i + lane], t, f, lanes, lane);
    std::memcpy(acc, lanes, sizeof lanes);
}

/// moment_lanes() over contiguous columns with each residual computed on the
/// way, r = |((x nx + y ny) + z nz) + d| rounded as kernels/plane_distance.hpp
/// rounds it: the same sums as plane_residuals() into a buffer and then
/// moment_lanes(), with one pass over the points instead of two.
SHAPESAC_KERNEL_SCALAR inline void moment_lanes_fused(const float* px, const float* py, const float* pz, std::ptrdiff_t count,
                                                      const PlaneOfMoments& plane, float t, const MomentFrame& f,
                                                      float (*acc)[kMomentLanes]) noexcept {
    SHAPESAC_NO_CONTRACT
    float lanes[kMomentSums][kMomentLanes];
    std::memcpy(lanes, acc, sizeof lanes);
    float r[kMomentLanes];
    for (std::ptrdiff_t i = 0; i + kMomentLanes <= count; i += kMomentLanes) {
        for (int lane = 0; lane < kMomentLanes; ++lane)
            r[lane] = std::abs(px[i + lane] * plane.nx + py[i + lane] * plane.ny + pz[i + lane] * plane.nz + plane.d);
        for (int lane = 0; lane < kMomentLanes; ++lane) add_moment_point(px, py, pz, i + lane, r[lane], t, f, lanes, lane);
    }
    std::memcpy(acc, lanes, sizeof lanes);
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// (qx m0 + qy m1) + qz m2, rounded after each operation.
SHAPESAC_KERNEL_AVX2 inline __m256 frame_row(__m256 qx, __m256 qy, __m256 qz, const __m256* m) noexcept {
    return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(qx, m[0]), _mm256_mul_ps(qy, m[1])), _mm256_mul_ps(qz, m[2]));
}

/// The moment lanes' constants: the threshold, the reference and the frame rows.
struct MomentConstants {
    __m256 t, one, rx, ry, rz, ru, m[9];
};

SHAPESAC_KERNEL_AVX2 inline MomentConstants moment_constants(float t, const MomentFrame& f) noexcept {
    MomentConstants c;
    c.t = _mm256_set1_ps(t);
    c.one = _mm256_set1_ps(1.f);
    c.rx = _mm256_set1_ps(f.rx);
    c.ry = _mm256_set1_ps(f.ry);
    c.rz = _mm256_set1_ps(f.rz);
    c.ru = _mm256_set1_ps(f.ru);
    for (int k = 0; k < 9; ++k) c.m[k] = _mm256_set1_ps(f.r[k]);
    return c;
}

/// Points i .. i + 7 with residuals r into the lane sums s.
SHAPESAC_KERNEL_AVX2 inline void add_moment_points(const float* px, const float* py, const float* pz, __m256 r, const MomentConstants& c,
                                                   __m256* s) noexcept {
    const __m256 w = _mm256_and_ps(_mm256_cmp_ps(r, c.t, _CMP_LT_OQ), c.one);
    const __m256 qx = _mm256_sub_ps(_mm256_loadu_ps(px), c.rx);
    const __m256 qy = _mm256_sub_ps(_mm256_loadu_ps(py), c.ry);
    const __m256 qz = _mm256_sub_ps(_mm256_loadu_ps(pz), c.rz);
    const __m256 a = _mm256_mul_ps(frame_row(qx, qy, qz, c.m), w);
    const __m256 b = _mm256_mul_ps(frame_row(qx, qy, qz, c.m + 3), w);
    const __m256 u = _mm256_mul_ps(_mm256_add_ps(frame_row(qx, qy, qz, c.m + 6), c.ru), w);
    s[0] = _mm256_add_ps(s[0], a);
    s[1] = _mm256_add_ps(s[1], b);
    s[2] = _mm256_add_ps(s[2], u);
    s[3] = _mm256_add_ps(s[3], _mm256_mul_ps(a, a));
    s[4] = _mm256_add_ps(s[4], _mm256_mul_ps(a, b));
    s[5] = _mm256_add_ps(s[5], _mm256_mul_ps(a, u));
    s[6] = _mm256_add_ps(s[6], _mm256_mul_ps(b, b));
    s[7] = _mm256_add_ps(s[7], _mm256_mul_ps(b, u));
    s[8] = _mm256_add_ps(s[8], _mm256_mul_ps(u, u));
    s[9] = _mm256_add_ps(s[9], w);
}

SHAPESAC_KERNEL_AVX2 inline void moment_lanes(const float* px, const float* py, const float* pz, const float* r, std::ptrdiff_t count,
                                              float t, const MomentFrame& f, float (*acc)[kMomentLanes]) noexcept {
    __m256 s[kMomentSums];
    for (int k = 0; k < kMomentSums; ++k) s[k] = _mm256_loadu_ps(acc[k]);
    const MomentConstants c = moment_constants(t, f);
    for (std::ptrdiff_t i = 0; i + kMomentLanes <= count; i += kMomentLanes) add_moment_points(px + i, py + i, pz + i, _mm256_loadu_ps(r + i), c, s);
    for (int k = 0; k < kMomentSums; ++k) _mm256_storeu_ps(acc[k], s[k]);
}

/// scalar::moment_lanes_fused(): the residual as avx2::plane_residuals computes it.
SHAPESAC_KERNEL_AVX2 inline void moment_lanes_fused(const float* px, const float* py, const float* pz, std::ptrdiff_t count,
                                                    const PlaneOfMoments& plane, float t, const MomentFrame& f,
                                                    float (*acc)[kMomentLanes]) noexcept {
    __m256 s[kMomentSums];
    for (int k = 0; k < kMomentSums; ++k) s[k] = _mm256_loadu_ps(acc[k]);
    const MomentConstants c = moment_constants(t, f);
    const __m256 nx = _mm256_set1_ps(plane.nx), ny = _mm256_set1_ps(plane.ny), nz = _mm256_set1_ps(plane.nz), d = _mm256_set1_ps(plane.d);
    for (std::ptrdiff_t i = 0; i + kMomentLanes <= count; i += kMomentLanes)
        add_moment_points(px + i, py + i, pz + i, plane_distance8(px + i, py + i, pz + i, nx, ny, nz, d), c, s);
    for (int k = 0; k < kMomentSums; ++k) _mm256_storeu_ps(acc[k], s[k]);
}

}  // namespace avx2
#endif

/// The lane sums of points [0, count) (a multiple of 8) of contiguous
/// columns, added into acc, on the active target (AVX2 where AVX2 or
/// AVX-512 runs: the same 8 lanes as the reference).
inline void moment_lanes(const float* px, const float* py, const float* pz, const float* r, std::ptrdiff_t count, float t,
                         const MomentFrame& f, float (*acc)[kMomentLanes]) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512:
        case Target::Avx2: return avx2::moment_lanes(px, py, pz, r, count, t, f, acc);
        default: break;
    }
#endif
    scalar::moment_lanes(px, py, pz, 1, r, count, t, f, acc);
}

/// moment_lanes() with the residuals of `plane` computed in the same pass
/// (points [0, count), a multiple of 8, of contiguous columns).
inline void moment_lanes_fused(const float* px, const float* py, const float* pz, std::ptrdiff_t count, const PlaneOfMoments& plane, float t,
                               const MomentFrame& f, float (*acc)[kMomentLanes]) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512:
        case Target::Avx2: return avx2::moment_lanes_fused(px, py, pz, count, plane, t, f, acc);
        default: break;
    }
#endif
    scalar::moment_lanes_fused(px, py, pz, count, plane, t, f, acc);
}

}  // namespace shapesac::kernels
