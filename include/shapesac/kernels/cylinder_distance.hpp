// shapesac/kernels/cylinder_distance.hpp — the cylinder's residuals over
// coordinate columns: | |(p - p0) x a| - r | (|a| = 1), or, for a cylinder
// bounded to [lo, hi] along a, the distance to its finite lateral surface,
// and optionally +inf where the point's normal is too far from the radial
// direction (models/cylinder.hpp).
//
// Each residual is computed as the scalar reference computes it, rounded
// after every operation, on every target: the squared distance to the axis
// from the cross product's components (no cancellation of |q|^2 - t^2),
// correctly rounded square roots (IEEE sqrt is exact on every CPU, where a
// reciprocal-square-root approximation is not), maxima as std::max's (the
// first operand unless the second is larger), no FMA contraction. The SSE2
// version (four points a step) is what a baseline x86-64 build runs; AVX2
// (eight) and AVX-512 (sixteen) are chosen at run time (kernels/target.hpp);
// every version leaves the last count % lanes points to the scalar loop.
//
// The normal test needs no square root or division: with w = q - (q.a) a
// the radial direction and |n| = 1, the angle between n and w is at most
// the limit when (n.w)^2 >= cos_max^2 |w|^2, where n.w = n.q - (q.a)(n.a)
// and |w|^2 is the squared distance to the axis. A non-finite normal fails
// it (the comparison is false), so such a point is an outlier, never NaN.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>
#include <limits>

namespace shapesac::kernels {

/// The cylinder through (px, py, pz) along the unit axis (ax, ay, az) with
/// radius r; when `bounded`, only its part with q . a in [lo, hi], q = p - p0.
struct CylinderCoefficients {
    float px = 0.f, py = 0.f, pz = 0.f;
    float ax = 0.f, ay = 0.f, az = 1.f;
    float r = 1.f;
    bool bounded = false;
    float lo = 0.f, hi = 0.f;
};

namespace scalar {

/// out[i] = the distance of point i of [0, count) to c's (lateral) surface.
/// With normals (nx, ny, nz not null): +inf instead where the angle between
/// the point's normal and the radial direction exceeds acos(sqrt(cos2)).
SHAPESAC_KERNEL_SCALAR inline void cylinder_residuals(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                                                      const float* nz, Index count, const CylinderCoefficients& c, float cos2,
                                                      float* out) noexcept {
    SHAPESAC_NO_CONTRACT
    constexpr float inf = std::numeric_limits<float>::infinity();
    for (Index i = 0; i < count; ++i) {
        const float qx = x[i] - c.px, qy = y[i] - c.py, qz = z[i] - c.pz;
        const float cx = qy * c.az - qz * c.ay, cy = qz * c.ax - qx * c.az, cz = qx * c.ay - qy * c.ax;
        const float d2 = cx * cx + cy * cy + cz * cz;
        const float t = qx * c.ax + qy * c.ay + qz * c.az;
        const float radial = std::sqrt(d2) - c.r;
        float res = std::abs(radial);
        if (c.bounded) {
            const float below = c.lo - t, above = t - c.hi;
            const float outer = below < above ? above : below;
            const float beyond = outer < 0.f ? 0.f : outer;
            res = std::sqrt(radial * radial + beyond * beyond);
        }
        if (nx != nullptr) {
            const float nw = nx[i] * qx + ny[i] * qy + nz[i] * qz - t * (nx[i] * c.ax + ny[i] * c.ay + nz[i] * c.az);
            const float penalty = nw * nw >= cos2 * d2 ? 0.f : inf;
            res = res < penalty ? penalty : res;
        }
        out[i] = res;
    }
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace sse2 {

/// c's coefficients in every lane.
struct Cylinder4 {
    __m128 px, py, pz, ax, ay, az, r, lo, hi;
};

// SHAPESAC_KERNEL_SCALAR: no contraction either where the including build enables FMA.
SHAPESAC_KERNEL_SCALAR inline __m128 residual4(const Cylinder4& c, bool bounded, const float* x, const float* y, const float* z,
                                               const float* nx, const float* ny, const float* nz, __m128 cos2) noexcept {
    const __m128 qx = _mm_sub_ps(_mm_loadu_ps(x), c.px), qy = _mm_sub_ps(_mm_loadu_ps(y), c.py), qz = _mm_sub_ps(_mm_loadu_ps(z), c.pz);
    const __m128 cx = _mm_sub_ps(_mm_mul_ps(qy, c.az), _mm_mul_ps(qz, c.ay));
    const __m128 cy = _mm_sub_ps(_mm_mul_ps(qz, c.ax), _mm_mul_ps(qx, c.az));
    const __m128 cz = _mm_sub_ps(_mm_mul_ps(qx, c.ay), _mm_mul_ps(qy, c.ax));
    const __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, cx), _mm_mul_ps(cy, cy)), _mm_mul_ps(cz, cz));
    const __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(qx, c.ax), _mm_mul_ps(qy, c.ay)), _mm_mul_ps(qz, c.az));
    const __m128 radial = _mm_sub_ps(_mm_sqrt_ps(d2), c.r);
    __m128 res = _mm_andnot_ps(_mm_set1_ps(-0.f), radial);
    if (bounded) {
        // _mm_max_ps(b, a) is a < b ? b : a, as std::max(a, b).
        const __m128 outer = _mm_max_ps(_mm_sub_ps(t, c.hi), _mm_sub_ps(c.lo, t));
        const __m128 beyond = _mm_max_ps(_mm_setzero_ps(), outer);
        res = _mm_sqrt_ps(_mm_add_ps(_mm_mul_ps(radial, radial), _mm_mul_ps(beyond, beyond)));
    }
    if (nx == nullptr) return res;
    const __m128 vnx = _mm_loadu_ps(nx), vny = _mm_loadu_ps(ny), vnz = _mm_loadu_ps(nz);
    const __m128 nq = _mm_add_ps(_mm_add_ps(_mm_mul_ps(vnx, qx), _mm_mul_ps(vny, qy)), _mm_mul_ps(vnz, qz));
    const __m128 na = _mm_add_ps(_mm_add_ps(_mm_mul_ps(vnx, c.ax), _mm_mul_ps(vny, c.ay)), _mm_mul_ps(vnz, c.az));
    const __m128 nw = _mm_sub_ps(nq, _mm_mul_ps(t, na));
    const __m128 pass = _mm_cmpge_ps(_mm_mul_ps(nw, nw), _mm_mul_ps(cos2, d2));
    const __m128 penalty = _mm_andnot_ps(pass, _mm_set1_ps(std::numeric_limits<float>::infinity()));
    return _mm_max_ps(penalty, res);
}

