// shapesac/spatial/voxel_grid.hpp — voxel-grid down-sampling.
//
// One output point per occupied voxel: the centroid of the voxel's points
// (paper 002 §IV-B1 down-samples with leaf d_ds "to achieve a more uniform
// point density"). Normals, when present, are averaged and renormalised.
//
// Voxel (i, j, k) of a point is (floor(x / lx), floor(y / ly), floor(z / lz)),
// computed as floor(double(x) * (1.0 / double(lx))); the grid is anchored at
// the origin, not at the cloud's minimum, so the same point falls into the same
// voxel whatever else is in the cloud. Each voxel gets one 64-bit key,
// (i - i0) + nx * ((j - j0) + ny * (k - k0)), when nx * ny * nz fits in 64 bits
// (1 mm leaves over 1 km use 60 bits), and the keys are LSD-radix-sorted, O(N).
// When key and point index fit in one word together (a depth frame at 1 cm:
// ~25 + 19 bits) they are sorted packed, 8 bytes a point. Grids beyond 2^64
// voxels fall back to sorting (k, j, i) triples, O(N log N). Output is
// ordered by (k, j, i) in every case. Every sort is stable on the point index,
// so a voxel's points are visited in input order: each centroid is the double
// sum of its points in input order times 1 / count, whichever path ran
// (deterministic, and bit-identical across paths).
// PCL refuses grids whose voxel count overflows 32 bits; we do not.
//
// Speed: the common path sweeps memory five times — keys with the radix histograms
// fused in (voxel indices a block at a time, the floor in SSE2), two radix
// passes, a run count, and one sweep in sorted order that labels points,
// sums each voxel in registers and writes its centroid (no per-voxel sum
// array, no branch on voxel boundaries). Scratch buffers are not zero-filled,
// and the one-shot functions reuse a per-thread VoxelGrid, so a stream of
// one-shot calls does not page-fault fresh scratch every frame. The rows of
// bench_spatial.cpp (BM_VoxelGrid*) time each path.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/scratch_buffer.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/voxel_keys.hpp>
#include <shapesac/spatial/voxel_grid_types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::spatial {

namespace detail {

using shapesac::detail::ScratchBuffer;  // core/scratch_buffer.hpp
using shapesac::detail::bit_width;        // core/radix_sort.hpp
using shapesac::detail::radix_sort_bits;
using shapesac::detail::radix_sort_pairs;
using shapesac::detail::RadixPlan;
using kernels::count_runs;  // kernels/voxel_keys.hpp
using kernels::floor_to_int32;
using kernels::min_max;

}  // namespace detail

/// Reusable voxel grid: keeps its scratch buffers between calls, so a
/// pipeline that down-samples every frame allocates only the output.
class VoxelGrid {
public:
    explicit VoxelGrid(const VoxelGridOptions& options = {}) : options_(options) { check(options_); }
    explicit VoxelGrid(float leaf_size) {
        options_.leaf_size = Eigen::Vector3f::Constant(leaf_size);
        check(options_);
    }

    const VoxelGridOptions& options() const noexcept { return options_; }

    /// New options for the next apply() (scratch buffers are kept).
    void set_options(const VoxelGridOptions& options) {
        check(options);
        options_ = options;
    }

    VoxelGridResult apply(const PointCloud& cloud) { return apply(cloud.view()); }

    /// Voxel-grid down-sampling of any contiguous view (see the file comment).
    VoxelGridResult apply(const CloudView& view) {
        VoxelGridResult result;
        apply(view, result);
        return result;
    }

    void apply(const PointCloud& cloud, VoxelGridResult& out) { apply(cloud.view(), out); }

