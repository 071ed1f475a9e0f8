// shapesac/sim/tabletop_scene.hpp — random kitchen-table scenes like papers 000 and 003.
//
// Paper 000 (MICA set, Sec. 4): a Kinect 0.5 - 0.8 m above a table about
// 0.8 m high, looking down at the table, which stands in the middle of the room
// or near a wall, sometimes with chairs next to it. Paper 003 (Sec. IV.A): the
// Kinect on a person's torso about 0.6 m above the table; cups of height 5 - 10
// cm and radius 3 - 5 cm, boxes of at least 10 x 10 cm (at most 20 cm wide,
// 30 cm high), 5 - 10 cm apart. The camera's pitch below the horizontal is
// drawn in [20, 50] deg (paper 000's alpha = 60 deg from the vertical is 30 deg
// below the horizontal).
//
// World frame: z up, floor z = 0, the first wall is x = 0 (room at x > 0),
// the optional second wall y = 0 (room at y > 0).
#pragma once

#include <shapesac/core/random.hpp>
#include <shapesac/sim/ground_truth.hpp>
#include <shapesac/sim/scene.hpp>

#include <optional>
#include <vector>

namespace shapesac::sim {

struct TabletopParams {
    double table_height_min = 0.70, table_height_max = 0.80;
    double table_length_min = 0.80, table_length_max = 1.60;
    double table_width_min = 0.60, table_width_max = 1.00;
    double table_thickness = 0.03;
    double near_wall_probability = 0.5;
    double second_wall_probability = 0.5;
    int chairs_min = 0, chairs_max = 2;
    int cups_min = 1, cups_max = 3;
    int boxes_min = 0, boxes_max = 2;
    double cup_radius_min = 0.03, cup_radius_max = 0.05;  // paper 003
    double cup_height_min = 0.05, cup_height_max = 0.10;
    double box_side_min = 0.10, box_side_max = 0.20;
    double box_height_min = 0.05, box_height_max = 0.30;
    double object_gap = 0.05;  // paper 003: objects 5 - 10 cm apart (0: objects may touch)
    // Harder scenes than paper 003's (all 0 by default: the default datasets draw nothing more).
    int lying_cylinders_min = 0, lying_cylinders_max = 0;  ///< cans and tins on their side (class cup: a cylinder)
    double lying_length_min = 0.08, lying_length_max = 0.20;
    int stacked_boxes_max = 0;  ///< boxes standing on the boxes placed (at most one each)
    int distractors_min = 0, distractors_max = 0;  ///< balls and irregular blobs (class other): neither cup nor box
    double distractor_radius_min = 0.03, distractor_radius_max = 0.08;
    double camera_above_table_min = 0.4, camera_above_table_max = 0.9;  // a robot head or arm camera (paper 000: 0.5 - 0.8 m)
    double camera_pitch_min_deg = 20.0, camera_pitch_max_deg = 50.0;
    double camera_roll_max_deg = 3.0;

