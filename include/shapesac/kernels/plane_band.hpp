// shapesac/kernels/plane_band.hpp — the points of a pixel run within a plane
// band |n . p + d| < t, written as their indices in pixel order.
//
// The table's full-resolution inlier test (pipelines/table_plane/
// plane_band.hpp) runs over pixel runs. Points ascend with their pixels, so
// where neighbouring pixels hold consecutive points, their coordinates are
// contiguous floats per column and are tested together: four at a time with
// SSE2, eight with AVX2 and AVX-512, and sixteen with AVX-512 in a run
// without a pixel map (chosen at run time, kernels/target.hpp; a whole run
// is one call, so the dispatch is paid once per run). The passing lanes are written as the first point's index plus
// their offsets: SSE2 and AVX2 look the offsets up by the lane mask (16
// entries of four, 256 of eight packed in nibbles), AVX-512 compresses them.
// A group of four with a hole in the pixel map (or points not in pixel order)
// is tested pixel by pixel. Every version does the same float operations in
// the same order as the scalar reference, so the indices are identical.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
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

/// Is point j within the band? (Also the dispatched versions' test of one
/// pixel: no contraction where it is inlined into an FMA target.)
inline bool near_plane(const float* x, const float* y, const float* z, Index j, const PlaneBandTest& b) noexcept {
    SHAPESAC_NO_CONTRACT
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

/// The points of map[c_begin, c_end) within the band (map: point per pixel,
/// -1 for a hole), written to `to` in pixel order; returns how many. `to` has
/// room for one index per pixel of the run.
SHAPESAC_KERNEL_SCALAR inline std::size_t append_near_mapped(const float* x, const float* y, const float* z, const std::int32_t* map,
                                                             int c_begin, int c_end, const PlaneBandTest& b, Index* to) noexcept {
    SHAPESAC_NO_CONTRACT
    std::size_t found = 0;
    for (int c = c_begin; c < c_end; ++c) {
        const std::int32_t j = map[c];
        const Index safe = Index(j < 0 ? 0 : j);  // a hole reads point 0 and is dropped
        to[found] = safe;
        found += std::size_t((j >= 0) & (std::abs(b.nx * x[safe] + b.ny * y[safe] + b.nz * z[safe] + b.d) < b.threshold));
    }
    return found;
}

/// The same for a run without holes: pixel c holds point first + c.
SHAPESAC_KERNEL_SCALAR inline std::size_t append_near_dense(const float* x, const float* y, const float* z, Index first, int c_begin,
                                                            int c_end, const PlaneBandTest& b, Index* to) noexcept {
    SHAPESAC_NO_CONTRACT
    std::size_t found = 0;
    for (int c = c_begin; c < c_end; ++c) {
        const Index j = first + Index(c);
        to[found] = j;
        found += std::size_t(std::abs(b.nx * x[j] + b.ny * y[j] + b.nz * z[j] + b.d) < b.threshold);
    }
    return found;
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

/// The run loops four pixels a step (SSE2 on x86, the scalar four-point
/// helpers elsewhere).
namespace sse2 {

/// Pixel holding point j (-1: a hole, written as point 0 and not kept).
inline std::size_t append_near_one(const float* x, const float* y, const float* z, std::int32_t j, const PlaneBandTest& b,
                                   Index* to) noexcept {
    const Index safe = Index(j < 0 ? 0 : j);
    *to = safe;
    return std::size_t((j >= 0) & scalar::near_plane(x, y, z, safe, b));
}

/// Pixels map[0..3]: four at once where they hold four consecutive points,
/// else one by one. Writes at most four indices.
inline std::size_t append_near_group4(const float* x, const float* y, const float* z, const std::int32_t* map, const PlaneBandTest& b,
                                      Index* to) noexcept {
    if (consecutive4(map)) return append_near4(x, y, z, Index(map[0]), b, to);
    std::size_t found = 0;
    for (int k = 0; k < 4; ++k) found += append_near_one(x, y, z, map[k], b, to + found);
    return found;
}

/// scalar::append_near_mapped(), four pixels a step.
inline std::size_t append_near_mapped(const float* x, const float* y, const float* z, const std::int32_t* map, int c_begin, int c_end,
                                      const PlaneBandTest& b, Index* to) noexcept {
    std::size_t found = 0;
    int c = c_begin;
    for (; c + 4 <= c_end; c += 4) found += append_near_group4(x, y, z, map + c, b, to + found);
    for (; c < c_end; ++c) found += append_near_one(x, y, z, map[c], b, to + found);
    return found;
}

/// scalar::append_near_dense(), four pixels a step.
inline std::size_t append_near_dense(const float* x, const float* y, const float* z, Index first, int c_begin, int c_end,
                                     const PlaneBandTest& b, Index* to) noexcept {
    std::size_t found = 0;
    int c = c_begin;
    for (; c + 4 <= c_end; c += 4) found += append_near4(x, y, z, first + Index(c), b, to + found);
    for (; c < c_end; ++c) {
        const Index j = first + Index(c);
        to[found] = j;
        found += std::size_t(scalar::near_plane(x, y, z, j, b));
    }
    return found;
}

}  // namespace sse2

#if SHAPESAC_KERNELS_X86
namespace avx2 {

/// For each mask of eight lanes: the offsets of its set lanes in order, four
/// bits each, the first in the lowest (1 KiB, where unpacked rows would take 8).
struct LaneCompaction8 {
    std::uint32_t packed[256];
};

constexpr LaneCompaction8 make_lane_compaction8() {
    LaneCompaction8 t{};
    for (int mask = 0; mask < 256; ++mask) {
        int k = 0;
        for (int lane = 0; lane < 8; ++lane)
            if (mask & (1 << lane)) t.packed[mask] |= std::uint32_t(lane) << (4 * k++);
    }
    return t;
}

inline constexpr LaneCompaction8 kLaneCompaction8 = make_lane_compaction8();

/// The band's coefficients in every lane.
struct Band8 {
    __m256 nx, ny, nz, d, threshold, magnitude;
};

SHAPESAC_KERNEL_AVX2 inline Band8 broadcast(const PlaneBandTest& b) noexcept {
    return {_mm256_set1_ps(b.nx),        _mm256_set1_ps(b.ny), _mm256_set1_ps(b.nz), _mm256_set1_ps(b.d), _mm256_set1_ps(b.threshold),
            _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))};
}

/// Do map[0..7] hold eight consecutive points j0 .. j0 + 7 (j0 = map[0] >= 0)?
SHAPESAC_KERNEL_AVX2 inline bool consecutive8(const std::int32_t* map) noexcept {
    const std::int32_t j0 = map[0];
    const __m256i got = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(map));
    const __m256i want = _mm256_add_epi32(_mm256_set1_epi32(j0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    return j0 >= 0 && _mm256_movemask_epi8(_mm256_cmpeq_epi32(got, want)) == -1;
}

/// Points j0 .. j0 + 7: writes eight indices to `to`, the passing ones first,
/// and returns how many pass (append_near4's operations, eight lanes wide).
SHAPESAC_KERNEL_AVX2 inline std::size_t append_near8(const float* x, const float* y, const float* z, Index j0, const Band8& b,
                                                     Index* to) noexcept {
    const __m256 px = _mm256_loadu_ps(x + j0), py = _mm256_loadu_ps(y + j0), pz = _mm256_loadu_ps(z + j0);
    const __m256 distance =
        _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(b.nx, px), _mm256_mul_ps(b.ny, py)), _mm256_mul_ps(b.nz, pz)), b.d);
    // cmplt_ps's predicate (ordered, signalling): a NaN distance fails.
    const __m256 pass = _mm256_cmp_ps(_mm256_and_ps(distance, b.magnitude), b.threshold, _CMP_LT_OS);
    const unsigned mask = unsigned(_mm256_movemask_ps(pass));
    const __m256i nibbles = _mm256_srlv_epi32(_mm256_set1_epi32(std::int32_t(kLaneCompaction8.packed[mask])),
                                              _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28));
    const __m256i lanes = _mm256_and_si256(nibbles, _mm256_set1_epi32(15));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(to), _mm256_add_epi32(_mm256_set1_epi32(std::int32_t(j0)), lanes));
    return std::size_t(_mm_popcnt_u32(mask));
}