    /// The same into `out`, reusing its vectors' memory (a per-frame loop
    /// that keeps one result does not page-fault a fresh result's memory on
    /// every frame, which costs about as much as the down-sampling itself).
    /// `out` is overwritten entirely; on an exception it is left valid but
    /// unspecified.
    void apply(const CloudView& view, VoxelGridResult& out) {
        using shapesac::detail::throw_invalid;
        if (view.empty()) throw_invalid("voxel_grid: the cloud is empty");
        const auto& p = view.points();
        if (!view.known_finite()) {
            const auto [bad, first] = count_non_finite(p);
            if (bad)
                throw_invalid("voxel_grid: " + std::to_string(bad) + " points are not finite (first at index " +
                              std::to_string(first) + ")");
        }
        const std::size_t n = std::size_t(p.rows());
        const Eigen::Vector3f leaf = options_.leaf_size;
        const float* col[3] = {p.data(), p.data() + p.outerStride(), p.data() + 2 * p.outerStride()};
        double inv[3];
        std::int64_t i0[3];
        std::uint64_t extent[3];
        bool int32_indices = true;
        // Voxel indices stay below 2^62 in magnitude, so differences and the
        // (k, j, i) triples never overflow int64.
        constexpr double kMaxIndex = 4.0e18;
        for (int a = 0; a < 3; ++a) {
            inv[a] = 1.0 / double(leaf[a]);
            float lo, hi;
            detail::min_max(col[a], n, lo, hi);
            // floor(double(x) * inv) is monotone in x: every point's index
            // lies in [flo, fhi].
            const double flo = std::floor(double(lo) * inv[a]), fhi = std::floor(double(hi) * inv[a]);
            if (!(std::abs(flo) < kMaxIndex && std::abs(fhi) < kMaxIndex))
                throw_invalid(std::string("voxel_grid: ") + kAxis[a] + " " + std::to_string(leaf[a]) +
                              " is too small for coordinates up to " + std::to_string(std::max(std::abs(lo), std::abs(hi))) +
                              " (more than 2^62 voxels along the axis)");
            i0[a] = std::int64_t(flo);
            extent[a] = std::uint64_t(std::int64_t(fhi) - i0[a]) + 1;
            int32_indices = int32_indices && flo >= -2147483648.0 && fhi <= 2147483647.0;
        }
        constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
        const bool one_key = extent[0] <= kMax / extent[1] && extent[0] * extent[1] <= kMax / extent[2];
        const int key_bits = one_key ? detail::bit_width(extent[0] * extent[1] * extent[2] - 1) : 64;
        const int index_bits = std::max(1, detail::bit_width(std::uint64_t(n - 1)));

        if (one_key && int32_indices && key_bits <= kBucketHighBits + kBucketLowBits)
            return bucketed(view, col, inv, i0, extent, key_bits, out);
        if (one_key && key_bits + index_bits <= 64) {
            // Common case: key and index packed in one word, radix-sorted on
            // the key bits. The index in the low bits makes the sort order
            // (key, index): ties keep input order.
            std::uint64_t* packed = packed_.get(n);
            std::uint64_t* tmp = scratch_.get(n);
            const detail::RadixPlan plan(key_bits);
            // Zero key bits (one voxel): no passes, packed is sorted as written.
            const std::size_t hsize = std::size_t(plan.passes) << plan.digit;
            hist_.assign(hsize + 1, 0);
            std::uint32_t* hist = hist_.data();
            if (int32_indices && plan.passes == 2)  // a depth frame at 1 cm: 25 key bits
                packed_keys_int32<2>(col, inv, i0, extent, n, index_bits, plan, hist, packed);
            else if (int32_indices && plan.passes == 3)
                packed_keys_int32<3>(col, inv, i0, extent, n, index_bits, plan, hist, packed);
            else if (int32_indices)
                packed_keys_int32<0>(col, inv, i0, extent, n, index_bits, plan, hist, packed);
            else
                packed_keys_int64(col, inv, i0, extent, n, index_bits, plan, hist, packed);
            const std::uint64_t* v = detail::radix_sort_bits(packed, tmp, n, index_bits, plan, hist);
            const std::uint64_t imask = (std::uint64_t(1) << index_bits) - 1;
            return gather(
                view, col, detail::count_runs(v, n, index_bits), out, [v, imask](std::size_t r) { return Index(v[r] & imask); },
                [v, index_bits](std::size_t r) { return (v[r] >> index_bits) != (v[r - 1] >> index_bits); });
        }
        order_.resize(n);  // order_[r]: input index of the r-th point in voxel order
        if (one_key) {
            // Wide keys (e.g. 1 mm over 1 km): radix-sort (key, index) pairs
            // (stable, from input order: ties keep input order).
            keys_.resize(n);
            const std::uint64_t nx = extent[0], nxy = extent[0] * extent[1];
            for (std::size_t i = 0; i < n; ++i) {
                keys_[i] = std::uint64_t(voxel(col, inv, i0, 0, i)) + nx * std::uint64_t(voxel(col, inv, i0, 1, i)) +
                           nxy * std::uint64_t(voxel(col, inv, i0, 2, i));
                order_[i] = Index(i);
            }
            detail::radix_sort_pairs(keys_, order_, keys_tmp_, order_tmp_, key_bits);
            std::size_t runs = 1;
            for (std::size_t r = 1; r < n; ++r) runs += std::size_t(keys_[r] != keys_[r - 1]);
            return gather(
                view, col, runs, out, [this](std::size_t r) { return order_[r]; },
                [this](std::size_t r) { return keys_[r] != keys_[r - 1]; });
        }
        // Beyond 64-bit keys: sort (k, j, i, index) tuples. O(N log N), still
        // exact; the index as last member keeps ties in input order.
        triples_.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            triples_[i] = {voxel(col, inv, i0, 2, i), voxel(col, inv, i0, 1, i), voxel(col, inv, i0, 0, i), std::int64_t(i)};
        std::sort(triples_.begin(), triples_.end());
        std::size_t runs = 1;
        for (std::size_t r = 1; r < n; ++r) runs += std::size_t(!same3(triples_[r], triples_[r - 1]));
        return gather(
            view, col, runs, out, [this](std::size_t r) { return Index(triples_[r][3]); },
            [this](std::size_t r) { return !same3(triples_[r], triples_[r - 1]); });
    }

private:
    static constexpr const char* kAxis[3] = {"leaf_size.x", "leaf_size.y", "leaf_size.z"};
    static constexpr std::size_t kBlock = 256;  // keys computed per block: stays in L1
    // The bucketed path: 2^13 buckets (their write positions stay in L1
    // during the scatter) of at most 2^14 keys each (the bitmap is 2 KiB).
    static constexpr int kBucketHighBits = 13;
    static constexpr int kBucketLowBits = 14;
    static constexpr std::size_t kBitmapWords = std::size_t(1) << (kBucketLowBits - 6);

