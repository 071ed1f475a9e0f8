// shapesac/pipelines/tabletop/solid_fit.hpp — one solid (surface pieces
// grouped by convexity, surface_segments.hpp) as a cuboid or a cylinder in
// any pose, or neither.
//
// Paper 003's Algorithm 2 asks two questions of a region: is it a cylinder,
// is it one to three perpendicular faces, each with an inlier share of at
// least t_inlier (80 %). Here they are asked of a solid, with the pose free:
//   cuboid:   the solid's faces (its planar pieces) fall into at most three
//             directions, mutually perpendicular (paper 003 writes
//             n1 x n2 = 0 for n1 . n2 = 0, see docs/papers.md); the box's
//             axes are those directions (an axis within the angle tolerance
//             of the table normal is snapped to it: a box resting on a flat
//             surface), its extents the points' spread along them;
//   cylinder: a curved piece with one axis: MSAC of models/cylinder.hpp on
//             points with normals (the two-point-and-normal minimal solver),
//             the radius in the physical range; the wall's normals point away
//             from the axis (a bowl's or a cup's inside is concave), and the
//             inlier share counts the wall and the flat ends.
// Both answer with the share of the solid on their surface and MSAC's cost;
// the caller takes the cheaper one when both hold.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/models/circle2.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

enum class SolidShape { cuboid, cylinder };

/// A cylinder's wall normals against its radial directions: the least mean cosine (see fit_solid_cylinder).
inline constexpr double kMinWallCosine = 0.85;

struct SolidFit {
    SolidShape shape = SolidShape::cuboid;
    /// Table frame (z up). Cuboid: columns = the box's axes, extents along
    /// them; cylinder: column 2 = the axis, size = (2r, 2r, length).
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    double radius = 0.0;
    bool upright = false;  ///< the box's axis 2 or the cylinder's axis along the table normal
    int faces = 0;          ///< cuboid: face directions seen
    double inlier_share = 0.0;
    double cost = 0.0;      ///< mean of min(d, thr)^2 / thr^2 (MSAC's cost), for choosing between shapes
};

/// The points of one solid in the table frame, with their normals (NaN rows
/// where unknown) and which of them lie on a planar piece.
struct SolidPoints {
    Points3d q;
    Points3d nq;
    std::vector<int> face;  ///< per point: index into `faces`, -1 on a curved piece
    struct Face {
        Eigen::Vector3d normal;
        std::size_t points;
    };
    std::vector<Face> faces;
    std::size_t curved = 0;  ///< points on curved pieces
};

