// shapesac/pipelines/tabletop/solid_fit.hpp — one solid (surface pieces
// grouped by convexity, surface_segments.hpp) as a cuboid or a cylinder in
// any pose, or neither.
//
// Paper 003's Algorithm 2 asks two questions of a region: is it a cylinder,
// is it one to three perpendicular faces, each with an inlier share of at
// least t_inlier (80 %). Here they are asked of a solid, with the pose free:
//   cuboid:   the solid's faces (its planar pieces) fall into at most three
//             directions, mutually perpendicular (paper 003 writes
//             n1 x n2 = 0 for n1 . n2 = 0, docs/papers.md, "Perpendicular box faces"); the box's
//             axes are those directions (the largest face's exactly, the
//             next made perpendicular to it: box_axes), its seen faces at
//             their points' median and its hidden sides at the points' spread;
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
#include <shapesac/pipelines/tabletop/rectangle_fill.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

enum class SolidShape {
    Cuboid,
    Cylinder,
    // The earlier spellings, kept for existing code (the JSON's "shape" strings are unchanged).
    cuboid [[deprecated("use SolidShape::Cuboid")]] = Cuboid,
    cylinder [[deprecated("use SolidShape::Cylinder")]] = Cylinder
};

/// A cylinder's wall normals against its radial directions: the least mean cosine (see fit_solid_cylinder).
inline constexpr double kMinWallCosine = 0.85;
/// The share of a cylinder's points on the inner face of its far wall that makes it open (see SolidFit::open).
inline constexpr double kOpenInsideShare = 0.1;

struct SolidFit {
    SolidShape shape = SolidShape::Cuboid;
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
    /// Cylinder: its inside is seen (the far wall's inner face above the
    /// near rim, as in a pot or a cup looked into): an open container, whose
    /// floor is seen through its top.
    bool open = false;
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
    Eigen::Vector3d camera = Eigen::Vector3d::Zero();  ///< the sensor's centre in the table frame
};

/// The heights of the solid's points above the table (the table frame's z).
inline std::vector<double> heights_of(const SolidPoints& s) {
    const auto z = s.q.col(2);  // column-major: contiguous
    return std::vector<double>(z.data(), z.data() + z.size());
}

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

/// The box axes from its face directions (table frame, z up; `weights`:
/// the faces' point counts). Two or three directions: the largest face's
/// direction exactly, the next largest made perpendicular to it, the third
/// their cross product. A plane's normal is the better measured the more
/// points and the wider the face: a least-squares compromise (orthogonal
/// Procrustes) would let a narrow side, tilted by the mixed pixels along
/// its lower edge, tilt a wide top out of its inlier band. One direction:
/// a top's yaw from its minimum-area rectangle, a side's from the table
/// normal. Column 2 is the axis nearest the table normal, pointing up.
inline std::optional<Eigen::Matrix3d> box_axes(const std::vector<Eigen::Vector3d>& dirs, const std::vector<double>& weights,
                                               const SolidPoints& s, double cos_tol) {
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d r;
    if (dirs.size() >= 2) {
        std::size_t a = 0, b = 1;
        if (weights[b] > weights[a]) std::swap(a, b);
        for (std::size_t k = 2; k < dirs.size(); ++k) {
            if (weights[k] > weights[a]) b = a, a = k;
            else if (weights[k] > weights[b]) b = k;
        }
        const Eigen::Vector3d first = dirs[a].normalized();
        const Eigen::Vector3d second = (dirs[b] - dirs[b].dot(first) * first).normalized();
        r << first, second, first.cross(second);
    } else if (std::abs(dirs[0].z()) >= cos_tol) {  // the top alone: its minimum-area rectangle gives the yaw
        Eigen::Matrix<double, Eigen::Dynamic, 2> top(Eigen::Index(s.q.rows()), 2);
        Eigen::Index m = 0;
        for (Eigen::Index i = 0; i < s.q.rows(); ++i)
            if (s.face[std::size_t(i)] >= 0) top.row(m++) = s.q.row(i).head<2>();
        if (m < 3) return std::nullopt;
        top.conservativeResize(m, 2);
        const double th = shapesac::detail::min_area_rectangle_angle(top);
        const Eigen::Vector3d z = dirs[0].z() > 0 ? dirs[0] : Eigen::Vector3d(-dirs[0]);
        const Eigen::Vector3d x0(std::cos(th), std::sin(th), 0.0);
        const Eigen::Vector3d x = (x0 - x0.dot(z) * z).normalized();
        r << x, z.cross(x), z;
    } else {  // one side: the table normal, made perpendicular to it, is the box's vertical
        const Eigen::Vector3d x = dirs[0];
        const Eigen::Vector3d z = (up - up.dot(x) * x).normalized();
        r << x, z.cross(x), z;
    }
    // Column 2 the most vertical axis, pointing up; a right-handed frame.
    Eigen::Index k = 0;
    r.row(2).cwiseAbs().maxCoeff(&k);
    if (k != 2) r.col(k).swap(r.col(2));
    if (r(2, 2) < 0) r.col(2) = -r.col(2);
    if (r.determinant() < 0) r.col(0) = -r.col(0);
    return r;
}