/// scalar::append_near_mapped(), eight pixels a step where they hold eight
/// consecutive points, else four (sse2::append_near_group4).
SHAPESAC_KERNEL_AVX2 inline std::size_t append_near_mapped(const float* x, const float* y, const float* z, const std::int32_t* map,
                                                           int c_begin, int c_end, const PlaneBandTest& b, Index* to) noexcept {
    const Band8 v = broadcast(b);
    std::size_t found = 0;
    int c = c_begin;
    while (c + 8 <= c_end) {
        if (consecutive8(map + c)) {
            found += append_near8(x, y, z, Index(map[c]), v, to + found);
            c += 8;
        } else {
            found += sse2::append_near_group4(x, y, z, map + c, b, to + found);
            c += 4;
        }
    }
    if (c + 4 <= c_end) {
        found += sse2::append_near_group4(x, y, z, map + c, b, to + found);
        c += 4;
    }
    for (; c < c_end; ++c) found += sse2::append_near_one(x, y, z, map[c], b, to + found);
    return found;
}

/// scalar::append_near_dense(), eight pixels a step.
SHAPESAC_KERNEL_AVX2 inline std::size_t append_near_dense(const float* x, const float* y, const float* z, Index first, int c_begin,
                                                          int c_end, const PlaneBandTest& b, Index* to) noexcept {
    const Band8 v = broadcast(b);
    std::size_t found = 0;
    int c = c_begin;
    for (; c + 8 <= c_end; c += 8) found += append_near8(x, y, z, first + Index(c), v, to + found);
    return found + sse2::append_near_dense(x, y, z, first, c, c_end, b, to + found);
}

}  // namespace avx2

