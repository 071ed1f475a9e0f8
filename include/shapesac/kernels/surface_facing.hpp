// shapesac/kernels/surface_facing.hpp — does the surface at a pixel face
// like a given normal? The test of the table pipeline's faces_like()
// (pipelines/table_plane.hpp) on padded coordinate images (NaN: no point of
// the region there), four pixels of a row at a time.
//
// The local normal is the cross product of the differences along the row and
// the column; faces_at() is the scalar reference, faces_at4() the same
// operations in the same order in SSE2, so they agree to the bit.
#pragma once

#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstddef>

namespace shapesac::kernels::facing {

/// The difference along one direction at p from its neighbours before and
/// after. Central where the surface is smooth; across a depth edge (one side
/// more than twice as far as the other: the table's back edge and the wall
/// seen through the gap behind it) the nearer side alone, which is on the
/// point's own surface; one-sided at a gap. `valid`: a neighbour on either side.
struct Difference {
    float x, y, z;
    bool valid;
};

inline Difference difference(float px, float py, float pz, float bx_, float by_, float bz_, float ax_, float ay_, float az_) {
    const float bx = px - bx_, by = py - by_, bz = pz - bz_;  // back: p - before
    const float ax = ax_ - px, ay = ay_ - py, az = az_ - pz;  // ahead: after - p
    const float b2 = bx * bx + (by * by + bz * bz), a2 = ax * ax + (ay * ay + az * az);
    const bool has_b = !std::isnan(b2), has_a = !std::isnan(a2);
    const bool only_b = has_b && (!has_a || a2 > 4 * b2);
    const bool only_a = has_a && (!has_b || b2 > 4 * a2);
    if (only_b) return {bx, by, bz, true};
    if (only_a) return {ax, ay, az, true};
    return {bx + ax, by + ay, bz + az, has_b || has_a};
}

/// Padded coordinate images, the normal to compare with, and cos^2 of the angle.
struct Images {
    const float *x, *y, *z;
    float mx, my, mz, cos2;
};

/// Does the surface at padded position i face like the normal, judged from
/// neighbours `k` positions away in a row and `up` positions away in a
/// column? |n . normal| >= cos_max |n|, squared (both sides >= 0): no root
/// per test. No neighbour in one of the directions: nothing says no.
inline bool faces_at(const Images& im, std::size_t i, std::size_t k, std::size_t up) {
    const float px = im.x[i], py = im.y[i], pz = im.z[i];
    const Difference dx = difference(px, py, pz, im.x[i - k], im.y[i - k], im.z[i - k], im.x[i + k], im.y[i + k], im.z[i + k]);
    const Difference dy = difference(px, py, pz, im.x[i - up], im.y[i - up], im.z[i - up], im.x[i + up], im.y[i + up], im.z[i + up]);
    if (!(dx.valid && dy.valid)) return true;
    const float nx = dx.y * dy.z - dx.z * dy.y, ny = dx.z * dy.x - dx.x * dy.z, nz = dx.x * dy.y - dx.y * dy.x;
    const float along = nx * im.mx + (ny * im.my + nz * im.mz);
    return along * along >= im.cos2 * (nx * nx + (ny * ny + nz * nz));
}

#if SHAPESAC_KERNELS_X86
struct Lanes {
    __m128 x, y, z, valid;
};

inline __m128 select(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

inline Lanes difference4(__m128 px, __m128 py, __m128 pz, const Images& im, std::size_t before, std::size_t after) {
    const __m128 bx = _mm_sub_ps(px, _mm_loadu_ps(im.x + before)), by = _mm_sub_ps(py, _mm_loadu_ps(im.y + before)),
                 bz = _mm_sub_ps(pz, _mm_loadu_ps(im.z + before));
    const __m128 ax = _mm_sub_ps(_mm_loadu_ps(im.x + after), px), ay = _mm_sub_ps(_mm_loadu_ps(im.y + after), py),
                 az = _mm_sub_ps(_mm_loadu_ps(im.z + after), pz);
    const __m128 b2 = _mm_add_ps(_mm_mul_ps(bx, bx), _mm_add_ps(_mm_mul_ps(by, by), _mm_mul_ps(bz, bz)));
    const __m128 a2 = _mm_add_ps(_mm_mul_ps(ax, ax), _mm_add_ps(_mm_mul_ps(ay, ay), _mm_mul_ps(az, az)));
    const __m128 four = _mm_set1_ps(4.f);
    const __m128 has_b = _mm_cmpord_ps(b2, b2), has_a = _mm_cmpord_ps(a2, a2);
    // Ordered comparisons: false where either side is NaN.
    const __m128 only_b = _mm_and_ps(has_b, _mm_or_ps(_mm_andnot_ps(has_a, has_b), _mm_cmpgt_ps(a2, _mm_mul_ps(four, b2))));
    const __m128 only_a = _mm_and_ps(has_a, _mm_or_ps(_mm_andnot_ps(has_b, has_a), _mm_cmpgt_ps(b2, _mm_mul_ps(four, a2))));
    return {select(only_b, bx, select(only_a, ax, _mm_add_ps(bx, ax))), select(only_b, by, select(only_a, ay, _mm_add_ps(by, ay))),
            select(only_b, bz, select(only_a, az, _mm_add_ps(bz, az))), _mm_or_ps(has_b, has_a)};
}

/// faces_at() for positions i .. i + 3, as bits 0-3.
inline int faces_at4(const Images& im, std::size_t i, std::size_t k, std::size_t up) {
    const __m128 px = _mm_loadu_ps(im.x + i), py = _mm_loadu_ps(im.y + i), pz = _mm_loadu_ps(im.z + i);
    const Lanes dx = difference4(px, py, pz, im, i - k, i + k);
    const Lanes dy = difference4(px, py, pz, im, i - up, i + up);
    const __m128 nx = _mm_sub_ps(_mm_mul_ps(dx.y, dy.z), _mm_mul_ps(dx.z, dy.y));
    const __m128 ny = _mm_sub_ps(_mm_mul_ps(dx.z, dy.x), _mm_mul_ps(dx.x, dy.z));
    const __m128 nz = _mm_sub_ps(_mm_mul_ps(dx.x, dy.y), _mm_mul_ps(dx.y, dy.x));
    const __m128 along =
        _mm_add_ps(_mm_mul_ps(nx, _mm_set1_ps(im.mx)), _mm_add_ps(_mm_mul_ps(ny, _mm_set1_ps(im.my)), _mm_mul_ps(nz, _mm_set1_ps(im.mz))));
    const __m128 n2 = _mm_add_ps(_mm_mul_ps(nx, nx), _mm_add_ps(_mm_mul_ps(ny, ny), _mm_mul_ps(nz, nz)));
    const __m128 pass = _mm_cmpge_ps(_mm_mul_ps(along, along), _mm_mul_ps(_mm_set1_ps(im.cos2), n2));
    const int judged = _mm_movemask_ps(_mm_and_ps(dx.valid, dy.valid));
    return (~judged | _mm_movemask_ps(pass)) & 0xF;
}
#else
/// faces_at() for positions i .. i + 3, as bits 0-3.
inline int faces_at4(const Images& im, std::size_t i, std::size_t k, std::size_t up) {
    int bits = 0;
    for (std::size_t lane = 0; lane < 4; ++lane) bits |= int(faces_at(im, i + lane, k, up)) << lane;
    return bits;
}
#endif


}  // namespace shapesac::kernels::facing
