// shapesac/models/cone.hpp — the cone with apex s, unit axis a (pointing from
// the apex into the opening) and half-angle theta in (0, pi/2); optionally
// bounded along the axis by extents [t_min, t_max] measured from the apex,
// like Cylinder.
//
// Traffic cones, funnels, lamp shades, the tapered end of a pipe. The
// minimal solver takes 3 points with normals (Schnabel, Wahl & Klein 2007,
// Sec. 4.1): the apex is the point common to the three tangent planes; the
// points' directions from the apex, normalised, lie on a circle of the unit
// sphere about the axis, so the axis is the normal of the plane through them
// and the half-angle their angle to it.
// Residual: with q = p - s, t = q.a and rho = |q x a|, the distance in the
// (t, rho) half-plane to the generator line (cos theta, sin theta):
// |rho cos theta - t sin theta| for points whose foot lies on the cone, |q|
// (the apex) for those behind it (Schnabel's cone distance). Refit:
// Levenberg-Marquardt on (apex shift, axis tilt in the tangent plane of the
// unit sphere, theta), then bounded by the densest run of the inliers'
// positions along the axis (detail::dense_range, as Cylinder).
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/cylinder.hpp>  // IgnoreNormals, NormalAngleWithinDeg, Points3d, detail::complete_basis, detail::dense_range
#include <shapesac/models/detail/fused_scoring.hpp>
#include <shapesac/models/detail/gather_points.hpp>
#include <shapesac/models/detail/levenberg_marquardt.hpp>
#include <shapesac/models/sample_defect.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace shapesac {

template <class T, class NormalTerm = IgnoreNormals>
class Cone {
public:
    using Scalar = T;
    using NormalTermType = NormalTerm;
    static constexpr std::size_t kSampleSize = 3;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = true;
    static constexpr double kPi = 3.14159265358979323846;
    /// Half-angles a sample may give (radians). Below 2 degrees the apex lies
    /// more than 28 radii beyond the points and the surface is a cylinder
    /// (fit Cylinder); above 88 degrees it is within 3.5 % of a plane.
    static constexpr double kMinHalfAngle = 2.0 * kPi / 180.0;
    static constexpr double kMaxHalfAngle = 88.0 * kPi / 180.0;
    /// Smallest |det| of the three unit normals: below it the tangent planes
    /// meet in a line, not a point (normals of a cylinder, or repeated ones).
    static constexpr double kMinNormalVolume = 1e-3;
    /// Smallest sine of an angle of the points' triangle (collinearity), as Plane.
    static constexpr double kMinTriangleSine = 1e-4;

    Cone() = default;
    /// Throws on a non-finite apex, a zero axis or a half-angle outside (0, pi/2).
    Cone(const Vector3<T>& apex, const Vector3<T>& axis, T half_angle) {
        const T len = axis.norm();
        if (!apex.allFinite()) detail::throw_invalid("Cone: the apex must be finite");
        if (!(len > T(0)) || !std::isfinite(double(len))) detail::throw_invalid("Cone: the axis must be finite and non-zero");
        if (!(half_angle > T(0)) || !(double(half_angle) < kPi / 2))
            detail::throw_invalid("Cone: the half-angle must be in (0, pi/2) radians (got " + std::to_string(double(half_angle)) + ")");
        apex_ = apex;
        axis_ = axis / len;
        angle_ = half_angle;
    }
    static Cone from_raw(const Vector3<T>& apex, const Vector3<T>& unit_axis, T half_angle) noexcept {
        Cone c;
        c.apex_ = apex;
        c.axis_ = unit_axis;
        c.angle_ = half_angle;
        return c;
    }

    const Vector3<T>& apex() const noexcept { return apex_; }
    const Vector3<T>& axis() const noexcept { return axis_; }
    T half_angle() const noexcept { return angle_; }
    /// The radius of the cone's cross-section at distance t from the apex.
    T radius_at(T t) const noexcept { return t * T(std::tan(double(angle_))); }

    bool bounded() const noexcept { return bounded_; }
    T extent_min() const noexcept { return t_min_; }
    T extent_max() const noexcept { return t_max_; }
    T length() const noexcept { return bounded_ ? t_max_ - t_min_ : std::numeric_limits<T>::infinity(); }
    Cone with_extents(T t_min, T t_max) const {
        if (!(t_min <= t_max) || !std::isfinite(double(t_min)) || !std::isfinite(double(t_max)))
            detail::throw_invalid("Cone::with_extents: need finite t_min <= t_max");
        Cone c = *this;
        c.bounded_ = true;
        c.t_min_ = t_min;
        c.t_max_ = t_max;
        return c;
    }
    Cone unbounded() const noexcept {
        Cone c = *this;
        c.bounded_ = false;
        c.t_min_ = c.t_max_ = T(0);
        return c;
    }

