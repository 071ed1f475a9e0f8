// shapesac/pipelines/tabletop/box_check.hpp — paper 003, Algorithm 2 lines
// 9-20: is a region a box, i.e. one to three perpendicular faces?
//
// Boxes are represented by their visible planar faces (Fig. 6: one, two or
// three sides). ProcedureFitPlane fits the faces one after another (MSAC,
// each on the points the previous faces left), every face horizontal (the
// top) or vertical (a side), since a box stands on the table; the faces must
// be mutually perpendicular (paper 003 writes n1 x n2 = 0, an erratum for
// n1 . n2 = 0, docs/papers.md, "Perpendicular box faces"); ProcedureInlierCuboid asks that >= t_inlier of
// the region lie on its nearest face. The box's yaw comes from its largest
// side face (or, when only the top is seen, from the minimum-area rectangle
// of the top), its horizontal extents from the region's spread along the
// box's axes, its height from the region's top (the box stands on z = 0),
// and its size must lie within the limits (w_b, size(b_w, b_h)).
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/rectangle_fill.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

struct BoxFit {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< table frame
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< table frame, columns = box axes (z up)
    Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< extents along the columns of rotation
    int faces = 0;
    double inlier_share = 0.0;
    double cost = 0.0;  ///< mean of min(d, threshold)^2 / threshold^2 over the region (MSAC's cost)
};


namespace detail {

/// One face of a box: its plane (the normal toward the camera), whether it
/// is the top, and its points.
struct BoxFace {
    Eigen::Vector3d normal;
    double offset;
    std::vector<Index> members;  // rows of the fitted sample, then (after assign_to_nearest_face) rows of the region
    bool horizontal;
};

/// ProcedureFitPlane: up to three faces of `qs`, each horizontal (the top)
/// or vertical (a side), each MSAC on the points the faces before it left.
inline std::vector<BoxFace> fit_box_faces(const PointMatrix& qs, double threshold, const Eigen::Vector3d& camera, const TabletopObjectsOptions& o,
                                          std::uint64_t seed, double sin_tol, double cos_tol) {
    const auto upright_face = hypothesis_constraint([&](const Plane<float>& p) {
        const double nz = std::abs(double(p.normal().z()));
        return nz >= cos_tol || nz <= sin_tol;
    });
    ConsensusOptions co(threshold, o.confidence, o.max_iterations);

    std::vector<BoxFace> faces;
    std::vector<Index> remaining(static_cast<std::size_t>(qs.rows()));
    for (Index i = 0; i < Index(qs.rows()); ++i) remaining[i] = i;
    // A tall box's top, seen at a grazing angle, holds only a few per cent of its points.
    const std::size_t min_rest = std::max<std::size_t>(o.min_face_points, std::size_t(0.03 * double(qs.rows())));
    for (int k = 0; k < 3 && remaining.size() >= min_rest; ++k) {
        PointMatrix rest(Eigen::Index(remaining.size()), 3);
        for (std::size_t j = 0; j < remaining.size(); ++j) rest.row(Eigen::Index(j)) = qs.row(remaining[j]);
        const auto r = Msac<Plane<float>>(co).fit(view_of(rest), seed + std::uint64_t(k), upright_face);
        if (!r.found() || r.inliers.size() < o.min_face_points) break;
        BoxFace f;
        f.normal = r.model->normal().cast<double>();
        f.offset = double(r.model->offset());
        f.horizontal = std::abs(f.normal.z()) >= cos_tol;
        if (f.normal.dot(camera) + f.offset < 0) {  // toward the camera
            f.normal = -f.normal;
            f.offset = -f.offset;
        }
        std::vector<char> taken(remaining.size(), 0);
        for (const Index j : r.inliers) {
            taken[j] = 1;
            f.members.push_back(remaining[j]);
        }
        std::vector<Index> next;
        for (std::size_t j = 0; j < remaining.size(); ++j)
            if (!taken[j]) next.push_back(remaining[j]);
        remaining.swap(next);
        faces.push_back(std::move(f));
    }
    return faces;
}

/// ProcedurePerpendicular2Plane, and what a box standing on the table shows:
/// every pair of faces perpendicular, one top at most, a top wherever the
/// camera looks down on the region, and the top at the region's `height`.
inline bool faces_form_box(const std::vector<BoxFace>& faces, const PointMatrix& qs, double height, double threshold, const Eigen::Vector3d& camera,
                           double sin_tol, std::string& why) {
    if (faces.empty()) {
        why = "no horizontal or vertical face";
        return false;
    }
    int tops = 0;
    for (std::size_t a = 0; a < faces.size(); ++a) {
        tops += faces[a].horizontal ? 1 : 0;
        for (std::size_t b = a + 1; b < faces.size(); ++b)
            if (std::abs(faces[a].normal.dot(faces[b].normal)) > sin_tol) {
                why = "faces " + std::to_string(a) + " and " + std::to_string(b) + " are not perpendicular";
                return false;
            }
    }
    if (tops > 1) {
        why = "two horizontal faces";
        return false;
    }
    // A camera above the region sees a box's top (paper 003 Fig. 6): a side
    // face without it is a wall or a board, not a box.
    if (tops == 0 && camera.z() > height + threshold) {
        why = "no top face although the camera looks down on the region";
        return false;
    }
    for (const BoxFace& f : faces) {
        if (!f.horizontal) continue;
        // The top lies at the region's top: a horizontal face lower down is a shelf, not a box.
        double z = 0;
        for (const Index i : f.members) z += double(qs(i, 2));
        z /= double(f.members.size());
        if (std::abs(z - height) > std::max(3.0 * threshold, 0.01)) {
            why = "the horizontal face is not the region's top";
            return false;
        }
    }
    return true;
}

/// ProcedureInlierCuboid's count: every point of the region `q` to its
/// nearest face, the faces' members from here on their inliers among all
/// points. Returns the points on a face; `cost` gets the sum of
/// min(d, threshold)^2 (MSAC's cost).
inline std::size_t assign_to_nearest_face(const PointMatrix& q, double threshold, std::vector<BoxFace>& faces, double& cost) {
    std::size_t on_faces = 0;
    const double thr2 = threshold * threshold;
    for (BoxFace& f : faces) f.members.clear();
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const Eigen::Vector3d p = q.row(i).transpose().cast<double>();
        double best = std::numeric_limits<double>::infinity();
        std::size_t nearest = 0;
        for (std::size_t k = 0; k < faces.size(); ++k) {
            const double d = std::abs(faces[k].normal.dot(p) + faces[k].offset);
            if (d < best) {
                best = d;
                nearest = k;
            }
        }
        if (best <= threshold) {
            ++on_faces;
            faces[nearest].members.push_back(Index(i));
        }
        cost += std::min(best * best, thr2);
    }
    return on_faces;
}

