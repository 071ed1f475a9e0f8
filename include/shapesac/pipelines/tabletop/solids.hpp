// shapesac/pipelines/tabletop/solids.hpp — the solids of the object points
// as objects: each solid fitted as a cuboid or a cylinder (solid_fit.hpp),
// what each object stands on, and which points are whose.
//
// Support: paper 003's objects stand on the table; on a real table they also
// stand on each other (a box on a box). An object whose lowest points are at
// the table stands on it; one whose lowest points are at the top of another
// object, above that object's footprint, stands on that object; any other
// object is partly hidden from below (behind an object in front of it) and
// stands on the table. An upright object's solid then reaches down to what
// it stands on: the camera sees its top and sides, never its bottom.
#pragma once

#include <shapesac/core/radix_sort.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/solid_fit.hpp>
#include <shapesac/pipelines/tabletop/sphere_rival.hpp>
#include <shapesac/pipelines/tabletop/surface_graph.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// One solid accepted as an object, in the table frame.
struct SolidObject {
    SolidFit fit;
    SolidPoints points;                 ///< what it was fitted to
    std::vector<std::int32_t> members;  ///< points of the objects' cloud
    double bottom = 0.0, top = 0.0;     ///< z of its lowest and highest points (1 % trimmed)
    Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  ///< its footprint's box on the table
    int support = -1;                   ///< -1: the table; else the index of the object it stands on
    bool paper = false;                 ///< found by paper 003's test on a whole region (paper_check.hpp), standing on the table
    /// It stands on another object and reaches past the crop (T + height_slack):
    /// its height and size are those of the part below the crop.
    bool cut_at_crop = false;
};

/// Points of the objects' cloud (`members`) in the table frame (rotation
/// `r`, translation `t` from the sensor's), with their normals and the
/// planar pieces of `seg` they lie on.
inline SolidPoints points_of_members(const PointCloud& cloud, const PointMatrix& normals, const Segmentation& seg,
                                     const std::vector<std::int32_t>& members, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
    SolidPoints s;
    s.camera = t;  // the sensor's origin, moved into the table frame
    const auto n = Eigen::Index(members.size());
    s.q.resize(n, 3);
    s.nq.resize(n, 3);
    s.face.assign(std::size_t(n), -1);
    std::map<std::int32_t, int> face_of;  // planar segment -> face index
    for (Eigen::Index row = 0; row < n; ++row) {
        const std::int32_t i = members[std::size_t(row)];
        s.q.row(row) = (r * cloud.point(Index(i)).cast<double>() + t).transpose();
        s.nq.row(row) = (r * normals.row(Eigen::Index(i)).transpose().cast<double>()).transpose();
        const std::int32_t l = seg.label[std::size_t(i)];
        if (l < 0 || !seg.segments[std::size_t(l)].planar) {
            ++s.curved;
            continue;
        }
        auto it = face_of.find(l);
        if (it == face_of.end()) {
            it = face_of.emplace(l, int(s.faces.size())).first;
            s.faces.push_back({r * seg.segments[std::size_t(l)].normal, 0});
        }
        s.face[std::size_t(row)] = it->second;
        ++s.faces[std::size_t(it->second)].points;
    }
    return s;
}

/// The points of solid `solid` of `seg` (its segments' members, into `members`).
inline SolidPoints solid_points(const PointCloud& cloud, const PointMatrix& normals, const Segmentation& seg,
                                const std::vector<std::size_t>& solid, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                std::vector<std::int32_t>& members) {
    members.clear();
    for (const std::size_t k : solid) members.insert(members.end(), seg.segments[k].members.begin(), seg.segments[k].members.end());
    return points_of_members(cloud, normals, seg, members, r, t);
}

