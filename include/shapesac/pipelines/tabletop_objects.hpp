// shapesac/pipelines/tabletop_objects.hpp — boxes and cylinders on a table,
// after paper 003 ("Finding objects using geometrical constraints on depth
// images", Sec. III.B):
//   Step 2  the table plane (pipelines/table_plane.hpp, paper 000);
//   Step 3  the table frame, Eqs. 2-7 (models/table_frame.hpp: x, y on the
//           table, z along its normal toward the camera);
//   Step 4  object points 0 < z < T above the table's outline, table points
//           z < t (tabletop/object_points.hpp);
//   Step 5  Euclidean regions (Algorithm 1), each judged whole by Algorithm 2
//           (tabletop/paper_check.hpp: a cup standing on the table, or a box);
//           the regions it refuses (objects that touch, stack, lie down or
//           hide each other) split into surfaces, grouped into solids by
//           convexity and fitted as cuboids or cylinders in any pose
//           (tabletop/surface_segments.hpp, solid_fit.hpp, solids.hpp); each
//           object must explain its points better than a sphere (a ball is
//           neither, tabletop/sphere_rival.hpp); what each object stands on;
//           what is left standing on the table, neither cuboid nor cylinder,
//           reported apart as unidentified (tabletop/unidentified.hpp).
// Beyond the paper: the object points are limited to the table's convex
// outline (the paper's false boxes on walls and chairs next to the table,
// Sec. IV.B), and the band t and the inlier thresholds grow with the Kinect's
// depth noise.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/models/table_frame.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop/object_points.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/paper_check.hpp>
#include <shapesac/pipelines/tabletop/solids.hpp>
#include <shapesac/pipelines/tabletop/stacked_split.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/pipelines/tabletop/surface_graph.hpp>
#include <shapesac/pipelines/tabletop/surface_segments.hpp>
#include <shapesac/pipelines/tabletop/unidentified.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

/// Paper 003's categories, and a cylinder that is not a cup (lying, wider or taller).
enum class ObjectLabel { Cup, Box, Cylinder };

inline const char* to_string(ObjectLabel label) noexcept {
    switch (label) {
        case ObjectLabel::Cup: return "cup";
        case ObjectLabel::Box: return "box";
        default: return "cylinder";
    }
}

using tabletop::SolidShape;

inline const char* to_string(SolidShape shape) noexcept { return shape == SolidShape::Cylinder ? "cylinder" : "cuboid"; }

struct DetectedObject {
    ObjectLabel label = ObjectLabel::Cup;
    SolidShape shape = SolidShape::Cylinder;
    /// Camera frame, metres: the solid's centre (a cylinder's on its axis,
    /// half way along it; an upright cup's is paper 003's point B raised to
    /// half the cup's height).
    Eigen::Vector3f center = Eigen::Vector3f::Zero();
    float radius = 0.f;  ///< cylinders
    float height = 0.f;  ///< the solid's extent along the table normal
    /// Extents along the columns of `rotation` (cylinders: 2r, 2r, length).
    Eigen::Vector3f size = Eigen::Vector3f::Zero();
    /// Camera from object: the columns are a box's axes (column 2 the table
    /// normal when the box rests flat), or a cylinder's radial directions and
    /// (column 2) its axis.
    Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
    Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();  ///< cylinders: the axis (camera frame, pointing up from the table)
    int support = -1;            ///< what it stands on: -1 the table, else the index of the object below
    /// It stands on another object and reaches past the crop (T + height_slack):
    /// `height` and `size` are those of its part below the crop, a lower bound.
    bool cut_at_crop = false;
    std::vector<Index> indices;  ///< its points, ascending indices into the input cloud
    double inlier_share = 0.0;   ///< share of its points on the cylinder / the box's faces
};

struct TabletopObjectsResult {
    TablePlaneResult table;
    std::vector<DetectedObject> objects;  ///< in the order of their solids (largest first)
    /// Objects on the table that are neither cuboid nor cylinder (a bowl, a
    /// ball, a bag): never cups or boxes, but there (tabletop/unidentified.hpp).
    std::vector<UnidentifiedObject> unidentified;
    std::size_t clusters = 0;             ///< solids examined (surfaces grouped by convexity)
    std::vector<std::string> rejected;    ///< per solid that is neither a cuboid nor a cylinder: why
    std::string message;                  ///< why nothing was found; empty when objects were
    double elapsed_ms = 0.0;
};

