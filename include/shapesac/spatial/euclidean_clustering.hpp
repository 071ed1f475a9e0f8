// shapesac/spatial/euclidean_clustering.hpp — Euclidean cluster extraction.
//
// Paper 000, Algorithm 1 (and paper 003, Algorithm 1): grow a region from each
// unprocessed point by repeatedly adding every point within `tolerance` of a
// point already in the region; a region is kept when its size lies in
// [min_size, max_size]. The clusters are the connected components of the graph
// "|p_i - p_j| <= tolerance", so they do not depend on the seed order.
//
// Two neighbour searches:
//  * kd-tree (any cloud): exact radius graph, as in the papers;
//  * organized (depth frames): only image neighbours within `pixel_window`
//    pixels are linked (still subject to the 3-D tolerance), found by a
//    union-find sweep over the pixel grid. This is the classic fast path for
//    depth images; it equals the kd-tree result whenever each object's surface
//    is connected in the image through steps shorter than the tolerance and
//    distinct objects are more than the tolerance apart (the usual case after
//    the table has been removed). It can split a cluster whose only link is
//    between pixels further apart in the image than the window.
//
// Output: clusters ordered largest first, ties by smallest member index; each
// cluster's indices ascending. Deterministic, and as sets invariant to the
// order of the points (the kd-tree path; the organized path is tied to pixels).
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac::spatial {

enum class ClusterSearch {
    Automatic,  ///< organized when the cloud is organized, else kd-tree
    KdTree,
    Organized,
    // The earlier spellings, kept for existing code.
    automatic [[deprecated("use ClusterSearch::Automatic")]] = Automatic,
    kd_tree [[deprecated("use ClusterSearch::KdTree")]] = KdTree,
    organized [[deprecated("use ClusterSearch::Organized")]] = Organized
};

struct ClusteringOptions {
    float tolerance = 0.02f;  ///< link distance in metres (paper 000: threshD; paper 003: Radius)
    Index min_size = 1;       ///< smallest kept cluster (paper 003: ThresSizeRegion)
    Index max_size = std::numeric_limits<Index>::max();
    ClusterSearch search = ClusterSearch::Automatic;
    int pixel_window = 1;  ///< organized path: link pixels up to this many rows/columns apart
};

using Clusters = std::vector<std::vector<Index>>;

namespace detail {

inline void check_clustering(const PointCloud& cloud, const ClusteringOptions& o) {
    shapesac::detail::require(o.tolerance > 0.f && std::isfinite(o.tolerance), "tolerance", "> 0 and finite", o.tolerance);
    shapesac::detail::require(o.min_size >= 1, "min_size", ">= 1", o.min_size);
    if (o.max_size < o.min_size)
        shapesac::detail::throw_invalid("max_size must be >= min_size (got max_size " + std::to_string(o.max_size) + ", min_size " +
                                        std::to_string(o.min_size) + ")");
    shapesac::detail::require(o.pixel_window >= 1 && o.pixel_window <= 64, "pixel_window", "in [1, 64]", o.pixel_window);
    if (cloud.empty()) shapesac::detail::throw_invalid("euclidean_clusters: the cloud is empty");
}

/// Sorts members, drops clusters outside [min, max], orders largest first
/// (ties: smallest member index, i.e. the first member after sorting).
inline Clusters finish_clusters(Clusters clusters, const ClusteringOptions& o) {
    Clusters kept;
    kept.reserve(clusters.size());
    for (auto& c : clusters) {
        if (c.size() < o.min_size || c.size() > o.max_size) continue;
        if (!std::is_sorted(c.begin(), c.end())) std::sort(c.begin(), c.end());  // the organized path fills them in order
        kept.push_back(std::move(c));
    }
    std::sort(kept.begin(), kept.end(), [](const std::vector<Index>& a, const std::vector<Index>& b) {
        return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
    });
    return kept;
}

/// The position of the lowest set bit of a non-zero word.
inline std::size_t lowest_bit(std::uint32_t bits) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return std::size_t(__builtin_ctz(bits));
#else
    std::size_t k = 0;
    while (!(bits & 1u)) {
        bits >>= 1;
        ++k;
    }
    return k;
#endif
}

/// Union-find with path halving; union by smaller root index keeps the
/// representative deterministic.
struct DisjointSets {
    std::vector<Index> parent;
    explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), Index(0)); }
    Index find(Index a) {
        while (parent[a] != a) {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        return a;
    }
    void unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) std::swap(a, b);
        parent[a] = b;
    }
};

