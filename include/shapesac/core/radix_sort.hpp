// shapesac/core/radix_sort.hpp — stable LSD radix sorts of 64-bit keys.
//
// O(N) in as few passes as possible: digits of at most kMaxDigit bits, so
// that a pass's histogram (8192 counters, 32 KiB) still fits L1, and a
// digit that is the same in every key is skipped. radix_sort_bits() sorts
// words on a bit field (key and payload packed in one word) from histograms
// the caller made while it computed the keys; radix_sort_pairs() sorts keys
// with a separate index array.
#pragma once

#include <shapesac/core/types.hpp>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace shapesac::detail {

constexpr int kMaxDigit = 13;  // 8192 counters (32 KiB) still fit L1

inline int bit_width(std::uint64_t v) noexcept {
    int b = 0;
    while (v) {
        ++b;
        v >>= 1;
    }
    return b;
}

/// Digits of an LSD radix sort over `bits` key bits: as few passes of at
/// most kMaxDigit bits as possible (2 passes for a 1 cm VGA frame).
struct RadixPlan {
    int passes = 0, digit = 0;
    std::uint64_t mask = 0;
    explicit RadixPlan(int bits) {
        if (bits <= 0) return;
        passes = (bits + kMaxDigit - 1) / kMaxDigit;
        digit = (bits + passes - 1) / passes;
        mask = (std::uint64_t(1) << digit) - 1;
    }
    /// Adds key `x` (already shifted down to bit 0) to all pass histograms.
    void count(std::uint32_t* hist, std::uint64_t x) const noexcept {
        for (int p = 0; p < passes; ++p) ++hist[(std::size_t(p) << digit) + ((x >> (p * digit)) & mask)];
    }
    /// The same for a plan of exactly P passes (unrolled: the generic loop
    /// above is a variable shift and a branch per pass and point).
    template <int P>
    void count_fixed(std::uint32_t* hist, std::uint64_t x) const noexcept {
        for (int p = 0; p < P; ++p) ++hist[(std::size_t(p) << digit) + ((x >> (p * digit)) & mask)];
    }
};

/// Stable LSD radix sort of the n words at `v` on bits [lo, lo + bits);
/// `count` holds the histograms of all passes (RadixPlan::count over every
/// key, made by the caller while it computes the keys: one sweep fewer).
/// `tmp` is scratch of n words. Returns the buffer holding the sorted words
/// (`v` or `tmp`). A digit that is the same in every key is skipped.
/// Wide digits mean few passes: each pass reads and writes every key once,
/// and a 13-bit histogram (32 KiB) still fits L1.
inline std::uint64_t* radix_sort_bits(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, const RadixPlan& plan,
                                      std::uint32_t* count) {
    if (plan.passes == 0 || n < 2) return v;
    const int passes = plan.passes, digit = plan.digit;
    const std::uint64_t mask = plan.mask;
    for (int p = 0; p < passes; ++p) {
        std::uint32_t* c = count + (std::size_t(p) << digit);
        const int shift = lo + p * digit;
        if (c[(v[0] >> shift) & mask] == n) continue;  // constant digit: nothing moves
        std::uint32_t sum = 0;
        for (std::size_t b = 0; b <= mask; ++b) {
            const std::uint32_t t = c[b];
            c[b] = sum;
            sum += t;
        }
        for (std::size_t i = 0; i < n; ++i) tmp[c[(v[i] >> shift) & mask]++] = v[i];
        std::swap(v, tmp);
    }
    return v;
}

/// The same on (key, index) pairs, for keys too wide to share a word with
/// the index (1 mm over 1 km: 60 key bits).
inline void radix_sort_pairs(std::vector<std::uint64_t>& keys, std::vector<Index>& idx, std::vector<std::uint64_t>& tmp,
                             std::vector<Index>& tmp_idx, int bits) {
    const std::size_t n = keys.size();
    if (bits <= 0 || n < 2) return;
    const int passes = (bits + kMaxDigit - 1) / kMaxDigit;
    const int digit = (bits + passes - 1) / passes;
    const std::uint64_t mask = (std::uint64_t(1) << digit) - 1;
    std::vector<std::uint32_t> count(std::size_t(passes) << digit, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (int p = 0; p < passes; ++p) ++count[(std::size_t(p) << digit) + ((keys[i] >> (p * digit)) & mask)];
    tmp.resize(n);
    tmp_idx.resize(n);
    for (int p = 0; p < passes; ++p) {
        std::uint32_t* c = count.data() + (std::size_t(p) << digit);
        const int shift = p * digit;
        if (c[(keys[0] >> shift) & mask] == n) continue;
        std::uint32_t sum = 0;
        for (std::size_t b = 0; b <= mask; ++b) {
            const std::uint32_t t = c[b];
            c[b] = sum;
            sum += t;
        }
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t pos = c[(keys[i] >> shift) & mask]++;
            tmp[pos] = keys[i];
            tmp_idx[pos] = idx[i];
        }
        keys.swap(tmp);
        idx.swap(tmp_idx);
    }
}

}  // namespace shapesac::detail
