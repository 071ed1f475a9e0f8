// shapesac/kernels/bit_mask.hpp — values below a threshold as a bit mask,
// and a bit mask as ascending indices.
//
// mark_below() compares 4 (SSE2) or 16 (AVX-512, chosen at run time) values
// per instruction into mask bits; expand_mask() turns each 16 bits into
// indices with AVX-512's compress, else one count-trailing-zeros per set bit.
// The scalar references give the same bits and indices on every target.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/target.hpp>

#include <algorithm>
#include <cstdint>

namespace shapesac::kernels {

inline int popcount64(std::uint64_t w) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_popcountll(w);
#else
    int c = 0;
    for (; w; w &= w - 1) ++c;
    return c;
#endif
}

inline int ctz64(std::uint64_t w) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(w);
#else
    int b = 0;
    while (!((w >> b) & 1u)) ++b;
    return b;
#endif
}

namespace scalar {

/// Bit i of words[i / 64] = (r[i] < t) for i in [0, count) (NaN is not below);
/// returns how many bits are set. Writes ceil(count / 64) words.
inline Index mark_below(const float* r, Index count, float t, std::uint64_t* words) noexcept {
    Index total = 0;
    for (Index w0 = 0; w0 < count; w0 += 64) {
        const Index c = std::min<Index>(64, count - w0);
        std::uint64_t word = 0;
        for (Index i = 0; i < c; ++i) word |= std::uint64_t(r[w0 + i] < t ? 1u : 0u) << i;
        words[w0 / 64] = word;
        total += Index(popcount64(word));
    }
    return total;
}

/// Writes base + i for every set bit i of the mask (count bits), ascending;
/// returns how many were written.
inline Index expand_mask(const std::uint64_t* words, Index count, Index base, Index* dst) noexcept {
    Index k = 0;
    for (Index w0 = 0; w0 < count; w0 += 64) {
        std::uint64_t word = words[w0 / 64];
        const Index c = std::min<Index>(64, count - w0);
        if (c < 64) word &= (std::uint64_t(1) << c) - 1;
        for (; word; word &= word - 1) dst[k++] = base + w0 + Index(ctz64(word));
    }
    return k;
}

}  // namespace scalar

#if SHAPESAC_KERNELS_X86
namespace sse2 {

/// scalar::mark_below(), 4 compares per instruction (the x86-64 baseline).
inline Index mark_below(const float* r, Index count, float t, std::uint64_t* words) noexcept {
    Index total = 0;
    const __m128 tv = _mm_set1_ps(t);
    for (Index w0 = 0; w0 < count; w0 += 64) {
        const Index c = std::min<Index>(64, count - w0);
        const float* x = r + w0;
        std::uint64_t word = 0;
        Index i = 0;
        for (; i + 4 <= c; i += 4) word |= std::uint64_t(unsigned(_mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(x + i), tv)))) << i;
        for (; i < c; ++i) word |= std::uint64_t(x[i] < t ? 1u : 0u) << i;
        words[w0 / 64] = word;
        total += Index(popcount64(word));
    }
    return total;
}

}  // namespace sse2

namespace avx512 {

/// scalar::mark_below(), 16 compares per instruction.
SHAPESAC_KERNEL_AVX512 inline Index mark_below(const float* r, Index count, float t, std::uint64_t* words) noexcept {
    Index total = 0;
    const __m512 tv = _mm512_set1_ps(t);
    for (Index w0 = 0; w0 < count; w0 += 64) {
        const Index c = std::min<Index>(64, count - w0);
        const float* x = r + w0;
        std::uint64_t word = 0;
        Index i = 0;
        for (; i + 16 <= c; i += 16) word |= std::uint64_t(_mm512_cmp_ps_mask(_mm512_loadu_ps(x + i), tv, _CMP_LT_OQ)) << i;
        for (; i < c; ++i) word |= std::uint64_t(x[i] < t ? 1u : 0u) << i;
        words[w0 / 64] = word;
        total += Index(_mm_popcnt_u64(word));
    }
    return total;
}

/// scalar::expand_mask(): each 16 bits into indices by one compress.
SHAPESAC_KERNEL_AVX512 inline Index expand_mask(const std::uint64_t* words, Index count, Index base, Index* dst) noexcept {
    static_assert(sizeof(Index) == 4, "the compress packs 32-bit indices");
    Index k = 0;
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    for (Index w0 = 0; w0 < count; w0 += 64) {
        std::uint64_t word = words[w0 / 64];
        const Index c = std::min<Index>(64, count - w0);
        if (c < 64) word &= (std::uint64_t(1) << c) - 1;
        if (word == 0) continue;
        for (int q = 0; q < 4; ++q) {
            const __mmask16 m = __mmask16((word >> (16 * q)) & 0xffffu);
            if (!m) continue;
            const __m512i idx = _mm512_add_epi32(lane, _mm512_set1_epi32(int(base + w0 + Index(16 * q))));
            // Compress in a register, then a masked store of the packed
            // lanes: the compress-to-memory form is microcoded on AMD Zen 4
            // (one every ~100 cycles).
            const int packed = _mm_popcnt_u32(m);
            _mm512_mask_storeu_epi32(dst + k, __mmask16((1u << packed) - 1u), _mm512_maskz_compress_epi32(m, idx));
            k += Index(packed);
        }
    }
    return k;
}

}  // namespace avx512
#endif

/// scalar::mark_below() on the active target: 16 compares per instruction on
/// AVX-512, else 4 (SSE2, the x86-64 baseline; AVX2 gains nothing over it
/// here, the loop being bound by the word assembly).
inline Index mark_below(const float* r, Index count, float t, std::uint64_t* words) noexcept {
#if SHAPESAC_KERNELS_X86
    if (active_target() == Target::Avx512) return avx512::mark_below(r, count, t, words);
    if (active_target() != Target::Scalar) return sse2::mark_below(r, count, t, words);
#endif
    return scalar::mark_below(r, count, t, words);
}

/// scalar::expand_mask() on the active target: AVX-512's compress, else one
/// count-trailing-zeros per set bit.
inline Index expand_mask(const std::uint64_t* words, Index count, Index base, Index* dst) noexcept {
#if SHAPESAC_KERNELS_X86
    if (active_target() == Target::Avx512) return avx512::expand_mask(words, count, base, dst);
#endif
    return scalar::expand_mask(words, count, base, dst);
}

}  // namespace shapesac::kernels
