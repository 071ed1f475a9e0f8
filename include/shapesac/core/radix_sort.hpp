// shapesac/core/radix_sort.hpp — stable LSD radix sorts of 64-bit keys.
//
// O(N) in as few passes as possible: digits of at most kMaxDigit bits, so
// that a pass's histogram (8192 counters, 32 KiB) still fits L1, and a
// digit that is the same in every key is skipped. radix_sort_bits() sorts
// words on a bit field (key and payload packed in one word) from histograms
// the caller made while it computed the keys; radix_sort_pairs() sorts keys
// with a separate index array; sort_finite() sorts floats or doubles by their
// bits; sort_indices() sorts 32-bit point indices; stable_order_by_key() lists
// indices in the order of 32-bit keys.
#pragma once

#include <shapesac/core/scratch_buffer.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <type_traits>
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

/// IEEE 754 order as unsigned order, for the bits of a float (32) or a double
/// (64): negative values have every bit flipped, non-negative ones the sign
/// bit set.
template <class Key>
constexpr Key float_order_key(Key bits) noexcept {
    constexpr Key kSign = Key(1) << (8 * sizeof(Key) - 1);
    return (bits & kSign) ? Key(~bits) : Key(bits | kSign);
}

/// The passes of an LSD radix sort of the n unsigned keys at `src` in digits
/// of kDigit bits, from the histograms of all passes in `count` (made by the
/// caller while it wrote the keys); `tmp` is scratch of n keys. A digit every
/// key shares is skipped. Returns the buffer holding the sorted keys.
template <int kDigit, int kPasses, class Key>
Key* radix_passes(Key* src, Key* tmp, std::size_t n, std::uint32_t* count) noexcept {
    constexpr std::size_t kBuckets = std::size_t(1) << kDigit;
    for (int d = 0; d < kPasses; ++d) {
        std::uint32_t* c = count + std::size_t(d) * kBuckets;
        const int shift = kDigit * d;
        if (c[(src[0] >> shift) & (kBuckets - 1)] == n) continue;  // every key has this digit
        std::uint32_t sum = 0;
        for (std::size_t b = 0; b < kBuckets; ++b) {
            const std::uint32_t k = c[b];
            c[b] = sum;
            sum += k;
        }
        for (std::size_t i = 0; i < n; ++i) tmp[c[(src[i] >> shift) & (kBuckets - 1)]++] = src[i];
        std::swap(src, tmp);
    }
    return src;
}

/// Sorts finite floats or doubles ascending: an LSD radix sort on
/// order-preserving unsigned keys of the same width (digits of 11 bits for
/// float, 3 passes; of 8 bits for double, 8 passes, so every histogram stays
/// in L1; a digit every key shares is skipped), O(N). The extents of every
/// cylinder refit sort the inliers' positions along the axis, where an
/// O(N log N) comparison sort is a large share of the refit. Below 256
/// values std::sort is faster and is used.
template <class F>
inline void sort_finite(std::vector<F>& t) {
    static_assert(std::is_same_v<F, float> || std::is_same_v<F, double>, "sort_finite sorts float or double");
    using Key = std::conditional_t<sizeof(F) == 8, std::uint64_t, std::uint32_t>;
    constexpr int kBits = int(8 * sizeof(F));
    constexpr int kDigit = sizeof(F) == 8 ? 8 : 11;
    constexpr int kPasses = (kBits + kDigit - 1) / kDigit;
    constexpr std::size_t kBuckets = std::size_t(1) << kDigit;
    constexpr Key kSign = Key(1) << (kBits - 1);
    const std::size_t n = t.size();
    if (n < 256) {
        std::sort(t.begin(), t.end());
        return;
    }
    // IEEE 754 order as unsigned order (float_order_key). The keys live in per-thread
    // buffers that keep their memory (core/scratch_buffer.hpp: freed, they
    // would be page-faulted again by the next refit).
    thread_local ScratchBuffer<Key> key_buffer, tmp_buffer;
    Key* key = key_buffer.get(n);
    Key* tmp = tmp_buffer.get(n);
    for (std::size_t i = 0; i < n; ++i) {
        Key b;
        std::memcpy(&b, &t[i], sizeof b);
        key[i] = float_order_key(b);
    }
    std::array<std::uint32_t, std::size_t(kPasses) * kBuckets> count{};
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < kPasses; ++d) ++count[std::size_t(d) * kBuckets + ((key[i] >> (kDigit * d)) & (kBuckets - 1))];
    key = radix_passes<kDigit, kPasses>(key, tmp, n, count.data());
    for (std::size_t i = 0; i < n; ++i) {
        const Key k = key[i];
        const Key b = (k & kSign) ? Key(k & ~kSign) : Key(~k);
        std::memcpy(&t[i], &b, sizeof b);
    }
    key_buffer.trim(kKeptScratchBytes);
    tmp_buffer.trim(kKeptScratchBytes);
}

/// Sorts point indices ascending: an LSD radix sort in 3 passes of 11 bits
/// (a digit every index shares is skipped, as the top one of a VGA frame's),
/// O(N); below 256 values std::sort is faster and is used. An object's points
/// come in the order its surfaces grew and are listed by index, where a
/// comparison sort was a visible share of a frame.
inline void sort_indices(std::vector<Index>& v) {
    static_assert(sizeof(Index) == 4, "three 11-bit digits cover a 32-bit index");
    constexpr int kDigit = 11, kPasses = 3;
    constexpr std::size_t kBuckets = std::size_t(1) << kDigit;
    const std::size_t n = v.size();
    if (n < 256) {
        std::sort(v.begin(), v.end());
        return;
    }
    thread_local ScratchBuffer<Index> tmp_buffer;
    Index* src = v.data();
    Index* tmp = tmp_buffer.get(n);
    std::array<std::uint32_t, std::size_t(kPasses) * kBuckets> count{};
    for (std::size_t i = 0; i < n; ++i)
        for (int d = 0; d < kPasses; ++d) ++count[std::size_t(d) * kBuckets + ((src[i] >> (kDigit * d)) & (kBuckets - 1))];
    src = radix_passes<kDigit, kPasses>(src, tmp, n, count.data());
    if (src != v.data()) std::copy(src, src + n, v.data());
    tmp_buffer.trim(kKeptScratchBytes);
}

/// The indices 0..n-1 in ascending order of their 32-bit keys, ties in index
/// order: a stable LSD radix sort in 3 passes of 11 bits, O(N).
inline std::vector<Index> stable_order_by_key(std::vector<std::uint32_t> keys) {
    const std::size_t n = keys.size();
    std::vector<Index> order(n), tmp(n);
    std::vector<std::uint32_t> tmp_keys(n);
    std::iota(order.begin(), order.end(), Index(0));
    Index* src = order.data();
    Index* dst = tmp.data();
    std::uint32_t* ksrc = keys.data();
    std::uint32_t* kdst = tmp_keys.data();
    for (int pass = 0; pass < 3; ++pass) {
        const int shift = pass * 11;
        std::vector<std::size_t> count(2049, 0);
        for (std::size_t i = 0; i < n; ++i) ++count[((ksrc[i] >> shift) & 0x7ffu) + 1];
        for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t slot = count[(ksrc[i] >> shift) & 0x7ffu]++;
            dst[slot] = src[i];
            kdst[slot] = ksrc[i];
        }
        std::swap(src, dst);
        std::swap(ksrc, kdst);
    }
    if (src != order.data()) std::copy(src, src + n, order.data());
    return order;
}

}  // namespace shapesac::detail
