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
// ordered by (k, j, i) in every case, and each centroid is summed in double
// in input order, so the result does not depend on the sort (deterministic).
// PCL refuses grids whose voxel count overflows 32 bits; we do not.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac::spatial {

/// What voxel_grid returns besides the cloud, for users who need to carry
/// labels or weights through the down-sampling.
struct VoxelGridResult {
    PointCloud cloud;                 ///< one centroid per kept voxel, ordered by voxel (k, j, i)
    std::vector<Index> counts;        ///< input points averaged into each output point
    std::vector<Index> voxel_of;      ///< for each input point: its output point, or kDropped
    static constexpr Index kDropped = std::numeric_limits<Index>::max();
};

/// Options: the leaf size per axis (metres) and the fewest points a voxel
/// needs to be kept (PCL's setMinimumPointsNumberPerVoxel).
struct VoxelGridOptions {
    Eigen::Vector3f leaf_size = Eigen::Vector3f::Constant(0.01f);
    Index min_points_per_voxel = 1;
};

namespace detail {

/// floor(v) for |v| < 2^62 without a libm call (baseline x86-64 has no
/// vector floor instruction, and std::floor is a call per coordinate).
inline std::int64_t floor_to_int(double v) noexcept {
    const auto i = static_cast<std::int64_t>(v);  // truncates toward zero
    return i - std::int64_t(v < double(i));
}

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
};

