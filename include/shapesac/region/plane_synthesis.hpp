// shapesac/region/plane_synthesis.hpp — planes into objects, paper 001 §III-E.
//
// Two planes m and m+n meet in the line L = P0 + t e with e = n_m x n_{m+n}
// (Eqs. 10, 11). Eq. 12 measures how the line "passes on" each plane: the
// residual r_m = sum_j |(P0 + t_mj e) - P_mj| of the plane's points to the
// line; the planes are merged when r_m and r_{m+n} are below a threshold, and
// an object is a set of merged planes (transitively).
//
// How we read Eq. 12, and what we add (the paper gives no threshold):
//  * The sum grows with the number of points, so the threshold applies to the
//    mean, r_m / R (both are reported): a face of a small object lies within
//    its own size of the line, a table does not.
//  * "Passes on the plane": the line must touch each plane's points (within
//    `edge_distance`) and the two touching stretches must overlap along the
//    line. Checked on the convex hulls when given (a few vertices), which
//    rejects most pairs before the O(R) residual.
//  * Convexity (optional, on by default): faces of one object meet at convex
//    edges; a box standing on a table meets it at a concave one. With normals
//    turned towards the viewpoint, each plane's centroid must lie behind the
//    other plane.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <vector>

namespace shapesac::region {

struct SynthesisOptions {
    double max_mean_residual = 0.15;  ///< metres: Eq. 12's threshold, on r_m / R
    double edge_distance = 0.01;      ///< metres: the line touches a plane's points this close
    double min_overlap = 0.3;         ///< touching stretches overlap by this share of the shorter one
    double min_angle_deg = 20.0;      ///< planes closer to parallel have no useful intersection line
    bool require_convex = true;
    Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< the sensor (camera frame: the origin)