/// The cylinder's axis settled where the solid says more than the wall's
/// normals: along the table normal when within the angle tolerance of it (a
/// can standing on the table), else along a flat end's normal when one is
/// seen (a lying tin's lid); then the circle across the axis refitted to the
/// wall (geometric least squares, models/circle2.hpp). False when the wall
/// leaves no circle.
inline bool settle_axis(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, bool walls_only, Eigen::Vector3d& axis,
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
        if (walls_only && s.face[std::size_t(i)] >= 0) continue;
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

/// The share of its minimum-area rectangle that the convex hull of the
/// solid's face points fills, seen along `normal` (a rectangle fills 1, a
/// disc pi / 4, a ragged patch less).
inline double face_fill(const SolidPoints& s, const Eigen::Vector3d& normal) {
    const auto [u, v] = shapesac::detail::complete_basis(normal);
    PointMatrix flat(s.q.rows(), 3);
    Eigen::Index m = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i)
        if (s.face[std::size_t(i)] >= 0) flat.row(m++) << float(s.q.row(i).dot(u.transpose())), float(s.q.row(i).dot(v.transpose())), 0.f;
    if (m < 3) return 0.0;
    flat.conservativeResize(m, 3);
    return rectangle_fill(std::move(flat)).value_or(0.0);
}

/// The fewest points of a face that sets a box's direction or a top: a few
/// per cent of the solid (a box's top seen at a grazing angle holds that
/// much), and never fewer than min_face_points; a smaller piece (a crease,
/// a label's edge) only counts in the share.
inline std::size_t setting_face_points(std::size_t solid_points, const TabletopObjectsOptions& o) {
    return std::max(o.min_face_points, std::size_t(0.03 * double(solid_points)));
}

/// The box's face directions, the largest faces first: each face parallel
/// to a direction so far (it joins it, weighted by its points), or
/// perpendicular to all of them (a new one, three at most). False (and
/// `why`) when the faces do not make a box's.
inline bool box_face_directions(const SolidPoints& s, const TabletopObjectsOptions& o, double cos_tol, double sin_tol, std::vector<Eigen::Vector3d>& dirs,
                                std::vector<double>& weights, std::string& why) {
    const Eigen::Index n = s.q.rows();
    std::vector<std::size_t> order(s.faces.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.faces[a].points > s.faces[b].points; });
    // A face sets a direction when it holds a few per cent of the solid (a
    // box's top seen at a grazing angle holds that much); a smaller piece (a
    // crease, a label's edge) only counts in the share. A face that fits no
    // direction fails the box when it is a tenth of the solid or more.
    const std::size_t setting = setting_face_points(std::size_t(n), o);
    const std::size_t conflicting = std::max(o.min_face_points, std::size_t(0.10 * double(n)));
    for (const std::size_t k : order) {
        const SolidPoints::Face& f = s.faces[k];
        if (f.points < setting) continue;
        bool placed = false, perpendicular = true;
        for (std::size_t j = 0; j < dirs.size() && !placed; ++j) {
            const double c = dirs[j].dot(f.normal);
            if (std::abs(c) >= cos_tol) {  // one more face along that direction (its opposite side, or a piece of it)
                dirs[j] = (weights[j] * dirs[j] + double(f.points) * (c < 0 ? -f.normal : f.normal)).normalized();
                weights[j] += double(f.points);
                placed = true;
            }
            if (std::abs(c) > sin_tol) perpendicular = false;
        }
        if (placed) continue;
        if (!perpendicular || dirs.size() == 3) {
            if (f.points < conflicting) continue;
            why = "faces neither parallel nor perpendicular";
            return false;
        }
        dirs.push_back(f.normal);
        weights.push_back(double(f.points));
    }
    if (dirs.empty()) {
        why = "no face";
        return false;
    }
    // A face seen alone is a box's top or one of its sides, or, tilted from
    // both, the top of a box leaning on another object. A tilted patch that
    // is not a rectangle (filling less of its minimum-area rectangle than a
    // box's top must, box_min_top_fill) is something else: a flat piece of
    // a bowl's inside, a bag's side.
    if (dirs.size() == 1 && std::abs(dirs[0].z()) < cos_tol && std::abs(dirs[0].z()) > sin_tol) {
        const double fill = face_fill(s, dirs[0]);
        if (fill < o.box_min_top_fill) {
            why = "a lone tilted face that fills " + std::to_string(fill) + " of its rectangle (not a box's)";
            return false;
        }
    }
    return true;
}