/// One solid as an object, or nothing and why. `depth`: its mean distance
/// from the sensor (the thresholds grow with the depth noise).
inline std::optional<SolidObject> classify_solid(const SolidPoints& s, double depth, const TabletopObjectsOptions& o, std::uint64_t seed,
                                                 std::string& why, bool past_crop = false) {
    const auto [bottom, top] = quantile_pair(heights_of(s), 0.01, 0.99);
    // Line 3 of Algorithm 2: HeighObject <= ThreHeObject (a solid reaching the crop is taller).
    // (`past_crop`: a load on another object, cut by the crop: stacked_split.hpp.)
    if (!past_crop && top > o.object_height_max + 0.5 * o.height_slack) {
        why = "taller than T";
        return std::nullopt;
    }
    std::string why_box, why_cylinder;
    auto box = fit_solid_cuboid(s, o.threshold_at(depth, o.box_threshold), o, why_box);
    const double box_cost = box ? box->cost : std::numeric_limits<double>::infinity();
    auto cylinder = fit_rival_cylinder(s, o.threshold_at(depth, o.cup_threshold), box_cost, o, seed, why_cylinder);
    if (box && box->size.maxCoeff() > o.object_edge_max) {
        why_box = "an edge of " + std::to_string(box->size.maxCoeff()) + " m (longer than object_edge_max)";
        box.reset();
    }
    if (cylinder && cylinder->size.z() > o.object_edge_max) {
        why_cylinder = "a length of " + std::to_string(cylinder->size.z()) + " m (longer than object_edge_max)";
        cylinder.reset();
    }
    if (!box && !cylinder) {
        why = "not a cuboid: " + why_box + "; not a cylinder: " + why_cylinder;
        return std::nullopt;
    }
    SolidObject obj;
    // Both hold (a short can seen from above, a box with rounded edges): the lower cost.
    const bool box_wins = box && (!cylinder || box->cost <= cylinder->cost);
    obj.fit = box_wins ? *box : *cylinder;
    // And it must beat a sphere: a ball passes a cylinder's tests, and its
    // rounded top a box's with one face (sphere_rival.hpp).
    const double thr = o.threshold_at(depth, box_wins ? o.box_threshold : o.cup_threshold);
    if (sphere_explains_better(s.q, thr, obj.fit.cost, o, seed + 2, why)) return std::nullopt;
    obj.points = s;
    obj.bottom = bottom;
    obj.top = top;
    obj.lo = s.q.leftCols<2>().colwise().minCoeff().transpose();
    obj.hi = s.q.leftCols<2>().colwise().maxCoeff().transpose();
    return obj;
}

/// The points a solid must not hide: where the frame is a depth image, the
/// input frame's pixels around the solid's own (table points included: a
/// table seen between two parts of a "solid" refutes it); otherwise every
/// object point. Table frame; `own` is what the solid was fitted to.
struct SeeThroughFrame {
    const PointCloud* cloud = nullptr;          ///< the input frame
    const std::vector<Index>* object_points = nullptr;  ///< objects' cloud -> input indices
    const Points3d* objects = nullptr;          ///< the objects' cloud in the table frame (unorganized frames)
    Eigen::Isometry3d table_from_sensor = Eigen::Isometry3d::Identity();
    double margin = 0.01;

    template <class F>
    void for_each_around(const std::vector<std::int32_t>& own, F&& f) const {
        if (!cloud->is_organized()) {
            for (Eigen::Index i = 0; i < objects->rows(); ++i) f(objects->row(i).transpose().eval(), Index((*object_points)[std::size_t(i)]));
            return;
        }
        const int W = cloud->width(), H = cloud->height();
        int r0 = H, r1 = -1, c0 = W, c1 = -1;
        for (const std::int32_t m : own) {
            const std::int64_t p = cloud->source_index((*object_points)[std::size_t(m)]);
            r0 = std::min(r0, int(p / W)), r1 = std::max(r1, int(p / W));
            c0 = std::min(c0, int(p % W)), c1 = std::max(c1, int(p % W));
        }
        const int pad = 4;  // the volume's outline beyond its points' (a hidden depth, a rounded edge)
        for (int r = std::max(0, r0 - pad); r <= std::min(H - 1, r1 + pad); ++r)
            for (int c = std::max(0, c0 - pad); c <= std::min(W - 1, c1 + pad); ++c) {
                const std::int64_t i = cloud->index_at_pixel(r, c);
                if (i >= 0) f((table_from_sensor * cloud->point(Index(i)).cast<double>()).eval(), Index(i));
            }
    }
};