/// Union-find links of an organized cloud (see euclidean_clusters_organized):
/// every point, in pixel order, joined to its earlier neighbours within the
/// tolerance. W > 0: the window, fixed at compile time; 0: `win` at run time.
template <int W>
void link_organized(const PointCloud& cloud, const std::int32_t* pix_data, int win, float tol2, std::vector<Index>& parent) {
    if (W > 0) win = W;
    const int w = cloud.width(), h = cloud.height();
    const Index n = cloud.size();
    const auto& P = cloud.points();
    const float* X = P.data();
    const float* Y = X + P.rows();
    const float* Z = Y + P.rows();
    const auto find = [&](Index a) {
        while (parent[a] != a) {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        return a;
    };
    // The earlier neighbours, the left one first: (rows up, columns right),
    // and the same as pixel offsets.
    constexpr std::size_t kFixed = W > 0 ? std::size_t(W + W * (2 * W + 1)) : 0;
    const std::size_t m = std::size_t(win + win * (2 * win + 1));
    std::vector<std::array<int, 2>> earlier;
    for (int dc = 1; dc <= win; ++dc) earlier.push_back({0, -dc});
    for (int dr = 1; dr <= win; ++dr)
        for (int dc = -win; dc <= win; ++dc) earlier.push_back({dr, dc});
    std::vector<std::ptrdiff_t> step(m);
    for (std::size_t k = 0; k < m; ++k) step[k] = -std::ptrdiff_t(earlier[k][0]) * w + earlier[k][1];
    std::array<std::int32_t, (kFixed > 0 ? kFixed : 1)> fixed_nb{};
    std::vector<std::int32_t> runtime_nb(kFixed > 0 ? 0 : m);
    std::int32_t* nb = kFixed > 0 ? fixed_nb.data() : runtime_nb.data();
    const std::size_t count = kFixed > 0 ? kFixed : m;
    Index previous = 0, previous_root = 0;  // the point processed last and its root
    const auto link_point = [&](Index a, std::int64_t pixel, int r, int c) {
        const float ax = X[a], ay = Y[a], az = Z[a];
        // Neighbour points (-1: outside the image or a hole); the interior skips the bounds tests.
        if (r >= win && c >= win && c + win < w) {
            for (std::size_t k = 0; k < count; ++k) nb[k] = pix_data[pixel + step[k]];
        } else {
            for (std::size_t k = 0; k < count; ++k) {
                const int rr = r - earlier[k][0], cc = c + earlier[k][1];
                nb[k] = rr >= 0 && cc >= 0 && cc < w ? pix_data[pixel + step[k]] : -1;
            }
        }
        Index root_a = a;  // a is still a singleton: only earlier points were linked
        const auto close = [&](std::int32_t b) {
            const float dx = ax - X[b], dy = ay - Y[b], dz = az - Z[b];
            return dx * dx + dy * dy + dz * dz <= tol2;
        };
        const auto join = [&](Index root_b) {
            if (root_b == root_a) return;
            if (root_b < root_a) {
                parent[root_a] = root_b;
                root_a = root_b;
            } else {
                parent[root_b] = root_a;
            }
        };
        // The left neighbour was the point just processed: its root is the one
        // it ended with (no union happened since).
        if (nb[0] >= 0 && close(nb[0])) join(Index(nb[0]) == previous ? previous_root : find(Index(nb[0])));
        // A neighbour already in a's set needs no distance test: on a smooth
        // surface the rows above were joined to the same root, so most
        // neighbours end at one load and compare.
        for (std::size_t k = 1; k < count; ++k) {
            const std::int32_t b = nb[k];
            if (b < 0 || parent[Index(b)] == root_a || Index(b) == root_a || !close(b)) continue;
            join(find(Index(b)));
        }
        previous = a;
        previous_root = root_a;
    };
    // The points in pixel order: their own order when they ascend with their
    // pixels (a sparse cloud, such as the objects above a table, then costs
    // its points, not its pixels), else listed from the pixel map.
    bool pixel_order = true;
    for (Index i = 1; i < n && pixel_order; ++i) pixel_order = cloud.source_index(i) > cloud.source_index(i - 1);
    std::vector<Index> by_pixel;
    if (!pixel_order) {
        by_pixel.reserve(n);
        for (std::int64_t p = 0; p < std::int64_t(w) * h; ++p)
            if (pix_data[p] >= 0) by_pixel.push_back(Index(pix_data[p]));
    }
    int r = 0;
    std::int64_t row_start = 0;
    for (Index i = 0; i < n; ++i) {
        const Index a = pixel_order ? i : by_pixel[i];
        const std::int64_t pixel = cloud.source_index(a);
        while (pixel >= row_start + w) {
            ++r;
            row_start += w;
        }
        link_point(a, pixel, r, int(pixel - row_start));
    }
}

}  // namespace detail