/// The points' spread along the box's axes (`local`: the points in the
/// box's frame), 1 % trimmed at each end against noise.
inline void box_spread(const Points3d& local, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
    const Eigen::Index n = local.rows();
    for (int k = 0; k < 3; ++k) {
        std::vector<double> along(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) along[std::size_t(i)] = local(i, k);
        std::tie(lo(k), hi(k)) = detail::spread_of(std::move(along), 0.01);
    }
}

/// The box's seen faces where their points are: along an axis that a face
/// is seen across, the extent's end on that face's side is the median of
/// its points' coordinate (the plane's least-absolute-deviation offset),
/// not the trimmed extreme of all the solid's points, which lies a couple of
/// noise deviations beyond the face (and, for a wide face a degree off the
/// axis, further) and would leave half its points outside the inlier band.
/// The other end stays the spread's: the hidden side.
inline void seat_seen_faces(const SolidPoints& s, const Points3d& local, const Eigen::Matrix3d& rotation, const TabletopObjectsOptions& o,
                            Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
    const Eigen::Vector3d mid = 0.5 * (lo + hi);
    std::vector<Eigen::Index> axis_of(s.faces.size());  // the box axis each face is seen across
    for (std::size_t f = 0; f < s.faces.size(); ++f) (rotation.transpose() * s.faces[f].normal).cwiseAbs().maxCoeff(&axis_of[f]);
    std::vector<double> side[3][2];  // per axis, per end (0: lo, 1: hi): the coordinates of the points of faces seen there
    for (Eigen::Index i = 0; i < local.rows(); ++i) {
        const int f = s.face[std::size_t(i)];
        if (f < 0) continue;
        const Eigen::Index k = axis_of[std::size_t(f)];
        side[k][local(i, k) > mid(k) ? 1 : 0].push_back(local(i, k));
    }
    // A face a few points large is a crease or a label's edge, not a side.
    const std::size_t setting = setting_face_points(std::size_t(local.rows()), o);
    for (int k = 0; k < 3; ++k)
        for (int end = 0; end < 2; ++end) {
            std::vector<double>& v = side[k][end];
            if (v.size() >= setting) (end ? hi : lo)(k) = quantile(v, 0.5);
        }
}

/// ProcedureInlierCuboid's count on the box as seen (centre `seen_centre`,
/// half extents `h`, in the box's frame): the points within `threshold` of
/// its surface; `cost` gets the sum of min(d, threshold)^2.
inline std::size_t box_inliers(const Points3d& local, const Eigen::Vector3d& seen_centre, const Eigen::Vector3d& h, double threshold, double& cost) {
    std::size_t on = 0;
    for (Eigen::Index i = 0; i < local.rows(); ++i) {
        const Eigen::Vector3d qi = local.row(i).transpose() - seen_centre;
        const double d = detail::box_surface_distance(qi, h);
        on += d <= threshold;
        cost += std::min(d * d, threshold * threshold);
    }
    return on;
}

