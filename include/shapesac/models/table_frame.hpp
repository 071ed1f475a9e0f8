// shapesac/models/table_frame.hpp — the coordinate frame of a supporting plane.
//
// Paper 003, Step 3 (Eqs. 2-7): move the cloud into a frame whose x, y lie in
// the table plane and whose z is the table normal, so that an object's height
// is its z and a cup standing on the table is an upright cylinder (a circle in
// x, y). The paper composes Ry(beta) Rx(alpha) from arcsines of the normal's
// components (Eq. 6), which loses the sign of c and is singular for a normal
// along x; here the rotation is built from an orthonormal basis instead, and
// the origin is the foot of a chosen point (e.g. the objects' centroid) on the
// plane, so float coordinates stay small.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <Eigen/Geometry>

#include <cmath>

namespace shapesac {

class TableFrame {
public:
    TableFrame() = default;

    /// z along the table normal, oriented so that `up_hint` has a positive
    /// component (e.g. the direction from the table to the camera); origin at
    /// the foot of `origin_hint` on the plane.
    static TableFrame from_plane(const Plane<double>& table, const Eigen::Vector3d& up_hint, const Eigen::Vector3d& origin_hint) {
        if (!up_hint.allFinite() || !origin_hint.allFinite()) detail::throw_invalid("TableFrame: hints must be finite");
        Eigen::Vector3d z = table.normal();
        const double along = z.dot(up_hint);
        if (!(std::abs(along) > 1e-9 * up_hint.norm())) detail::throw_invalid("TableFrame: up_hint must not lie in the table plane");
        if (along < 0) z = -z;
        const Eigen::Vector3d helper = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d x = (helper - helper.dot(z) * z).normalized();
        const Eigen::Vector3d y = z.cross(x);
        TableFrame f;
        Eigen::Matrix3d r;
        r.row(0) = x.transpose();
        r.row(1) = y.transpose();
        r.row(2) = z.transpose();
        f.table_from_sensor_.linear() = r;
        const Eigen::Vector3d origin = table.project(origin_hint);
        f.table_from_sensor_.translation() = -r * origin;
        return f;
    }

    /// q = table_from_sensor * p.
    const Eigen::Isometry3d& table_from_sensor() const noexcept { return table_from_sensor_; }
    Eigen::Isometry3d sensor_from_table() const { return table_from_sensor_.inverse(); }

    /// Rows of `sensor_points` in the table frame (float, N x 3).
    PointMatrix to_table(const PointMatrix& sensor_points) const {
        const Eigen::Matrix3f r = table_from_sensor_.linear().cast<float>();
        const Eigen::RowVector3f t = table_from_sensor_.translation().cast<float>().transpose();
        PointMatrix out = sensor_points * r.transpose();
        out.rowwise() += t;
        return out;
    }
    /// Directions (normals) rotated into the table frame.
    PointMatrix directions_to_table(const PointMatrix& sensor_directions) const {
        return sensor_directions * table_from_sensor_.linear().cast<float>().transpose();
    }

private:
    Eigen::Isometry3d table_from_sensor_ = Eigen::Isometry3d::Identity();
};

}  // namespace shapesac
