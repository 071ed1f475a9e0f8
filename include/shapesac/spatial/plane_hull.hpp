// shapesac/spatial/plane_hull.hpp — convex hull of points on a plane.
//
// Paper 001 §III-D extracts "an edge of plane" by a convex hull of the plane's
// points, because point density varies with distance and the hull does not.
// The points are projected onto the plane n . p + d = 0 (n unit; given as raw
// values so that this header needs no model class), expressed in an
// orthonormal basis (u, v) of the plane, and hulled by Andrew's monotone chain
// in double precision. The polygon is counter-clockwise seen from the side n
// points to; collinear points on the hull's edges are left out.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <Eigen/Geometry>  // cross

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac::spatial {

struct PlaneHull {
    std::vector<Index> vertices;               ///< indices into the input cloud, counter-clockwise
    std::vector<Eigen::Vector2d> polygon_2d;   ///< the same vertices in plane coordinates (u, v)
    std::vector<Eigen::Vector3f> polygon_3d;   ///< the same vertices projected onto the plane, in 3-D
    double area = 0.0;                         ///< square metres (0 for fewer than 3 vertices)
    /// Metres; for a degenerate hull (all points on one segment) twice the
    /// segment's length, the perimeter of the zero-area polygon that encloses it.
    double perimeter = 0.0;
    Eigen::Vector3d origin, u, v, normal;      ///< plane frame: p = origin + a u + b v
};

namespace detail {

/// Orthonormal (u, v) with u x v = n; stable for any unit n.
inline void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v) {
    const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    u = (helper - n * n.dot(helper)).normalized();
    v = n.cross(u);
}

inline double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace detail

namespace detail {

/// The positions k of q that may be hull vertices, ascending. Points strictly
/// inside the polygon of the extremes in eight directions (Akl & Toussaint
/// 1978) are no hull vertices: a dense face (a box top of thousands of
/// points) leaves few to sort. The margin keeps every point within rounding
/// of that polygon's edges. (32 points or fewer: all of them.)
inline std::vector<std::size_t> hull_candidates(const std::vector<Eigen::Vector2d>& q) {
    const std::size_t m = q.size();
    std::vector<std::size_t> ord;
    ord.reserve(m);
    if (m <= 32) {
        for (std::size_t k = 0; k < m; ++k) ord.push_back(k);
        return ord;
    }
    std::size_t ext[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // counter-clockwise: -y, (1,-1), +x, (1,1), +y, (-1,1), -x, (-1,-1)
    const auto along = [&](int e, std::size_t k) {
        static constexpr double kDir[8][2] = {{0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}};
        return kDir[e][0] * q[k].x() + kDir[e][1] * q[k].y();
    };
    double best[8];  // along(e, ext[e]), kept instead of recomputed through the index
    for (int e = 0; e < 8; ++e) best[e] = along(e, 0);
    double lo_x = q[0].x(), hi_x = lo_x, lo_y = q[0].y(), hi_y = lo_y;
    for (std::size_t k = 1; k < m; ++k) {
        for (int e = 0; e < 8; ++e) {
            const double a = along(e, k);
            if (a > best[e]) {
                best[e] = a;
                ext[e] = k;
            }
        }
        lo_x = std::min(lo_x, q[k].x()), hi_x = std::max(hi_x, q[k].x());
        lo_y = std::min(lo_y, q[k].y()), hi_y = std::max(hi_y, q[k].y());
    }
    std::vector<std::size_t> poly;
    for (const std::size_t e : ext)
        if (poly.empty() || q[e] != q[poly.back()]) poly.push_back(e);
    while (poly.size() > 1 && q[poly.front()] == q[poly.back()]) poly.pop_back();
    const double extent = std::max(hi_x - lo_x, hi_y - lo_y);
    const double margin = 1e-9 * extent * extent;
    // Each edge a -> b as the line ex * y - ey * x > c: the same test as
    // cross2(a, b, p) > margin up to rounding far below the margin, which
    // only decides whether a point is sorted, not whether it is a vertex.
    struct Edge {
        double ex, ey, c;
    };
    std::vector<Edge> edges;
    if (poly.size() >= 3)
        for (std::size_t j = 0; j < poly.size(); ++j) {
            const Eigen::Vector2d& a = q[poly[j]];
            const Eigen::Vector2d& b = q[poly[(j + 1) % poly.size()]];
            const double ex = b.x() - a.x(), ey = b.y() - a.y();
            edges.push_back({ex, ey, ex * a.y() - ey * a.x() + margin});
        }
    for (std::size_t k = 0; k < m; ++k) {
        bool inside = !edges.empty();
        for (std::size_t j = 0; j < edges.size() && inside; ++j)
            inside = edges[j].ex * q[k].y() - edges[j].ey * q[k].x() > edges[j].c;
        if (!inside) ord.push_back(k);
    }
    return ord;
}

/// Andrew's monotone chain over `ord` (sorted by (a, b), no duplicates): the
/// hull's positions in q, counter-clockwise.
inline std::vector<std::size_t> monotone_chain(const std::vector<Eigen::Vector2d>& q, const std::vector<std::size_t>& ord) {
    if (ord.size() <= 2) return ord;
    std::vector<std::size_t> chain;
    // Andrew's monotone chain: lower hull left to right, upper hull back;
    // cross <= 0 pops, so collinear points are dropped.
    chain.resize(2 * ord.size());
    std::size_t k = 0;
    for (std::size_t t = 0; t < ord.size(); ++t) {
        while (k >= 2 && cross2(q[chain[k - 2]], q[chain[k - 1]], q[ord[t]]) <= 0.0) --k;
        chain[k++] = ord[t];
    }
    for (std::size_t t = ord.size() - 1, lo = k + 1; t-- > 0;) {
        while (k >= lo && cross2(q[chain[k - 2]], q[chain[k - 1]], q[ord[t]]) <= 0.0) --k;
        chain[k++] = ord[t];
    }
    chain.resize(k - 1);  // the last point repeats the first
    return chain;
}

/// The hull's area and perimeter from its polygon_2d.
inline void hull_area_perimeter(PlaneHull& hull) {
    const std::size_t h = hull.polygon_2d.size();
    if (h < 2) return;
    // Shoelace relative to the first vertex (a fan of triangles): the
    // absolute form cancels catastrophically when the plane lies far from
    // the origin (its coordinates share a large offset) and could return a
    // negative area (found by fuzz_spatial). A convex polygon's area is >= 0;
    // what rounding leaves below that is 0.
    double area2 = 0.0, perim = 0.0;
    const Eigen::Vector2d& first = hull.polygon_2d[0];
    for (std::size_t a = 0; a < h; ++a) {
        const Eigen::Vector2d& p0 = hull.polygon_2d[a];
        const Eigen::Vector2d& p1 = hull.polygon_2d[(a + 1) % h];
        area2 += cross2(first, p0, p1);
        perim += (p1 - p0).norm();
    }
    hull.area = h >= 3 ? std::max(0.0, 0.5 * area2) : 0.0;
    hull.perimeter = perim;  // h == 2: there and back, twice the length
}

}  // namespace detail

/// Convex hull of the points `subset` of `cloud` (at least one), projected
/// onto the plane n . p + d = 0. `n` need not be exactly unit: n and d are
/// divided by |n|.
inline PlaneHull plane_hull(const CloudView& cloud, const std::vector<Index>& subset, const Eigen::Vector3f& n, float d) {
    using shapesac::detail::throw_invalid;
    if (!n.allFinite() || !std::isfinite(d)) throw_invalid("plane_hull: plane normal and offset must be finite");
    const double len = n.cast<double>().norm();
    if (!(len > 1e-12)) throw_invalid("plane_hull: plane normal must be non-zero");
    if (subset.empty()) throw_invalid("plane_hull: no points to hull (empty index list)");
    const auto& P = cloud.points();
    for (Index i : subset)
        if (i >= cloud.size()) throw_invalid("plane_hull: index " + std::to_string(i) + " out of range " + std::to_string(cloud.size()));

    PlaneHull hull;
    hull.normal = n.cast<double>() / len;
    const double off = double(d) / len;
    hull.origin = -off * hull.normal;  // the plane point closest to the origin
    detail::plane_basis(hull.normal, hull.u, hull.v);

    const std::size_t m = subset.size();
    std::vector<Eigen::Vector2d> q(m);
    for (std::size_t k = 0; k < m; ++k) {
        const Index i = subset[k];
        const Eigen::Vector3d p(P(i, 0), P(i, 1), P(i, 2));
        if (!p.allFinite()) throw_invalid("plane_hull: point " + std::to_string(i) + " is not finite");
        const Eigen::Vector3d r = p - hull.origin;
        q[k] = {r.dot(hull.u), r.dot(hull.v)};
    }
    std::vector<std::size_t> ord = detail::hull_candidates(q);
    // Sort by (a, b, index): duplicates keep the smallest index, deterministically.
    std::sort(ord.begin(), ord.end(), [&](std::size_t a, std::size_t b) {
        if (q[a].x() != q[b].x()) return q[a].x() < q[b].x();
        if (q[a].y() != q[b].y()) return q[a].y() < q[b].y();
        return subset[a] < subset[b];
    });
    ord.erase(std::unique(ord.begin(), ord.end(), [&](std::size_t a, std::size_t b) { return q[a] == q[b]; }), ord.end());

    for (std::size_t c : detail::monotone_chain(q, ord)) {
        hull.vertices.push_back(subset[c]);
        hull.polygon_2d.push_back(q[c]);
        hull.polygon_3d.push_back((hull.origin + q[c].x() * hull.u + q[c].y() * hull.v).cast<float>());
    }
    detail::hull_area_perimeter(hull);
    return hull;
}

/// All points of a cloud.
inline PlaneHull plane_hull(const PointCloud& cloud, const Eigen::Vector3f& n, float d) {
    std::vector<Index> all(cloud.size());
    std::iota(all.begin(), all.end(), Index(0));
    return plane_hull(cloud.view(), all, n, d);
}

/// The points `subset` (e.g. a plane's inliers) of a cloud.
inline PlaneHull plane_hull(const PointCloud& cloud, const std::vector<Index>& subset, const Eigen::Vector3f& n, float d) {
    return plane_hull(cloud.view(), subset, n, d);
}

}  // namespace shapesac::spatial