/// Stable LSD radix sort of `v` on bits [lo, lo + bits); `count` holds the
/// histograms of all passes (RadixPlan::count over every key, made by the
/// caller while it computes the keys: one sweep fewer). `tmp` is scratch.
inline void radix_sort_bits(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp, int lo, const RadixPlan& plan,
                            std::vector<std::uint32_t>& count) {
    const std::size_t n = v.size();
    if (plan.passes == 0 || n < 2) return;
    const int passes = plan.passes, digit = plan.digit;
    const std::uint64_t mask = plan.mask;
    tmp.resize(n);
    for (int p = 0; p < passes; ++p) {
        std::uint32_t* c = count.data() + (std::size_t(p) << digit);
        const int shift = lo + p * digit;
        if (c[(v[0] >> shift) & mask] == n) continue;  // constant digit: nothing moves
        std::uint32_t sum = 0;
        for (std::size_t b = 0; b <= mask; ++b) {
            const std::uint32_t t = c[b];
            c[b] = sum;
            sum += t;
        }
        for (std::size_t i = 0; i < n; ++i) tmp[c[(v[i] >> shift) & mask]++] = v[i];
        v.swap(tmp);
    }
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

    VoxelGridResult apply(const PointCloud& cloud) { return apply(cloud.view()); }

    /// Voxel-grid down-sampling of any contiguous view (see the file comment).
    VoxelGridResult apply(const CloudView& view) {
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
        // Voxel indices stay below 2^62 in magnitude, so differences and the
        // (k, j, i) triples never overflow int64.
        constexpr double kMaxIndex = 4.0e18;
        for (int a = 0; a < 3; ++a) {
            inv[a] = 1.0 / double(leaf[a]);
            const float lo = p.col(a).minCoeff(), hi = p.col(a).maxCoeff();  // vectorised
            const double flo = std::floor(double(lo) * inv[a]), fhi = std::floor(double(hi) * inv[a]);
            if (!(std::abs(flo) < kMaxIndex && std::abs(fhi) < kMaxIndex))
                throw_invalid(std::string("voxel_grid: ") + kAxis[a] + " " + std::to_string(leaf[a]) +
                              " is too small for coordinates up to " + std::to_string(std::max(std::abs(lo), std::abs(hi))) +
                              " (more than 2^62 voxels along the axis)");
            i0[a] = std::int64_t(flo);
            extent[a] = std::uint64_t(std::int64_t(fhi) - i0[a]) + 1;
        }
        constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
        const bool one_key = extent[0] <= kMax / extent[1] && extent[0] * extent[1] <= kMax / extent[2];
        const int key_bits = one_key ? detail::bit_width(extent[0] * extent[1] * extent[2] - 1) : 64;
        const int index_bits = std::max(1, detail::bit_width(std::uint64_t(n - 1)));

        if (one_key && key_bits + index_bits <= 64) {
            // Common case: key and index packed in one word, radix-sorted on
            // the key bits.
            packed_.resize(n);
            const std::uint64_t nx = extent[0], nxy = extent[0] * extent[1];
            const detail::RadixPlan plan(key_bits);
            // Two histogram copies, for even and odd points: neighbouring
            // points of a depth frame share digits, and one copy would chain
            // every increment on the previous store.
            const std::size_t hsize = std::size_t(plan.passes) << plan.digit;
            hist_.assign(2 * hsize, 0);
            std::uint32_t* hist = hist_.data();
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint64_t key = std::uint64_t(voxel(col, inv, i0, 0, i)) + nx * std::uint64_t(voxel(col, inv, i0, 1, i)) +
                                          nxy * std::uint64_t(voxel(col, inv, i0, 2, i));
                packed_[i] = (key << index_bits) | i;
                plan.count(hist + (i & 1) * hsize, key);
            }
            for (std::size_t b = 0; b < hsize; ++b) hist[b] += hist[hsize + b];
            detail::radix_sort_bits(packed_, scratch_, index_bits, plan, hist_);
            const std::uint64_t imask = (std::uint64_t(1) << index_bits) - 1;
            const std::uint64_t* v = packed_.data();
            return gather(
                view, col, [v, imask](std::size_t r) { return Index(v[r] & imask); },
                [v, index_bits](std::size_t r, std::size_t s) { return (v[r] >> index_bits) == (v[s] >> index_bits); });
        }
        order_.resize(n);  // order_[r]: input index of the r-th point in voxel order
        if (one_key) {
            // Wide keys (e.g. 1 mm over 1 km): radix-sort (key, index) pairs.
            packed_.resize(n);
            const std::uint64_t nx = extent[0], nxy = extent[0] * extent[1];
            for (std::size_t i = 0; i < n; ++i) {
                packed_[i] = std::uint64_t(voxel(col, inv, i0, 0, i)) + nx * std::uint64_t(voxel(col, inv, i0, 1, i)) +
                             nxy * std::uint64_t(voxel(col, inv, i0, 2, i));
                order_[i] = Index(i);
            }
            detail::radix_sort_pairs(packed_, order_, scratch_, scratch_idx_, key_bits);
            return gather(
                view, col, [this](std::size_t r) { return order_[r]; },
                [this](std::size_t r, std::size_t s) { return packed_[r] == packed_[s]; });
        }
        // Beyond 64-bit keys: sort (k, j, i, index) tuples. O(N log N), still exact.
        triples_.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            triples_[i] = {voxel(col, inv, i0, 2, i), voxel(col, inv, i0, 1, i), voxel(col, inv, i0, 0, i), std::int64_t(i)};
        std::sort(triples_.begin(), triples_.end());
        return gather(
            view, col, [this](std::size_t r) { return Index(triples_[r][3]); },
            [this](std::size_t r, std::size_t s) { return same3(triples_[r], triples_[s]); });
    }