    /// Distance to the infinite (one-sided) cone surface.
    T distance(const Vector3<T>& p) const noexcept {
        const Vector3<T> q = p - apex_;
        const T t = q.dot(axis_), rho = q.cross(axis_).norm();
        const T c = T(std::cos(double(angle_))), s = T(std::sin(double(angle_)));
        return t * c + rho * s >= T(0) ? std::abs(rho * c - t * s) : q.norm();
    }
    /// Unsigned angle between the axes, in [0, pi/2].
    T angle_to(const Cone& other) const noexcept {
        return T(std::atan2(double(axis_.cross(other.axis_).norm()), std::abs(double(axis_.dot(other.axis_)))));
    }

    template <class Isometry>
    Cone transformed(const Isometry& motion) const {
        Cone c = *this;
        c.apex_ = motion.rotation().template cast<T>() * apex_ + motion.translation().template cast<T>();
        c.axis_ = motion.rotation().template cast<T>() * axis_;
        return c;
    }
    template <class U, class N2 = NormalTerm>
    Cone<U, N2> cast() const {
        auto c = Cone<U, N2>::from_raw(apex_.template cast<U>(), axis_.template cast<U>(), U(angle_));
        return bounded_ ? c.with_extents(U(t_min_), U(t_max_)) : c;
    }

    // ---- minimal solver -------------------------------------------------