    void validate() const {
        auto range = [](double lo, double hi, const char* name) {
            if (!(std::isfinite(lo) && std::isfinite(hi) && lo > 0 && lo <= hi))
                shapesac::detail::throw_invalid(std::string(name) + " range must be finite with 0 < min <= max (got [" +
                                                std::to_string(lo) + ", " + std::to_string(hi) + "])");
        };
        range(table_height_min, table_height_max, "table_height");
        range(table_length_min, table_length_max, "table_length");
        range(table_width_min, table_width_max, "table_width");
        range(cup_radius_min, cup_radius_max, "cup_radius");
        range(cup_height_min, cup_height_max, "cup_height");
        range(box_side_min, box_side_max, "box_side");
        range(box_height_min, box_height_max, "box_height");
        range(camera_above_table_min, camera_above_table_max, "camera_above_table");
        range(camera_pitch_min_deg, camera_pitch_max_deg, "camera_pitch_deg");
        shapesac::detail::require(camera_pitch_max_deg < 90, "camera_pitch_max_deg", "< 90", camera_pitch_max_deg);
        shapesac::detail::require(table_thickness > 0 && table_thickness < table_height_min, "table_thickness",
                                  "in (0, table_height_min)", table_thickness);
        shapesac::detail::require(chairs_min >= 0 && chairs_min <= chairs_max && chairs_max <= 8, "chairs", "0 <= min <= max <= 8",
                                  chairs_max);
        shapesac::detail::require(cups_min >= 0 && cups_min <= cups_max && cups_max <= 32, "cups", "0 <= min <= max <= 32", cups_max);
        shapesac::detail::require(boxes_min >= 0 && boxes_min <= boxes_max && boxes_max <= 32, "boxes", "0 <= min <= max <= 32",
                                  boxes_max);
        shapesac::detail::require(object_gap >= 0, "object_gap", ">= 0", object_gap);
        shapesac::detail::require(lying_cylinders_min >= 0 && lying_cylinders_min <= lying_cylinders_max && lying_cylinders_max <= 16,
                                  "lying_cylinders", "0 <= min <= max <= 16", lying_cylinders_max);
        range(lying_length_min, lying_length_max, "lying_length");
        shapesac::detail::require(stacked_boxes_max >= 0 && stacked_boxes_max <= 16, "stacked_boxes_max", "in [0, 16]", stacked_boxes_max);
        shapesac::detail::require(distractors_min >= 0 && distractors_min <= distractors_max && distractors_max <= 16, "distractors",
                                  "0 <= min <= max <= 16", distractors_max);
        range(distractor_radius_min, distractor_radius_max, "distractor_radius");
        shapesac::detail::require(camera_roll_max_deg >= 0 && camera_roll_max_deg < 45, "camera_roll_max_deg", "in [0, 45)",
                                  camera_roll_max_deg);
        shapesac::detail::require(near_wall_probability >= 0 && near_wall_probability <= 1, "near_wall_probability", "in [0, 1]",
                                  near_wall_probability);
        shapesac::detail::require(second_wall_probability >= 0 && second_wall_probability <= 1, "second_wall_probability",
                                  "in [0, 1]", second_wall_probability);
    }
};

struct TabletopScene {
    Scene scene;
    Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
    std::int32_t floor_id = kNoLabel;
    std::int32_t table_id = kNoLabel;  // the table top (a box); its top face is the table plane
    std::vector<std::int32_t> wall_ids, table_leg_ids, chair_ids, object_ids;
    bool near_wall = false;
    double table_height = 0.0;                             // of the top surface above the floor
    Eigen::Vector2d table_size = Eigen::Vector2d::Zero();  // length x width
    Eigen::Vector3d table_centre_world = Eigen::Vector3d::Zero();  // centre of the top surface

    /// Ground truth in the camera frame; `point_labels` (of a rendered frame) fills the visible point counts.
    GroundTruth ground_truth(const std::vector<std::int32_t>& point_labels = {}) const {
        GroundTruth gt;
        gt.kind = "tabletop";
        gt.environment = near_wall ? "near_wall" : "free_standing";
        fill_common_truth(scene, world_from_camera, point_labels, gt);
        std::vector<std::size_t> counts(scene.size(), 0);
        for (std::int32_t l : point_labels)
            if (l >= 0 && std::size_t(l) < counts.size()) ++counts[std::size_t(l)];
        PlaneTruth top = plane_in_sensor(Eigen::Vector3d::UnitZ(), table_centre_world, world_from_camera);
        top.id = table_id;
        top.object_class = ObjectClass::Table;
        top.bounded = true;
        top.visible_points = counts[std::size_t(table_id)];
        gt.planes.push_back(top);
        gt.table_plane = top;
        const Eigen::Isometry3d camera_from_world = world_from_camera.inverse(Eigen::Isometry);
        gt.table_centre = camera_from_world * table_centre_world;
        gt.table_size = table_size;
        for (std::int32_t id : object_ids) {
            const Primitive& p = scene.at(id);
            ObjectTruth o;
            o.id = id;
            o.object_class = p.object_class;
            o.shape = p.shape;
            o.centre = camera_from_world * p.centre();
            o.rotation = camera_from_world.linear() * p.pose.linear();
            o.size = 2 * p.half_extents;
            o.radius = p.shape == Shape::Cylinder ? p.radius() : 0.0;
            o.height = p.height();
            o.visible_points = counts[std::size_t(id)];
            gt.objects.push_back(o);
        }
        return gt;
    }
};

namespace detail {

inline Eigen::Isometry3d yaw_pose(const Eigen::Vector3d& t, double yaw) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.translation() = t;
    return p;
}

/// Camera frame (x right, y down, z forward) looking along `forward`, world z up, rolled by `roll`.
inline Eigen::Isometry3d look_along(const Eigen::Vector3d& eye, const Eigen::Vector3d& forward, double roll) {
    const Eigen::Vector3d z = forward.normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear().col(0) = x;
    p.linear().col(1) = y;
    p.linear().col(2) = z;
    p.linear() = p.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.translation() = eye;
    return p;
}

/// Is the 2-D point inside the table footprint (centre c, yaw, half sizes) grown by margin?
inline bool in_footprint(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double yaw, const Eigen::Vector2d& half, double margin) {
    const Eigen::Vector2d d = Eigen::Rotation2Dd(-yaw) * (p - c);
    return std::abs(d.x()) <= half.x() + margin && std::abs(d.y()) <= half.y() + margin;
}

inline int uniform_int(Random& rng, int lo, int hi) { return lo + int(rng.uniform_index(std::uint32_t(hi - lo + 1))); }

}  // namespace detail
namespace detail {

struct PlacedBox {
    Eigen::Vector2d centre;
    double yaw;
    Eigen::Vector3d size;
};

}  // namespace detail