SHAPESAC_KERNEL_SCALAR inline void cylinder_residuals(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                                                      const float* nz, Index count, const CylinderCoefficients& c, float cos2,
                                                      float* out) noexcept {
    const Cylinder4 v{_mm_set1_ps(c.px), _mm_set1_ps(c.py), _mm_set1_ps(c.pz), _mm_set1_ps(c.ax), _mm_set1_ps(c.ay),
                      _mm_set1_ps(c.az), _mm_set1_ps(c.r),  _mm_set1_ps(c.lo), _mm_set1_ps(c.hi)};
    const __m128 vcos2 = _mm_set1_ps(cos2);
    const bool normals = nx != nullptr;
    Index i = 0;
    for (; i + 4 <= count; i += 4)
        _mm_storeu_ps(out + i, residual4(v, c.bounded, x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr,
                                         normals ? nz + i : nullptr, vcos2));
    scalar::cylinder_residuals(x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr, normals ? nz + i : nullptr,
                               count - i, c, cos2, out + i);
}

}  // namespace sse2

namespace avx2 {

struct Cylinder8 {
    __m256 px, py, pz, ax, ay, az, r, lo, hi;
};

SHAPESAC_KERNEL_AVX2 inline __m256 residual8(const Cylinder8& c, bool bounded, const float* x, const float* y, const float* z,
                                             const float* nx, const float* ny, const float* nz, __m256 cos2) noexcept {
    const __m256 qx = _mm256_sub_ps(_mm256_loadu_ps(x), c.px), qy = _mm256_sub_ps(_mm256_loadu_ps(y), c.py);
    const __m256 qz = _mm256_sub_ps(_mm256_loadu_ps(z), c.pz);
    const __m256 cx = _mm256_sub_ps(_mm256_mul_ps(qy, c.az), _mm256_mul_ps(qz, c.ay));
    const __m256 cy = _mm256_sub_ps(_mm256_mul_ps(qz, c.ax), _mm256_mul_ps(qx, c.az));
    const __m256 cz = _mm256_sub_ps(_mm256_mul_ps(qx, c.ay), _mm256_mul_ps(qy, c.ax));
    const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(cx, cx), _mm256_mul_ps(cy, cy)), _mm256_mul_ps(cz, cz));
    const __m256 t = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(qx, c.ax), _mm256_mul_ps(qy, c.ay)), _mm256_mul_ps(qz, c.az));
    const __m256 radial = _mm256_sub_ps(_mm256_sqrt_ps(d2), c.r);
    __m256 res = _mm256_andnot_ps(_mm256_set1_ps(-0.f), radial);
    if (bounded) {
        const __m256 outer = _mm256_max_ps(_mm256_sub_ps(t, c.hi), _mm256_sub_ps(c.lo, t));
        const __m256 beyond = _mm256_max_ps(_mm256_setzero_ps(), outer);
        res = _mm256_sqrt_ps(_mm256_add_ps(_mm256_mul_ps(radial, radial), _mm256_mul_ps(beyond, beyond)));
    }
    if (nx == nullptr) return res;
    const __m256 vnx = _mm256_loadu_ps(nx), vny = _mm256_loadu_ps(ny), vnz = _mm256_loadu_ps(nz);
    const __m256 nq = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(vnx, qx), _mm256_mul_ps(vny, qy)), _mm256_mul_ps(vnz, qz));
    const __m256 na = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(vnx, c.ax), _mm256_mul_ps(vny, c.ay)), _mm256_mul_ps(vnz, c.az));
    const __m256 nw = _mm256_sub_ps(nq, _mm256_mul_ps(t, na));
    const __m256 pass = _mm256_cmp_ps(_mm256_mul_ps(nw, nw), _mm256_mul_ps(cos2, d2), _CMP_GE_OQ);
    const __m256 penalty = _mm256_andnot_ps(pass, _mm256_set1_ps(std::numeric_limits<float>::infinity()));
    return _mm256_max_ps(penalty, res);
}

