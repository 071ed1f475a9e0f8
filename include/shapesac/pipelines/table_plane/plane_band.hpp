// shapesac/pipelines/table_plane/plane_band.hpp — the full-resolution inlier
// test of the table plane, |n . p + d| < threshold, for the pixels of a run.
//
// After the estimator has chosen the table on the strided image, every pixel
// of the table's blocks is tested once against the plane (about 100 000 per
// VGA frame). Points ascend with their pixels, so four neighbouring pixels
// without a hole hold four consecutive points: their coordinates are four
// contiguous floats per column, tested together, and the indices that pass
// are written as j0 plus the passing lanes' offsets, looked up by the lane
// mask (no shuffle, so SSE2 suffices). Any other group of four (a hole, or a
// cloud whose points are not in pixel order) goes through the scalar test.
// Both tests do the same float operations in the same order.
#pragma once

#include <shapesac/core/types.hpp>

#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace shapesac::pipelines::detail {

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

/// The points of a cloud's coordinate columns within `threshold` of a plane.
class PlaneBand {
public:
    PlaneBand(const float* x, const float* y, const float* z, float nx, float ny, float nz, float d, float threshold)
        : x_(x), y_(y), z_(z), nx_(nx), ny_(ny), nz_(nz), d_(d), threshold_(threshold) {}

    bool near(Index i) const { return std::abs(nx_ * x_[i] + ny_ * y_[i] + nz_ * z_[i] + d_) < threshold_; }

    /// Appends the points of `map[c_begin, c_end)` near the plane to `to` at
    /// `found` (map: point per pixel, -1 for a hole). `to` has room for one
    /// index per pixel of the run past `found`.
    void append_mapped(const std::int32_t* map, int c_begin, int c_end, Index* to, std::size_t& found) const {
        int c = c_begin;
#if defined(__SSE2__)
        const __m128i ramp = _mm_set_epi32(3, 2, 1, 0);
        for (; c + 4 <= c_end; c += 4) {
            const std::int32_t j0 = map[c];
            const __m128i got = _mm_loadu_si128(reinterpret_cast<const __m128i*>(map + c));
            const __m128i want = _mm_add_epi32(_mm_set1_epi32(j0), ramp);
            if (j0 >= 0 && _mm_movemask_epi8(_mm_cmpeq_epi32(got, want)) == 0xFFFF) {
                append4(Index(j0), to, found);
                continue;
            }
            for (int k = c; k < c + 4; ++k) append_one(map[k], to, found);
        }
#endif
        for (; c < c_end; ++c) append_one(map[c], to, found);
    }

    /// The same for a cloud without holes: pixel p holds point `first + p`.
    void append_dense(Index first, int c_begin, int c_end, Index* to, std::size_t& found) const {
        int c = c_begin;
#if defined(__SSE2__)
        for (; c + 4 <= c_end; c += 4) append4(first + Index(c), to, found);
#endif
        for (; c < c_end; ++c) {
            const Index j = first + Index(c);
            to[found] = j;
            found += std::size_t(near(j));
        }
    }

private:
    void append_one(std::int32_t j, Index* to, std::size_t& found) const {
        const Index safe = Index(j < 0 ? 0 : j);  // a hole reads point 0 and is dropped
        to[found] = safe;
        found += std::size_t((j >= 0) & near(safe));
    }

#if defined(__SSE2__)
    /// Points j0 .. j0 + 3: writes four indices (room for them is there), keeps the passing ones.
    void append4(Index j0, Index* to, std::size_t& found) const {
        const __m128 x = _mm_loadu_ps(x_ + j0), y = _mm_loadu_ps(y_ + j0), z = _mm_loadu_ps(z_ + j0);
        const __m128 distance = _mm_add_ps(
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(nx_), x), _mm_mul_ps(_mm_set1_ps(ny_), y)), _mm_mul_ps(_mm_set1_ps(nz_), z)),
            _mm_set1_ps(d_));
        const __m128 magnitude = _mm_and_ps(distance, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)));
        const int mask = _mm_movemask_ps(_mm_cmplt_ps(magnitude, _mm_set1_ps(threshold_)));
        const __m128i lanes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kLaneCompaction.offsets[mask]));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(to + found), _mm_add_epi32(_mm_set1_epi32(std::int32_t(j0)), lanes));
        found += std::size_t(kLaneCompaction.count[mask]);
    }
#endif

    const float *x_, *y_, *z_;
    float nx_, ny_, nz_, d_, threshold_;
};

}  // namespace shapesac::pipelines::detail