/// How many visible points a solid would hide or hold: a visible point
/// cannot lie inside a solid object, nor behind it along the ray from the
/// camera. The test volume is the solid shrunk by the margin (the Kinect's
/// mixed pixels along a depth edge float between the object and what lies
/// behind it); a cylinder's is the square prism inscribed in it.
inline std::size_t points_seen_through(const SolidFit& f, const std::vector<std::int32_t>& own, const SeeThroughFrame& frame) {
    Eigen::Vector3d h = 0.5 * f.size;
    if (f.shape == SolidShape::Cylinder) h.x() = h.y() = f.radius * 0.7071067811865476;
    h.array() -= frame.margin;
    if ((h.array() <= 0.0).any()) return 0;
    const Eigen::Vector3d camera = frame.table_from_sensor.translation();
    const Eigen::Vector3d c = f.rotation.transpose() * (camera - f.center);
    std::vector<Index> mine;
    mine.reserve(own.size());
    for (const std::int32_t m : own) mine.push_back((*frame.object_points)[std::size_t(m)]);
    shapesac::detail::sort_indices(mine);
    std::size_t count = 0;
    frame.for_each_around(own, [&](const Eigen::Vector3d& p, Index i) {
        const Eigen::Vector3d d = f.rotation.transpose() * (p - f.center) - c;
        // An open container's inside is seen through its top, the end facing the camera.
        if (f.open && std::abs(d.z()) > 1e-12) {
            const double rim = std::copysign(0.5 * f.size.z(), c.z()), s = (rim - c.z()) / d.z();
            if (s > 0 && s < 1 && (c + s * d).head<2>().norm() <= f.radius) return;
        }
        // The segment camera -> point against the box's slabs.
        double t0 = 0.0, t1 = 1.0;
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
            if (std::abs(d(k)) < 1e-12) {
                if (std::abs(c(k)) > h(k)) t0 = 2.0;
                continue;
            }
            double a = (-h(k) - c(k)) / d(k), b = (h(k) - c(k)) / d(k);
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
        }
        if (t0 <= t1 && !std::binary_search(mine.begin(), mine.end(), i)) ++count;
    });
    return count;
}

/// Whether no visible point contradicts the solid (points_seen_through): at
/// most a few per cent of its own points' worth, for the noise of its fit.
inline bool solid_holds(const SolidFit& f, const std::vector<std::int32_t>& own, const SeeThroughFrame& frame, std::size_t& through) {
    through = points_seen_through(f, own, frame);
    return double(through) <= std::max(20.0, 0.05 * double(own.size()));
}

/// A solid no shape explains alone, or one a visible point refutes: its
/// points, and why it is not an object.
struct RefusedSolid {
    SolidPoints points;
    std::vector<std::int32_t> members;
    std::string why;
};

/// The solids some visible point refutes leave the objects for `refused`
/// (their points may yet be part of another object: join_refused).
inline void drop_see_through(std::vector<SolidObject>& objects, const SeeThroughFrame& frame, std::vector<RefusedSolid>& refused) {
    std::vector<SolidObject> kept;
    for (SolidObject& obj : objects) {
        std::size_t through = 0;
        if (!obj.paper && !solid_holds(obj.fit, obj.members, frame, through)) {
            std::string why = std::to_string(obj.members.size()) + " points: " + std::to_string(through) + " points seen through its " +
                              (obj.fit.shape == SolidShape::Cylinder ? "cylinder" : "box");
            refused.push_back({std::move(obj.points), std::move(obj.members), std::move(why)});
            continue;
        }
        kept.push_back(std::move(obj));
    }
    objects = std::move(kept);
}

/// The points of two solids as one.
inline SolidPoints joined(const SolidPoints& a, const SolidPoints& b) {
    SolidPoints u = a;
    const Eigen::Index na = u.q.rows(), nb = b.q.rows();
    u.q.conservativeResize(na + nb, 3);
    u.nq.conservativeResize(na + nb, 3);
    u.q.bottomRows(nb) = b.q;
    u.nq.bottomRows(nb) = b.nq;
    const int shift = int(u.faces.size());
    for (const int f : b.face) u.face.push_back(f < 0 ? f : f + shift);
    u.faces.insert(u.faces.end(), b.faces.begin(), b.faces.end());
    u.curved += b.curved;
    return u;
}

/// Mean distance of a solid's points from the sensor.
inline double mean_depth(const SolidPoints& s) {
    double depth = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) depth += (s.q.row(i).transpose() - s.camera).norm();
    return s.q.rows() > 0 ? depth / double(s.q.rows()) : 0.0;
}

/// A solid with this share of its points inside another is a piece of it
/// (the rest: its fit's noise and the margin of mixed pixels).
inline constexpr double kPieceInsideShare = 0.8;