SHAPESAC_KERNEL_AVX2 inline void cylinder_residuals(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                                                    const float* nz, Index count, const CylinderCoefficients& c, float cos2,
                                                    float* out) noexcept {
    const Cylinder8 v{_mm256_set1_ps(c.px), _mm256_set1_ps(c.py), _mm256_set1_ps(c.pz), _mm256_set1_ps(c.ax), _mm256_set1_ps(c.ay),
                      _mm256_set1_ps(c.az), _mm256_set1_ps(c.r),  _mm256_set1_ps(c.lo), _mm256_set1_ps(c.hi)};
    const __m256 vcos2 = _mm256_set1_ps(cos2);
    const bool normals = nx != nullptr;
    Index i = 0;
    for (; i + 8 <= count; i += 8)
        _mm256_storeu_ps(out + i, residual8(v, c.bounded, x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr,
                                            normals ? nz + i : nullptr, vcos2));
    scalar::cylinder_residuals(x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr, normals ? nz + i : nullptr,
                               count - i, c, cos2, out + i);
}

}  // namespace avx2

namespace avx512 {

struct Cylinder16 {
    __m512 px, py, pz, ax, ay, az, r, lo, hi;
};

// _mm512_sqrt_ps and _mm512_max_ps in every lane, spelt with a zero mask:
// the plain intrinsics' undefined pass-through operand trips g++ 12's
// -Wmaybe-uninitialized.
SHAPESAC_KERNEL_AVX512 inline __m512 sqrt16(__m512 v) noexcept { return _mm512_maskz_sqrt_ps(__mmask16(0xFFFF), v); }
SHAPESAC_KERNEL_AVX512 inline __m512 max16(__m512 a, __m512 b) noexcept { return _mm512_maskz_max_ps(__mmask16(0xFFFF), a, b); }

SHAPESAC_KERNEL_AVX512 inline __m512 residual16(const Cylinder16& c, bool bounded, const float* x, const float* y, const float* z,
                                                const float* nx, const float* ny, const float* nz, __m512 cos2) noexcept {
    const __m512 qx = _mm512_sub_ps(_mm512_loadu_ps(x), c.px), qy = _mm512_sub_ps(_mm512_loadu_ps(y), c.py);
    const __m512 qz = _mm512_sub_ps(_mm512_loadu_ps(z), c.pz);
    const __m512 cx = _mm512_sub_ps(_mm512_mul_ps(qy, c.az), _mm512_mul_ps(qz, c.ay));
    const __m512 cy = _mm512_sub_ps(_mm512_mul_ps(qz, c.ax), _mm512_mul_ps(qx, c.az));
    const __m512 cz = _mm512_sub_ps(_mm512_mul_ps(qx, c.ay), _mm512_mul_ps(qy, c.ax));
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(cx, cx), _mm512_mul_ps(cy, cy)), _mm512_mul_ps(cz, cz));
    const __m512 t = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(qx, c.ax), _mm512_mul_ps(qy, c.ay)), _mm512_mul_ps(qz, c.az));
    const __m512 radial = _mm512_sub_ps(sqrt16(d2), c.r);
    __m512 res = _mm512_abs_ps(radial);
    if (bounded) {
        const __m512 outer = max16(_mm512_sub_ps(t, c.hi), _mm512_sub_ps(c.lo, t));
        const __m512 beyond = max16(_mm512_setzero_ps(), outer);
        res = sqrt16(_mm512_add_ps(_mm512_mul_ps(radial, radial), _mm512_mul_ps(beyond, beyond)));
    }
    if (nx == nullptr) return res;
    const __m512 vnx = _mm512_loadu_ps(nx), vny = _mm512_loadu_ps(ny), vnz = _mm512_loadu_ps(nz);
    const __m512 nq = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(vnx, qx), _mm512_mul_ps(vny, qy)), _mm512_mul_ps(vnz, qz));
    const __m512 na = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(vnx, c.ax), _mm512_mul_ps(vny, c.ay)), _mm512_mul_ps(vnz, c.az));
    const __m512 nw = _mm512_sub_ps(nq, _mm512_mul_ps(t, na));
    const __mmask16 pass = _mm512_cmp_ps_mask(_mm512_mul_ps(nw, nw), _mm512_mul_ps(cos2, d2), _CMP_GE_OQ);
    const __m512 penalty = _mm512_mask_blend_ps(pass, _mm512_set1_ps(std::numeric_limits<float>::infinity()), _mm512_setzero_ps());
    return max16(penalty, res);
}