/// The top of a box is a rectangle: its convex hull fills its minimum-area
/// rectangle, where a disc (a bowl or a wide tin, beyond the cup radius)
/// fills pi / 4 of it.
inline bool tops_are_rectangles(const PointMatrix& q, const std::vector<BoxFace>& faces, double min_fill, std::string& why) {
    for (const BoxFace& f : faces) {
        if (!f.horizontal || f.members.size() < 3) continue;
        PointMatrix flat(Eigen::Index(f.members.size()), 3);
        for (std::size_t j = 0; j < f.members.size(); ++j) flat.row(Eigen::Index(j)) << q(f.members[j], 0), q(f.members[j], 1), 0.f;
        const std::optional<double> filled = rectangle_fill(std::move(flat));
        if (!filled) continue;
        const double fill = *filled;
        if (fill < min_fill) {
            why = "the top fills " + std::to_string(fill) + " of its rectangle (not rectangular)";
            return false;
        }
    }
    return true;
}

/// The box's yaw: the largest side face's normal (`side`, null when only
/// the top is seen), or the top's minimum-area rectangle.
inline std::optional<double> box_yaw(const PointMatrix& q, const std::vector<BoxFace>& faces, const BoxFace*& side, std::string& why) {
    side = nullptr;
    for (const BoxFace& f : faces)
        if (!f.horizontal && (!side || f.members.size() > side->members.size())) side = &f;
    if (side) return std::atan2(side->normal.y(), side->normal.x());
    if (faces.front().members.size() < 3) {
        why = "too few points on the top face";
        return std::nullopt;
    }
    Eigen::Matrix<double, Eigen::Dynamic, 2> top(Eigen::Index(faces.front().members.size()), 2);
    for (std::size_t j = 0; j < faces.front().members.size(); ++j) {
        top(Eigen::Index(j), 0) = double(q(faces.front().members[j], 0));
        top(Eigen::Index(j), 1) = double(q(faces.front().members[j], 1));
    }
    return shapesac::detail::min_area_rectangle_angle(top);
}