namespace tabletop {

/// Normals of the object points, facing the sensor (NaN where unknown):
/// from the image on a depth frame, from the 16 nearest points otherwise.
inline PointMatrix object_normals(const PointCloud& objects) {
    if (objects.is_organized()) return spatial::estimate_normals_organized(objects);
    if (objects.size() < 3) return PointMatrix::Constant(objects.size(), 3, std::numeric_limits<float>::quiet_NaN());
    spatial::KnnNormalOptions o;
    o.k = std::min<Index>(16, objects.size());
    return spatial::estimate_normals(objects, o).normals;
}

/// The object in the sensor's frame; `object_points` maps the objects'
/// cloud to the input cloud.
inline DetectedObject as_detected(const SolidObject& s, const Eigen::Isometry3d& sensor_from_table, const std::vector<Index>& object_points,
                                  const TabletopObjectsOptions& o) {
    DetectedObject d;
    const SolidFit& f = s.fit;
    d.shape = f.shape;
    d.center = (sensor_from_table * f.center).cast<float>();
    d.rotation = (sensor_from_table.linear() * f.rotation).cast<float>();
    d.size = f.size.cast<float>();
    d.axis = d.rotation.col(2);
    d.radius = float(f.radius);
    d.support = s.support;
    d.cut_at_crop = s.cut_at_crop;
    d.inlier_share = f.inlier_share;
    // The vertical extent: the half extents projected on the table normal.
    d.height = float((f.rotation.transpose() * Eigen::Vector3d::UnitZ()).cwiseAbs().dot(f.size));
    if (f.shape == SolidShape::Cylinder) {  // the axis's share of the length, the cross-section's of the diameter
        const double c = std::abs(f.rotation(2, 2)), sine = std::sqrt(std::max(0.0, 1.0 - c * c));
        d.height = float(c * f.size.z() + 2.0 * f.radius * sine);
    }
    if (f.shape == SolidShape::Cuboid) {
        d.label = ObjectLabel::Box;
    } else {
        // Paper 003's cup: an upright cylinder within the cup's radius and height limits.
        const bool cup = f.upright && f.radius >= o.cup_radius_min && f.radius <= o.cup_radius_max && f.size.z() >= o.cup_height_min &&
                         f.size.z() <= o.cup_height_max;
        d.label = cup ? ObjectLabel::Cup : ObjectLabel::Cylinder;
    }
    d.indices.reserve(s.members.size());
    for (const std::int32_t i : s.members) d.indices.push_back(object_points[std::size_t(i)]);
    shapesac::detail::sort_indices(d.indices);
    return d;
}

namespace detail {

/// Algorithm 1's regions of the object points, each judged whole by
/// Algorithm 2 (one cup or one box standing on the table; `r`, `t`: table
/// from sensor): the objects it finds go to `solids`, their regions' points
/// marked in `taken`. Returns how many it found.
inline std::size_t paper_objects(const PointCloud& objects_cloud, const PointMatrix& normals, const Segmentation& seg, const Eigen::Matrix3f& r,
                                 const Eigen::Vector3f& t, const Eigen::Matrix3d& tr, const Eigen::Vector3d& tt, const TabletopObjectsOptions& options,
                                 std::vector<char>& taken, std::vector<SolidObject>& solids) {
    spatial::ClusteringOptions co;
    co.tolerance = options.cluster_tolerance;
    co.min_size = Index(options.min_cluster_points);
    co.search = spatial::ClusterSearch::Automatic;  // the organized fast path on depth frames
    co.pixel_window = options.cluster_pixel_window;
    const auto regions = spatial::euclidean_clusters(objects_cloud, co);
    std::size_t found = 0;
    for (std::size_t c = 0; c < regions.size(); ++c) {
        std::string why;
        auto obj = paper_region_object(objects_cloud, regions[c], r, t, options, options.seed + 7919 * std::uint64_t(c), why);
        if (!obj) continue;
        for (const Index i : regions[c]) taken[std::size_t(i)] = 1;
        obj->points = points_of_members(objects_cloud, normals, seg, obj->members, tr, tt);
        let_cylinder_compete(*obj, options, options.seed + 7919 * std::uint64_t(c) + 3);
        ++found;
        solids.push_back(std::move(*obj));
    }
    return found;
}

/// The solids of the surface split (surfaces grouped by convexity) that no
/// region Algorithm 2 explained holds the most of, each a cuboid or a
/// cylinder in any pose: those go to `solids`, the others to `refused` with
/// why. Returns the solids examined.
inline std::size_t fit_solids(const PointCloud& objects_cloud, const PointMatrix& normals, const Segmentation& seg, const std::vector<char>& taken,
                              const Eigen::Matrix3d& tr, const Eigen::Vector3d& tt, const TabletopObjectsOptions& options,
                              std::vector<SolidObject>& solids, std::vector<RefusedSolid>& refused) {
    std::size_t examined = 0;
    std::vector<std::int32_t> members;
    for (std::size_t k = 0; k < seg.solids.size(); ++k) {
        const SolidPoints s = solid_points(objects_cloud, normals, seg, seg.solids[k], tr, tt, members);
        if (members.size() < options.min_cluster_points) continue;  // ThresSizeRegion: clutter, not an object
        std::size_t in_taken = 0;
        for (const std::int32_t i : members) in_taken += taken[std::size_t(i)];
        if (2 * in_taken > members.size()) continue;  // a region Algorithm 2 explained whole
        ++examined;
        double depth = 0;
        for (const std::int32_t i : members) depth += double(objects_cloud.point(Index(i)).norm());
        depth /= double(members.size());
        std::string why;
        auto obj = classify_solid(s, depth, options, options.seed + 7919 * std::uint64_t(k), why);
        if (!obj) {
            refused.push_back({s, members, std::to_string(members.size()) + " points: " + why});
            continue;
        }
        obj->members = members;
        solids.push_back(std::move(*obj));
    }
    return examined;
}

/// The object points in the table frame, against which an unorganized
/// frame's solids are judged (a depth frame's are judged against its
/// pixels around each solid: empty).
inline Points3d objects_in_table_frame(const PointCloud& cloud, const PointCloud& objects_cloud, const Eigen::Isometry3d& table_from_sensor) {
    Points3d objects_in_table;
    if (!cloud.is_organized()) {
        objects_in_table.resize(Eigen::Index(objects_cloud.size()), 3);
        for (Index i = 0; i < objects_cloud.size(); ++i)
            objects_in_table.row(Eigen::Index(i)) = (table_from_sensor * objects_cloud.point(i).cast<double>()).transpose();
    }
    return objects_in_table;
}

/// What the solids are judged against (see-through points, occluded parts);
/// it refers to `cloud`, `object_points` and `objects_in_table`.
inline SeeThroughFrame see_through_frame(const PointCloud& cloud, const std::vector<Index>& object_points, const Points3d& objects_in_table,
                                         const Eigen::Isometry3d& table_from_sensor, const TabletopObjectsOptions& options) {
    SeeThroughFrame frame_view;
    frame_view.cloud = &cloud;
    frame_view.object_points = &object_points;
    frame_view.objects = &objects_in_table;
    frame_view.table_from_sensor = table_from_sensor;
    // Mixed pixels float up to a centimetre off a depth edge (more on the far table).
    frame_view.margin = std::max(0.01, options.threshold_at(1.0, options.box_threshold));
    return frame_view;
}

}  // namespace detail

}  // namespace tabletop

