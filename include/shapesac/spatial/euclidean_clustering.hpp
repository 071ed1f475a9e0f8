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
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac::spatial {

enum class ClusterSearch {
    automatic,  ///< organized when the cloud is organized, else kd-tree
    kd_tree,
    organized,
};

struct ClusteringOptions {
    float tolerance = 0.02f;  ///< link distance in metres (paper 000: threshD; paper 003: Radius)
    Index min_size = 1;       ///< smallest kept cluster (paper 003: ThresSizeRegion)
    Index max_size = std::numeric_limits<Index>::max();
    ClusterSearch search = ClusterSearch::automatic;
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
    const auto& P = cloud.points();
    const float* X = P.data();
    const float* Y = X + P.rows();
    const float* Z = Y + P.rows();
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
    // Union-find over the pixels in pixel order, each linked to its earlier
    // neighbours (left in the same row, and the window in the rows above): the
    // same unordered pairs as linking forward, but the pixel's own set is then
    // still the singleton it was made, and its root is carried along instead of
    // found again per neighbour. Parents always point to a smaller index (union
    // by smaller root, path halving), so one forward pass resolves every root.
    detail::DisjointSets sets(n);
    std::vector<Index>& parent = sets.parent;
    const auto unite_into = [&](Index& root_a, std::int32_t b) {
        const Index root_b = sets.find(Index(b));
        if (root_b == root_a) return;
        if (root_b < root_a) {
            parent[root_a] = root_b;
            root_a = root_b;
        } else {
            parent[root_b] = root_a;
        }
    };
    const auto close = [&](float ax, float ay, float az, std::int32_t b) {
        const float dx = ax - X[b], dy = ay - Y[b], dz = az - Z[b];
        return dx * dx + dy * dy + dz * dz <= tol2;
    };
    if (win == 1) {
        // The common window, in two steps per pixel: first which of the four
        // earlier neighbours (left, upper left, up, upper right) are within
        // the tolerance, as bits and without branches (a depth edge makes
        // the test unpredictable), then the unions of the linked ones.
        for (int r = 0; r < h; ++r) {
            const std::int32_t* row = pix_data + std::size_t(r) * std::size_t(w);
            const std::int32_t* above = r > 0 ? row - std::ptrdiff_t(w) : nullptr;
            Index previous_root = 0;  // the root of the pixel to the left, when it is a point
            for (int c = 0; c < w; ++c) {
                const std::int32_t a = row[c];
                if (a < 0) continue;
                const float ax = X[a], ay = Y[a], az = Z[a];
                std::int32_t nb[4] = {c > 0 ? row[c - 1] : -1, above && c > 0 ? above[c - 1] : -1, above ? above[c] : -1,
                                      above && c + 1 < w ? above[c + 1] : -1};
                unsigned bits = 0;
                for (int k = 0; k < 4; ++k) {
                    const std::int32_t b = nb[k] < 0 ? a : nb[k];  // a hole reads the point itself and is dropped
                    bits |= unsigned(nb[k] >= 0 && close(ax, ay, az, b)) << k;
                }
                // The left neighbour is the pixel just processed: its root is
                // the one that pixel ended with (no union happened since).
                Index root_a = Index(a);
                if (bits & 1u) {
                    if (previous_root < root_a) {
                        parent[root_a] = previous_root;
                        root_a = previous_root;
                    } else {
                        parent[previous_root] = root_a;
                    }
                    bits &= ~1u;
                }
                while (bits) {
                    const int k = __builtin_ctz(bits);
                    bits &= bits - 1;
                    // A neighbour that already points at the root is in the set.
                    if (parent[Index(nb[k])] == root_a) continue;
                    unite_into(root_a, nb[k]);
                }
                previous_root = root_a;
            }
        }
    } else {
        for (int r = 0; r < h; ++r) {
            const std::int32_t* row = pix_data + std::size_t(r) * std::size_t(w);
            for (int c = 0; c < w; ++c) {
                const std::int32_t a = row[c];
                if (a < 0) continue;
                const float ax = X[a], ay = Y[a], az = Z[a];
                Index root_a = Index(a);
                const auto link = [&](std::int32_t b) {
                    if (b >= 0 && close(ax, ay, az, b)) unite_into(root_a, b);
                };
                for (int dc = 1; dc <= win && c - dc >= 0; ++dc) link(row[c - dc]);
                for (int dr = 1; dr <= win && r - dr >= 0; ++dr) {
                    const std::int32_t* up = row - std::ptrdiff_t(dr) * std::ptrdiff_t(w);
                    const int c0 = std::max(0, c - win), c1 = std::min(w - 1, c + win);
                    for (int cc = c0; cc <= c1; ++cc) link(up[cc]);
                }
            }
        }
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
    const bool organized = options.search == ClusterSearch::organized ||
                           (options.search == ClusterSearch::automatic && cloud.is_organized());
    if (organized) return euclidean_clusters_organized(cloud, options);
    detail::check_clustering(cloud, options);
    const KdTree tree(cloud);
    return euclidean_clusters(cloud, tree, options);
}

}  // namespace shapesac::spatial