/// The share of `s`'s points inside solid `f` grown by `tol` (on its surface or within it).
inline double share_inside(const SolidFit& f, const SolidPoints& s, double tol) {
    if (s.q.rows() == 0) return 0.0;
    const Eigen::Vector3d h = 0.5 * f.size + Eigen::Vector3d::Constant(tol);
    std::size_t in = 0;
    for (Eigen::Index i = 0; i < s.q.rows(); ++i) {
        const Eigen::Vector3d q = f.rotation.transpose() * (s.q.row(i).transpose() - f.center);
        in += f.shape == SolidShape::Cylinder ? q.head<2>().norm() <= f.radius + tol && std::abs(q.z()) <= h.z()
                                              : (q.cwiseAbs().array() <= h.array()).all();
    }
    return double(in) / double(s.q.rows());
}

/// Two objects of one shape that one solid explains, and that no visible
/// point refutes, are the parts of one object an occluder cuts in two (a
/// box behind a can): each is reported once.
inline void merge_parts(std::vector<SolidObject>& objects, const SeeThroughFrame& frame, const TabletopObjectsOptions& o,
                        std::uint64_t seed) {
    for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t a = 0; a < objects.size() && !merged; ++a)
            for (std::size_t b = a + 1; b < objects.size() && !merged; ++b) {
                const SolidObject &A = objects[a], &B = objects[b];
                // Two solids cannot hold one volume: an object whose points
                // lie within another's solid is a piece of it (a cup's inside
                // parted from its outside).
                const double tol = frame.margin;
                if (share_inside(A.fit, B.points, tol) >= kPieceInsideShare || share_inside(B.fit, A.points, tol) >= kPieceInsideShare) {
                    const bool a_holds = A.members.size() >= B.members.size();
                    SolidObject whole = a_holds ? A : B;
                    const SolidObject& piece = a_holds ? B : A;
                    whole.points = joined(whole.points, piece.points);
                    whole.members.insert(whole.members.end(), piece.members.begin(), piece.members.end());
                    whole.bottom = std::min(A.bottom, B.bottom), whole.top = std::max(A.top, B.top);
                    whole.lo = A.lo.cwiseMin(B.lo), whole.hi = A.hi.cwiseMax(B.hi);
                    objects[a] = std::move(whole);
                    objects.erase(objects.begin() + std::ptrdiff_t(b));
                    merged = true;
                    continue;
                }
                if (A.fit.shape != B.fit.shape) continue;
                const Eigen::Vector2d lo = A.lo.cwiseMin(B.lo), hi = A.hi.cwiseMax(B.hi);
                if ((hi - lo).norm() > o.object_edge_max) continue;
                // Parts of one object share its top and its axes (up to their order).
                if (std::abs(A.top - B.top) > o.support_tolerance) continue;
                const Eigen::Matrix3d turn = A.fit.rotation.transpose() * B.fit.rotation;
                const double cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
                if (A.fit.shape == SolidShape::Cuboid ? turn.cwiseAbs().colwise().maxCoeff().minCoeff() < cos_tol
                                                      : std::abs(turn(2, 2)) < cos_tol)
                    continue;
                const SolidPoints u = joined(A.points, B.points);
                std::vector<std::int32_t> members = A.members;
                members.insert(members.end(), B.members.begin(), B.members.end());
                std::string why;
                auto obj = classify_solid(u, mean_depth(u), o, seed + a * 131 + b, why);
                std::size_t through = 0;
                if (!obj || obj->fit.shape != A.fit.shape || !solid_holds(obj->fit, members, frame, through)) continue;
                obj->members = std::move(members);
                objects[a] = std::move(*obj);
                objects.erase(objects.begin() + std::ptrdiff_t(b));
                merged = true;
            }
    }
}