namespace detail {

/// Robust range of values: the p and 1 - p quantiles.
inline std::pair<double, double> spread_of(std::vector<double> v, double p) {
    if (v.empty()) return {0.0, 0.0};
    return quantile_pair(v, p, 1.0 - p);
}

/// Distance of a box-local point q to the box surface of half extents h.
inline double box_surface_distance(const Eigen::Vector3d& q, const Eigen::Vector3d& h) {
    const Eigen::Vector3d a = q.cwiseAbs();
    const Eigen::Vector3d out = (a - h).cwiseMax(0.0);
    if (out.squaredNorm() > 0) return out.norm();
    return (h - a).minCoeff();
}

/// The box axes from its face directions (table frame, z up).
inline std::optional<Eigen::Matrix3d> box_axes(const std::vector<Eigen::Vector3d>& dirs, const SolidPoints& s, double cos_tol,
                                               double sin_tol) {
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d* side = nullptr;
    bool has_top = false;
    for (const auto& d : dirs) {
        if (std::abs(d.z()) >= cos_tol) has_top = true;
        else if (std::abs(d.z()) <= sin_tol && !side) side = &d;
    }
    Eigen::Matrix3d r;
    if (has_top || side) {  // resting flat: one axis is the table normal
        Eigen::Vector3d x;
        if (side) {
            x = Eigen::Vector3d(side->x(), side->y(), 0.0).normalized();
        } else {  // the top alone: its minimum-area rectangle gives the yaw
            Eigen::Matrix<double, Eigen::Dynamic, 2> top(Eigen::Index(s.q.rows()), 2);
            Eigen::Index m = 0;
            for (Eigen::Index i = 0; i < s.q.rows(); ++i)
                if (s.face[std::size_t(i)] >= 0) top.row(m++) = s.q.row(i).head<2>();
            if (m < 3) return std::nullopt;
            top.conservativeResize(m, 2);
            const double th = shapesac::detail::min_area_rectangle_angle(top);
            x = Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
        }
        r.col(0) = x;
        r.col(1) = up.cross(x);
        r.col(2) = up;
        return r;
    }
    // Tilted: the first direction, the second made perpendicular to it.
    r.col(0) = dirs[0];
    Eigen::Vector3d y = dirs.size() > 1 ? dirs[1] : shapesac::detail::complete_basis(dirs[0]).first;
    y = (y - y.dot(r.col(0)) * r.col(0)).normalized();
    r.col(1) = y;
    r.col(2) = r.col(0).cross(y);
    return r;
}

/// The cylinder's axis settled where the solid says more than the wall's
/// normals: along the table normal when within the angle tolerance of it (a
/// can standing on the table), else along a flat end's normal when one is
/// seen (a lying tin's lid); then the circle across the axis refitted to the
/// wall (geometric least squares, models/circle2.hpp). False when the wall
/// leaves no circle.
inline bool settle_axis(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, Eigen::Vector3d& axis,
                        Eigen::Vector3d& p0, double& rad) {
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    if (axis.z() < 0) axis = -axis;
    Eigen::Vector3d settled = axis;
    if (axis.z() >= cos_tol) {
        settled = Eigen::Vector3d::UnitZ();
    } else {
        std::size_t best = 0;
        for (const auto& f : s.faces)
            if (std::abs(f.normal.dot(axis)) >= cos_tol && f.points > best) best = f.points, settled = f.normal;
        if (settled.z() < 0) settled = -settled;
    }
    const auto [b1, b2] = shapesac::detail::complete_basis(settled);
    std::vector<Eigen::Index> wall;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (s.face[std::size_t(i)] >= 0) continue;
        const Eigen::Vector3d v = s.q.row(i).transpose() - p0;
        if (std::abs((v - v.dot(axis) * axis).norm() - rad) <= 2.0 * threshold) wall.push_back(i);
    }
    if (wall.size() < 10) return false;
    Points2d flat(Eigen::Index(wall.size()), 2);
    for (std::size_t k = 0; k < wall.size(); ++k) {
        const Eigen::Vector3d p = s.q.row(wall[k]).transpose();
        flat.row(Eigen::Index(k)) << p.dot(b1), p.dot(b2);
    }
    const Circle2<double> start(Eigen::Vector2d(p0.dot(b1), p0.dot(b2)), rad);
    const auto fit = Circle2<double>::fit_geometric(flat, start);
    if (!fit || !fit->circle.center().allFinite() || !(fit->circle.radius() > 0)) return false;
    axis = settled;
    p0 = fit->circle.center().x() * b1 + fit->circle.center().y() * b2;
    rad = fit->circle.radius();
    return true;
}

}  // namespace detail