private:
    static constexpr const char* kAxis[3] = {"leaf_size.x", "leaf_size.y", "leaf_size.z"};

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

    /// Centroids (and normals) of the runs of order_ (sorted positions r, s
    /// are in one voxel when same(r, s)). Two sweeps instead of a gather in
    /// sorted order: label each point with its voxel (voxel_of, 4 bytes a
    /// point, stays in cache), then sum in input order, where neighbouring
    /// points land in neighbouring voxels. Sums in input order also make the
    /// centroids independent of the sort.
    template <class IndexAt, class Same>
    VoxelGridResult gather(const CloudView& view, const float* const* col, IndexAt index_at, Same same) {
        const std::size_t n = std::size_t(view.size());
        const Index min_points = options_.min_points_per_voxel;
        VoxelGridResult result;
        result.voxel_of.resize(n);
        result.counts.resize(n);  // trimmed below; push_back was 7 % of the run time
        // Sweep 1 (sorted order): the voxel of every point; kept voxels are
        // numbered in (k, j, i) order.
        Index* label = result.voxel_of.data();
        Index* counts = result.counts.data();
        Index kept = 0;
        bool dropped = false;
        for (std::size_t r = 0; r < n;) {
            std::size_t s = r + 1;
            while (s < n && same(s, r)) ++s;
            Index v = VoxelGridResult::kDropped;
            if (s - r >= min_points) {
                v = kept++;
                counts[v] = Index(s - r);
            } else {
                dropped = true;
            }
            for (std::size_t t = r; t < s; ++t) label[index_at(t)] = v;
            r = s;
        }
        result.counts.resize(kept);
        const std::size_t out = kept;
        // Sweep 2 (input order): sums, x y z of a voxel side by side.
        sums_.assign(3 * out, 0.0);
        double* sum = sums_.data();
        for (std::size_t i = 0; i < n; ++i) {
            const Index v = label[i];
            if (dropped && v == VoxelGridResult::kDropped) continue;
            double* acc = sum + 3 * std::size_t(v);
            acc[0] += col[0][i];
            acc[1] += col[1][i];
            acc[2] += col[2][i];
        }
        PointMatrix pts(Eigen::Index(out), 3);
        for (std::size_t v = 0; v < out; ++v) {
            const double w = 1.0 / double(result.counts[v]);
            const double* acc = sum + 3 * v;
            pts(Eigen::Index(v), 0) = float(acc[0] * w);
            pts(Eigen::Index(v), 1) = float(acc[1] * w);
            pts(Eigen::Index(v), 2) = float(acc[2] * w);
        }
        if (!view.has_normals()) {
            result.cloud = PointCloud(pts);
            return result;
        }
        // Normals: mean of the finite normals, renormalised; NaN if none.
        const auto& nm = view.normals();
        const float* ncol[3] = {nm.data(), nm.data() + nm.outerStride(), nm.data() + 2 * nm.outerStride()};
        sums_.assign(3 * out, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            const Index v = label[i];
            const float a = ncol[0][i], b = ncol[1][i], c = ncol[2][i];
            if (v == VoxelGridResult::kDropped || !(std::isfinite(a) && std::isfinite(b) && std::isfinite(c))) continue;
            double* acc = sum + 3 * std::size_t(v);
            acc[0] += a;
            acc[1] += b;
            acc[2] += c;
        }
        constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
        PointMatrix nrm(Eigen::Index(out), 3);
        for (std::size_t v = 0; v < out; ++v) {
            const double* acc = sum + 3 * v;
            const double len = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
            const bool ok = len > 1e-12;
            nrm(Eigen::Index(v), 0) = ok ? float(acc[0] / len) : kNaN;
            nrm(Eigen::Index(v), 1) = ok ? float(acc[1] / len) : kNaN;
            nrm(Eigen::Index(v), 2) = ok ? float(acc[2] / len) : kNaN;
        }
        result.cloud = PointCloud(pts, nrm);
        return result;
    }

    VoxelGridOptions options_;
    std::vector<std::uint64_t> packed_, scratch_;
    std::vector<std::array<std::int64_t, 4>> triples_;
    std::vector<Index> order_, scratch_idx_;
    std::vector<double> sums_;
    std::vector<std::uint32_t> hist_;
};

/// One-shot voxel grid (allocates its scratch; keep a VoxelGrid to reuse it).
inline VoxelGridResult voxel_grid(const CloudView& view, const VoxelGridOptions& options) {
    VoxelGrid grid(options);
    return grid.apply(view);
}

inline VoxelGridResult voxel_grid(const PointCloud& cloud, const VoxelGridOptions& options) {
    return voxel_grid(cloud.view(), options);
}

/// The down-sampled cloud only, with the same leaf size on every axis.
inline PointCloud voxel_downsample(const PointCloud& cloud, float leaf_size) {
    VoxelGrid grid(leaf_size);
    return grid.apply(cloud.view()).cloud;
}

}  // namespace shapesac::spatial
