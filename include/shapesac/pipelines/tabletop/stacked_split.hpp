// shapesac/pipelines/tabletop/stacked_split.hpp — a refused solid cut where
// one object rests on another.
//
// A box stacked on another, its sides flush with or turned against the
// lower one's, can leave the surface split one convex solid: the lower
// box's top meets the upper box's sides at a concave crease that the
// smoothed normals of the depth edge round off. Neither box then explains
// the whole. An object resting on another stands on its top, a horizontal
// surface below the solid's own top (both parallel to the table: the
// support relation of assign_support). So a refused solid that shows such a
// lower top is cut at its height: the points up to it (within the fit's
// threshold) are the lower object, those above it the upper one, and each
// part is judged like any solid. This is the issue's "extract models one
// after another inside the region" where the surface split is not enough.
#pragma once

#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/solids.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The rows of `s` that `keep` marks, with their faces renumbered.
inline SolidPoints subset_of(const SolidPoints& s, const std::vector<char>& keep) {
    SolidPoints u;
    u.camera = s.camera;
    const auto n = Eigen::Index(std::count(keep.begin(), keep.end(), char(1)));
    u.q.resize(n, 3);
    u.nq.resize(n, 3);
    std::vector<int> renumber(s.faces.size(), -1);
    Eigen::Index row = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (!keep[std::size_t(i)]) continue;
        u.q.row(row) = s.q.row(i);
        u.nq.row(row) = s.nq.row(i);
        const int f = s.face[std::size_t(i)];
        if (f < 0) {
            u.face.push_back(-1);
            ++u.curved;
        } else {
            if (renumber[std::size_t(f)] < 0) {
                renumber[std::size_t(f)] = int(u.faces.size());
                u.faces.push_back({s.faces[std::size_t(f)].normal, 0});
            }
            u.face.push_back(renumber[std::size_t(f)]);
            ++u.faces[std::size_t(renumber[std::size_t(f)])].points;
        }
        ++row;
    }
    return u;
}

/// The heights (medians of their points' z) of the horizontal faces of `s`
/// that lie below its top by more than the least box height, lowest first.
inline std::vector<double> lower_tops(const SolidPoints& s, double top, const TabletopObjectsOptions& o) {
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    const std::size_t setting = detail::setting_face_points(std::size_t(s.q.rows()), o);
    std::vector<std::vector<double>> z(s.faces.size());
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        const int f = s.face[std::size_t(i)];
        if (f >= 0 && std::abs(s.faces[std::size_t(f)].normal.z()) >= cos_tol) z[std::size_t(f)].push_back(s.q(i, 2));
    }
    std::vector<double> heights;
    for (std::vector<double>& v : z) {
        if (v.size() < setting) continue;
        const double height = quantile(v, 0.5);
        if (height < top - o.box_height_min) heights.push_back(height);
    }
    std::sort(heights.begin(), heights.end());
    return heights;
}

/// Solid `s` (points of the objects' cloud `members`) cut at the first of
/// `heights` that leaves two objects no visible point refutes: the points up
/// to the height (within the fit's threshold) the lower one, those above it
/// the upper one. The upper one stands on the lower: paper 003's T bounds
/// each object, so the crop may cut the upper one's top (loads_past_crop,
/// below), and it is judged with the T test waived. Nothing where no cut does.
inline std::optional<std::pair<SolidObject, SolidObject>> cut_at_lower_top(const SolidPoints& s, const std::vector<std::int32_t>& members,
                                                                           const std::vector<double>& heights, const SeeThroughFrame& frame,
                                                                           const TabletopObjectsOptions& o, std::uint64_t seed) {
    const Eigen::Index n = s.q.rows();
    const double band = o.threshold_at(mean_depth(s), o.box_threshold);
    for (const double height : heights) {
        std::vector<char> below(std::size_t(n), 0), above(std::size_t(n), 0);
        std::vector<std::int32_t> low_members, high_members;
        for (Eigen::Index i = 0; i < n; ++i) {
            const bool low = s.q(i, 2) <= height + band;
            (low ? below : above)[std::size_t(i)] = 1;
            (low ? low_members : high_members).push_back(members[std::size_t(i)]);
        }
        if (low_members.size() < o.min_cluster_points || high_members.size() < o.min_cluster_points) continue;
        std::string why;
        const SolidPoints lower = subset_of(s, below), upper = subset_of(s, above);
        auto a = classify_solid(lower, mean_depth(lower), o, seed, why);
        auto b = classify_solid(upper, mean_depth(upper), o, seed + 1, why, true);
        std::size_t through = 0;
        if (!a || !b || !solid_holds(a->fit, low_members, frame, through) || !solid_holds(b->fit, high_members, frame, through)) continue;
        b->cut_at_crop = b->top > o.object_height_max + 0.5 * o.height_slack;
        a->members = std::move(low_members);
        b->members = std::move(high_members);
        return std::make_pair(std::move(*a), std::move(*b));
    }
    return std::nullopt;
}