/// Hypotheses for the cylinder: the wall's points with normals (the curved
/// pieces', or every point's when `walls_only` is false), an even stride
/// through them, at most `limit`. False when fewer than 20.
inline bool wall_samples(const SolidPoints& s, bool walls_only, std::size_t limit, PointMatrix& pts, PointMatrix& nrm) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i)
        if ((!walls_only || s.face[std::size_t(i)] < 0) && std::isfinite(s.nq(i, 0))) rows.push_back(i);
    const std::size_t m = std::min(rows.size(), limit);
    if (m < 20) return false;
    pts.resize(Eigen::Index(m), 3);
    nrm.resize(Eigen::Index(m), 3);
    for (std::size_t k = 0; k < m; ++k) {
        const Eigen::Index i = rows[k * rows.size() / m];
        pts.row(Eigen::Index(k)) = s.q.row(i).cast<float>();
        nrm.row(Eigen::Index(k)) = s.nq.row(i).cast<float>();
    }
    return true;
}

/// The solid's extent along the cylinder's axis (from `p0`), 1 % trimmed at each end.
inline std::pair<double, double> axis_extent(const SolidPoints& s, const Eigen::Vector3d& p0, const Eigen::Vector3d& axis) {
    std::vector<double> t(static_cast<std::size_t>(s.q.rows()));
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) t[std::size_t(i)] = (s.q.row(i).transpose() - p0).dot(axis);
    return detail::spread_of(std::move(t), 0.01);
}

/// What the solid's points say of a closed cylinder (axis through `p0`,
/// radius `rad`, from t0 to t1 along the axis).
struct CylinderTally {
    std::size_t on = 0;      ///< points within the threshold of its surface
    std::size_t wall = 0;    ///< points on the near wall with a normal
    std::size_t inside = 0;  ///< points on the far wall's inner face, below the rim
    double cost = 0;         ///< sum of min(d, threshold)^2
    double outward = 0;      ///< sum of the near wall's normals' cosines with the radial directions
};

inline CylinderTally cylinder_tally(const SolidPoints& s, const Eigen::Vector3d& p0, const Eigen::Vector3d& axis, double rad, double t0, double t1,
                                    double threshold) {
    CylinderTally c;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        const Eigen::Vector3d v = s.q.row(i).transpose() - p0;
        const double ti = v.dot(axis);
        const Eigen::Vector3d radial = v - ti * axis;
        const double rho = radial.norm();
        // Distance to the closed surface: the wall between the ends, the discs at the ends.
        const double beyond = std::max({0.0, t0 - ti, ti - t1});
        const double to_wall = std::hypot(rho - rad, beyond);
        const double to_end = std::hypot(std::max(0.0, rho - rad), std::min(std::abs(ti - t0), std::abs(ti - t1)));
        double d = std::min(to_wall, to_end);
        // The camera sees a closed cylinder's wall on its own side of the
        // axis only; a point behind the axis, inside the wall, is the inside
        // of an open one (a cup's far inner wall above its rim).
        const bool near_side = radial.dot(s.camera - s.q.row(i).transpose()) > 0;
        if (!near_side && rho <= rad + threshold && beyond <= threshold) d = 0;
        // The far wall's inner face, below the rim (not the lid of a closed can).
        c.inside += !near_side && std::abs(rho - rad) <= threshold && ti < t1 - 2 * threshold;
        c.on += d <= threshold;
        c.cost += std::min(d * d, threshold * threshold);
        if (near_side && to_wall <= threshold && rho > 0 && std::isfinite(s.nq(i, 0))) {
            c.outward += s.nq.row(i).dot(radial / rho);
            ++c.wall;
        }
    }
    return c;
}

/// The arc the wall turns by around the axis (x, y across it), in degrees:
/// the 10-degree bins that hold a point within `threshold` of the wall.
inline double wall_arc_deg(const SolidPoints& s, bool walls_only, const Eigen::Vector3d& p0, const Eigen::Vector3d& axis, const Eigen::Vector3d& x,
                           const Eigen::Vector3d& y, double rad, double threshold) {
    constexpr int kBins = 36;
    bool seen[kBins] = {};
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (walls_only && s.face[std::size_t(i)] >= 0) continue;
        const Eigen::Vector3d v = s.q.row(i).transpose() - p0;
        const Eigen::Vector3d radial = v - v.dot(axis) * axis;
        if (std::abs(radial.norm() - rad) > threshold) continue;
        const double a = std::atan2(radial.dot(y), radial.dot(x));
        seen[std::min(kBins - 1, std::max(0, int((a / (2 * 3.141592653589793) + 0.5) * kBins)))] = true;
    }
    return 360.0 * double(std::count(seen, seen + kBins, true)) / kBins;
}

}  // namespace detail

