// shapesac/sim/ground_truth.hpp — what an estimator should find in a rendered scene.
//
// Everything is in the sensor frame (camera: x right, y down, z forward;
// LiDAR: x forward, z up), since that is the frame an estimator works in.
// Planes are n . p + d = 0 with |n| = 1 and n pointing towards the sensor
// (d >= 0 is the sensor's distance to the plane). Note that paper 002's ground
// normal points the other way (down, Eq. 1 p_q = r_s n); the inclination metric
// in shapesac/eval is sign-agnostic.
#pragma once

#include <shapesac/sim/primitive.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::sim {

struct PlaneTruth {
    std::int32_t id = kNoLabel;
    ObjectClass object_class = ObjectClass::Other;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double offset = 0.0;
    bool bounded = false;
    std::size_t visible_points = 0;

    double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// A cup (cylinder) or box (or any other bounded primitive) in the sensor frame.
struct ObjectTruth {
    std::int32_t id = kNoLabel;
    ObjectClass object_class = ObjectClass::Other;
    Shape shape = Shape::Box;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // geometric centre
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // sensor_from_local; column 2 = cylinder axis
    Eigen::Vector3d size = Eigen::Vector3d::Zero();    // box: full extents; cylinder: (2r, 2r, height)
    double radius = 0.0;                               // cylinders
    double height = 0.0;                               // extent along the local z axis
    std::size_t visible_points = 0;
};

/// Per label id: what the pixels with that label are.
struct LabelTruth {
    std::int32_t id = kNoLabel;
    ObjectClass object_class = ObjectClass::Other;
    Shape shape = Shape::Plane;
};

struct GroundTruth {
    std::string kind;         // "tabletop", "tabletop_tof", "lidar"
    std::string sensor;       // "kinect_v1", "sr3000", "hesai_xt32"
    std::string environment;  // tabletop: "near_wall" / "free_standing"; lidar: "A_hallway" ... "H_tunnel"
    std::uint64_t seed = 0;
    std::uint64_t index = 0;  // scene (frame) index in the dataset
    int width = 0, height = 0;
    std::optional<Eigen::Vector4d> intrinsics;  // cameras: fx, fy, cx, cy (pixels); depth PNG in millimetres
    Eigen::Isometry3d world_from_sensor = Eigen::Isometry3d::Identity();  // world: z up, floor z = 0
    Eigen::Vector3d gravity = -Eigen::Vector3d::UnitZ();                   // unit gravity in the sensor frame
    std::vector<LabelTruth> labels;
    std::vector<PlaneTruth> planes;  // every planar surface: plane primitives and the table top

    // Tabletop scenes (papers 000, 003).
    std::optional<PlaneTruth> table_plane;
    Eigen::Vector3d table_centre = Eigen::Vector3d::Zero();  // centre of the table top surface
    Eigen::Vector2d table_size = Eigen::Vector2d::Zero();     // length x width of the top
    std::vector<ObjectTruth> objects;                          // cups and boxes on the table

    // LiDAR scenes (paper 002).
    std::optional<Eigen::Vector3d> ground_normal;  // unit, sensor frame, pointing up (away from the ground)
    std::optional<PlaneTruth> ground_plane;        // the tangent plane at the sphere's contact point
    double angular_speed = 0.0;                    // rad/s of the rolling sphere
    std::uint64_t frame = 0;                       // frame index in its sequence

    const LabelTruth* label(std::int32_t id) const {
        for (const auto& l : labels)
            if (l.id == id) return &l;
        return nullptr;
    }
};

/// The plane truth of a planar primitive (or of a box's top face) in the sensor frame.
inline PlaneTruth plane_in_sensor(const Eigen::Vector3d& world_normal, const Eigen::Vector3d& world_point,
                                  const Eigen::Isometry3d& world_from_sensor) {
    const Eigen::Isometry3d sensor_from_world = world_from_sensor.inverse(Eigen::Isometry);
    PlaneTruth t;
    t.normal = (sensor_from_world.linear() * world_normal).normalized();
    t.offset = -t.normal.dot(sensor_from_world * world_point);
    if (t.offset < 0) {  // point the normal towards the sensor
        t.normal = -t.normal;
        t.offset = -t.offset;
    }
    return t;
}

/// Fills the generic parts every scene shares: labels, planes of plane
/// primitives, visible point counts (from `point_labels`, may be empty).
template <class SceneT>
inline void fill_common_truth(const SceneT& scene, const Eigen::Isometry3d& world_from_sensor,
                              const std::vector<std::int32_t>& point_labels, GroundTruth& gt) {
    gt.world_from_sensor = world_from_sensor;
    gt.gravity = world_from_sensor.linear().transpose() * -Eigen::Vector3d::UnitZ();
    std::vector<std::size_t> counts(scene.size(), 0);
    for (std::int32_t l : point_labels)
        if (l >= 0 && std::size_t(l) < counts.size()) ++counts[std::size_t(l)];
    gt.labels.clear();
    gt.planes.clear();
    for (const Primitive& p : scene.primitives()) {
        gt.labels.push_back({p.id, p.object_class, p.shape});
        if (p.shape == Shape::Plane) {
            PlaneTruth t = plane_in_sensor(p.axis(), p.centre(), world_from_sensor);
            t.id = p.id;
            t.object_class = p.object_class;
            t.bounded = p.bounded();
            t.visible_points = counts[std::size_t(p.id)];
            gt.planes.push_back(t);
        }
    }
}

}  // namespace shapesac::sim