/// Kd-tree path (paper 000, Algorithm 1) with a tree the caller already built
/// over the same cloud.
inline Clusters euclidean_clusters(const PointCloud& cloud, const KdTree& tree, const ClusteringOptions& options) {
    detail::check_clustering(cloud, options);
    if (tree.size() != cloud.size())
        shapesac::detail::throw_invalid("euclidean_clusters: the kd-tree indexes " + std::to_string(tree.size()) +
                                        " points but the cloud has " + std::to_string(cloud.size()));
    const Index n = cloud.size();
    std::vector<char> processed(n, 0);
    Clusters clusters;
    std::vector<Index> queue;
    for (Index seed = 0; seed < n; ++seed) {
        if (processed[seed]) continue;
        // Algorithm 1, steps 5-11: breadth-first growth through the queue Q.
        queue.clear();
        queue.push_back(seed);
        processed[seed] = 1;
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const Eigen::Vector3f q = cloud.point(queue[head]);
            tree.for_each_in_radius(q, options.tolerance, [&](Index j, float) {
                if (!processed[j]) {
                    processed[j] = 1;
                    queue.push_back(j);
                }
            });
        }
        if (queue.size() >= options.min_size && queue.size() <= options.max_size) clusters.push_back(queue);
    }
    return detail::finish_clusters(std::move(clusters), options);
}

/// Organized fast path: union-find over image neighbours (see file comment).
inline Clusters euclidean_clusters_organized(const PointCloud& cloud, const ClusteringOptions& options) {
    detail::check_clustering(cloud, options);
    if (!cloud.is_organized())
        shapesac::detail::throw_invalid("euclidean_clusters_organized: the cloud is not organized (use the kd-tree path)");
    const int w = cloud.width(), h = cloud.height(), win = options.pixel_window;
    const Index n = cloud.size();
    const float tol2 = options.tolerance * options.tolerance;
    // Point index per pixel as one dense int32 image (index_at_pixel does a
    // bounds check per call, too slow for the inner loop): the cloud's own
    // pixel map where it has one (a frame with holes), else built here.
    std::vector<std::int32_t> built;
    const std::int32_t* pix_data = cloud.pixel_map().data();
    if (cloud.pixel_map().size() != std::size_t(w) * std::size_t(h)) {
        built.assign(std::size_t(w) * std::size_t(h), -1);
        for (Index i = 0; i < n; ++i) built[std::size_t(cloud.source_index(i))] = std::int32_t(i);
        pix_data = built.data();
    }
    // Union-find over the points in pixel order, each linked to its earlier
    // neighbours (left in the same row, and the window in the rows above): the
    // same unordered pairs as linking forward, but the point's own set is then
    // still the singleton it was made, and its root is carried along instead of
    // found again per neighbour. Parents always point to a smaller index (union
    // by smaller root, path halving), so one forward pass resolves every root.
    detail::DisjointSets sets(n);
    std::vector<Index>& parent = sets.parent;
    switch (win) {  // the common windows with their neighbour count fixed at compile time
        case 1: detail::link_organized<1>(cloud, pix_data, win, tol2, parent); break;
        case 2: detail::link_organized<2>(cloud, pix_data, win, tol2, parent); break;
        case 3: detail::link_organized<3>(cloud, pix_data, win, tol2, parent); break;
        default: detail::link_organized<0>(cloud, pix_data, win, tol2, parent); break;
    }
    // Roots are the smallest member index; bucket members by root in index
    // order. Neighbouring indices mostly share a root, so sizes are added a
    // run at a time (one counter bumped per point is a chain through memory).
    std::vector<Index> size(n, 0), root(n);
    Index run_root = 0, run = 0;
    for (Index i = 0; i < n; ++i) {
        const Index rt = parent[i] == i ? i : root[parent[i]];  // parent[i] < i: already resolved
        root[i] = rt;
        if (rt == run_root) {
            ++run;
        } else {
            size[run_root] += run;
            run_root = rt;
            run = 1;
        }
    }
    if (n > 0) size[run_root] += run;
    // Each kept cluster sized once, then filled through a write position per root.
    std::vector<Index*> fill(n, nullptr);
    Clusters clusters;
    for (Index i = 0; i < n; ++i)
        if (root[i] == i && size[i] >= options.min_size && size[i] <= options.max_size) clusters.emplace_back(size[i]);
    for (Index i = 0, k = 0; i < n; ++i)
        if (root[i] == i && size[i] >= options.min_size && size[i] <= options.max_size) fill[i] = clusters[k++].data();
    for (Index i = 0; i < n; ++i)
        if (Index* at = fill[root[i]]) {
            *at = i;
            fill[root[i]] = at + 1;
        }
    return detail::finish_clusters(std::move(clusters), options);
}

/// Euclidean clusters of a cloud; ClusteringOptions::search picks the path.
inline Clusters euclidean_clusters(const PointCloud& cloud, const ClusteringOptions& options) {
    const bool organized = options.search == ClusterSearch::Organized ||
                           (options.search == ClusterSearch::Automatic && cloud.is_organized());
    if (organized) return euclidean_clusters_organized(cloud, options);
    detail::check_clustering(cloud, options);
    const KdTree tree(cloud);
    return euclidean_clusters(cloud, tree, options);
}

}  // namespace shapesac::spatial
