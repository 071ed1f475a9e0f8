// shapesac/sim/shape_scene.hpp — random scenes of every primitive for the
// whole-scene shape detector (pipelines/scene_shapes.hpp): a room (floor,
// walls, balls, standing and lying pipes, traffic cones and boxes on the
// floor) and a tabletop (a table with balls, cans, cones and boxes), seen by a
// depth camera; and a street (the ground, a facade, lamp posts and sign poles,
// traffic cones, bollards, cabinets and drain pipes) around paper 002's
// rolling-sphere LiDAR. Every surface is an analytic primitive, so the truth of each
// shape is exact (eval/scene_shapes_eval.hpp turns the primitives into shape
// truths and scores a detection against them).
//
// World frame: z up, floor z = 0; the camera stands at the origin's side and
// looks along +y, pitched down. Objects stand apart (a gap of `object_gap`)
// and inside the camera's view. In a street the LiDAR sits at the sphere's
// centre (its radius above the ground) at the origin, the facade runs along x
// on one side, and the objects stand around the sensor on the other.
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/sim/primitive.hpp>
#include <shapesac/sim/scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <optional>
#include <vector>

namespace shapesac::sim {

enum class ShapeSceneKind : std::uint8_t { Room, Tabletop, Street };

struct ShapeSceneParams {
    ShapeSceneKind kind = ShapeSceneKind::Room;
    int objects_min = 3, objects_max = 6;
    /// Room objects: sizes of household and workshop things on a floor.
    double ball_radius_min = 0.08, ball_radius_max = 0.20;    ///< footballs to gym balls
    double pipe_radius_min = 0.04, pipe_radius_max = 0.12;    ///< drain pipes to bins
    double pipe_length_min = 0.35, pipe_length_max = 0.80;
    double cone_half_angle_min = 0.20, cone_half_angle_max = 0.45;  ///< traffic cones: 11 - 26 degrees
    double cone_height_min = 0.30, cone_height_max = 0.75;
    double box_side_min = 0.20, box_side_max = 0.50;
    /// Tabletop objects are scaled by this (cans, tennis balls, small boxes).
    double tabletop_scale = 0.35;
    double object_gap = 0.08;  ///< metres between objects' footprints
    double camera_height_min = 1.0, camera_height_max = 1.4;  ///< a robot's head camera (room)
    double camera_pitch_min_deg = 30.0, camera_pitch_max_deg = 45.0;
    /// Street: poles from sign posts to lamp posts (capped: a post's top is
    /// above every beam of the XT32 near the sensor, so it is rarely seen).
    double pole_radius_min = 0.04, pole_radius_max = 0.15;
    double pole_height_min = 2.0, pole_height_max = 4.0;
    /// Street objects stand this far from the sensor: beyond the shell's
    /// spurious returns (paper 002's r_fil = 0.35 m) and the lowest beam's
    /// ground ring (0.5 m at -16 degrees from 0.145 m), within the range
    /// where a 0.3 m cone still spans 8 of the 32 beams.
    double street_range_min = 1.0, street_range_max = 5.0;
    double facade_distance_min = 3.0, facade_distance_max = 6.0;
    /// The building whose facade it is: a block of this length along the
    /// street and height (a house to a five-storey block), 10 m deep.
    double building_length_min = 10.0, building_length_max = 30.0;
    double building_height_min = 6.0, building_height_max = 15.0;
    /// The sensor's height: paper 002's shell radius (the LiDAR at its centre).
    double lidar_height = 0.145;
};

struct ShapeScene {
    Scene scene;
    Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
    std::vector<std::int32_t> object_ids;  ///< the objects (not floor, walls or table)
};

namespace detail {

/// Object kinds of a shape scene.
enum class ShapeObject { Ball, StandingPipe, LyingPipe, Cone, Box, Pole };

/// Adds one object of `kind` on the support plane z = `base` at `at`
/// (scale `s` on every size); false when its footprint does not fit.
template <class Fits>
bool add_shape_object(ShapeScene& out, Random& rng, const ShapeSceneParams& p, ShapeObject kind, double base, double s,
                      const Eigen::Vector2d& at, Fits&& fits) {
    constexpr double kHalfPi = 1.5707963267948966;
    const double yaw = rng.uniform(0.0, 4 * kHalfPi);
    switch (kind) {
        case ShapeObject::Ball: {
            const double r = s * rng.uniform(p.ball_radius_min, p.ball_radius_max);
            if (!fits(at, r)) return false;
            out.object_ids.push_back(out.scene.add(Primitive::sphere({at.x(), at.y(), base + r}, r, ObjectClass::Other)));
            return true;
        }
        case ShapeObject::StandingPipe: {
            const double r = s * rng.uniform(p.pipe_radius_min, p.pipe_radius_max), h = s * rng.uniform(p.pipe_length_min, p.pipe_length_max);
            if (!fits(at, r)) return false;
            // Capped (a can, a bin with a lid): the top disc is a plane of its own.
            out.object_ids.push_back(out.scene.add(Primitive::cylinder(yaw_pose({at.x(), at.y(), base + h / 2}, yaw), r, h, ObjectClass::Cup)));
            return true;
        }
        case ShapeObject::LyingPipe: {
            const double r = s * rng.uniform(p.pipe_radius_min, p.pipe_radius_max), len = s * rng.uniform(p.pipe_length_min, p.pipe_length_max);
            if (!fits(at, 0.5 * std::hypot(len, 2 * r))) return false;
            Eigen::Isometry3d pose = yaw_pose({at.x(), at.y(), base + r}, yaw);
            pose.linear() = pose.linear() * Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
            out.object_ids.push_back(out.scene.add(Primitive::cylinder(pose, r, len, ObjectClass::Other, false)));
            return true;
        }
        case ShapeObject::Cone: {
            // A traffic cone: apex up, its tip cut 10 % below the apex, standing on its base.
            const double alpha = rng.uniform(p.cone_half_angle_min, p.cone_half_angle_max), h = s * rng.uniform(p.cone_height_min, p.cone_height_max);
            if (!fits(at, h * std::tan(alpha))) return false;
            out.object_ids.push_back(out.scene.add(
                Primitive::cone({at.x(), at.y(), base + h}, -Eigen::Vector3d::UnitZ(), alpha, 0.1 * h, h, ObjectClass::Other)));
            return true;
        }
        case ShapeObject::Pole: {
            const double r = rng.uniform(p.pole_radius_min, p.pole_radius_max), h = rng.uniform(p.pole_height_min, p.pole_height_max);
            if (!fits(at, r)) return false;
            out.object_ids.push_back(out.scene.add(Primitive::cylinder(yaw_pose({at.x(), at.y(), base + h / 2}, yaw), r, h, ObjectClass::Other)));
            return true;
        }
        case ShapeObject::Box: {
            const Eigen::Vector3d size(s * rng.uniform(p.box_side_min, p.box_side_max), s * rng.uniform(p.box_side_min, p.box_side_max),
                                       s * rng.uniform(p.box_side_min, p.box_side_max));
            if (!fits(at, 0.5 * std::hypot(size.x(), size.y()))) return false;
            out.object_ids.push_back(out.scene.add(Primitive::box(yaw_pose({at.x(), at.y(), base + size.z() / 2}, yaw), size, ObjectClass::Box)));
            return true;
        }
    }
    return false;
}

}  // namespace detail

/// A street around the LiDAR: the ground, a building whose facade runs along
/// x at y = d, and objects at free places between the sensor's near range
/// and the facade (poles twice as often as any other kind: a street's
/// commonest upright).
inline ShapeScene make_street_scene(Random& rng, const ShapeSceneParams& params) {
    ShapeScene out;
    out.scene.add(Primitive::plane(Eigen::Vector3d::UnitZ(), 0.0, ObjectClass::Floor));
    const double facade = rng.uniform(params.facade_distance_min, params.facade_distance_max);
    const Eigen::Vector3d building(rng.uniform(params.building_length_min, params.building_length_max), 10.0,
                                   rng.uniform(params.building_height_min, params.building_height_max));
    const double along = rng.uniform(-0.3, 0.3) * building.x();  // the sensor somewhere along its middle
    out.scene.add(Primitive::box(detail::yaw_pose({along, facade + building.y() / 2, building.z() / 2}, 0.0), building, ObjectClass::Wall));
    Eigen::Isometry3d sensor = Eigen::Isometry3d::Identity();
    sensor.translation() = Eigen::Vector3d(0, 0, params.lidar_height);
    sensor.linear() = Eigen::AngleAxisd(rng.uniform(0.0, 2 * 3.14159265358979323846), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.world_from_camera = sensor;
    std::vector<std::pair<Eigen::Vector2d, double>> placed;
    const auto fits = [&](const Eigen::Vector2d& at, double r) {
        if (at.y() + r > facade - params.object_gap) return false;  // in front of the facade
        for (const auto& [c, rc] : placed)
            if ((c - at).norm() < r + rc + params.object_gap) return false;
        placed.emplace_back(at, r);
        return true;
    };
    constexpr detail::ShapeObject kinds[] = {detail::ShapeObject::Pole, detail::ShapeObject::Pole,      detail::ShapeObject::Cone,
                                             detail::ShapeObject::Ball, detail::ShapeObject::LyingPipe, detail::ShapeObject::Box};
    const int n = detail::uniform_int(rng, params.objects_min, params.objects_max);
    for (int k = 0, tries = 0; k < n && tries < 50 * n; ++tries) {
        const auto kind = kinds[rng.uniform_index(6)];
        const double range = rng.uniform(params.street_range_min, params.street_range_max);
        const double azimuth = rng.uniform(0.0, 2 * 3.14159265358979323846);
        const Eigen::Vector2d at(range * std::cos(azimuth), range * std::sin(azimuth));
        if (detail::add_shape_object(out, rng, params, kind, 0.0, 1.0, at, fits)) ++k;
    }
    return out;
}

/// A random scene of `params.kind`.
inline ShapeScene make_shape_scene(Random& rng, const ShapeSceneParams& params = {}) {
    if (params.kind == ShapeSceneKind::Street) return make_street_scene(rng, params);
    ShapeScene out;
    const bool room = params.kind == ShapeSceneKind::Room;
    out.scene.add(Primitive::plane(Eigen::Vector3d::UnitZ(), 0.0, ObjectClass::Floor));
    // The camera: looking along +y, pitched down, at a robot head's height
    // (room) or 0.5 - 0.8 m above the table (tabletop, as paper 000).
    double base = 0.0, scale = 1.0;
    Eigen::Vector2d centre(0.0, 0.0), half(0.0, 0.0);
    double eye_z = rng.uniform(params.camera_height_min, params.camera_height_max);
    const double pitch = rng.uniform(params.camera_pitch_min_deg, params.camera_pitch_max_deg) * 3.14159265358979323846 / 180.0;
    if (room) {
        out.scene.add(Primitive::plane(Eigen::Vector3d(0, -1, 0), 4.0, ObjectClass::Wall));  // y = 4
        if (rng.uniform01() < 0.5) out.scene.add(Primitive::plane(Eigen::Vector3d(1, 0, 0), 1.8, ObjectClass::Wall));  // x = -1.8
        // The floor seen between about 1.3 and 3 m ahead.
        centre = {0.0, eye_z / std::tan(pitch) + 0.2};
        half = {0.8, 0.6};
    } else {
        base = rng.uniform(0.70, 0.80);
        const Eigen::Vector2d size(rng.uniform(0.9, 1.4), rng.uniform(0.7, 0.9));
        eye_z = base + rng.uniform(0.5, 0.8);
        const double ahead = (eye_z - base) / std::tan(pitch);
        const Eigen::Vector3d top_centre(0.0, ahead, base);
        out.scene.add(Primitive::box(detail::yaw_pose(top_centre - Eigen::Vector3d(0, 0, 0.015), 0.0), {size.x(), size.y(), 0.03}, ObjectClass::Table));
        centre = top_centre.head<2>();
        half = 0.5 * size - Eigen::Vector2d::Constant(0.08);
        scale = params.tabletop_scale;
    }
    out.world_from_camera =
        detail::look_along({0.0, 0.0, eye_z}, Eigen::Vector3d(0.0, std::cos(pitch), -std::sin(pitch)), 0.0);
    // Objects at free places of the support's rectangle.
    std::vector<std::pair<Eigen::Vector2d, double>> placed;
    const auto fits = [&](const Eigen::Vector2d& at, double r) {
        for (const auto& [c, rc] : placed)
            if ((c - at).norm() < r + rc + params.object_gap) return false;
        placed.emplace_back(at, r);
        return true;
    };
    const int n = detail::uniform_int(rng, params.objects_min, params.objects_max);
    for (int k = 0, tries = 0; k < n && tries < 50 * n; ++tries) {
        const auto kind = detail::ShapeObject(rng.uniform_index(5));
        const Eigen::Vector2d at = centre + Eigen::Vector2d(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()));
        if (detail::add_shape_object(out, rng, params, kind, base, scale, at, fits)) ++k;
    }
    return out;
}

}  // namespace shapesac::sim
