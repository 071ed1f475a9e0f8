// shapesac/sim/scene.hpp — a list of primitives and exact ray casting into it.
//
// A primitive's id is its index in the scene, so a label image maps back to
// the primitive (and its class) in O(1). Sensors cast all their rays from one
// origin, so the scene is first "prepared" for a sensor pose: every primitive's
// local_from_sensor transform is computed once, and per ray only a rotation and
// the closed-form intersection remain (no allocation per ray).
#pragma once

#include <shapesac/sim/primitive.hpp>

#include <cstddef>
#include <vector>

namespace shapesac::sim {

class Scene {
public:
    /// Adds a primitive and returns its id (= index).
    std::int32_t add(Primitive p) {
        p.id = static_cast<std::int32_t>(primitives_.size());
        primitives_.push_back(p);
        return p.id;
    }

    const std::vector<Primitive>& primitives() const noexcept { return primitives_; }
    std::size_t size() const noexcept { return primitives_.size(); }
    bool empty() const noexcept { return primitives_.empty(); }

    const Primitive& at(std::int32_t id) const {
        if (id < 0 || std::size_t(id) >= primitives_.size())
            shapesac::detail::throw_invalid("scene has no primitive with id " + std::to_string(id));
        return primitives_[std::size_t(id)];
    }

    /// Nearest hit of the world ray origin + t * dir, t > t_min; returns the id or kNoLabel.
    std::int32_t cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double& t_out, double t_min = 0.0) const {
        double best = detail::kInf;
        std::int32_t id = kNoLabel;
        for (const Primitive& p : primitives_) {
            const Eigen::Isometry3d inv = p.pose.inverse(Eigen::Isometry);
            const double t = detail::intersect_local(p, inv * origin, inv.linear() * dir, t_min);
            if (t < best) {
                best = t;
                id = p.id;
            }
        }
        t_out = best;
        return id;
    }

private:
    std::vector<Primitive> primitives_;
};

namespace detail {

/// A primitive seen from a sensor at the origin of the sensor frame.
struct PreparedPrimitive {
    const Primitive* primitive;
    Eigen::Matrix3d local_from_sensor;  // rotation part
    Eigen::Vector3d origin_local;       // the sensor origin in the local frame
    Eigen::Isometry3d sensor_from_local;

    double intersect(const Eigen::Vector3d& dir_sensor, double t_min) const noexcept {
        return intersect_local(*primitive, origin_local, local_from_sensor * dir_sensor, t_min);
    }
};

inline std::vector<PreparedPrimitive> prepare(const Scene& scene, const Eigen::Isometry3d& world_from_sensor) {
    std::vector<PreparedPrimitive> out;
    out.reserve(scene.size());
    for (const Primitive& p : scene.primitives()) {
        const Eigen::Isometry3d local_from_sensor = p.pose.inverse(Eigen::Isometry) * world_from_sensor;
        out.push_back({&p, local_from_sensor.linear(), local_from_sensor.translation(),
                       local_from_sensor.inverse(Eigen::Isometry)});
    }
    return out;
}

/// The 8 corners of a bounded primitive's local bounding box, in the sensor frame.
inline bool bounding_corners(const PreparedPrimitive& pp, Eigen::Vector3d corners[8]) {
    const Primitive& p = *pp.primitive;
    if (!p.bounded()) return false;
    Eigen::Vector3d h = p.half_extents;
    if (p.shape == Shape::Plane) h.z() = 0.0;
    for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d c((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z());
        corners[k] = pp.sensor_from_local * c;
    }
    return true;
}

}  // namespace detail
}  // namespace shapesac::sim