SHAPESAC_KERNEL_AVX512 inline void cylinder_residuals(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                                                      const float* nz, Index count, const CylinderCoefficients& c, float cos2,
                                                      float* out) noexcept {
    const Cylinder16 v{_mm512_set1_ps(c.px), _mm512_set1_ps(c.py), _mm512_set1_ps(c.pz), _mm512_set1_ps(c.ax), _mm512_set1_ps(c.ay),
                       _mm512_set1_ps(c.az), _mm512_set1_ps(c.r),  _mm512_set1_ps(c.lo), _mm512_set1_ps(c.hi)};
    const __m512 vcos2 = _mm512_set1_ps(cos2);
    const bool normals = nx != nullptr;
    Index i = 0;
    for (; i + 16 <= count; i += 16)
        _mm512_storeu_ps(out + i, residual16(v, c.bounded, x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr,
                                             normals ? nz + i : nullptr, vcos2));
    scalar::cylinder_residuals(x + i, y + i, z + i, normals ? nx + i : nullptr, normals ? ny + i : nullptr, normals ? nz + i : nullptr,
                               count - i, c, cos2, out + i);
}

}  // namespace avx512
#endif

/// out[i] = the distance of point i of [0, count) of the columns x, y, z to
/// c's surface (the finite lateral surface when c.bounded), on the active
/// target.
inline void cylinder_residuals(const float* x, const float* y, const float* z, Index count, const CylinderCoefficients& c,
                               float* out) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::cylinder_residuals(x, y, z, nullptr, nullptr, nullptr, count, c, 0.f, out);
        case Target::Avx2: return avx2::cylinder_residuals(x, y, z, nullptr, nullptr, nullptr, count, c, 0.f, out);
        case Target::Sse2: return sse2::cylinder_residuals(x, y, z, nullptr, nullptr, nullptr, count, c, 0.f, out);
        default: break;
    }
#endif
    scalar::cylinder_residuals(x, y, z, nullptr, nullptr, nullptr, count, c, 0.f, out);
}

/// As cylinder_residuals(), and +inf where the unit normal (nx, ny, nz)
/// of the point is further than acos(sqrt(cos2)) from the radial direction
/// (either sign) or not finite.
inline void cylinder_residuals_facing(const float* x, const float* y, const float* z, const float* nx, const float* ny, const float* nz,
                                      Index count, const CylinderCoefficients& c, float cos2, float* out) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::cylinder_residuals(x, y, z, nx, ny, nz, count, c, cos2, out);
        case Target::Avx2: return avx2::cylinder_residuals(x, y, z, nx, ny, nz, count, c, cos2, out);
        case Target::Sse2: return sse2::cylinder_residuals(x, y, z, nx, ny, nz, count, c, cos2, out);
        default: break;
    }
#endif
    scalar::cylinder_residuals(x, y, z, nx, ny, nz, count, c, cos2, out);
}

}  // namespace shapesac::kernels