/// The box's footprint and pose from its faces' `on_faces` points and its
/// `yaw`: the extents along its axes trimmed by 1 % at each end against
/// noise, within the size limits; it stands on z = 0 up to `height`.
/// `lone_side`: one side face seen alone, whose axis u (its normal, toward
/// the camera) shows no depth.
inline bool place_box(const PointMatrix& q, const std::vector<BoxFace>& faces, std::size_t on_faces, double yaw, bool lone_side, double height,
                      const TabletopObjectsOptions& o, BoxFit& box, std::string& why) {
    const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), v(-std::sin(yaw), std::cos(yaw));
    std::vector<double> au(on_faces), av(on_faces);  // every point on a face is a member of exactly one
    std::size_t at = 0;
    for (const BoxFace& f : faces)
        for (const Index i : f.members) {
            const Eigen::Vector2d p(double(q(i, 0)), double(q(i, 1)));
            au[at] = p.dot(u);
            av[at] = p.dot(v);
            ++at;
        }
    const auto [u0, u1] = quantile_pair(au, 0.01, 0.99);
    const auto [v0, v1] = quantile_pair(av, 0.01, 0.99);
    double su = u1 - u0, sv = v1 - v0;
    // One side face seen alone shows no depth: paper 003 takes a (b_w, b_h, b_w) box.
    if (lone_side) su = sv;
    const double lo = std::min(su, sv), hi = std::max(su, sv);
    if (lo < o.box_side_min || lo > o.box_width_max || hi > o.box_length_max) {
        why = "box footprint " + std::to_string(su) + " x " + std::to_string(sv) + " m outside the size limits";
        return false;
    }
    double cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
    if (lone_side) cu = 0.5 * (u0 + u1) - 0.5 * su;  // u is the face's normal, toward the camera
    const Eigen::Vector2d c2 = cu * u + cv * v;
    box.center = Eigen::Vector3d(c2.x(), c2.y(), 0.5 * height);
    box.rotation.col(0) << u.x(), u.y(), 0;
    box.rotation.col(1) << v.x(), v.y(), 0;
    box.rotation.col(2) = Eigen::Vector3d::UnitZ();
    box.size = Eigen::Vector3d(su, sv, height);
    return true;
}

}  // namespace detail

/// `q`: the region in the table frame; `height`: its robust top; `threshold`:
/// the inlier distance at its depth; `camera`: the camera centre in the table
/// frame (a side face seen alone hides the box behind it).
inline std::optional<BoxFit> check_box(const PointMatrix& q, double height, double threshold, const Eigen::Vector3d& camera,
                                       const TabletopObjectsOptions& o, std::uint64_t seed, std::string& why) {
    const Eigen::Index n = q.rows();
    const PointMatrix qs = strided_rows(q, o.max_fit_points);  // the faces' hypotheses come from here
    if (height < o.box_height_min || height > o.object_height_max) {
        why = "height " + std::to_string(height) + " m outside the box range";
        return std::nullopt;
    }
    const double sin_tol = std::sin(deg_to_rad(o.face_angle_tolerance_deg));
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    std::vector<detail::BoxFace> faces = detail::fit_box_faces(qs, threshold, camera, o, seed, sin_tol, cos_tol);
    if (!detail::faces_form_box(faces, qs, height, threshold, camera, sin_tol, why)) return std::nullopt;
    // ProcedureInlierCuboid: the share of the region on its nearest face.
    double cost = 0;
    const std::size_t on_faces = detail::assign_to_nearest_face(q, threshold, faces, cost);
    const double thr2 = threshold * threshold;
    BoxFit box;
    box.faces = int(faces.size());
    box.inlier_share = double(on_faces) / double(n);
    box.cost = cost / (thr2 * double(n));
    if (box.inlier_share < o.min_inlier_share) {
        why = "box inlier share " + std::to_string(box.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    if (!detail::tops_are_rectangles(q, faces, o.box_min_top_fill, why)) return std::nullopt;
    const detail::BoxFace* side = nullptr;
    const std::optional<double> yaw = detail::box_yaw(q, faces, side, why);
    if (!yaw) return std::nullopt;
    if (!detail::place_box(q, faces, on_faces, *yaw, faces.size() == 1 && side, height, o, box, why)) return std::nullopt;
    return box;
}

}  // namespace shapesac::pipelines::tabletop
