// shapesac/kernels/plane_band.hpp — four consecutive points against a
// plane band |n . p + d| < t, and the passing lanes written as indices.
//
// The table's full-resolution inlier test (pipelines/table_plane/
// plane_band.hpp) runs over pixel runs; where four neighbouring pixels hold
// four consecutive points, their coordinates are four contiguous floats per
// column, tested together (SSE2), and the indices that pass are written as
// j0 plus the passing lanes' offsets, looked up by the lane mask (no shuffle,
// so SSE2 suffices). The scalar references do the same float operations in
// the same order.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <cmath>
#include <cstdint>

namespace shapesac::kernels {

/// For each mask of four lanes: the offsets of its set lanes, in order (the
/// rest 0), and how many there are.
struct LaneCompaction {
    std::int32_t offsets[16][4];
    std::int32_t count[16];
};

constexpr LaneCompaction make_lane_compaction() {
    LaneCompaction t{};
    for (int mask = 0; mask < 16; ++mask) {
        int k = 0;
        for (int lane = 0; lane < 4; ++lane)
            if (mask & (1 << lane)) t.offsets[mask][k++] = lane;
        t.count[mask] = k;
    }
    return t;
}

inline constexpr LaneCompaction kLaneCompaction = make_lane_compaction();

/// A plane band: |nx x + ny y + nz z + d| < threshold.
struct PlaneBandTest {
    float nx, ny, nz, d, threshold;
};

namespace scalar {

/// Do map[0..3] hold four consecutive points j0 .. j0 + 3 (j0 = map[0] >= 0)?
inline bool consecutive4(const std::int32_t* map) noexcept {
    const std::int32_t j0 = map[0];
    return j0 >= 0 && map[1] == j0 + 1 && map[2] == j0 + 2 && map[3] == j0 + 3;
}

/// Is point j within the band?
inline bool near_plane(const float* x, const float* y, const float* z, Index j, const PlaneBandTest& b) noexcept {
    return std::abs(b.nx * x[j] + b.ny * y[j] + b.nz * z[j] + b.d) < b.threshold;
}

/// Points j0 .. j0 + 3: writes four indices to `to`, the passing ones first,
/// and returns how many pass.
inline std::size_t append_near4(const float* x, const float* y, const float* z, Index j0, const PlaneBandTest& b, Index* to) noexcept {
    int mask = 0;
    for (int lane = 0; lane < 4; ++lane) mask |= int(near_plane(x, y, z, j0 + Index(lane), b)) << lane;
    for (int lane = 0; lane < 4; ++lane) to[lane] = j0 + Index(kLaneCompaction.offsets[mask][lane]);
    return std::size_t(kLaneCompaction.count[mask]);
}

}  // namespace scalar

/// scalar::consecutive4(), one SSE2 compare.
inline bool consecutive4(const std::int32_t* map) noexcept {
#if SHAPESAC_KERNELS_X86
    const std::int32_t j0 = map[0];
    const __m128i got = _mm_loadu_si128(reinterpret_cast<const __m128i*>(map));
    const __m128i want = _mm_add_epi32(_mm_set1_epi32(j0), _mm_set_epi32(3, 2, 1, 0));
    return j0 >= 0 && _mm_movemask_epi8(_mm_cmpeq_epi32(got, want)) == 0xFFFF;
#else
    return scalar::consecutive4(map);
#endif
}

/// scalar::append_near4() in SSE2.
inline std::size_t append_near4(const float* x, const float* y, const float* z, Index j0, const PlaneBandTest& b, Index* to) noexcept {
#if SHAPESAC_KERNELS_X86
    const __m128 px = _mm_loadu_ps(x + j0), py = _mm_loadu_ps(y + j0), pz = _mm_loadu_ps(z + j0);
    const __m128 distance =
        _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(b.nx), px), _mm_mul_ps(_mm_set1_ps(b.ny), py)), _mm_mul_ps(_mm_set1_ps(b.nz), pz)),
                   _mm_set1_ps(b.d));
    const __m128 magnitude = _mm_and_ps(distance, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)));
    const int mask = _mm_movemask_ps(_mm_cmplt_ps(magnitude, _mm_set1_ps(b.threshold)));
    const __m128i lanes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kLaneCompaction.offsets[mask]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to), _mm_add_epi32(_mm_set1_epi32(std::int32_t(j0)), lanes));
    return std::size_t(kLaneCompaction.count[mask]);
#else
    return scalar::append_near4(x, y, z, j0, b, to);
#endif
}

}  // namespace shapesac::kernels