/// The harder objects of TabletopParams on a table top at `height`: lying
/// cylinders, boxes standing on the boxes placed, balls and blobs (several
/// overlapping spheres resting on the table). `place(r)` finds a free
/// footprint of radius r. Nothing is drawn from `rng` when all are off.
template <class Place>
void add_harder_objects(TabletopScene& s, Random& rng, const TabletopParams& prm, double height,
                        const std::vector<detail::PlacedBox>& boxes, Place& place) {
    constexpr double kHalfPi = 1.5707963267948966;
    const int lying = prm.lying_cylinders_max > 0 ? detail::uniform_int(rng, prm.lying_cylinders_min, prm.lying_cylinders_max) : 0;
    for (int k = 0; k < lying; ++k) {
        const double r = rng.uniform(prm.cup_radius_min, prm.cup_radius_max);
        const double len = rng.uniform(prm.lying_length_min, prm.lying_length_max);
        const double yaw = rng.uniform(0.0, 2 * kHalfPi);
        if (auto p = place(0.5 * std::hypot(len, 2 * r))) {
            Eigen::Isometry3d pose = detail::yaw_pose({p->x(), p->y(), height + r}, yaw);
            pose.linear() = pose.linear() * Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitX()).toRotationMatrix();  // axis horizontal
            s.object_ids.push_back(s.scene.add(Primitive::cylinder(pose, r, len, ObjectClass::Cup)));
        }
    }
    const int stacked = prm.stacked_boxes_max > 0 ? std::min<int>(prm.stacked_boxes_max, int(boxes.size())) : 0;
    for (int k = 0; k < stacked; ++k) {
        const detail::PlacedBox& base = boxes[std::size_t(k)];
        const double side = std::min(base.size.x(), base.size.y());
        const double sx = rng.uniform(0.5, 0.9) * side;  // one draw a statement: the same scene from every compiler
        const double sy = rng.uniform(0.5, 0.9) * side;
        const double sz = rng.uniform(prm.box_height_min, std::max(prm.box_height_min, 0.3 - base.size.z()));
        const Eigen::Vector3d size(sx, sy, sz);
        const double yaw = base.yaw + rng.uniform(-0.4, 0.4);
        const double top = height + base.size.z();
        s.object_ids.push_back(
            s.scene.add(Primitive::box(detail::yaw_pose({base.centre.x(), base.centre.y(), top + size.z() / 2}, yaw), size, ObjectClass::Box)));
    }
    const int distractors = prm.distractors_max > 0 ? detail::uniform_int(rng, prm.distractors_min, prm.distractors_max) : 0;
    for (int k = 0; k < distractors; ++k) {
        const double r = rng.uniform(prm.distractor_radius_min, prm.distractor_radius_max);
        const bool blob = rng.uniform(0.0, 1.0) < 0.5;
        const auto p = place(blob ? 1.8 * r : r);
        if (!p) continue;
        if (!blob) {  // a ball resting on the table
            s.object_ids.push_back(s.scene.add(Primitive::sphere({p->x(), p->y(), height + r}, r, ObjectClass::Other)));
            continue;
        }
        // An irregular blob (a bag, a crumpled cloth): three overlapping lobes resting on the table.
        for (int lobe = 0; lobe < 3; ++lobe) {
            const double rl = rng.uniform(0.5, 0.9) * r;
            const double ox = rng.uniform(-0.8, 0.8) * r;
            const double oy = rng.uniform(-0.8, 0.8) * r;
            const Eigen::Vector2d off(ox, oy);
            s.object_ids.push_back(s.scene.add(Primitive::sphere({p->x() + off.x(), p->y() + off.y(), height + rl}, rl, ObjectClass::Other)));
        }
    }
}


