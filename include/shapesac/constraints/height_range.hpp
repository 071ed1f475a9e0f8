// shapesac/constraints/height_range.hpp — where a plane lies along an axis.
//
// "The table lies 0.5–1.2 m below the camera": the plane meets the line
// {t · axis} at t = -d / (n · axis); that t must lie in [min, max]. A plane
// parallel to the axis never meets it and is rejected.
#pragma once

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <cmath>
#include <string>

namespace shapesac {

struct PlaneHeightRange : Constraint<PlaneHeightRange> {
    Eigen::Vector3d axis;
    double min_height;
    double max_height;
    PlaneHeightRange(const Eigen::Vector3d& axis_, double min_h, double max_h)
        : axis(detail::unit_axis(axis_, "PlaneHeightRange")), min_height(min_h), max_height(max_h) {
        if (!(min_h <= max_h) || !std::isfinite(min_h) || !std::isfinite(max_h))
            detail::throw_invalid("PlaneHeightRange: need finite min <= max (got " + std::to_string(min_h) + ", " +
                                  std::to_string(max_h) + ")");
    }
    /// Distance from the origin along `axis` to the plane (NaN when parallel).
    template <class M>
    double height_of(const M& plane) const {
        const double along = plane.normal().template cast<double>().dot(axis);
        if (std::abs(along) < 1e-9) return std::nan("");
        return -double(plane.offset()) / along;
    }
    template <class M>
    bool accept_hypothesis(const M& plane) const {
        const double h = height_of(plane);
        return h >= min_height && h <= max_height;
    }
};

/// |d| (the plane's distance from the origin) in [min, max].
struct PlaneDistanceRange : Constraint<PlaneDistanceRange> {
    double min_distance;
    double max_distance;
    PlaneDistanceRange(double min_d, double max_d) : min_distance(min_d), max_distance(max_d) {
        if (!(min_d <= max_d) || !(min_d >= 0) || !std::isfinite(max_d))
            detail::throw_invalid("PlaneDistanceRange: need finite 0 <= min <= max (got " + std::to_string(min_d) + ", " +
                                  std::to_string(max_d) + ")");
    }
    template <class M>
    bool accept_hypothesis(const M& plane) const {
        const double d = std::abs(double(plane.offset()));
        return d >= min_distance && d <= max_distance;
    }
};

}  // namespace shapesac