    static void check(const VoxelGridOptions& o) {
        for (int a = 0; a < 3; ++a)
            shapesac::detail::require(o.leaf_size[a] > 0.f && std::isfinite(o.leaf_size[a]), kAxis[a], "> 0 and finite", o.leaf_size[a]);
        if (o.min_points_per_voxel == 0) shapesac::detail::throw_invalid("voxel_grid: min_points_per_voxel must be >= 1 (got 0)");
    }

    static std::int64_t voxel(const float* const* col, const double* inv, const std::int64_t* i0, int a, std::size_t i) noexcept {
        return detail::floor_to_int(double(col[a][i]) * inv[a]) - i0[a];
    }

    static bool same3(const std::array<std::int64_t, 4>& a, const std::array<std::int64_t, 4>& b) noexcept {
        return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
    }

    /// Voxel indices minus i0 of m coordinates, when every index fits int32
    /// (kernels/voxel_keys.hpp).
    static void offsets_int32(const float* x, std::size_t m, double inv, std::uint32_t origin, std::uint32_t* out) noexcept {
        kernels::voxel_offsets_int32(x, m, inv, origin, out);
    }

    /// A point as the bucketed path moves it: coordinates travel with it, so
    /// the per-bucket sweep reads memory in order instead of gathering.
    struct BucketRecord {
        float x, y, z;
        std::uint32_t index;  // input index
        std::uint32_t low;    // key bits below the bucket's
    };

