// shapesac/hough/plane_parameters.hpp — the Hough parameters (rho, theta, phi) of a plane.
//
// One convention inside (docs/papers.md, "Normal angles: papers 001 and 002 differ"):
// paper 002, Eqs. 3-5, with paper 000, Eq. 1,
//     n = (cos(theta) sin(phi), sin(theta) sin(phi), cos(phi)),   n . p = rho,
// theta in [0, 2 pi) the azimuth from +x, phi in [0, pi] the polar angle from
// +z, rho >= 0 the plane's distance from the origin. A Plane<T> (n . p + d = 0)
// maps to it by orienting the normal away from the origin, so rho = -d >= 0.
// A plane through the origin (rho = 0) has two parameter sets (n and -n); the
// conversion keeps the given orientation there, so votes for planes that pass
// (almost) through the sensor may split between two antipodal cells.
//
// Paper 001 (Eq. 3) uses the elevation psi = asin(n_z) instead of phi; its
// helpers below convert at the edge (psi = pi/2 - phi). Its theta = acos(n_x /
// cos psi) loses the sign of n_y; we keep the full azimuth from atan2.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <cmath>
#include <string>

namespace shapesac::hough {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;

/// (rho, theta, phi) in paper 002's convention (see the file comment).
struct SphericalPlane {
    double rho = 0.0;    ///< distance from the origin, metres, >= 0
    double theta = 0.0;  ///< azimuth in [0, 2 pi)
    double phi = 0.0;    ///< polar angle from +z in [0, pi]
};

/// theta wrapped into [0, 2 pi).
inline double wrap_azimuth(double theta) noexcept {
    double t = std::fmod(theta, kTwoPi);
    if (t < 0.0) t += kTwoPi;
    return t >= kTwoPi ? 0.0 : t;  // fmod(-tiny) + 2 pi can round up to 2 pi
}

/// Paper 002, Eqs. 3-5: the unit normal of (theta, phi).
inline Eigen::Vector3d normal_from_angles(double theta, double phi) noexcept {
    const double s = std::sin(phi);
    return {std::cos(theta) * s, std::sin(theta) * s, std::cos(phi)};
}

/// The inverse of Eqs. 3-5 for a unit (or any non-zero) vector: (theta, phi).
/// atan2 in both angles keeps full accuracy near the poles, unlike acos.
inline std::pair<double, double> angles_from_normal(const Eigen::Vector3d& n) noexcept {
    const double theta = wrap_azimuth(std::atan2(n.y(), n.x()));
    const double phi = std::atan2(std::hypot(n.x(), n.y()), n.z());
    return {theta, phi};
}

/// Plane -> (rho, theta, phi), oriented so that rho >= 0.
template <class T>
SphericalPlane to_spherical(const Plane<T>& plane) noexcept {
    Eigen::Vector3d n = plane.normal().template cast<double>();
    double rho = -double(plane.offset());
    if (rho < 0.0) {
        n = -n;
        rho = -rho;
    }
    const auto [theta, phi] = angles_from_normal(n);
    return {rho, theta, phi};
}

/// (rho, theta, phi) -> Plane with n . p - rho = 0 and n from Eqs. 3-5.
/// Throws InvalidArgument for a negative or non-finite rho or non-finite angles.
template <class T = float>
Plane<T> to_plane(const SphericalPlane& s) {
    if (!(s.rho >= 0.0) || !std::isfinite(s.rho))
        shapesac::detail::throw_invalid("to_plane: rho must be a finite distance >= 0 (got " + std::to_string(s.rho) + ")");
    if (!std::isfinite(s.theta) || !std::isfinite(s.phi)) shapesac::detail::throw_invalid("to_plane: theta and phi must be finite");
    const Eigen::Vector3d n = normal_from_angles(s.theta, s.phi);
    return Plane<T>::from_raw(n.cast<T>(), T(-s.rho));
}

// ---- paper 001's elevation convention, at the edge only ------------------

/// Paper 001, Eq. 3: n = (cos(theta) cos(psi), sin(theta) cos(psi), sin(psi)),
/// psi = asin(n_z) in [-pi/2, pi/2].
struct ElevationPlane {
    double rho = 0.0;
    double azimuth = 0.0;    ///< theta, [0, 2 pi)
    double elevation = 0.0;  ///< psi = asin(n_z)
};

inline ElevationPlane to_elevation(const SphericalPlane& s) noexcept { return {s.rho, s.theta, 0.5 * kPi - s.phi}; }
inline SphericalPlane from_elevation(const ElevationPlane& e) noexcept {
    return {e.rho, wrap_azimuth(e.azimuth), 0.5 * kPi - e.elevation};
}

}  // namespace shapesac::hough