/// The solid as a box, or nothing (and `why`).
inline std::optional<SolidFit> fit_solid_cuboid(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, std::string& why) {
    const Eigen::Index n = s.q.rows();
    if (double(s.curved) > (1.0 - o.min_inlier_share) * double(n)) {
        why = "curved (" + std::to_string(s.curved) + " of " + std::to_string(n) + " points)";
        return std::nullopt;
    }
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg)), sin_tol = std::sin(deg_to_rad(o.face_angle_tolerance_deg));
    // Face directions, the largest faces first: each face parallel to a
    // direction so far, or perpendicular to all of them.
    std::vector<std::size_t> order(s.faces.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.faces[a].points > s.faces[b].points; });
    std::vector<Eigen::Vector3d> dirs;
    for (const std::size_t k : order) {
        const SolidPoints::Face& f = s.faces[k];
        if (f.points < o.min_face_points) continue;
        bool placed = false, perpendicular = true;
        for (const auto& d : dirs) {
            const double c = std::abs(d.dot(f.normal));
            if (c >= cos_tol) placed = true;
            if (c > sin_tol) perpendicular = false;
        }
        if (placed) continue;
        if (!perpendicular || dirs.size() == 3) {
            why = "faces neither parallel nor perpendicular";
            return std::nullopt;
        }
        dirs.push_back(f.normal);
    }
    if (dirs.empty()) {
        why = "no face";
        return std::nullopt;
    }
    const auto axes = detail::box_axes(dirs, s, cos_tol, sin_tol);
    if (!axes) {
        why = "too few points on the top";
        return std::nullopt;
    }
    SolidFit fit;
    fit.shape = SolidShape::cuboid;
    fit.rotation = *axes;
    fit.faces = int(dirs.size());
    fit.upright = std::abs(fit.rotation(2, 2)) >= cos_tol;
    // Extents: the points' spread along the axes, 1 % trimmed at each end against noise.
    const Points3d local = s.q * fit.rotation;
    Eigen::Vector3d lo, hi;
    for (int k = 0; k < 3; ++k) {
        std::vector<double> along(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) along[std::size_t(i)] = local(i, k);
        std::tie(lo(k), hi(k)) = detail::spread_of(std::move(along), 0.01);
    }
    fit.size = hi - lo;
    fit.center = fit.rotation * (0.5 * (lo + hi));
    // ProcedureInlierCuboid: the share of the solid on the box's surface.
    const Eigen::Vector3d h = 0.5 * fit.size;
    std::size_t on = 0;
    double cost = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d qi = local.row(i).transpose() - 0.5 * (lo + hi);
        const double d = detail::box_surface_distance(qi, h);
        on += d <= threshold;
        cost += std::min(d * d, threshold * threshold);
    }
    fit.inlier_share = double(on) / double(n);
    fit.cost = cost / (threshold * threshold * double(n));
    if (fit.inlier_share < o.min_inlier_share) {
        why = "box inlier share " + std::to_string(fit.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    return fit;
}

/// The solid as a cylinder, or nothing (and `why`).
inline std::optional<SolidFit> fit_solid_cylinder(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, std::uint64_t seed,
                                                  std::string& why) {
    const Eigen::Index n = s.q.rows();
    if (double(s.curved) < 0.3 * double(n)) {
        why = "flat (" + std::to_string(s.curved) + " of " + std::to_string(n) + " points curved)";
        return std::nullopt;
    }
    // Hypotheses from the wall: the curved pieces' points with normals (an
    // even stride through them); the flat ends count in the share below.
    PointMatrix pts, nrm;
    {
        std::vector<Eigen::Index> rows;
        for (Eigen::Index i = 0; i < n; ++i)
            if (s.face[std::size_t(i)] < 0 && std::isfinite(s.nq(i, 0))) rows.push_back(i);
        const std::size_t m = std::min(rows.size(), o.max_fit_points);
        if (m < 20) {
            why = "too few normals";
            return std::nullopt;
        }
        pts.resize(Eigen::Index(m), 3);
        nrm.resize(Eigen::Index(m), 3);
        for (std::size_t k = 0; k < m; ++k) {
            const Eigen::Index i = rows[k * rows.size() / m];
            pts.row(Eigen::Index(k)) = s.q.row(i).cast<float>();
            nrm.row(Eigen::Index(k)) = s.nq.row(i).cast<float>();
        }
    }
    ConsensusOptions co(threshold, o.confidence, o.max_iterations);
    const RadiusRange radius(o.cylinder_radius_min, o.cylinder_radius_max);
    const auto r = Msac<Cylinder<float, NormalAngleWithinDeg<30>>>(co).fit(view_of(pts, nrm), seed, radius);
    if (!r.found()) {
        why = "no cylinder with radius in [" + std::to_string(o.cylinder_radius_min) + ", " + std::to_string(o.cylinder_radius_max) + "] m";
        return std::nullopt;
    }
    Eigen::Vector3d axis = r.model->axis().cast<double>(), p0 = r.model->point().cast<double>();
    double rad = double(r.model->radius());
    if (!detail::settle_axis(s, threshold, o, axis, p0, rad)) {
        why = "no circle across the axis";
        return std::nullopt;
    }
    if (rad < o.cylinder_radius_min || rad > o.cylinder_radius_max) {
        why = "radius " + std::to_string(rad) + " m outside [" + std::to_string(o.cylinder_radius_min) + ", " +
              std::to_string(o.cylinder_radius_max) + "]";
        return std::nullopt;
    }
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    SolidFit fit;
    fit.shape = SolidShape::cylinder;
    fit.radius = rad;
    fit.upright = axis.z() >= cos_tol;
    // The extent along the axis, and the outward normals of the wall.
    std::vector<double> t(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) t[std::size_t(i)] = (s.q.row(i).transpose() - p0).dot(axis);
    const auto [t0, t1] = detail::spread_of(t, 0.01);
    std::size_t on = 0, wall = 0;
    double cost = 0, outward = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d v = s.q.row(i).transpose() - p0;
        const double ti = v.dot(axis);
        const Eigen::Vector3d radial = v - ti * axis;
        const double rho = radial.norm();
        // Distance to the closed surface: the wall between the ends, the discs at the ends.
        const double beyond = std::max({0.0, t0 - ti, ti - t1});
        const double to_wall = std::hypot(rho - rad, beyond);
        const double to_end = std::hypot(std::max(0.0, rho - rad), std::min(std::abs(ti - t0), std::abs(ti - t1)));
        const double d = std::min(to_wall, to_end);
        on += d <= threshold;
        cost += std::min(d * d, threshold * threshold);
        if (to_wall <= threshold && rho > 0 && std::isfinite(s.nq(i, 0))) {
            outward += s.nq.row(i).dot(radial / rho);
            ++wall;
        }
    }
    fit.inlier_share = double(on) / double(n);
    fit.cost = cost / (threshold * threshold * double(n));
    if (std::getenv("DBG_CYL")) {
        std::size_t won = 0, wn = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
            if (s.face[std::size_t(i)] >= 0) continue;
            ++wn;
            const Eigen::Vector3d v = s.q.row(i).transpose() - p0;
            const double ti = v.dot(axis);
            won += std::abs((v - ti * axis).norm() - rad) <= threshold;
        }
        std::fprintf(stderr, "cyl: r %.4f axis (%.2f %.2f %.2f) t %.3f..%.3f thr %.4f share %.3f out %.3f wall %zu/%zu inl-fit %zu/%ld\n", rad, axis.x(), axis.y(), axis.z(), t0, t1, threshold, fit.inlier_share, wall ? outward / double(wall) : 0.0, won, wn, r.inliers.size(), long(pts.rows()));
    }
    if (fit.inlier_share < o.min_inlier_share) {
        why = "cylinder inlier share " + std::to_string(fit.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    // The camera sees the outside of a cylinder: its wall's normals are the
    // radial directions, up to the normal window's blur near the silhouette
    // and a cup's taper (a mean cosine above 0.9). A concave wall (a bowl's
    // inside) points inward, and the wall of a bowl, a ball or a cone, cut
    // by a cylinder, tilts from the radial by 30 degrees and more on average.
    if (wall == 0 || outward / double(wall) < kMinWallCosine) {
        why = outward < 0 ? "the curved surface is concave" : "the wall's normals are not radial (a bowl, a ball or a cone)";
        return std::nullopt;
    }
    const Eigen::Vector3d x = shapesac::detail::complete_basis(axis).first;
    fit.rotation.col(0) = x;
    fit.rotation.col(1) = axis.cross(x);
    fit.rotation.col(2) = axis;
    fit.center = p0 + 0.5 * (t0 + t1) * axis;
    fit.size = Eigen::Vector3d(2 * rad, 2 * rad, t1 - t0);
    return fit;
}

}  // namespace shapesac::pipelines::tabletop