    /// The common path (a depth frame at 1 cm: 25 key bits): one counting
    /// pass on the key's high bits into at most 2^13 buckets, then each
    /// bucket on its own. A bucket spans at most 2^14 consecutive keys, so
    /// its occupied keys are ranked with an L1-resident bitmap (bits set,
    /// then read in order) instead of a second radix pass, and its voxels
    /// are summed in a small table. Buckets and ranks go in key order, so
    /// the output is in (k, j, i) order, and the counting pass is stable,
    /// so a voxel's points are summed in input order: bit-identical to the
    /// radix paths. The counting pass carries the coordinates with the
    /// keys, so no later pass gathers the input at random addresses.
    void bucketed(const CloudView& view, const float* const* col, const double* inv, const std::int64_t* i0,
                  const std::uint64_t* extent, int key_bits, VoxelGridResult& result) {
        const std::size_t n = std::size_t(view.size());
        const int high_bits = std::min(key_bits, kBucketHighBits);
        const int low_bits = key_bits - high_bits;
        const std::uint32_t low_mask = (std::uint32_t(1) << low_bits) - 1;
        const std::size_t buckets = std::size_t(1) << high_bits;
        // Pass 1: keys (< 2^27, so 32 bits).
        std::uint32_t* key = keys32_.get(n);
        for_each_key_int32(col, inv, i0, extent, n, [key](std::size_t i, std::uint64_t k) { key[i] = std::uint32_t(k); });
        // Bucket histograms of the two halves [0, h) and [h, n), counted
        // side by side: neighbouring points share a bucket, and one counter
        // would be a chain of increments through the same memory word.
        const std::size_t h = n / 2;
        hist_.assign(2 * buckets, 0);
        std::uint32_t* first = hist_.data();       // first half's counts, then its write positions
        std::uint32_t* second = first + buckets;   // the same for the second half
        for (std::size_t i = 0; i < h; ++i) {
            ++first[key[i] >> low_bits];
            ++second[key[h + i] >> low_bits];
        }
        if (n - h > h) ++second[key[n - 1] >> low_bits];
        std::uint32_t* start = next_.get(buckets + 1);  // bucket b holds records [start[b], start[b + 1])
        std::uint32_t total = 0;
        for (std::size_t b = 0; b < buckets; ++b) {
            const std::uint32_t c0 = first[b], c1 = second[b];
            start[b] = total;
            first[b] = total;        // the first half goes first: stable
            second[b] = total + c0;
            total += c0 + c1;
        }
        start[buckets] = total;

        // Pass 2: stable scatter into the buckets, coordinates included, the
        // two halves interleaved for the same reason.
        BucketRecord* rec = records_.get(n);
        const auto put = [&](std::uint32_t* pos, std::size_t i) {
            const std::uint32_t k = key[i];
            rec[pos[k >> low_bits]++] = {col[0][i], col[1][i], col[2][i], std::uint32_t(i), k & low_mask};
        };
        for (std::size_t i = 0; i < h; ++i) {
            put(first, i);
            put(second, h + i);
        }
        if (n - h > h) put(second, n - 1);

        // Pass 3: per bucket, rank the occupied keys and sum their voxels.
        result.voxel_of.resize(n);
        Index* label = result.voxel_of.data();
        float* cx = centroid_.get(3 * n);  // at most n voxels: columns at 0, n, 2n
        Index* counts = counts_.get(n);
        std::uint64_t* bits = bitmap_.get(2 * kBitmapWords);  // two bitmaps, kept zero between buckets
        std::fill(bits, bits + 2 * kBitmapWords, std::uint64_t(0));
        std::uint16_t* rank = ranks_.get(std::size_t(1) << kBucketLowBits);
        Sum* sum = bucket_sums_.get(std::size_t(1) << kBucketLowBits);
        static const detail::InverseCounts inverse;
        std::size_t voxels = 0;
        for (std::size_t b = 0; b < buckets; ++b) {
            const std::uint32_t s = start[b], e = start[b + 1];
            if (s == e) continue;
            // Occupancy bits, alternate records into two bitmaps (neighbours
            // set bits of one word: a chain through memory otherwise).
            std::uint32_t wlo = rec[s].low >> 6, whi = wlo;
            const auto mark = [&](std::uint64_t* map, std::uint32_t l) {
                map[l >> 6] |= std::uint64_t(1) << (l & 63);
                wlo = std::min(wlo, l >> 6);
                whi = std::max(whi, l >> 6);
            };
            std::uint32_t r = s;
            for (; r + 2 <= e; r += 2) {
                mark(bits, rec[r].low);
                mark(bits + kBitmapWords, rec[r + 1].low);
            }
            if (r < e) mark(bits, rec[r].low);
            std::uint32_t local = 0;
            for (std::uint32_t w = wlo; w <= whi; ++w) {
                std::uint64_t word = bits[w] | bits[kBitmapWords + w];
                bits[w] = 0;
                bits[kBitmapWords + w] = 0;
                while (word) {
                    rank[(w << 6) + std::uint32_t(ctz64(word))] = std::uint16_t(local);
                    sum[local] = {0.0, 0.0, 0.0, 0};
                    ++local;
                    word &= word - 1;
                }
            }
            for (r = s; r < e; ++r) {
                const BucketRecord& p = rec[r];
                const std::uint32_t v = rank[p.low];
                Sum& a = sum[v];
                a.x += double(p.x);
                a.y += double(p.y);
                a.z += double(p.z);
                ++a.c;
                label[p.index] = Index(voxels + v);
            }
            for (std::uint32_t v = 0; v < local; ++v) {
                const Sum& a = sum[v];
                const double w = inverse(a.c);
                counts[voxels + v] = a.c;
                cx[voxels + v] = float(a.x * w);
                cx[n + voxels + v] = float(a.y * w);
                cx[2 * n + voxels + v] = float(a.z * w);
            }
            voxels += local;
        }
        PointMatrix pts(Eigen::Index(voxels), 3);
        for (int a = 0; a < 3; ++a) std::copy(cx + a * n, cx + a * n + voxels, pts.col(a).data());
        result.counts.assign(counts, counts + voxels);
        finish(view, result, std::move(pts));
    }

