// shapesac/pipelines/tabletop/paper_check.hpp — paper 003's Algorithm 2 on a
// whole Euclidean region (Algorithm 1's output): is the region one cup
// standing on the table (tabletop/cup_check.hpp) or one box standing on it
// (tabletop/box_check.hpp)?
//
// Where a region is one object standing alone, the paper's test on all its
// points is the surest: it knows the object stands on z = 0, so a far cup
// whose wall the depth noise leaves with blurred normals is still a circle
// on the table. The solids (solids.hpp) take the regions it refuses: objects
// that touch, stack, lie down or hide each other.
#pragma once

#include <shapesac/pipelines/tabletop/box_check.hpp>
#include <shapesac/pipelines/tabletop/cup_check.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>
#include <shapesac/pipelines/tabletop/sphere_rival.hpp>
#include <shapesac/pipelines/tabletop/solids.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

/// The region (points of the objects' cloud `cloud`, sensor frame) as one
/// cup or box standing on the table (`r`, `t`: the table frame from the
/// sensor's), or nothing (and `why`).
inline std::optional<SolidObject> paper_region_object(const PointCloud& cloud, const std::vector<Index>& region, const Eigen::Matrix3f& r,
                                                      const Eigen::Vector3f& t, const TabletopObjectsOptions& o, std::uint64_t seed,
                                                      std::string& why) {
    PointMatrix q(Eigen::Index(region.size()), 3);
    double depth = 0;
    for (std::size_t k = 0; k < region.size(); ++k) {
        const Eigen::Vector3f p = cloud.point(region[k]);
        q.row(Eigen::Index(k)) = (r * p + t).transpose();
        depth += double(p.z());
    }
    depth /= double(region.size());
    std::vector<double> zs(region.size());
    for (std::size_t k = 0; k < region.size(); ++k) zs[k] = double(q(Eigen::Index(k), 2));
    const double height = upper_quantile(zs, 0.99);
    // Line 3: HeighObject <= ThreHeObject (a region reaching the crop is taller).
    if (height > o.object_height_max + 0.5 * o.height_slack) {
        why = "region taller than T";
        return std::nullopt;
    }
    // The footprint's diameter bounds what the region can be before any fit.
    const Eigen::Vector2f lo = q.leftCols<2>().colwise().minCoeff(), hi = q.leftCols<2>().colwise().maxCoeff();
    const double span = double((hi - lo).norm());
    const double cup_thr = o.threshold_at(depth, o.cup_threshold);
    const double box_thr = o.threshold_at(depth, o.box_threshold);
    const Eigen::Vector3d camera = t.cast<double>();
    std::string why_cup = "footprint too wide", why_box = "footprint too wide";
    std::optional<CupFit> cup;
    std::optional<BoxFit> box;
    if (span <= 2 * (o.cup_radius_max + cup_thr) * std::sqrt(2.0)) cup = check_cup(q, height, cup_thr, o, seed, why_cup);
    if (span <= std::hypot(o.box_width_max, o.box_length_max) + 2 * box_thr) box = check_box(q, height, box_thr, camera, o, seed + 1, why_box);
    // A region both models explain (a small flat box, a wide cup) takes the
    // one with the lower cost: the paper's cup-first order labels every such
    // box a cup (Sec. IV.B: "the size of small boxes and cups is similar").
    SolidObject obj;
    SolidFit& f = obj.fit;
    f.upright = true;
    if (cup && (!box || cup->cost <= box->cost)) {
        f.shape = SolidShape::Cylinder;
        f.radius = cup->circle.radius();
        f.center = Eigen::Vector3d(cup->circle.center().x(), cup->circle.center().y(), 0.5 * cup->height);
        f.rotation = Eigen::Matrix3d::Identity();
        f.size = Eigen::Vector3d(2 * f.radius, 2 * f.radius, cup->height);
        f.inlier_share = cup->inlier_share;
        f.cost = cup->cost;
    } else if (box) {
        f.shape = SolidShape::Cuboid;
        f.center = box->center;
        f.rotation = box->rotation;
        f.size = box->size;
        f.faces = box->faces;
        f.inlier_share = box->inlier_share;
        f.cost = box->cost;
    } else {
        why = "not a cup: " + why_cup + "; not a box: " + why_box;
        return std::nullopt;
    }
    // A ball's circle on the table passes the cup's tests, its rounded top a
    // one-faced box's (sphere_rival.hpp).
    const double thr = f.shape == SolidShape::Cylinder ? cup_thr : box_thr;
    if (sphere_explains_better(q, thr, f.cost, o, seed + 2, why)) return std::nullopt;
    obj.bottom = 0.0;
    obj.top = height;
    obj.lo = lo.cast<double>();
    obj.hi = hi.cast<double>();
    obj.paper = true;
    obj.members.assign(region.begin(), region.end());
    return obj;
}

/// Algorithm 2's box is made of planes, and a can lying on its side passes
/// it: its top is a strip within the inlier distance of a plane, its flanks
/// two more. A cylinder in any pose (fit_rival_cylinder) competes with every
/// box the paper's test finds, on the region's points, and the lower cost is
/// the object, as between a cup and a box above; the cylinder is then judged
/// like any solid (the see-through test). A far can's wall can come out of
/// the split with no curved piece at all (its smoothed normals make it flat
/// strips), so the competition does not wait for one.
inline void let_cylinder_compete(SolidObject& obj, const TabletopObjectsOptions& o, std::uint64_t seed) {
    if (obj.fit.shape != SolidShape::Cuboid) return;
    std::string why;
    const double threshold = o.threshold_at(mean_depth(obj.points), o.cup_threshold);
    const auto cylinder = fit_rival_cylinder(obj.points, threshold, obj.fit.cost, o, seed, why);
    if (!cylinder || cylinder->cost >= obj.fit.cost || cylinder->size.z() > o.object_edge_max) return;
    obj.fit = *cylinder;
    obj.paper = false;
}

}  // namespace shapesac::pipelines::tabletop