/// Solids refused alone that, joined, are one object no visible point
/// refutes: an open pot or a bowl-less tin seen over its rim shows the
/// inside of its far wall (a concave piece, never an object alone) above the
/// outside of its near wall (a narrow convex band); the local-convexity
/// grouping parts them at the rim. Pieces are tried in pairs whose
/// footprints on the table lie within the largest cylinder radius of each
/// other (the two walls of a container face each other across its
/// diameter, their arcs' footprints less than a radius apart), the joined
/// object then judged like any solid.
inline void join_refused(std::vector<RefusedSolid>& refused, std::vector<SolidObject>& objects, const SeeThroughFrame& frame,
                         const TabletopObjectsOptions& o, std::uint64_t seed) {
    const auto footprint = [](const SolidPoints& s) {
        return std::make_pair(Eigen::Vector2d(s.q.leftCols<2>().colwise().minCoeff().transpose()),
                              Eigen::Vector2d(s.q.leftCols<2>().colwise().maxCoeff().transpose()));
    };
    const double touch = o.cylinder_radius_max;
    for (bool joined_one = true; joined_one;) {
        joined_one = false;
        for (std::size_t a = 0; a < refused.size() && !joined_one; ++a)
            for (std::size_t b = a + 1; b < refused.size() && !joined_one; ++b) {
                const auto [alo, ahi] = footprint(refused[a].points);
                const auto [blo, bhi] = footprint(refused[b].points);
                const Eigen::Vector2d gap = (alo.cwiseMax(blo) - ahi.cwiseMin(bhi)).cwiseMax(0.0);
                if (gap.norm() > touch) continue;
                if ((ahi.cwiseMax(bhi) - alo.cwiseMin(blo)).norm() > o.object_edge_max) continue;
                const SolidPoints u = joined(refused[a].points, refused[b].points);
                std::vector<std::int32_t> members = refused[a].members;
                members.insert(members.end(), refused[b].members.begin(), refused[b].members.end());
                std::string why;
                auto obj = classify_solid(u, mean_depth(u), o, seed + a * 131 + b, why);
                std::size_t through = 0;
                if (!obj || !solid_holds(obj->fit, members, frame, through)) continue;
                obj->members = std::move(members);
                objects.push_back(std::move(*obj));
                refused.erase(refused.begin() + std::ptrdiff_t(b));
                refused.erase(refused.begin() + std::ptrdiff_t(a));
                joined_one = true;
            }
    }
}

/// What each object stands on (see the file's comment), and the upright
/// objects extended down to it.
inline void assign_support(std::vector<SolidObject>& objects, const TabletopObjectsOptions& o) {
    const double tol = o.support_tolerance;
    for (std::size_t a = 0; a < objects.size(); ++a) {
        SolidObject& obj = objects[a];
        obj.support = -1;
        double surface = 0.0;
        if (obj.bottom > tol) {
            for (std::size_t b = 0; b < objects.size(); ++b) {
                const SolidObject& under = objects[b];
                if (b == a || std::abs(under.top - obj.bottom) > tol || under.top >= obj.top) continue;
                // Footprints overlap: the upper one rests on the lower one's top.
                const Eigen::Vector2d lo = obj.lo.cwiseMax(under.lo), hi = obj.hi.cwiseMin(under.hi);
                if ((hi - lo).minCoeff() <= 0.0) continue;
                if (obj.support < 0 || under.top > surface) obj.support = int(b), surface = under.top;
            }
        }
        SolidFit& f = obj.fit;
        if (!f.upright) continue;
        // Down to the surface: the box's vertical axis or the cylinder's axis, kept at the top.
        const Eigen::Vector3d axis = f.rotation.col(2);
        const double half = 0.5 * f.size.z();
        const Eigen::Vector3d top_point = f.center + half * axis;
        const double length = std::max(f.size.z(), (top_point.z() - surface) / std::max(1e-6, axis.z()));
        f.size.z() = length;
        f.center = top_point - 0.5 * length * axis;
    }
}

/// The points no solid took (creases, small pieces) given to the object next
/// to them on the surface graph, breadth first up to `rings` steps.
inline void claim_leftovers(const SurfaceGraph& g, const std::vector<std::int32_t>& seg_label, std::vector<SolidObject>& objects,
                            int rings) {
    std::vector<std::int32_t> owner(g.points(), -1);
    std::vector<std::int32_t> frontier;
    for (std::size_t k = 0; k < objects.size(); ++k)
        for (const std::int32_t i : objects[k].members) {
            owner[std::size_t(i)] = std::int32_t(k);
            frontier.push_back(i);
        }
    for (int ring = 0; ring < rings && !frontier.empty(); ++ring) {
        std::vector<std::int32_t> next;
        for (const std::int32_t i : frontier)
            g.for_each_neighbour(std::size_t(i), [&](std::size_t j) {
                if (owner[j] != -1 || seg_label[j] != -1) return;  // a piece of a rejected solid stays out
                owner[j] = owner[std::size_t(i)];
                next.push_back(std::int32_t(j));
            });
        for (const std::int32_t j : next) objects[std::size_t(owner[std::size_t(j)])].members.push_back(j);
        frontier = std::move(next);
    }
}

}  // namespace shapesac::pipelines::tabletop