    struct Sum {
        double x, y, z;
        Index c;
    };

    static int ctz64(std::uint64_t w) noexcept {
#if defined(__GNUC__) || defined(__clang__)
        return __builtin_ctzll(w);
#else
        int b = 0;
        while (!(w & 1)) {
            w >>= 1;
            ++b;
        }
        return b;
#endif
    }

    /// Packed (key << index_bits | index) words and the radix histograms,
    /// when every voxel index fits int32 (any cloud within +-2^31 leaves of
    /// the origin). Block-wise: the offsets are computed a block at a time
    /// (vectorised), then combined into keys and counted.
    /// P > 0: the plan has exactly P passes (unrolled counting); 0: any.
    template <int P>
    static void packed_keys_int32(const float* const* col, const double* inv, const std::int64_t* i0, const std::uint64_t* extent,
                                  std::size_t n, int index_bits, const detail::RadixPlan& plan, std::uint32_t* hist,
                                  std::uint64_t* packed) {
        for_each_key_int32(col, inv, i0, extent, n, [&](std::size_t i, std::uint64_t key) {
            packed[i] = (key << index_bits) | i;
            if constexpr (P > 0)
                plan.count_fixed<P>(hist, key);
            else
                plan.count(hist, key);
        });
    }

    /// use(i, key) for every point in order, the keys computed a block at a
    /// time (the voxel offsets vectorised), when every voxel index fits int32.
    template <class Use>
    static void for_each_key_int32(const float* const* col, const double* inv, const std::int64_t* i0, const std::uint64_t* extent,
                                   std::size_t n, Use&& use) {
        const std::uint64_t nx = extent[0], nxy = extent[0] * extent[1];
        // Offsets in uint32: i - i0 < 2^32 and wraps correctly.
        std::uint32_t origin[3];
        for (int a = 0; a < 3; ++a) origin[a] = std::uint32_t(std::int32_t(i0[a]));
        std::uint32_t oa[kBlock], ob[kBlock], oc[kBlock];
        for (std::size_t base = 0; base < n; base += kBlock) {
            const std::size_t m = std::min(kBlock, n - base);
            offsets_int32(col[0] + base, m, inv[0], origin[0], oa);
            offsets_int32(col[1] + base, m, inv[1], origin[1], ob);
            offsets_int32(col[2] + base, m, inv[2], origin[2], oc);
            for (std::size_t t = 0; t < m; ++t)
                use(base + t, std::uint64_t(oa[t]) + nx * std::uint64_t(ob[t]) + nxy * std::uint64_t(oc[t]));
        }
    }

