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

#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/solid_fit.hpp>
#include <shapesac/pipelines/tabletop/surface_graph.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// One solid accepted as an object, in the table frame.
struct SolidObject {
    SolidFit fit;
    std::vector<std::int32_t> members;  ///< points of the objects' cloud
    double bottom = 0.0, top = 0.0;     ///< z of its lowest and highest points (1 % trimmed)
    Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  ///< its footprint's box on the table
    int support = -1;                   ///< -1: the table; else the index of the object it stands on
};

/// The points of solid `solid` of `seg` in the table frame (rotation `r`,
/// translation `t` from the sensor's), with their normals.
inline SolidPoints solid_points(const PointCloud& cloud, const PointMatrix& normals, const Segmentation& seg,
                                const std::vector<std::size_t>& solid, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                                std::vector<std::int32_t>& members) {
    SolidPoints s;
    s.camera = t;  // the sensor's origin, moved into the table frame
    members.clear();
    for (const std::size_t k : solid) members.insert(members.end(), seg.segments[k].members.begin(), seg.segments[k].members.end());
    const auto n = Eigen::Index(members.size());
    s.q.resize(n, 3);
    s.nq.resize(n, 3);
    s.face.assign(std::size_t(n), -1);
    Eigen::Index row = 0;
    for (const std::size_t k : solid) {
        const SurfaceSegment& piece = seg.segments[k];
        const int face = piece.planar ? int(s.faces.size()) : -1;
        if (piece.planar) s.faces.push_back({r * piece.normal, piece.members.size()});
        else s.curved += piece.members.size();
        for (const std::int32_t i : piece.members) {
            s.q.row(row) = (r * cloud.point(Index(i)).cast<double>() + t).transpose();
            s.nq.row(row) = (r * normals.row(Eigen::Index(i)).transpose().cast<double>()).transpose();
            s.face[std::size_t(row)] = face;
            ++row;
        }
    }
    return s;
}

/// One solid as an object, or nothing and why. `depth`: its mean distance
/// from the sensor (the thresholds grow with the depth noise).
inline std::optional<SolidObject> classify_solid(const SolidPoints& s, double depth, const TabletopObjectsOptions& o, std::uint64_t seed,
                                                 std::string& why) {
    const Eigen::Index n = s.q.rows();
    std::vector<double> z(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) z[std::size_t(i)] = s.q(i, 2);
    const auto [bottom, top] = quantile_pair(z, 0.01, 0.99);
    // Line 3 of Algorithm 2: HeighObject <= ThreHeObject (a solid reaching the crop is taller).
    if (top > o.object_height_max + 0.5 * o.height_slack) {
        why = "taller than T";
        return std::nullopt;
    }
    std::string why_box, why_cylinder;
    auto box = fit_solid_cuboid(s, o.threshold_at(depth, o.box_threshold), o, why_box);
    auto cylinder = fit_solid_cylinder(s, o.threshold_at(depth, o.cup_threshold), o, seed, why_cylinder);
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
    obj.fit = box && (!cylinder || box->cost <= cylinder->cost) ? *box : *cylinder;
    obj.bottom = bottom;
    obj.top = top;
    obj.lo = s.q.leftCols<2>().colwise().minCoeff().transpose();
    obj.hi = s.q.leftCols<2>().colwise().maxCoeff().transpose();
    return obj;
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