/// The solid as a box, or nothing (and `why`).
inline std::optional<SolidFit> fit_solid_cuboid(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, std::string& why) {
    // The faces' directions set the box; every point of the solid, on a face
    // or on a piece found curved (a top seen at a grazing angle, bent by the
    // depth edge's smear), counts in its inlier share.
    const Eigen::Index n = s.q.rows();
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg)), sin_tol = std::sin(deg_to_rad(o.face_angle_tolerance_deg));
    std::vector<Eigen::Vector3d> dirs;
    std::vector<double> weights;
    if (!detail::box_face_directions(s, o, cos_tol, sin_tol, dirs, weights, why)) return std::nullopt;
    const auto axes = detail::box_axes(dirs, weights, s, cos_tol);
    if (!axes) {
        why = "too few points on the top";
        return std::nullopt;
    }
    SolidFit fit;
    fit.shape = SolidShape::Cuboid;
    fit.rotation = *axes;
    fit.faces = int(dirs.size());
    fit.upright = std::abs(fit.rotation(2, 2)) >= cos_tol;
    const Points3d local = s.q * fit.rotation;
    Eigen::Vector3d lo, hi;
    detail::box_spread(local, lo, hi);
    detail::seat_seen_faces(s, local, fit.rotation, o, lo, hi);
    // ProcedureInlierCuboid, below, on the box as seen.
    const Eigen::Vector3d seen_centre = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    // An axis the visible faces do not span (a side face seen alone) has no
    // seen depth: the box reaches away from the camera by the least side a
    // box has (paper 003 assumes a (b_w, b_h, b_w) box instead).
    const Eigen::Vector3d view = fit.rotation.transpose() * (fit.rotation * seen_centre - s.camera);
    // Every face of a box has both edges at least box_side_min long; a solid
    // seen over less than that along two axes is a piece (an occluded corner,
    // an edge seen past another object) whose box would be invented, not seen.
    if (((hi - lo).array() < o.box_side_min).count() >= 2) {
        why = "seen over less than box_side_min along two axes (a piece of an object)";
        return std::nullopt;
    }
    for (int k = 0; k < 3; ++k)
        if (hi(k) - lo(k) < o.box_side_min) {
            if (view(k) > 0) hi(k) = lo(k) + o.box_side_min;
            else lo(k) = hi(k) - o.box_side_min;
        }
    fit.size = hi - lo;
    fit.center = fit.rotation * (0.5 * (lo + hi));
    double cost = 0;
    const std::size_t on = detail::box_inliers(local, seen_centre, h, threshold, cost);
    fit.inlier_share = double(on) / double(n);
    fit.cost = cost / (threshold * threshold * double(n));
    if (fit.inlier_share < o.min_inlier_share) {
        why = "box inlier share " + std::to_string(fit.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    return fit;
}

/// The solid as a cylinder, or nothing (and `why`). `every_point_a_wall`:
/// hypotheses from every point, not only the curved pieces.
inline std::optional<SolidFit> fit_solid_cylinder(const SolidPoints& s, double threshold, const TabletopObjectsOptions& o, std::uint64_t seed,
                                                  std::string& why, bool every_point_a_wall = false) {
    const Eigen::Index n = s.q.rows();
    // The wall: the curved pieces (a short wide tin seen from above shows
    // mostly its lid). A far cup's wall can come out of the split as narrow
    // "faces" (the depth noise's distance spans a third of its circle): with
    // no curved piece, every point is a wall candidate, and the share, the
    // arc and the wall's normals below decide. The flat ends count in the share.
    const bool walls_only = !every_point_a_wall && s.curved >= o.segmentation.min_curved_points;
    PointMatrix pts, nrm;
    if (!detail::wall_samples(s, walls_only, o.max_fit_points, pts, nrm)) {
        why = "too few normals";
        return std::nullopt;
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
    if (!detail::settle_axis(s, threshold, o, walls_only, axis, p0, rad)) {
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
    fit.shape = SolidShape::Cylinder;
    fit.radius = rad;
    fit.upright = axis.z() >= cos_tol;
    const auto [t0, t1] = detail::axis_extent(s, p0, axis);
    const detail::CylinderTally c = detail::cylinder_tally(s, p0, axis, rad, t0, t1, threshold);
    fit.inlier_share = double(c.on) / double(n);
    fit.cost = c.cost / (threshold * threshold * double(n));
    // A closed cylinder hides its far wall; a tenth of the points on its
    // inner face is more than the noise of the rim puts there.
    fit.open = double(c.inside) >= kOpenInsideShare * double(n);
    if (fit.inlier_share < o.min_inlier_share) {
        why = "cylinder inlier share " + std::to_string(fit.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    // The camera sees the outside of a cylinder: its wall's normals are the
    // radial directions, up to the normal window's blur near the silhouette
    // and a cup's taper (a mean cosine above 0.9). A concave wall (a bowl's
    // inside) points inward, and the wall of a bowl, a ball or a cone, cut
    // by a cylinder, tilts from the radial by 30 degrees and more on average.
    if (c.wall == 0 || c.outward / double(c.wall) < kMinWallCosine) {
        why = c.outward < 0 ? "the curved surface is concave"
                            : "the wall's normals are not radial (mean cosine " + std::to_string(c.wall ? c.outward / double(c.wall) : 0.0) +
                                  " below " + std::to_string(kMinWallCosine) + ": a bowl, a ball or a cone)";
        return std::nullopt;
    }
    // The wall must turn: a strip a few degrees wide of a wide cylinder is
    // as well a plane, and its radius is the noise's. Paper 003 asks the
    // same of a cup's circle (cup_min_arc_deg); an occluded cylinder shows
    // less than the half a camera sees, but no less than cylinder_min_arc_deg.
    const Eigen::Vector3d x = shapesac::detail::complete_basis(axis).first, y = axis.cross(x);
    const double arc = detail::wall_arc_deg(s, walls_only, p0, axis, x, y, rad, threshold);
    if (arc < o.cylinder_min_arc_deg) {
        why = "the wall turns by " + std::to_string(int(arc)) + " degrees only";
        return std::nullopt;
    }
    fit.rotation.col(0) = x;
    fit.rotation.col(1) = y;
    fit.rotation.col(2) = axis;
    fit.center = p0 + 0.5 * (t0 + t1) * axis;
    fit.size = Eigen::Vector3d(2 * rad, 2 * rad, t1 - t0);
    return fit;
}

/// The solid as a cylinder that competes with a box of cost `rival_cost`
/// (infinite: no box holds): from the curved pieces' hypotheses first, then,
/// where a box holds and those find no cylinder or a costlier one, from every
/// point's as well, and the lower cost of the two. The surface split can part
/// a lying can's wall into narrow flat strips with thin curved bands between
/// them: the bands alone then miss its axis, and the strips pass as a box's
/// faces. Where no box holds, the search from every point is not made: the
/// solid is then no box, and what only that search would call a cylinder
/// (blobs of balls) stays unidentified.
inline std::optional<SolidFit> fit_rival_cylinder(const SolidPoints& s, double threshold, double rival_cost, const TabletopObjectsOptions& o,
                                                  std::uint64_t seed, std::string& why) {
    auto cylinder = fit_solid_cylinder(s, threshold, o, seed, why);
    // With too few curved points the first fit already drew from every point.
    const bool walls_only = s.curved >= o.segmentation.min_curved_points;
    if (!walls_only || !std::isfinite(rival_cost) || (cylinder && cylinder->cost < rival_cost)) return cylinder;
    std::string why_all;
    auto from_all = fit_solid_cylinder(s, threshold, o, seed + 1, why_all, true);
    if (!from_all) return cylinder;
    if (!cylinder || from_all->cost < cylinder->cost) {
        why.clear();
        return from_all;
    }
    return cylinder;
}

}  // namespace shapesac::pipelines::tabletop