/// Refused solids cut at a lower top into two objects, each no visible
/// point refutes; the cut parts replace the solid in `objects`.
inline void split_stacked(std::vector<RefusedSolid>& refused, std::vector<SolidObject>& objects, const SeeThroughFrame& frame,
                          const TabletopObjectsOptions& o, std::uint64_t seed) {
    for (std::size_t k = 0; k < refused.size();) {
        const SolidPoints& s = refused[k].points;
        const double top = upper_quantile(heights_of(s), 0.99);
        auto parts = cut_at_lower_top(s, refused[k].members, lower_tops(s, top, o), frame, o, seed + 2 * k);
        if (!parts) {
            ++k;
            continue;
        }
        objects.push_back(std::move(parts->first));
        objects.push_back(std::move(parts->second));
        refused.erase(refused.begin() + std::ptrdiff_t(k));
    }
}

/// Whether point `i` of `s` lies on a horizontal face at `height` (within `band`).
inline bool on_level_face(const SolidPoints& s, Eigen::Index i, double height, double band, double cos_tol) {
    const int k = s.face[std::size_t(i)];
    return k >= 0 && std::abs(s.faces[std::size_t(k)].normal.z()) >= cos_tol && std::abs(s.q(i, 2) - height) <= band;
}

/// Whether most points of the horizontal faces of `s` at `height` (within
/// `band`) lie inside the box `f` by more than `band`: the camera sees a
/// box's surface, never its inside, so such a face refutes the one box and
/// is the top of a lower object, the box above standing on it.
inline bool face_inside_box(const SolidPoints& s, const SolidFit& f, double height, double band, double cos_tol) {
    const Eigen::Vector3d h = 0.5 * f.size - Eigen::Vector3d::Constant(band);
    if ((h.array() <= 0).any()) return false;
    std::size_t on = 0, inside = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (!on_level_face(s, i, height, band, cos_tol)) continue;
        ++on;
        const Eigen::Vector3d local = f.rotation.transpose() * (s.q.row(i).transpose() - f.center);
        inside += (local.cwiseAbs().array() < h.array()).all();
    }
    return 2 * inside > on;
}

/// Whether at least an object's worth of the points of `s` (Algorithm 1's
/// min_cluster_points) lies above `height` + `band`, over the footprint of its
/// horizontal faces at `height`: a box's top has nothing standing on it
/// but a load (a box fitted to the lower one leaves the load to its outliers).
inline bool load_over_face(const SolidPoints& s, double height, double band, double cos_tol, const TabletopObjectsOptions& o) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        if (!on_level_face(s, i, height, band, cos_tol)) continue;
        lo = lo.cwiseMin(s.q.row(i).leftCols<2>().transpose());
        hi = hi.cwiseMax(s.q.row(i).leftCols<2>().transpose());
    }
    std::size_t above = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i)
        above += s.q(i, 2) > height + band && s.q(i, 0) >= lo.x() && s.q(i, 0) <= hi.x() && s.q(i, 1) >= lo.y() && s.q(i, 1) <= hi.y();
    return above >= o.min_cluster_points;
}