    /// The same with int64 voxel indices (clouds far from the origin).
    static void packed_keys_int64(const float* const* col, const double* inv, const std::int64_t* i0, const std::uint64_t* extent,
                                  std::size_t n, int index_bits, const detail::RadixPlan& plan, std::uint32_t* hist,
                                  std::uint64_t* packed) {
        const std::uint64_t nx = extent[0], nxy = extent[0] * extent[1];
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint64_t key = std::uint64_t(voxel(col, inv, i0, 0, i)) + nx * std::uint64_t(voxel(col, inv, i0, 1, i)) +
                                      nxy * std::uint64_t(voxel(col, inv, i0, 2, i));
            packed[i] = (key << index_bits) | i;
            plan.count(hist, key);
        }
    }

    /// Centroids (and normals) of the runs of the sorted order: index_at(r)
    /// is the input index of the r-th sorted point, starts(r) (r >= 1) is
    /// true when it begins a new voxel. Within a voxel the sorted order is
    /// input order, so sums are in input order whatever the sort.
    ///
    /// One fused sweep, without branches on voxel boundaries (a voxel holds
    /// ~2 points at 1 cm, so a boundary branch mispredicts every other
    /// point): the running sum restarts at a boundary, and after every point
    /// the voxel's count and centroid so far are written to its output slot;
    /// the last write is the voxel's answer. Voxels below
    /// min_points_per_voxel are compacted away afterwards.
    template <class IndexAt, class Starts>
    void gather(const CloudView& view, const float* const* col, std::size_t runs, VoxelGridResult& result, IndexAt index_at,
                Starts starts) {
        const std::size_t n = std::size_t(view.size());
        result.voxel_of.resize(n);
        result.counts.resize(runs);
        Index* label = result.voxel_of.data();
        Index* counts = result.counts.data();
        PointMatrix pts(Eigen::Index(runs), 3);
        float* px = pts.col(0).data();
        float* py = pts.col(1).data();
        float* pz = pts.col(2).data();
        static const detail::InverseCounts inverse;
        struct Lane {
            std::size_t v;  // voxel of the last point
            Index c;        // its points so far
            double sx, sy, sz;
        };
        const auto open = [&](Lane& lane, std::size_t r, std::size_t v) {
            const Index i = index_at(r);
            lane = {v, 1, double(col[0][i]), double(col[1][i]), double(col[2][i])};  // 0.0 + x == x
            label[i] = Index(v);
            counts[v] = 1;
            px[v] = col[0][i];
            py[v] = col[1][i];
            pz[v] = col[2][i];
        };
        const auto step = [&](Lane& lane, std::size_t r) {
            const bool b = starts(r);
            const Index k = index_at(r);
            lane.v += std::size_t(b);
            lane.c = b ? 1 : lane.c + 1;
            lane.sx = (b ? 0.0 : lane.sx) + double(col[0][k]);
            lane.sy = (b ? 0.0 : lane.sy) + double(col[1][k]);
            lane.sz = (b ? 0.0 : lane.sz) + double(col[2][k]);
            label[k] = Index(lane.v);
            counts[lane.v] = lane.c;
            const double w = inverse(lane.c);
            px[lane.v] = float(lane.sx * w);
            py[lane.v] = float(lane.sy * w);
            pz[lane.v] = float(lane.sz * w);
        };
        Lane first{};
        open(first, 0, 0);
        for (std::size_t r = 1; r < n; ++r) step(first, r);
        finish(view, result, std::move(pts));
    }

    /// What every path shares once labels, counts and centroids are known:
    /// the normals (mean of the voxel's finite normals in input order,
    /// renormalised; NaN if none), the min_points_per_voxel filter, and the
    /// cloud, adopted without a finiteness sweep (a centroid of finite
    /// points is finite).
    void finish(const CloudView& view, VoxelGridResult& result, PointMatrix pts) {
        const std::size_t n = std::size_t(view.size()), runs = result.counts.size();
        PointMatrix nrm;
        if (view.has_normals()) {
            const auto& nm = view.normals();
            const float* ncol[3] = {nm.data(), nm.data() + nm.outerStride(), nm.data() + 2 * nm.outerStride()};
            sums_.assign(3 * runs, 0.0);
            double* sum = sums_.data();
            const Index* label = result.voxel_of.data();
            for (std::size_t k = 0; k < n; ++k) {
                const float a = ncol[0][k], b = ncol[1][k], c = ncol[2][k];
                if (!(std::isfinite(a) && std::isfinite(b) && std::isfinite(c))) continue;
                double* acc = sum + 3 * std::size_t(label[k]);
                acc[0] += a;
                acc[1] += b;
                acc[2] += c;
            }
            constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
            nrm.resize(Eigen::Index(runs), 3);
            for (std::size_t u = 0; u < runs; ++u) {
                const double* acc = sum + 3 * u;
                const double len = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
                const bool ok = len > 1e-12;
                nrm(Eigen::Index(u), 0) = ok ? float(acc[0] / len) : kNaN;
                nrm(Eigen::Index(u), 1) = ok ? float(acc[1] / len) : kNaN;
                nrm(Eigen::Index(u), 2) = ok ? float(acc[2] / len) : kNaN;
            }
        }
        const Index min_points = options_.min_points_per_voxel;
        if (min_points > 1) detail::drop_small_voxels(result, pts, nrm, view.has_normals(), min_points);
        result.cloud = shapesac::detail::OrganizedCloudAssembly::adopt_finite(std::move(pts), std::move(nrm));
    }

    VoxelGridOptions options_;
    detail::ScratchBuffer<std::uint64_t> packed_, scratch_;
    std::vector<std::uint64_t> keys_, keys_tmp_;
    std::vector<std::array<std::int64_t, 4>> triples_;
    std::vector<Index> order_, order_tmp_;
    std::vector<double> sums_;
    std::vector<std::uint32_t> hist_;
    detail::ScratchBuffer<std::uint32_t> keys32_, next_;
    detail::ScratchBuffer<BucketRecord> records_;
    detail::ScratchBuffer<float> centroid_;
    detail::ScratchBuffer<Index> counts_;
    detail::ScratchBuffer<std::uint64_t> bitmap_;
    detail::ScratchBuffer<std::uint16_t> ranks_;
    detail::ScratchBuffer<Sum> bucket_sums_;
};