namespace detail {

/// The table's frame on the floor: centre, half sizes, yaw (and its 2-D
/// rotation) and the height of its top.
struct TableFrame {
    Eigen::Vector2d centre;
    Eigen::Vector2d half;
    double yaw;
    Eigen::Matrix2d rot;
    double height;
};

/// The table: the long side along the wall (s.near_wall), or any yaw when
/// free-standing; its top and four legs.
inline TableFrame add_table(TabletopScene& s, Random& rng, const TabletopParams& prm) {
    s.near_wall = rng.uniform01() < prm.near_wall_probability;
    const double length = rng.uniform(prm.table_length_min, prm.table_length_max);
    const double width = rng.uniform(prm.table_width_min, prm.table_width_max);
    const double height = rng.uniform(prm.table_height_min, prm.table_height_max);
    double yaw, cx, cy;
    if (s.near_wall) {
        const bool long_side_to_wall = rng.uniform01() < 0.5;
        yaw = long_side_to_wall ? kPi / 2 : 0.0;
        const double depth_from_wall = long_side_to_wall ? width : length;
        cx = rng.uniform(0.0, 0.1) + depth_from_wall / 2;
        cy = rng.uniform(1.0, 3.0);
    } else {
        yaw = rng.uniform(0.0, kPi);
        cx = rng.uniform(1.6, 3.0);
        cy = rng.uniform(1.6, 3.0);
    }
    s.table_height = height;
    s.table_size = {length, width};
    s.table_centre_world = {cx, cy, height};
    const TableFrame t{Eigen::Vector2d(cx, cy), Eigen::Vector2d(length / 2, width / 2), yaw, Eigen::Rotation2Dd(yaw).toRotationMatrix(), height};
    Primitive top = Primitive::box(yaw_pose({cx, cy, height - prm.table_thickness / 2}, yaw), {length, width, prm.table_thickness}, ObjectClass::Table);
    s.table_id = s.scene.add(top);
    const double leg_h = height - prm.table_thickness;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d corner((k & 1 ? 1 : -1) * (t.half.x() - 0.05), (k & 2 ? 1 : -1) * (t.half.y() - 0.05));
        const Eigen::Vector2d c = t.centre + t.rot * corner;
        s.table_leg_ids.push_back(s.scene.add(Primitive::box(yaw_pose({c.x(), c.y(), leg_h / 2}, yaw), {0.04, 0.04, leg_h}, ObjectClass::Table)));
    }
    return t;
}