/// Paper 003, Steps 2-5.
inline TabletopObjectsResult detect_tabletop_objects(const PointCloud& cloud, const TabletopObjectsOptions& options = {}) {
    options.validate();
    Stopwatch clock;
    TabletopObjectsResult out;
    const auto finish = [&](std::string message) {
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return std::move(out);
    };
    // Step 2: the table plane.
    out.table = detect_table_plane(cloud, options.table);
    if (!out.table.found()) return finish("no table plane: " + out.table.message);

    // Step 3: the table frame (Eqs. 2-7), z toward the camera, origin under the table's centroid.
    const Plane<double> plane = out.table.plane->cast<double>();
    const TableFrame frame = TableFrame::from_plane(plane, plane.normal(), out.table.centroid.cast<double>());
    const Eigen::Isometry3d& table_from_sensor = frame.table_from_sensor();
    const Eigen::Isometry3d sensor_from_table = frame.sensor_from_table();
    const Eigen::Matrix3f r = table_from_sensor.linear().cast<float>();
    const Eigen::Vector3f t = table_from_sensor.translation().cast<float>();

    // The table's outline in the table frame: its inliers' convex hull (on a
    // depth frame, of the inliers on the kept pixels: the extent is the same
    // within a block, for 1/stride^2 of the work).
    const std::vector<Index>& outline_points = out.table.sampled_inliers.empty() ? out.table.inliers : out.table.sampled_inliers;
    const tabletop::ConvexRegion on_table(tabletop::table_outline(cloud, outline_points, r, t), options.outline_margin);

    // Step 4: object points t < z < T above the outline.
    const tabletop::PickedPoints picked = tabletop::pick_object_points(cloud, r, t, on_table, options);
    const std::vector<Index>& object_points = picked.index;
    if (object_points.size() < options.min_cluster_points)
        return finish("no objects: " + std::to_string(object_points.size()) + " points above the table");

    // Step 5: the object points split into surfaces, grouped into solids,
    // each solid a cuboid or a cylinder (Algorithm 2, any pose).
    const PointCloud objects_cloud = tabletop::picked_cloud(cloud, picked);
    const PointMatrix normals = tabletop::object_normals(objects_cloud);
    const tabletop::SurfaceGraph graph = tabletop::surface_graph(objects_cloud, options.surface_graph);
    const tabletop::Segmentation seg = tabletop::segment_surfaces(objects_cloud, normals, graph, options.segmentation);
    const Eigen::Matrix3d tr = table_from_sensor.linear();
    const Eigen::Vector3d tt = table_from_sensor.translation();
    // Algorithm 1's regions, each first judged whole by Algorithm 2 (one cup
    // or one box standing on the table); the regions it refuses are left to
    // the solids.
    std::vector<tabletop::SolidObject> solids;
    std::vector<char> taken(std::size_t(objects_cloud.size()), 0);
    out.clusters += tabletop::detail::paper_objects(objects_cloud, normals, seg, r, t, tr, tt, options, taken, solids);
    std::vector<tabletop::RefusedSolid> refused;
    out.clusters += tabletop::detail::fit_solids(objects_cloud, normals, seg, taken, tr, tt, options, solids, refused);
    // Solids no visible point contradicts, the parts of one occluded object joined.
    const Points3d objects_in_table = tabletop::detail::objects_in_table_frame(cloud, objects_cloud, table_from_sensor);
    const tabletop::SeeThroughFrame frame_view = tabletop::detail::see_through_frame(cloud, object_points, objects_in_table, table_from_sensor, options);
    tabletop::drop_see_through(solids, frame_view, refused);
    tabletop::join_refused(refused, solids, frame_view, options, options.seed + 15485863);
    tabletop::split_stacked(refused, solids, frame_view, options, options.seed + 32452843);
    tabletop::loads_past_crop(refused, solids, frame_view, options, options.seed + 67867967);
    tabletop::split_stacked_boxes(solids, frame_view, options, options.seed + 49979687);
    for (const tabletop::RefusedSolid& f : refused) out.rejected.push_back(f.why);
    tabletop::merge_parts(solids, frame_view, options, options.seed + 104729);
    tabletop::assign_support(solids, options);
    tabletop::claim_leftovers(graph, seg.label, solids, 2 * options.segmentation.absorb_rings);
    for (const tabletop::SolidObject& s : solids) out.objects.push_back(tabletop::as_detected(s, sensor_from_table, object_points, options));
    out.unidentified = tabletop::unidentified_objects(objects_cloud, refused, solids, tr, tt, sensor_from_table, object_points, options);
    if (out.objects.empty())
        return finish("no cup, box or cylinder among " + std::to_string(out.clusters) + " solids" +
                      (out.rejected.empty() ? std::string() : " (last: " + out.rejected.back() + ")"));
    return finish("");
}

}  // namespace shapesac::pipelines