namespace avx512 {

/// The band's coefficients in every lane.
struct Band16 {
    __m512 nx, ny, nz, d, threshold;
};

SHAPESAC_KERNEL_AVX512 inline Band16 broadcast(const PlaneBandTest& b) noexcept {
    return {_mm512_set1_ps(b.nx), _mm512_set1_ps(b.ny), _mm512_set1_ps(b.nz), _mm512_set1_ps(b.d), _mm512_set1_ps(b.threshold)};
}

/// The lanes of `valid` whose points px, py, pz lie within the band.
SHAPESAC_KERNEL_AVX512 inline __mmask16 near16(__mmask16 valid, __m512 px, __m512 py, __m512 pz, const Band16& b) noexcept {
    const __m512 distance =
        _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(b.nx, px), _mm512_mul_ps(b.ny, py)), _mm512_mul_ps(b.nz, pz)), b.d);
    return _mm512_mask_cmp_ps_mask(valid, _mm512_abs_ps(distance), b.threshold, _CMP_LT_OS);
}

/// The indices j0 + lane of the lanes of `pass`, in order.
SHAPESAC_KERNEL_AVX512 inline __m512i compact16(Index j0, __mmask16 pass) noexcept {
    const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    return _mm512_maskz_compress_epi32(pass, _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(j0)), lanes));
}

/// Points j0 .. j0 + 15: writes sixteen indices to `to`, the passing ones
/// first, and returns how many pass. Compressed in a register and stored
/// whole: the compress-to-memory form is microcoded on some CPUs (Zen 4).
SHAPESAC_KERNEL_AVX512 inline std::size_t append_near16(const float* x, const float* y, const float* z, Index j0, const Band16& b,
                                                        Index* to) noexcept {
    const __mmask16 pass = near16(0xFFFF, _mm512_loadu_ps(x + j0), _mm512_loadu_ps(y + j0), _mm512_loadu_ps(z + j0), b);
    _mm512_storeu_si512(to, compact16(j0, pass));
    return std::size_t(_mm_popcnt_u32(pass));
}

/// Points j0 .. j0 + n - 1, n < 16: writes only the passing ones' indices.
SHAPESAC_KERNEL_AVX512 inline std::size_t append_near_partial(const float* x, const float* y, const float* z, Index j0, int n,
                                                              const Band16& b, Index* to) noexcept {
    const __mmask16 valid = __mmask16((1u << n) - 1u);
    const __mmask16 pass = near16(valid, _mm512_maskz_loadu_ps(valid, x + j0), _mm512_maskz_loadu_ps(valid, y + j0),
                                  _mm512_maskz_loadu_ps(valid, z + j0), b);
    const unsigned count = unsigned(_mm_popcnt_u32(pass));
    _mm512_mask_storeu_epi32(to, __mmask16((1u << count) - 1u), compact16(j0, pass));
    return count;
}

/// scalar::append_near_dense(), sixteen pixels a step and the rest in one.
SHAPESAC_KERNEL_AVX512 inline std::size_t append_near_dense(const float* x, const float* y, const float* z, Index first, int c_begin,
                                                            int c_end, const PlaneBandTest& b, Index* to) noexcept {
    const Band16 v = broadcast(b);
    std::size_t found = 0;
    int c = c_begin;
    for (; c + 16 <= c_end; c += 16) found += append_near16(x, y, z, first + Index(c), v, to + found);
    if (c < c_end) found += append_near_partial(x, y, z, first + Index(c), c_end - c, v, to + found);
    return found;
}

}  // namespace avx512
#endif

/// The points of map[c_begin, c_end) within the band (map: point per pixel,
/// -1 for a hole), written to `to` in pixel order, on the active target;
/// returns how many. `to` has room for one index per pixel of the run (the
/// indices past the returned count are scratch).
inline std::size_t append_near_mapped(const float* x, const float* y, const float* z, const std::int32_t* map, int c_begin, int c_end,
                                      const PlaneBandTest& b, Index* to) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        // Eight lanes on AVX-512 too: sixteen-pixel steps over a pixel map
        // with holes ran no faster (bench_kernels.cpp, BM_KernelPlaneBandMapped).
        case Target::Avx512:
        case Target::Avx2: return avx2::append_near_mapped(x, y, z, map, c_begin, c_end, b, to);
        case Target::Scalar: return scalar::append_near_mapped(x, y, z, map, c_begin, c_end, b, to);
        default: break;
    }
#endif
    return sse2::append_near_mapped(x, y, z, map, c_begin, c_end, b, to);
}

/// The same for a run without holes: pixel c holds point first + c.
inline std::size_t append_near_dense(const float* x, const float* y, const float* z, Index first, int c_begin, int c_end,
                                     const PlaneBandTest& b, Index* to) noexcept {
#if SHAPESAC_KERNELS_X86
    switch (active_target()) {
        case Target::Avx512: return avx512::append_near_dense(x, y, z, first, c_begin, c_end, b, to);
        case Target::Avx2: return avx2::append_near_dense(x, y, z, first, c_begin, c_end, b, to);
        case Target::Scalar: return scalar::append_near_dense(x, y, z, first, c_begin, c_end, b, to);
        default: break;
    }
#endif
    return sse2::append_near_dense(x, y, z, first, c_begin, c_end, b, to);
}

}  // namespace shapesac::kernels