/// Chairs beside the table's free sides (seat, backrest, four legs), facing it.
inline void add_chairs(TabletopScene& s, Random& rng, const TabletopParams& prm, const TableFrame& t, bool second_wall) {
    const int chairs = uniform_int(rng, prm.chairs_min, prm.chairs_max);
    for (int k = 0; k < chairs; ++k) {
        const int side = int(rng.uniform_index(4));  // +x, -x, +y, -y of the table frame
        const Eigen::Vector2d out_dir = side == 0 ? Eigen::Vector2d(1, 0) : side == 1 ? Eigen::Vector2d(-1, 0)
                                      : side == 2 ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(0, -1);
        const double reach = (side < 2 ? t.half.x() : t.half.y()) + rng.uniform(0.15, 0.35);
        const double along = rng.uniform(-0.3, 0.3) * (side < 2 ? t.half.y() : t.half.x());
        const Eigen::Vector2d local = out_dir * reach + Eigen::Vector2d(-out_dir.y(), out_dir.x()) * along;
        const Eigen::Vector2d c = t.centre + t.rot * local;
        if (c.x() < 0.3 || (second_wall && c.y() < 0.3)) continue;  // would stand in a wall
        const Eigen::Vector2d facing = t.rot * (-out_dir);           // the chair faces the table
        const double chair_yaw = std::atan2(facing.y(), facing.x());
        const double seat_h = rng.uniform(0.42, 0.48);
        const Eigen::Matrix2d cr = Eigen::Rotation2Dd(chair_yaw).toRotationMatrix();
        s.chair_ids.push_back(
            s.scene.add(Primitive::box(yaw_pose({c.x(), c.y(), seat_h - 0.02}, chair_yaw), {0.42, 0.42, 0.04}, ObjectClass::Chair)));
        const Eigen::Vector2d back = c + cr * Eigen::Vector2d(-0.19, 0);
        s.chair_ids.push_back(
            s.scene.add(Primitive::box(yaw_pose({back.x(), back.y(), seat_h + 0.22}, chair_yaw), {0.04, 0.42, 0.44}, ObjectClass::Chair)));
        for (int l = 0; l < 4; ++l) {
            const Eigen::Vector2d lc = c + cr * Eigen::Vector2d((l & 1 ? 1 : -1) * 0.18, (l & 2 ? 1 : -1) * 0.18);
            s.chair_ids.push_back(s.scene.add(
                Primitive::box(yaw_pose({lc.x(), lc.y(), (seat_h - 0.04) / 2}, chair_yaw), {0.03, 0.03, seat_h - 0.04}, ObjectClass::Chair)));
        }
    }
}

/// Free footprints on the table top: operator()(r) draws a centre (up to 200
/// tries) whose bounding circle of radius r keeps object_gap from those
/// placed, and records it.
class TopPlacer {
public:
    TopPlacer(Random& rng, const TableFrame& t, double gap) : rng_(rng), t_(t), gap_(gap) {}

    std::optional<Eigen::Vector2d> operator()(double r) {
        for (int attempt = 0; attempt < 200; ++attempt) {
            // One draw a statement: the order of a call's arguments is unspecified
            // (g++ and clang++ differ); this is the order the datasets were drawn in.
            const double ly = rng_.uniform(-t_.half.y() + r + 0.03, t_.half.y() - r - 0.03);
            const double lx = rng_.uniform(-t_.half.x() + r + 0.03, t_.half.x() - r - 0.03);
            const Eigen::Vector2d lp(lx, ly);
            const Eigen::Vector2d p = t_.centre + t_.rot * lp;
            bool ok = true;
            for (const Foot& f : feet_) ok = ok && (p - f.c).norm() >= f.r + r + gap_;
            if (ok) {
                feet_.push_back({p, r});
                return p;
            }
        }
        return std::nullopt;
    }

private:
    struct Foot {
        Eigen::Vector2d c;
        double r;
    };
    Random& rng_;
    const TableFrame& t_;
    double gap_;
    std::vector<Foot> feet_;
};

/// Cups and boxes on the top, footprints (bounding circles) apart by
/// object_gap; the boxes placed.
inline std::vector<PlacedBox> add_cups_and_boxes(TabletopScene& s, Random& rng, const TabletopParams& prm, double height, TopPlacer& place) {
    std::vector<PlacedBox> placed_boxes;
    const int cups = uniform_int(rng, prm.cups_min, prm.cups_max);
    const int boxes = uniform_int(rng, prm.boxes_min, prm.boxes_max);
    for (int k = 0; k < cups + boxes; ++k) {
        if (k < cups) {
            const double r = rng.uniform(prm.cup_radius_min, prm.cup_radius_max);
            const double h = rng.uniform(prm.cup_height_min, prm.cup_height_max);
            if (auto p = place(r))
                s.object_ids.push_back(s.scene.add(Primitive::cylinder(yaw_pose({p->x(), p->y(), height + h / 2}, 0.0), r, h, ObjectClass::Cup)));
        } else {
            const double sz = rng.uniform(prm.box_height_min, prm.box_height_max);  // one draw a statement (see TopPlacer)
            const double sy = rng.uniform(prm.box_side_min, prm.box_side_max);
            const double sx = rng.uniform(prm.box_side_min, prm.box_side_max);
            const Eigen::Vector3d size(sx, sy, sz);
            const double box_yaw = rng.uniform(0.0, kPi);
            if (auto p = place(0.5 * std::hypot(size.x(), size.y()))) {
                s.object_ids.push_back(
                    s.scene.add(Primitive::box(yaw_pose({p->x(), p->y(), height + size.z() / 2}, box_yaw), size, ObjectClass::Box)));
                placed_boxes.push_back({*p, box_yaw, size});
            }
        }
    }
    return placed_boxes;
}

