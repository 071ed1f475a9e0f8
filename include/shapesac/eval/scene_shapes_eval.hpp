// shapesac/eval/scene_shapes_eval.hpp — the whole-scene detector
// (pipelines/scene_shapes.hpp) judged against a simulated scene's exact
// primitives.
//
// Truths: every surface of the scene's primitives that the frame shows, in
// the camera frame — a plane (floor, wall), each face of a box, the lateral
// surface and each cap of a cylinder, a sphere, the lateral surface and the
// base of a cone. A point's truth is its primitive (the renderer's label) and
// the part of it the point lies on.
//
// A detected shape is true when at least half of its points lie on one truth,
// its type is that truth's and its parameters are within tolerance of it
// (ShapeTolerances); one-to-one, largest detection first (a surface split in
// two gives one true and one false detection). Recall counts the truths the
// frame shows with at least `min_visible` points: the detector's own
// min_points, below which no shape is reported by definition; smaller ones
// are counted apart.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/pipelines/scene_shapes.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/primitive.hpp>
#include <shapesac/sim/scene.hpp>
#include <shapesac/sim/shape_scene.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <variant>
#include <vector>

namespace shapesac::eval {

struct ShapeTruth {
    SceneShapeType type = SceneShapeType::Plane;
    std::int32_t primitive = -1;
    int part = 0;  ///< box: face 2 axis + (0 for +, 1 for -); cylinder and cone: 0 lateral, 1 / 2 the caps
    std::variant<Plane<double>, Cylinder<double>, Sphere<double>, Cone<double>> model;  ///< camera frame
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< of the part, camera frame (a plane's anchor)
    std::size_t visible_points = 0;
};

/// How far a detection may be from its truth and still be that shape. The
/// defaults are for the detector's 1 cm threshold on a structured-light
/// camera: the distance threshold itself for a radius or offset (a model off
/// by less fits the same points), twice it for a centre or an axis line, 3
/// degrees for a plane's normal and 5 for an axis (what a partial view of a
/// curved surface pins down), 3 degrees of a cone's half-angle and a tenth
/// of its length for its apex (extrapolated beyond the cut tip).
struct ShapeTolerances {
    double distance = 0.01;
    double normal_deg = 3.0;
    double axis_deg = 5.0;
    double half_angle_deg = 3.0;
    double apex_share = 0.1;
};

struct ShapeTypeCounts {
    std::size_t truths = 0, found = 0;            ///< truths with >= min_visible points, and those found
    std::size_t detections = 0, true_detections = 0;
};

struct ShapeSceneScore {
    std::array<ShapeTypeCounts, 4> by_type{};  ///< indexed by SceneShapeType
    std::size_t small_truths = 0;              ///< truths seen with fewer than min_visible points
    ShapeTypeCounts total() const {
        ShapeTypeCounts t;
        for (const auto& c : by_type) {
            t.truths += c.truths;
            t.found += c.found;
            t.detections += c.detections;
            t.true_detections += c.true_detections;
        }
        return t;
    }
    void add(const ShapeSceneScore& o) {
        for (std::size_t k = 0; k < by_type.size(); ++k) {
            by_type[k].truths += o.by_type[k].truths;
            by_type[k].found += o.by_type[k].found;
            by_type[k].detections += o.by_type[k].detections;
            by_type[k].true_detections += o.by_type[k].true_detections;
        }
        small_truths += o.small_truths;
    }
};

namespace detail {

/// The part of primitive `p` that local point `q` lies on (see ShapeTruth::part).
inline int primitive_part(const sim::Primitive& p, const Eigen::Vector3d& q) {
    const Eigen::Vector3d n = p.local_normal(q);
    switch (p.shape) {
        case sim::Shape::Box: {
            Eigen::Index axis = 0;
            n.cwiseAbs().maxCoeff(&axis);
            return 2 * int(axis) + (n(axis) > 0 ? 0 : 1);
        }
        case sim::Shape::Cylinder:
        case sim::Shape::Cone:
            if (std::abs(n.z()) > 0.999 && std::hypot(n.x(), n.y()) < 1e-6) return n.z() > 0 ? 1 : 2;
            return 0;
        default: return 0;
    }
}

/// The truth of part `part` of `p`, in the camera frame.
inline ShapeTruth primitive_truth(const sim::Primitive& p, int part, const Eigen::Isometry3d& camera_from_world) {
    ShapeTruth t;
    t.primitive = p.id;
    t.part = part;
    const Eigen::Isometry3d pose = camera_from_world * p.pose;  // camera_from_local
    const Eigen::Matrix3d R = pose.linear();
    const Eigen::Vector3d o = pose.translation();
    const auto plane = [&](const Eigen::Vector3d& n, const Eigen::Vector3d& at) {
        t.type = SceneShapeType::Plane;
        t.model = Plane<double>::through(at, n);
        t.centre = at;
    };
    const Eigen::Vector3d& h = p.half_extents;
    switch (p.shape) {
        case sim::Shape::Plane: plane(R.col(2), o); break;
        case sim::Shape::Box: {
            const int axis = part / 2;
            const double sign = part % 2 ? -1.0 : 1.0;
            plane(sign * R.col(axis), o + sign * h(axis) * R.col(axis));
            break;
        }
        case sim::Shape::Cylinder:
            if (part == 0) {
                t.type = SceneShapeType::Cylinder;
                t.model = Cylinder<double>(o, R.col(2), h.x()).with_extents(-h.z(), h.z());
                t.centre = o;
            } else {
                plane(R.col(2) * (part == 1 ? 1.0 : -1.0), o + (part == 1 ? h.z() : -h.z()) * R.col(2));
            }
            break;
        case sim::Shape::Sphere:
            t.type = SceneShapeType::Sphere;
            t.model = Sphere<double>(o, h.x());
            t.centre = o;
            break;
        case sim::Shape::Cone:
            if (part == 0) {
                t.type = SceneShapeType::Cone;
                t.model = Cone<double>(o, R.col(2), p.half_angle()).with_extents(p.cone_near, h.z());
                t.centre = o + 0.5 * (p.cone_near + h.z()) * R.col(2);
            } else {
                plane(R.col(2), o + h.z() * R.col(2));
            }
            break;
    }
    return t;
}

inline double line_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}
inline double distance_to_line(const Eigen::Vector3d& x, const Eigen::Vector3d& point, const Eigen::Vector3d& axis) {
    const Eigen::Vector3d d = x - point;
    return (d - d.dot(axis) * axis).norm();
}

}  // namespace detail

/// The truths of `scene` that the frame shows, and per point of the frame's
/// cloud (camera frame; `point_labels` from the renderer) its truth's index
/// in the returned list, -1 for none.
inline std::vector<ShapeTruth> shape_truths(const sim::Scene& scene, const Eigen::Isometry3d& world_from_camera, const PointCloud& cloud,
                                            const std::vector<std::int32_t>& point_labels, std::vector<int>& point_truth) {
    if (point_labels.size() != std::size_t(cloud.size()))
        shapesac::detail::throw_invalid("shape_truths: " + std::to_string(point_labels.size()) + " labels for " + std::to_string(cloud.size()) +
                                        " points");
    const Eigen::Isometry3d camera_from_world = world_from_camera.inverse(Eigen::Isometry);
    std::vector<ShapeTruth> truths;
    std::map<std::pair<std::int32_t, int>, int> index;
    point_truth.assign(point_labels.size(), -1);
    for (std::size_t i = 0; i < point_labels.size(); ++i) {
        const std::int32_t l = point_labels[i];
        if (l < 0 || std::size_t(l) >= scene.size()) continue;
        const sim::Primitive& p = scene.at(l);
        const Eigen::Vector3d world = world_from_camera * cloud.point(Index(i)).cast<double>();
        const int part = detail::primitive_part(p, p.pose.inverse(Eigen::Isometry) * world);
        const auto [it, inserted] = index.emplace(std::make_pair(l, part), int(truths.size()));
        if (inserted) truths.push_back(detail::primitive_truth(p, part, camera_from_world));
        point_truth[i] = it->second;
        ++truths[std::size_t(it->second)].visible_points;
    }
    return truths;
}

/// Is detection `s` the shape `t` within `tol`?
inline bool shape_matches(const SceneShape& s, const ShapeTruth& t, const ShapeTolerances& tol) {
    if (s.type != t.type) return false;
    if (const auto* p = std::get_if<Plane<float>>(&s.model)) {
        const auto& q = std::get<Plane<double>>(t.model);
        const Eigen::Vector3d n = p->normal().cast<double>();
        return detail::line_angle_deg(n, q.normal()) <= tol.normal_deg && std::abs(n.dot(t.centre) + double(p->offset())) <= tol.distance;
    }
    if (const auto* c = std::get_if<Cylinder<float>>(&s.model)) {
        const auto& q = std::get<Cylinder<double>>(t.model);
        return detail::line_angle_deg(c->axis().cast<double>(), q.axis()) <= tol.axis_deg &&
               std::abs(double(c->radius()) - q.radius()) <= tol.distance &&
               detail::distance_to_line(t.centre, c->point().cast<double>(), c->axis().cast<double>().normalized()) <= 2 * tol.distance;
    }
    if (const auto* b = std::get_if<Sphere<float>>(&s.model)) {
        const auto& q = std::get<Sphere<double>>(t.model);
        return (b->center().cast<double>() - q.center()).norm() <= 2 * tol.distance && std::abs(double(b->radius()) - q.radius()) <= tol.distance;
    }
    const auto& k = std::get<Cone<float>>(s.model);
    const auto& q = std::get<Cone<double>>(t.model);
    return detail::line_angle_deg(k.axis().cast<double>(), q.axis()) <= tol.axis_deg &&
           std::abs(double(k.half_angle()) - q.half_angle()) * 180.0 / 3.14159265358979323846 <= tol.half_angle_deg &&
           (k.apex().cast<double>() - q.apex()).norm() <= tol.apex_share * q.extent_max();
}

/// Scores the detector's result on one frame (see the file comment).
inline ShapeSceneScore score_scene_shapes(const SceneShapesResult& r, const std::vector<ShapeTruth>& truths,
                                          const std::vector<int>& point_truth, std::size_t min_visible,
                                          const ShapeTolerances& tol = {}) {
    ShapeSceneScore score;
    std::vector<char> found(truths.size(), 0);
    for (const SceneShape& s : r.shapes) {  // largest first
        auto& by = score.by_type[std::size_t(s.type)];
        ++by.detections;
        std::map<int, std::size_t> on;
        for (const Index i : s.inliers) ++on[point_truth[std::size_t(i)]];
        const auto best = std::max_element(on.begin(), on.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
        if (best == on.end() || best->first < 0 || 2 * best->second < s.inliers.size()) continue;
        const std::size_t t = std::size_t(best->first);
        if (found[t] || !shape_matches(s, truths[t], tol)) continue;
        found[t] = 1;
        ++by.true_detections;
    }
    for (std::size_t t = 0; t < truths.size(); ++t) {
        if (truths[t].visible_points < min_visible) {
            ++score.small_truths;
            continue;
        }
        auto& by = score.by_type[std::size_t(truths[t].type)];
        ++by.truths;
        by.found += found[t] ? 1 : 0;
    }
    return score;
}

/// The detector's threshold for a kind of shape scene: three times the
/// Kinect's depth noise at the far end of its range (2 cm in rooms, 1 cm on
/// tabletops); in a street four times the XT32's 0.5 cm range noise (2 cm:
/// the beam's 0.36 degree footprint adds up to 3 cm across a surface at 5 m).
inline double shape_scene_threshold(sim::ShapeSceneKind kind) noexcept { return kind == sim::ShapeSceneKind::Tabletop ? 0.01 : 0.02; }

/// The fewest points a shape needs in a kind of scene: the detector's default
/// (200) for the depth camera; 60 for the XT32 in a street, whose beams 1
/// degree apart and columns 0.36 degrees apart put about 70 points on a pole
/// 20 cm across at 5 m, the scene's far range (17 beams by 4 columns); smaller
/// surfaces are counted apart, as every scene's are.
inline std::size_t shape_scene_min_points(sim::ShapeSceneKind kind) noexcept {
    return kind == sim::ShapeSceneKind::Street ? 60 : SceneShapesOptions{}.min_points;
}

/// The XT32 of paper 002 as the street scenes' LiDAR: without its shell's
/// spurious returns (paper 002 filters them out by range before any fit);
/// `ideal` drops the range noise too.
inline sim::LidarModel street_lidar(bool ideal) {
    sim::LidarModel m = sim::LidarModel::hesai_xt32();
    m.shell = false;
    return ideal ? m.ideal() : m;
}

/// `camera` seeing out to the range where its disparity step q z^2 reaches
/// `threshold` (beyond it a floor breaks into steps thicker than the
/// threshold; 2.6 m for 2 cm, 1.9 m for 1 cm); `ideal` drops the noise after.
inline sim::DepthCameraModel camera_to_threshold(sim::DepthCameraModel camera, double threshold, bool ideal) {
    camera.max_depth = std::sqrt(threshold / camera.disparity_step);
    return ideal ? camera.ideal() : camera;
}

/// Scores of a set of simulated frames.
struct ShapeSceneRun {
    ShapeSceneScore score;
    std::size_t frames = 0, points = 0;
    double detect_ms = 0.0;  ///< the detector's time, all frames
};

/// Renders `frames` random scenes of `params` (seeds first_seed, first_seed
/// + 1, ...) with `sensor` (a sim::DepthCameraModel or a sim::LidarModel),
/// runs the detector with `options` on each and scores it; the tolerances'
/// distance is the detector's threshold.
template <class Sensor>
ShapeSceneRun evaluate_shape_scenes(const sim::ShapeSceneParams& params, const Sensor& sensor, const SceneShapesOptions& options, int frames,
                                    std::uint64_t first_seed = 1) {
    ShapeSceneRun run;
    ShapeTolerances tol;
    tol.distance = options.threshold;
    for (int k = 0; k < frames; ++k) {
        Random rng(first_seed + std::uint64_t(k));
        const sim::ShapeScene sc = sim::make_shape_scene(rng, params);
        const auto f = sim::render(sensor, sc.scene, sc.world_from_camera, rng);
        std::vector<int> point_truth;
        const std::vector<ShapeTruth> truths = shape_truths(sc.scene, sc.world_from_camera, f.cloud, f.point_labels, point_truth);
        const SceneShapesResult r = detect_scene_shapes(f.cloud, options);
        run.score.add(score_scene_shapes(r, truths, point_truth, options.min_points, tol));
        run.detect_ms += r.elapsed_ms;
        run.points += std::size_t(f.cloud.size());
        ++run.frames;
    }
    return run;
}

}  // namespace shapesac::eval