/// Upright boxes that hold a lower top inside them, or a load on their top
/// (a box stacked on another, both taken as one box by Algorithm 2 on their
/// region or by the solids), cut there into two objects, as refused solids
/// are (split_stacked).
inline void split_stacked_boxes(std::vector<SolidObject>& objects, const SeeThroughFrame& frame, const TabletopObjectsOptions& o, std::uint64_t seed) {
    const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    const std::size_t count = objects.size();
    for (std::size_t k = 0; k < count; ++k) {
        const SolidObject& obj = objects[k];
        if (obj.fit.shape != SolidShape::Cuboid || !obj.fit.upright) continue;
        const double band = o.threshold_at(mean_depth(obj.points), o.box_threshold);
        std::vector<double> inside;
        for (const double height : lower_tops(obj.points, obj.top, o))
            if (face_inside_box(obj.points, obj.fit, height, band, cos_tol) || load_over_face(obj.points, height, band, cos_tol, o))
                inside.push_back(height);
        if (inside.empty()) continue;
        auto parts = cut_at_lower_top(obj.points, obj.members, inside, frame, o, seed + 2 * k);
        if (!parts) continue;
        objects[k] = std::move(parts->first);
        objects.push_back(std::move(parts->second));
    }
}

/// Whether most points of `s` lie over the footprint of one of the first
/// `found` objects, its lowest points (`bottom`) at that object's top.
inline bool rests_on_found(const SolidPoints& s, double bottom, const std::vector<SolidObject>& objects, std::size_t found,
                           const TabletopObjectsOptions& o) {
    for (std::size_t b = 0; b < found; ++b) {
        const SolidObject& under = objects[b];
        if (std::abs(under.top - bottom) > o.support_tolerance) continue;
        std::size_t over = 0;
        for (Eigen::Index i = 0; i < s.q.rows(); ++i)
            over += s.q(i, 0) >= under.lo.x() && s.q(i, 0) <= under.hi.x() && s.q(i, 1) >= under.lo.y() && s.q(i, 1) <= under.hi.y();
        if (2 * over > std::size_t(s.q.rows())) return true;
    }
    return false;
}

/// Paper 003 bounds an object's height by T, not a stack's: a box standing
/// on another can reach past the crop (T + height_slack), and Step 4 cuts its
/// top off; its solid is then refused as taller than T. A refused solid
/// that reaches the crop and rests on an object found (its lowest points at
/// that object's top, most of it over that object's footprint) is such a
/// load, not a wall or a person behind the table (they rise from the
/// table's height, beside the objects): it is judged like any solid with the
/// T test waived, and marked cut_at_crop (its height is the part below the crop).
inline void loads_past_crop(std::vector<RefusedSolid>& refused, std::vector<SolidObject>& objects, const SeeThroughFrame& frame,
                            const TabletopObjectsOptions& o, std::uint64_t seed) {
    const double reach = o.object_height_max + 0.5 * o.height_slack;
    const std::size_t found = objects.size();
    for (std::size_t k = 0; k < refused.size();) {
        const SolidPoints& s = refused[k].points;
        const auto [bottom, top] = quantile_pair(heights_of(s), 0.01, 0.99);
        std::optional<SolidObject> obj;
        std::size_t through = 0;
        std::string why;
        if (top > reach && rests_on_found(s, bottom, objects, found, o)) obj = classify_solid(s, mean_depth(s), o, seed + k, why, true);
        if (!obj || !solid_holds(obj->fit, refused[k].members, frame, through)) {
            ++k;
            continue;
        }
        obj->members = std::move(refused[k].members);
        obj->cut_at_crop = true;
        objects.push_back(std::move(*obj));
        refused.erase(refused.begin() + std::ptrdiff_t(k));
    }
}

}  // namespace shapesac::pipelines::tabletop