/// The camera: above the table, pitched down, looking at a point of the top,
/// standing outside the table footprint and inside the room (up to 200 tries;
/// the last one's pose otherwise).
inline Eigen::Isometry3d table_camera_pose(Random& rng, const TabletopParams& prm, const TableFrame& t, bool near_wall, bool second_wall) {
    const double roll_max = prm.camera_roll_max_deg * kPi / 180;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int attempt = 0; attempt < 200; ++attempt) {
        const double above = rng.uniform(prm.camera_above_table_min, prm.camera_above_table_max);
        const double pitch = rng.uniform(prm.camera_pitch_min_deg, prm.camera_pitch_max_deg) * kPi / 180;
        const double az = near_wall ? kPi + rng.uniform(-kPi / 3, kPi / 3) : rng.uniform(-kPi, kPi);
        const double spread = attempt < 100 ? 0.2 : 0.7;  // later attempts aim further from the centre
        const double ty = rng.uniform(-spread, spread) * t.half.y();  // one draw a statement (see TopPlacer)
        const double tx = rng.uniform(-spread, spread) * t.half.x();
        const Eigen::Vector2d target = t.centre + t.rot * Eigen::Vector2d(tx, ty);
        const double dist = above / std::tan(pitch);
        const Eigen::Vector2d dir(std::cos(az), std::sin(az));
        const Eigen::Vector2d eye2 = target - dist * dir;
        const double roll = rng.uniform(-roll_max, roll_max);
        pose = look_along({eye2.x(), eye2.y(), t.height + above}, {dir.x() * std::cos(pitch), dir.y() * std::cos(pitch), -std::sin(pitch)}, roll);
        const bool in_room = eye2.x() > 0.3 && (!second_wall || eye2.y() > 0.3);
        if (in_room && !in_footprint(eye2, t.centre, t.yaw, t.half, 0.1)) break;
    }
    return pose;
}

}  // namespace detail

/// A random tabletop room; deterministic in the state of `rng` (the draws in
/// this order: walls, table, chairs, objects on the top, camera).
inline TabletopScene make_tabletop_scene(Random& rng, const TabletopParams& prm = {}) {
    prm.validate();
    TabletopScene s;
    s.floor_id = s.scene.add(Primitive::plane(Eigen::Vector3d::UnitZ(), 0.0, ObjectClass::Floor));
    s.wall_ids.push_back(s.scene.add(Primitive::plane(Eigen::Vector3d::UnitX(), 0.0, ObjectClass::Wall)));
    const bool second_wall = rng.uniform01() < prm.second_wall_probability;
    if (second_wall) s.wall_ids.push_back(s.scene.add(Primitive::plane(Eigen::Vector3d::UnitY(), 0.0, ObjectClass::Wall)));
    const detail::TableFrame table = detail::add_table(s, rng, prm);
    detail::add_chairs(s, rng, prm, table, second_wall);
    detail::TopPlacer place(rng, table, prm.object_gap);
    const std::vector<detail::PlacedBox> placed_boxes = detail::add_cups_and_boxes(s, rng, prm, table.height, place);
    add_harder_objects(s, rng, prm, table.height, placed_boxes, place);
    s.world_from_camera = detail::table_camera_pose(rng, prm, table, s.near_wall, second_wall);
    return s;
}

}  // namespace shapesac::sim