    /// The cone of three points with normals; nothing (and the defect in *why)
    /// for coincident or collinear points, tangent planes that meet in a line
    /// rather than a point, or a half-angle outside [kMinHalfAngle, kMaxHalfAngle].
    static std::optional<Cone> from_points_normals(const Vector3<T>* points, const Vector3<T>* normals, SampleDefect* why = nullptr) {
        using R = detail::Refuse;
        Eigen::Vector3d p[3], n[3];
        double magnitude = 0.0;
        for (int k = 0; k < 3; ++k) {
            p[k] = points[k].template cast<double>();
            n[k] = normals[k].template cast<double>();
            const double l = n[k].norm();
            if (!p[k].allFinite() || !(l > 0) || !std::isfinite(l)) return R::with<std::optional<Cone>>(SampleDefect::NonFinite, why);
            n[k] /= l;
            magnitude = std::max(magnitude, p[k].cwiseAbs().maxCoeff());
        }
        const double floor = detail::float_resolution(magnitude);
        for (int i = 0; i < 3; ++i)
            if (!((p[i] - p[(i + 1) % 3]).norm() > floor)) return R::with<std::optional<Cone>>(SampleDefect::Coincident, why);
        {
            const Eigen::Vector3d u = p[1] - p[0], v = p[2] - p[0], w = p[2] - p[1];
            const double longest = std::max({u.norm(), v.norm(), w.norm()});
            if (!(u.cross(v).norm() > kMinTriangleSine * longest * longest)) return R::with<std::optional<Cone>>(SampleDefect::Collinear, why);
        }
        Eigen::Matrix3d m;
        Eigen::Vector3d rhs;
        for (int k = 0; k < 3; ++k) {
            m.row(k) = n[k].transpose();
            rhs(k) = n[k].dot(p[k]);
        }
        if (!(std::abs(m.determinant()) > kMinNormalVolume)) return R::with<std::optional<Cone>>(SampleDefect::ParallelNormals, why);
        const Eigen::Vector3d apex = m.partialPivLu().solve(rhs);
        Eigen::Vector3d dir[3];
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d d = p[k] - apex;
            const double l = d.norm();
            if (!(l > floor)) return R::with<std::optional<Cone>>(SampleDefect::Inconsistent, why);  // a point at the apex
            dir[k] = d / l;
        }
        Eigen::Vector3d a = (dir[1] - dir[0]).cross(dir[2] - dir[0]);
        const double la = a.norm();
        if (!(la > 1e-9) || !std::isfinite(la)) return R::with<std::optional<Cone>>(SampleDefect::Inconsistent, why);
        a /= la;
        if (a.dot(dir[0] + dir[1] + dir[2]) < 0) a = -a;
        double angle = 0.0;
        for (int k = 0; k < 3; ++k) angle += std::atan2(dir[k].cross(a).norm(), dir[k].dot(a)) / 3.0;
        if (!(angle >= kMinHalfAngle && angle <= kMaxHalfAngle)) return R::with<std::optional<Cone>>(SampleDefect::Inconsistent, why);
        if (!apex.cast<T>().allFinite()) return R::with<std::optional<Cone>>(SampleDefect::NonFinite, why);
        if (why) *why = SampleDefect::None;
        return from_raw(apex.cast<T>(), a.cast<T>(), T(angle));
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Cone* out) {
        Vector3<T> p[3], n[3];
        for (int k = 0; k < 3; ++k) {
            p[k] = view.point(sample[k]).template cast<T>();
            n[k] = view.normal(sample[k]).template cast<T>();
        }
        const auto c = from_points_normals(p, n);
        if (!c) return 0;
        out[0] = *c;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// Distance to the cone (to its finite part when bounded: the distance to
    /// the infinite surface and the overshoot past the extents in quadrature,
    /// as Cylinder); with the normal term, +inf where the point's normal is
    /// further than the angle from the surface normal cos(theta) e - sin(theta) a
    /// (e the radial unit vector) or not finite.
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float sx = float(apex_.x()), sy = float(apex_.y()), sz = float(apex_.z());
        const float ax = float(axis_.x()), ay = float(axis_.y()), az = float(axis_.z());
        const float c = float(std::cos(double(angle_))), s = float(std::sin(double(angle_)));
        const float lo = float(t_min_), hi = float(t_max_);
        [[maybe_unused]] const float cos_max = float(std::cos(NormalTerm::kMaxAngleRad));
        constexpr float inf = std::numeric_limits<float>::infinity();
        for (Index k = 0; k < count; ++k) {
            const Index i = begin + k;
            const float qx = pts(i, 0) - sx, qy = pts(i, 1) - sy, qz = pts(i, 2) - sz;
            const float t = qx * ax + qy * ay + qz * az;
            const float cx = qy * az - qz * ay, cy = qz * ax - qx * az, cz = qx * ay - qy * ax;
            const float rho = std::sqrt(cx * cx + cy * cy + cz * cz);
            float d = t * c + rho * s >= 0.f ? std::abs(rho * c - t * s) : std::sqrt(qx * qx + qy * qy + qz * qz);
            if (bounded_) {
                const float beyond = std::max({lo - t, t - hi, 0.f});
                d = std::sqrt(d * d + beyond * beyond);
            }
            if constexpr (NormalTerm::kEnabled) {
                const auto& nrm = view.normals();
                const float nq = nrm(i, 0) * qx + nrm(i, 1) * qy + nrm(i, 2) * qz;
                const float na = nrm(i, 0) * ax + nrm(i, 1) * ay + nrm(i, 2) * az;
                // rho (n . surface normal) without the division by rho.
                const float dot = c * (nq - t * na) - rho * s * na;
                if (!(std::abs(dot) >= cos_max * rho)) d = inf;
            }
            out[k] = d;
        }
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal refit -----------------------------------------------

    struct Fit {
        Cone cone;  ///< bounded by the densest run of the points' positions along the axis
        /// Covariance of (apex x, y, z [m], axis tilt along u, along v [rad],
        /// half-angle [rad]): sigma^2 (J^T J)^-1 at the solution.
        Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  ///< the tangent basis of the tilts
        double rms = 0.0;
        double sigma = 0.0;  ///< sqrt(SSR / (N - 6))
        std::size_t points = 0;
        int iterations = 0;
        bool converged = false;
        double half_angle_stddev() const { return std::sqrt(covariance(5, 5)); }
        double axis_stddev() const { return std::sqrt(covariance(3, 3) + covariance(4, 4)); }
    };

    /// Geometric least squares of rho cos(theta) - t sin(theta) from `initial`.
    static std::optional<Fit> fit(const PointsRef& points, const Cone& initial, int max_iterations = 40) {
        const Eigen::Index n = points.rows();
        if (n < 6 || !points.allFinite()) return std::nullopt;
        struct State {
            Eigen::Vector3d apex, a;
            double theta;
        };
        const auto evaluate = [&](const State& st) {
            detail::NormalEquations<6> ne;
            const auto [u, v] = detail::complete_basis(st.a);
            const double c = std::cos(st.theta), s = std::sin(st.theta);
            for (Eigen::Index i = 0; i < n; ++i) {
                const Eigen::Vector3d q = points.row(i).transpose() - st.apex;
                const double t = q.dot(st.a);
                const Eigen::Vector3d w = q - t * st.a;
                const double rho = w.norm();
                if (!(rho > 0.0)) continue;  // on the axis: no radial direction
                const Eigen::Vector3d e = w / rho;
                const double qu = q.dot(u), qv = q.dot(v);
                const Eigen::Vector3d d_apex = -c * e + s * st.a;
                Eigen::Matrix<double, 6, 1> j;
                j << d_apex, -c * t * qu / rho - s * qu, -c * t * qv / rho - s * qv, -rho * s - t * c;
                ne.add(j, rho * c - t * s);
            }
            return ne;
        };
        const auto retract = [](const State& st, const Eigen::Matrix<double, 6, 1>& dx) {
            const auto [u, v] = detail::complete_basis(st.a);
            State next;
            next.apex = st.apex + dx.template head<3>();
            next.a = (st.a + dx(3) * u + dx(4) * v).normalized();
            next.theta = st.theta + dx(5);
            return next;
        };
        const Eigen::Vector3d a0 = initial.axis().template cast<double>().normalized();
        const State start{initial.apex().template cast<double>(), a0, double(initial.half_angle())};
        if (!start.apex.allFinite() || !a0.allFinite()) return std::nullopt;
        const auto lm = detail::levenberg_marquardt<6>(start, evaluate, retract, max_iterations, 1e-10);
        const State& st = lm.state;
        // The solver's range holds for the refit too: a cone of 89 degrees is a plane.
        if (!st.apex.allFinite() || !st.a.allFinite() || !(st.theta >= kMinHalfAngle) || !(st.theta <= kMaxHalfAngle)) return std::nullopt;
        if (!st.apex.template cast<T>().allFinite()) return std::nullopt;
        Fit f;
        f.cone = from_raw(st.apex.template cast<T>(), st.a.template cast<T>(), T(st.theta));
        f.points = lm.at_solution.count;
        const double ssr = lm.at_solution.cost;
        f.rms = std::sqrt(ssr / double(std::max<std::size_t>(f.points, 1)));
        const double sigma2 = f.points > 6 ? ssr / double(f.points - 6) : 0.0;
        f.sigma = std::sqrt(sigma2);
        std::tie(f.u, f.v) = detail::complete_basis(st.a);
        f.covariance = detail::covariance_from_normal_equations<6>(lm.at_solution.jtj, sigma2);
        f.iterations = lm.iterations;
        f.converged = lm.converged;
        // Bounded by the densest run of the points' positions along the axis.
        std::vector<double> along(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) along[std::size_t(i)] = (points.row(i).transpose() - st.apex).dot(st.a);
        const auto [lo, hi] = detail::dense_range(along);
        if (!std::isfinite(double(T(lo))) || !std::isfinite(double(T(hi)))) return std::nullopt;
        f.cone = f.cone.with_extents(T(lo), T(hi));
        return f;
    }

    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices, const Cone& initial) {
        return fit(detail::gather_points(view, indices), initial);
    }

    /// Engine hook: the geometric refit on the inliers, started at the hint;
    /// then twice more on the points of the view within the inliers' largest
    /// residual of the refitted cone. A 3-point hypothesis with a tilted axis
    /// selects a tilted band of the surface, and a fit on that band alone
    /// keeps much of the tilt (as Cylinder::refit).
    template <class View>
    static std::optional<Cone> refit(const View& view, const std::vector<Index>& inliers, const Cone& hint) {
        auto f = fit(detail::gather_points(view, inliers), hint.unbounded());
        if (!f || inliers.empty()) return f ? std::optional<Cone>(f->cone) : std::nullopt;
        std::vector<float> r(inliers.size());
        float band = 0.f;
        {
            const Cone h = hint.unbounded();
            for (std::size_t k = 0; k < inliers.size(); ++k) {
                h.residuals(view, inliers[k], 1, &r[k]);
                if (std::isfinite(r[k])) band = std::max(band, r[k]);
            }
        }
        std::vector<float> all(std::size_t(view.size()));
        for (int pass = 0; pass < 2; ++pass) {
            f->cone.unbounded().residuals(view, 0, view.size(), all.data());
            std::vector<Index> grown;
            for (Index i = 0; i < view.size(); ++i)
                if (all[std::size_t(i)] <= band) grown.push_back(i);
            if (grown.size() < inliers.size() / 2) break;
            auto again = fit(detail::gather_points(view, grown), f->cone.unbounded());
            if (!again) break;
            f = again;
        }
        return f->cone;
    }

private:
    Vector3<T> apex_ = Vector3<T>::Zero();
    Vector3<T> axis_ = Vector3<T>::UnitZ();
    T angle_ = T(0.5);
    bool bounded_ = false;
    T t_min_ = T(0), t_max_ = T(0);
};

}  // namespace shapesac
