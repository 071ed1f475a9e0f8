// shapesac/constraints/axis_angle.hpp — direction constraints, the cheapest
// rejection: checked on the hypothesis before it is scored.
//
// For a plane the direction is its normal; for a model with an axis (a
// cylinder) it is the axis. Angles are sign-agnostic (a normal and its
// negation are the same plane).
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

namespace shapesac {

namespace detail {
template <class M, class = void>
struct has_axis : std::false_type {};
template <class M>
struct has_axis<M, std::void_t<decltype(std::declval<const M&>().axis())>> : std::true_type {};

/// The model's direction in double: axis() if it has one, else normal().
template <class M>
Eigen::Vector3d model_direction(const M& m) {
    if constexpr (has_axis<M>::value) return m.axis().template cast<double>();
    else return m.normal().template cast<double>();
}

/// Unsigned angle between two lines through the origin, in [0, pi/2].
inline double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));
}

inline Eigen::Vector3d unit_axis(const Eigen::Vector3d& axis, const char* who) {
    const double n = axis.norm();
    if (!(n > 0) || !std::isfinite(n)) throw_invalid(std::string(who) + ": axis must be finite and non-zero");
    return axis / n;
}

inline double checked_angle(double radians, const char* who) {
    if (!(radians >= 0.0) || !(radians <= 3.14159265358979323846 / 2 + 1e-12))
        throw_invalid(std::string(who) + ": max angle must be in [0, 90] degrees (got " + std::to_string(radians * 57.29577951308232) +
                      ")");
    return radians;
}
}  // namespace detail

constexpr double deg_to_rad(double deg) noexcept { return deg * 3.14159265358979323846 / 180.0; }
constexpr double rad_to_deg(double rad) noexcept { return rad * 180.0 / 3.14159265358979323846; }

/// The model's normal (or axis) within `max_angle` of `axis`: "the table's
/// normal within 10 degrees of gravity".
struct DirectionNearAxis : Constraint<DirectionNearAxis> {
    Eigen::Vector3d axis;
    double max_angle;
    DirectionNearAxis(const Eigen::Vector3d& axis_, double max_angle_rad)
        : axis(detail::unit_axis(axis_, "DirectionNearAxis")), max_angle(detail::checked_angle(max_angle_rad, "DirectionNearAxis")) {}
    template <class M>
    bool accept_hypothesis(const M& m) const {
        return detail::line_angle(detail::model_direction(m), axis) <= max_angle;
    }
};

/// The model's normal (or axis) perpendicular to `axis` within `tolerance`:
/// walls have normals perpendicular to gravity.
struct DirectionPerpendicularToAxis : Constraint<DirectionPerpendicularToAxis> {
    Eigen::Vector3d axis;
    double tolerance;
    DirectionPerpendicularToAxis(const Eigen::Vector3d& axis_, double tolerance_rad)
        : axis(detail::unit_axis(axis_, "DirectionPerpendicularToAxis")),
          tolerance(detail::checked_angle(tolerance_rad, "DirectionPerpendicularToAxis")) {}
    template <class M>
    bool accept_hypothesis(const M& m) const {
        return detail::line_angle(detail::model_direction(m), axis) >= 3.14159265358979323846 / 2 - tolerance;
    }
};

/// Degrees at the user's edge.
inline DirectionNearAxis normal_within_deg(const Eigen::Vector3d& axis, double max_angle_deg) {
    return {axis, deg_to_rad(max_angle_deg)};
}
inline DirectionPerpendicularToAxis normal_perpendicular_deg(const Eigen::Vector3d& axis, double tolerance_deg) {
    return {axis, deg_to_rad(tolerance_deg)};
}

}  // namespace shapesac
