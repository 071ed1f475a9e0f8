// shapesac/eval/plane_metrics.hpp — how far a detected plane is from the truth.
//
// Planes are n . p + d = 0. A plane and its negation (-n, -d) are the same
// plane, so every metric first orients the estimate to agree with the truth.
// Paper 000: the error function Error_f (Eq. 4) and the true-detection rule
// (Sec. 4: angle between normals < 5 deg and the ground-truth table centre lies
// on the detected plane).
#pragma once

#include <shapesac/core/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace shapesac::eval {

namespace detail {

inline Eigen::Vector3d unit(const Eigen::Vector3d& n, const char* name) {
    const double len = n.norm();
    if (!(len > 0.0) || !std::isfinite(len)) shapesac::detail::throw_invalid(std::string(name) + " must be finite and non-zero");
    return n / len;
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace detail

constexpr double deg(double radians) noexcept { return radians * 180.0 / detail::kPi; }
constexpr double rad(double degrees) noexcept { return degrees * detail::kPi / 180.0; }

/// Angle between two plane normals in [0, pi/2], sign-agnostic (n and -n are
/// the same plane). atan2 of |cross| and |dot| stays accurate near 0 and pi/2.
inline double angle_between_normals(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ua = detail::unit(a, "first normal"), ub = detail::unit(b, "second normal");
    return std::atan2(ua.cross(ub).norm(), std::abs(ua.dot(ub)));
}

inline double angle_between_normals_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return deg(angle_between_normals(a, b));
}

/// |d_est - d_true| after normalising both planes and orienting the estimate
/// like the truth: the difference of the distances from the sensor origin.
inline double offset_error(const Eigen::Vector3d& n_est, double d_est, const Eigen::Vector3d& n_true, double d_true) {
    const double le = n_est.norm(), lt = n_true.norm();
    const Eigen::Vector3d ue = detail::unit(n_est, "estimated normal"), ut = detail::unit(n_true, "true normal");
    const double sign = ue.dot(ut) < 0 ? -1.0 : 1.0;
    return std::abs(sign * d_est / le - d_true / lt);
}

/// Paper 000, Eq. 4: Error_f = sqrt((a' - a)^2 + (b' - b)^2 + (c' - c)^2) on
/// the unit normals (a, b, c) of the truth and (a', b', c') of the detection,
/// the detection's sign aligned with the truth. Equals 2 sin(theta / 2) for
/// the angle theta between the planes, so it lies in [0, sqrt(2)].
inline double paper000_error(const Eigen::Vector3d& n_est, const Eigen::Vector3d& n_true) {
    Eigen::Vector3d ue = detail::unit(n_est, "estimated normal");
    const Eigen::Vector3d ut = detail::unit(n_true, "true normal");
    if (ue.dot(ut) < 0) ue = -ue;
    return (ue - ut).norm();
}

/// Paper 000's true table detection. The paper says the ground-truth centre
/// must "belong to the plane detection" without a tolerance; we take the
/// point-to-plane distance <= max_centre_distance (2 cm by default: the
/// detection is the table and not a parallel box top or the floor).
struct TableDetectionRule {
    double max_angle_deg = 5.0;
    double max_centre_distance = 0.02;

    void validate() const {
        shapesac::detail::require(max_angle_deg > 0 && max_angle_deg <= 90, "max_angle_deg", "in (0, 90]", max_angle_deg);
        shapesac::detail::require(max_centre_distance >= 0 && std::isfinite(max_centre_distance), "max_centre_distance",
                                  "finite and >= 0", max_centre_distance);
    }
};

inline bool is_true_table_detection(const Eigen::Vector3d& n_est, double d_est, const Eigen::Vector3d& n_true,
                                    const Eigen::Vector3d& true_centre, const TableDetectionRule& rule = {}) {
    rule.validate();
    if (!(angle_between_normals(n_est, n_true) < rad(rule.max_angle_deg))) return false;
    const double distance = std::abs(n_est.dot(true_centre) + d_est) / n_est.norm();
    return distance <= rule.max_centre_distance;
}

}  // namespace shapesac::eval
