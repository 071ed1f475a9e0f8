// shapesac/region/detail/spd_row_kernel.hpp — paper 001's SPD (Eqs. 1-3)
// for a run of interior pixels at once.
//
// spd_from_vectors() tests one pixel; over a whole frame the first stencil
// succeeds at almost every pixel of a planar surface, and its arithmetic is
// the same straight-line code at every pixel. Here the frame is laid out as
// dense x, y, z images (NaN where depth is missing), the three stencil
// neighbours of a pixel sit at fixed offsets in them, and a chunk of
// consecutive pixels goes through Eqs. 1-3 as Eigen arrays, which Eigen
// vectorises explicitly (sqrt included). A pixel whose first stencil fails
// (missing neighbour, crease, noise) is left to the scalar path, which tries
// the rotated stencils in turn, so the field is the same as the scalar one's.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace shapesac::region::detail {

/// Dense images of one frame's coordinates, NaN at pixels without a point:
/// `readable` floats from each pointer may be read. They point into `storage`,
/// or straight into a cloud's point columns when every pixel holds a point
/// in pixel order (then nothing is copied).
struct DenseXyz {
    const float* x = nullptr;
    const float* y = nullptr;
    const float* z = nullptr;
    std::size_t readable = 0;
    std::vector<float> storage;
};

/// SPD with the first stencil for `count` (<= kSpdChunk) consecutive pixels
/// starting at pixel index `first`. offsets[k] is the k-th neighbour's pixel
/// offset. Writes per pixel ok (1 when Eqs. 1-3 accept) and (n, rho).
inline constexpr int kSpdChunk = 64;

struct SpdChunkOut {
    Eigen::Array<float, kSpdChunk, 1> nx, ny, nz, rho;
    Eigen::Array<bool, kSpdChunk, 1> ok;  // 1 where the first stencil passes Eqs. 1-3
};

inline void spd_chunk(const DenseXyz& img, std::ptrdiff_t first, int count, const std::ptrdiff_t (&offsets)[3], float max_volume,
                      float min_barycentric, SpdChunkOut& out) {
    // Callers guarantee every read (first + t + offsets[k], t < kSpdChunk)
    // is below img.readable; pixels past `count` compute values that
    // are ignored, so the loops have a fixed trip count.
    static_cast<void>(count);
    const float* X = img.x + first;
    const float* Y = img.y + first;
    const float* Z = img.z + first;
    const std::ptrdiff_t o1 = offsets[0], o2 = offsets[1], o3 = offsets[2];
    const float max_volume2 = max_volume * max_volume;
    const float inf = std::numeric_limits<float>::infinity();
    // Everything is computed in local arrays and copied out at the end: the
    // loops then store to memory that cannot alias the images, so they
    // vectorise whether or not this function is inlined.
    alignas(64) float sx_[kSpdChunk], sy_[kSpdChunk], sz_[kSpdChunk], sum2[kSpdChunk];
    alignas(64) bool ok_[kSpdChunk];
    // Pass 1, branch-free and without square roots so that the compiler
    // vectorises it: Eqs. 1 and 2 and the surround test of spd_from_vectors.
    for (int t = 0; t < kSpdChunk; ++t) {
        const float px = X[t], py = Y[t], pz = Z[t];
        const float v1x = X[t + o1] - px, v1y = Y[t + o1] - py, v1z = Z[t + o1] - pz;
        const float v2x = X[t + o2] - px, v2y = Y[t + o2] - py, v2z = Z[t + o2] - pz;
        const float v3x = X[t + o3] - px, v3y = Y[t + o3] - py, v3z = Z[t + o3] - pz;
        // Eq. 2: c1 = v1 x v2, c2 = v2 x v3, c3 = v3 x v1.
        const float c1x = v1y * v2z - v1z * v2y, c1y = v1z * v2x - v1x * v2z, c1z = v1x * v2y - v1y * v2x;
        const float c2x = v2y * v3z - v2z * v3y, c2y = v2z * v3x - v2x * v3z, c2z = v2x * v3y - v2y * v3x;
        const float c3x = v3y * v1z - v3z * v1y, c3y = v3z * v1x - v3x * v1z, c3z = v3x * v1y - v3y * v1x;
        const float n1 = v1x * v1x + v1y * v1y + v1z * v1z;
        const float n2 = v2x * v2x + v2y * v2y + v2z * v2z;
        const float n3 = v3x * v3x + v3y * v3y + v3z * v3z;
        // Eq. 1 without square roots: V^2 <= max^2 |v1|^2 |v2|^2 |v3|^2, V = v1 . (v2 x v3).
        const float volume = v1x * c2x + v1y * c2y + v1z * c2z;
        const float scale2 = n1 * n2 * n3;
        const float sx = c1x + c2x + c3x, sy = c1y + c2y + c3y, sz = c1z + c2z + c3z;
        const float s2 = sx * sx + sy * sy + sz * sz;
        const float longest2 = n1 > n2 ? (n1 > n3 ? n1 : n3) : (n2 > n3 ? n2 : n3);
        const float floor = min_barycentric * s2;
        // NaN (a missing neighbour) fails every comparison, as in the scalar test.
        ok_[t] = (volume * volume <= max_volume2 * scale2) & (scale2 > 0.f) & (s2 > 1e-12f * longest2 * longest2) & (s2 < inf) &
                 (c1x * sx + c1y * sy + c1z * sz >= floor) & (c2x * sx + c2y * sy + c2z * sz >= floor) &
                 (c3x * sx + c3y * sy + c3z * sz >= floor);
        sx_[t] = sx;
        sy_[t] = sy;
        sz_[t] = sz;
        sum2[t] = s2;
    }
    // Pass 2: the unit normal and Eq. 3's rho = n . p >= 0; Eigen's array
    // sqrt is vectorised whatever the math-errno setting.
    using Chunk = Eigen::Array<float, kSpdChunk, 1>;
    const Chunk inv = Eigen::Map<const Chunk, Eigen::Aligned64>(sum2).sqrt().inverse();
    alignas(64) float rho_[kSpdChunk];
    for (int t = 0; t < kSpdChunk; ++t) {
        const float nx = sx_[t] * inv(t), ny = sy_[t] * inv(t), nz = sz_[t] * inv(t);
        const float rho = nx * X[t] + ny * Y[t] + nz * Z[t];
        const float sign = rho < 0.f ? -1.f : 1.f;
        sx_[t] = nx * sign;
        sy_[t] = ny * sign;
        sz_[t] = nz * sign;
        rho_[t] = rho * sign;
    }
    out.nx = Eigen::Map<const Chunk, Eigen::Aligned64>(sx_);
    out.ny = Eigen::Map<const Chunk, Eigen::Aligned64>(sy_);
    out.nz = Eigen::Map<const Chunk, Eigen::Aligned64>(sz_);
    out.rho = Eigen::Map<const Chunk, Eigen::Aligned64>(rho_);
    out.ok = Eigen::Map<const Eigen::Array<bool, kSpdChunk, 1>>(ok_);
}

}  // namespace shapesac::region::detail