    void validate() const {
        using shapesac::detail::require;
        if (!(max_mean_residual > 0.0) || !std::isfinite(max_mean_residual))
            require(false, "SynthesisOptions::max_mean_residual", "a finite distance > 0", max_mean_residual);
        if (!(edge_distance > 0.0) || !std::isfinite(edge_distance))
            require(false, "SynthesisOptions::edge_distance", "a finite distance > 0", edge_distance);
        if (!(min_overlap >= 0.0 && min_overlap <= 1.0)) require(false, "SynthesisOptions::min_overlap", "in [0, 1]", min_overlap);
        if (!(min_angle_deg > 0.0 && min_angle_deg <= 90.0)) require(false, "SynthesisOptions::min_angle_deg", "in (0, 90]", min_angle_deg);
        if (!viewpoint.allFinite()) shapesac::detail::throw_invalid("SynthesisOptions::viewpoint must be finite");
    }
};

/// Eq. 11: L = point + t direction, |direction| = 1.
struct IntersectionLine {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< P0: the line's point closest to the origin
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
};

/// Eqs. 10-11: the line where planes a and b meet, or nothing when the angle
/// between them is below `min_angle_rad` (parallel planes).
template <class T>
std::optional<IntersectionLine> intersection_line(const Plane<T>& a, const Plane<T>& b, double min_angle_rad = 1e-6) {
    const Eigen::Vector3d na = a.normal().template cast<double>(), nb = b.normal().template cast<double>();
    const Eigen::Vector3d e = na.cross(nb);  // Eq. 10
    const double s = e.norm();
    if (!(s > std::sin(min_angle_rad))) return std::nullopt;
    Eigen::Matrix3d m;
    m.row(0) = na.transpose();
    m.row(1) = nb.transpose();
    m.row(2) = e.transpose();
    const Eigen::Vector3d rhs(-double(a.offset()), -double(b.offset()), 0.0);
    IntersectionLine line;
    line.point = m.partialPivLu().solve(rhs);
    line.direction = e / s;
    return line;
}

/// Eq. 12 for one plane's points.
struct LineResidual {
    double sum = 0.0;   ///< r_m as printed: the sum of the distances to the line
    double mean = 0.0;  ///< r_m / R
    std::size_t points = 0;
};

/// Eq. 12: t_j = (P_j - P0) . e / |e|^2 and r = sum_j |(P0 + t_j e) - P_j|.
template <class View>
LineResidual line_residual(const View& view, const std::vector<Index>& indices, const IntersectionLine& line) {
    LineResidual r;
    const Eigen::Vector3d& e = line.direction;
    const double e2 = e.squaredNorm();
    for (const Index i : indices) {
        const Eigen::Vector3d p = view.point(i).template cast<double>();
        const double t = (p - line.point).dot(e) / e2;
        r.sum += (line.point + t * e - p).norm();
    }
    r.points = indices.size();
    r.mean = r.points ? r.sum / double(r.points) : 0.0;
    return r;
}

/// Where a plane's outline touches a line lying in that plane: the nearest
/// in-plane distance and the stretch [t_lo, t_hi] of the line within `band`.
struct LineContact {
    double nearest = std::numeric_limits<double>::infinity();
    double t_lo = std::numeric_limits<double>::infinity();
    double t_hi = -std::numeric_limits<double>::infinity();
    bool touches() const noexcept { return t_lo <= t_hi; }
};

/// Contact of a polygon (or any point list, taken as a closed polyline) with
/// the line, measured in the plane with normal `n` (the line lies in it).
inline LineContact line_contact(const std::vector<Eigen::Vector3d>& outline, const Eigen::Vector3d& n, const IntersectionLine& line,
                                double band) {
    LineContact c;
    const Eigen::Vector3d side = n.cross(line.direction).normalized();  // in-plane, across the line
    const std::size_t m = outline.size();
    std::vector<double> t(m), s(m);
    for (std::size_t k = 0; k < m; ++k) {
        const Eigen::Vector3d q = outline[k] - line.point;
        t[k] = q.dot(line.direction);
        s[k] = q.dot(side);
    }
    const auto take = [&](double tt, double ss) {
        c.nearest = std::min(c.nearest, std::abs(ss));
        if (std::abs(ss) <= band) {
            c.t_lo = std::min(c.t_lo, tt);
            c.t_hi = std::max(c.t_hi, tt);
        }
    };
    for (std::size_t k = 0; k < m; ++k) {
        take(t[k], s[k]);
        if (m < 2) break;
        const std::size_t l = (k + 1) % m;
        // Where the edge crosses s = -band, 0, +band.
        for (const double level : {-band, 0.0, band}) {
            const double ds = s[l] - s[k];
            if (ds == 0.0) continue;
            const double lambda = (level - s[k]) / ds;
            if (lambda > 0.0 && lambda < 1.0) take(t[k] + lambda * (t[l] - t[k]), level);
        }
    }
    return c;
}

/// One plane as synthesis sees it.
struct SynthesisPlane {
    Plane<float> plane;
    const std::vector<Index>* points = nullptr;   ///< indices into the view
    std::vector<Eigen::Vector3d> outline;         ///< its convex hull (empty: use the points)
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

struct MergeDecision {
    bool merge = false;
    std::optional<IntersectionLine> line;
    LineResidual residual_a, residual_b;
    bool convex = false;
    const char* reason = "";  ///< why not merged
};

/// Whether planes a and b belong to one object (see the file comment).
template <class View>
MergeDecision merge_decision(const View& view, const SynthesisPlane& a, const SynthesisPlane& b, const SynthesisOptions& options) {
    MergeDecision d;
    d.line = intersection_line(a.plane, b.plane, options.min_angle_deg * 3.14159265358979323846 / 180.0);
    if (!d.line) {
        d.reason = "parallel";
        return d;
    }
    Eigen::Vector3d na = a.plane.normal().template cast<double>(), nb = b.plane.normal().template cast<double>();
    if (na.dot(options.viewpoint - a.centroid) < 0.0) na = -na;
    if (nb.dot(options.viewpoint - b.centroid) < 0.0) nb = -nb;
    d.convex = (b.centroid - a.centroid).dot(na) < 0.0 && (a.centroid - b.centroid).dot(nb) < 0.0;
    if (options.require_convex && !d.convex) {
        d.reason = "concave";
        return d;
    }
    const auto outline_of = [&view](const SynthesisPlane& p) {
        if (!p.outline.empty()) return p.outline;
        std::vector<Eigen::Vector3d> pts;
        if (p.points)
            for (const Index i : *p.points) pts.push_back(p.plane.project(view.point(i)).template cast<double>());
        return pts;
    };
    const LineContact ca = line_contact(outline_of(a), na, *d.line, options.edge_distance);
    const LineContact cb = line_contact(outline_of(b), nb, *d.line, options.edge_distance);
    if (!ca.touches() || !cb.touches()) {
        d.reason = "line misses a plane";
        return d;
    }
    const double overlap = std::min(ca.t_hi, cb.t_hi) - std::max(ca.t_lo, cb.t_lo);
    const double shorter = std::min(ca.t_hi - ca.t_lo, cb.t_hi - cb.t_lo);
    if (!(overlap >= options.min_overlap * shorter) || overlap < 0.0) {
        d.reason = "no common edge";
        return d;
    }
    static const std::vector<Index> none;
    d.residual_a = line_residual(view, a.points ? *a.points : none, *d.line);
    d.residual_b = line_residual(view, b.points ? *b.points : none, *d.line);
    if (!(d.residual_a.mean <= options.max_mean_residual && d.residual_b.mean <= options.max_mean_residual)) {
        d.reason = "residual above threshold";
        return d;
    }
    d.merge = true;
    return d;
}

/// Objects as sets of plane ids (every plane is in exactly one object; a
/// plane merged with nothing is an object of its own). Objects are ordered
/// by their smallest plane id; ids inside an object ascend.
template <class View>
std::vector<std::vector<std::size_t>> synthesize_objects(const View& view, const std::vector<SynthesisPlane>& planes,
                                                         const SynthesisOptions& options = {}) {
    options.validate();
    const std::size_t n = planes.size();
    std::vector<std::size_t> parent(n);
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    const auto find = [&parent](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            const std::size_t ra = find(a), rb = find(b);
            if (ra == rb) continue;
            if (merge_decision(view, planes[a], planes[b], options).merge) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
    std::vector<std::vector<std::size_t>> objects;
    std::vector<std::size_t> slot(n, std::size_t(-1));
    for (std::size_t p = 0; p < n; ++p) {
        const std::size_t root = find(p);
        if (slot[root] == std::size_t(-1)) {
            slot[root] = objects.size();
            objects.emplace_back();
        }
        objects[slot[root]].push_back(p);
    }
    return objects;
}

}  // namespace shapesac::region
