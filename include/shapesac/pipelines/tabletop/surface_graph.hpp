// shapesac/pipelines/tabletop/surface_graph.hpp — which object points lie on
// one continuous surface with which: the neighbour graph that splitting a
// region into surfaces walks on.
//
// On a depth frame the neighbours of a point are its 8 image neighbours (the
// next pixel in each direction, or the one after it when a dropout leaves a
// hole); on an unorganized cloud its k nearest neighbours within a radius. An
// edge is kept only when the two points are close enough to lie on one
// surface: a pixel step at depth d spans d / f on a surface facing the camera
// and d / (f cos theta) on one inclined by theta, so a gap of more than
// `jump_ratio * d` per pixel step (plus three sigma of the depth noise) is a
// depth discontinuity: the edge of an object seen in front of another.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace shapesac::pipelines::tabletop {

struct SurfaceGraphOptions {
    /// Metres of gap per metre of depth and pixel step still on one surface:
    /// 0.012 is the spacing of a surface inclined 80 degrees to the rays of a
    /// 525-pixel focal length (1.9 mm per metre / cos 80 degrees); steeper
    /// surfaces a Kinect barely samples.
    double jump_ratio = 0.012;
    double depth_noise = 1.425e-3;  ///< sigma(d) = depth_noise * d^2 (Kinect v1); its 3 sigma are added
    Index knn = 10;                 ///< unorganized clouds: neighbours per point (the point itself excluded)
    float knn_radius = 0.02f;       ///< unorganized clouds: no neighbour farther than this (metres)
};

/// Undirected graph in compressed rows: the neighbours of point i are
/// target[offset[i]] ... target[offset[i + 1] - 1].
struct SurfaceGraph {
    std::vector<std::uint32_t> offset;
    std::vector<std::int32_t> target;

    std::size_t points() const noexcept { return offset.empty() ? 0 : offset.size() - 1; }
    template <class F>
    void for_each_neighbour(std::size_t i, F&& f) const {
        for (std::uint32_t k = offset[i]; k < offset[i + 1]; ++k) f(std::size_t(target[k]));
    }
};

namespace detail {

/// Rows from an edge list (each edge once, a < b).
inline SurfaceGraph graph_from_edges(std::size_t n, const std::vector<std::pair<std::int32_t, std::int32_t>>& edges) {
    SurfaceGraph g;
    g.offset.assign(n + 1, 0);
    for (const auto& [a, b] : edges) ++g.offset[std::size_t(a) + 1], ++g.offset[std::size_t(b) + 1];
    for (std::size_t i = 0; i < n; ++i) g.offset[i + 1] += g.offset[i];
    g.target.resize(g.offset[n]);
    std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
    for (const auto& [a, b] : edges) {
        g.target[fill[std::size_t(a)]++] = b;
        g.target[fill[std::size_t(b)]++] = a;
    }
    return g;
}

}  // namespace detail

/// The surface graph of `cloud` (organized: image neighbours; else k nearest).
inline SurfaceGraph surface_graph(const PointCloud& cloud, const SurfaceGraphOptions& o = {}) {
    const std::size_t n = std::size_t(cloud.size());
    std::vector<std::pair<std::int32_t, std::int32_t>> edges;
    edges.reserve(4 * n);
    const auto close = [&](std::size_t a, std::size_t b, int step) {
        const Eigen::Vector3f pa = cloud.point(Index(a)), pb = cloud.point(Index(b));
        const double d = 0.5 * double(pa.norm() + pb.norm());
        const double limit = o.jump_ratio * d * step + 3.0 * o.depth_noise * d * d;
        return double((pa - pb).squaredNorm()) <= limit * limit;
    };
    if (cloud.is_organized()) {
        const int W = cloud.width(), H = cloud.height();
        const auto& map = cloud.pixel_map();
        // Forward directions only (right, down-left, down, down-right): every edge once.
        constexpr int kDr[4] = {0, 1, 1, 1}, kDc[4] = {1, -1, 0, 1};
        for (std::size_t i = 0; i < n; ++i) {
            const std::int64_t p = cloud.source_index(Index(i));
            const int r = int(p / W), c = int(p % W);
            for (int d = 0; d < 4; ++d)
                for (int step = 1; step <= 2; ++step) {  // the next pixel, or across a one-pixel dropout
                    const int rr = r + kDr[d] * step, cc = c + kDc[d] * step;
                    if (rr < 0 || rr >= H || cc < 0 || cc >= W) break;
                    const std::int32_t j = map[std::size_t(rr) * std::size_t(W) + std::size_t(cc)];
                    if (j < 0) continue;
                    if (close(i, std::size_t(j), step)) edges.emplace_back(std::int32_t(i), j);
                    break;
                }
        }
    } else if (n > 1) {
        const spatial::KdTree tree(cloud);
        spatial::Neighbours nb;
        const float r2 = o.knn_radius * o.knn_radius;
        for (std::size_t i = 0; i < n; ++i) {
            tree.knn(cloud.point(Index(i)), o.knn + 1, nb);
            for (std::size_t k = 0; k < nb.size(); ++k) {
                const auto j = std::size_t(nb.indices[k]);
                if (j == i || nb.squared_distances[k] > r2 || !close(i, j, 1)) continue;
                // k nearest is not symmetric: a pair found from either side, once.
                edges.emplace_back(std::int32_t(std::min(i, j)), std::int32_t(std::max(i, j)));
            }
        }
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    }
    return detail::graph_from_edges(n, edges);
}

}  // namespace shapesac::pipelines::tabletop