namespace detail {

/// The VoxelGrid behind the one-shot functions: one per thread, so its
/// scratch (16 bytes a point) is reused instead of page-faulted on every
/// call. The result owns no scratch, so calls do not interfere.
inline VoxelGrid& thread_voxel_grid(const VoxelGridOptions& options) {
    thread_local VoxelGrid grid;
    grid.set_options(options);
    return grid;
}

/// After a one-shot call on more than 2^22 points (64 MB of scratch or more),
/// the per-thread grid lets its scratch go: one huge cloud should not pin
/// its memory for the thread's lifetime.
inline void release_large_scratch(VoxelGrid& grid, Index points) {
    constexpr Index kKeptPoints = Index(1) << 22;
    if (points > kKeptPoints) grid = VoxelGrid(grid.options());
}

}  // namespace detail

/// One-shot voxel grid (reuses a per-thread VoxelGrid's scratch; keep your
/// own VoxelGrid to control that memory's lifetime).
inline VoxelGridResult voxel_grid(const CloudView& view, const VoxelGridOptions& options) {
    VoxelGrid& grid = detail::thread_voxel_grid(options);
    VoxelGridResult result = grid.apply(view);
    detail::release_large_scratch(grid, view.size());
    return result;
}

inline VoxelGridResult voxel_grid(const PointCloud& cloud, const VoxelGridOptions& options) {
    return voxel_grid(cloud.view(), options);
}

/// The down-sampled cloud only, with the same leaf size on every axis. The
/// labels and counts it does not return stay in a per-thread result that
/// keeps their memory, so only the cloud is fresh memory.
inline PointCloud voxel_downsample(const PointCloud& cloud, float leaf_size) {
    VoxelGridOptions options;
    options.leaf_size = Eigen::Vector3f::Constant(leaf_size);
    thread_local VoxelGridResult kept;
    VoxelGrid& grid = detail::thread_voxel_grid(options);
    grid.apply(cloud.view(), kept);
    PointCloud out = std::move(kept.cloud);
    detail::release_large_scratch(grid, cloud.size());
    if (cloud.size() > (Index(1) << 22)) kept = VoxelGridResult{};
    return out;
}

}  // namespace shapesac::spatial
