// shapesac/models/line3.hpp — the 3-D line {p0 + t a}, |a| = 1, optionally
// bounded to the segment t in [t_min, t_max] of its inliers.
//
// Poles and masts in a LiDAR sweep, cables, the edges where two faces meet.
// Minimal solver: 2 points. Residual: |(p - p0) x a| (the distance to the
// line; to the segment when bounded). Refit: total least squares (PCA: the
// centroid and the scatter's principal eigenvector), with covariance.
// DirectionNearAxis / DirectionPerpendicularToAxis (constraints/axis_angle.hpp)
// apply to the line's direction through axis().
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/cylinder.hpp>  // Points3d, detail::complete_basis, detail::dense_range, detail::float_resolution
#include <shapesac/models/detail/fused_scoring.hpp>
#include <shapesac/models/sample_defect.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace shapesac {

template <class T>
class Line3 {
public:
    using Scalar = T;
    static constexpr std::size_t kSampleSize = 2;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;

    Line3() = default;
    /// Throws on a non-finite point or a zero or non-finite direction.
    Line3(const Vector3<T>& point, const Vector3<T>& direction) {
        const T len = direction.norm();
        if (!point.allFinite()) detail::throw_invalid("Line3: the point must be finite");
        if (!(len > T(0)) || !std::isfinite(double(len))) detail::throw_invalid("Line3: the direction must be finite and non-zero");
        point_ = point;
        axis_ = direction / len;
    }
    static Line3 from_raw(const Vector3<T>& point, const Vector3<T>& unit_direction) noexcept {
        Line3 l;
        l.point_ = point;
        l.axis_ = unit_direction;
        return l;
    }

    const Vector3<T>& point() const noexcept { return point_; }
    /// The unit direction (named as the cylinder's so axis constraints apply).
    const Vector3<T>& axis() const noexcept { return axis_; }
    const Vector3<T>& direction() const noexcept { return axis_; }

    bool bounded() const noexcept { return bounded_; }
    T extent_min() const noexcept { return t_min_; }
    T extent_max() const noexcept { return t_max_; }
    T length() const noexcept { return bounded_ ? t_max_ - t_min_ : std::numeric_limits<T>::infinity(); }
    Vector3<T> start() const noexcept { return point_ + t_min_ * axis_; }
    Vector3<T> end() const noexcept { return point_ + t_max_ * axis_; }
    Line3 with_extents(T t_min, T t_max) const {
        if (!(t_min <= t_max) || !std::isfinite(double(t_min)) || !std::isfinite(double(t_max)))
            detail::throw_invalid("Line3::with_extents: need finite t_min <= t_max");
        Line3 l = *this;
        l.bounded_ = true;
        l.t_min_ = t_min;
        l.t_max_ = t_max;
        return l;
    }
    Line3 unbounded() const noexcept {
        Line3 l = *this;
        l.bounded_ = false;
        l.t_min_ = l.t_max_ = T(0);
        return l;
    }

    /// Distance to the infinite line.
    T distance(const Vector3<T>& p) const noexcept { return (p - point_).cross(axis_).norm(); }
    Vector3<T> project(const Vector3<T>& p) const noexcept { return point_ + (p - point_).dot(axis_) * axis_; }
    T angle_to(const Line3& other) const noexcept {
        return T(std::atan2(double(axis_.cross(other.axis_).norm()), std::abs(double(axis_.dot(other.axis_)))));
    }

    template <class Isometry>
    Line3 transformed(const Isometry& motion) const {
        Line3 l = *this;
        l.point_ = motion.rotation().template cast<T>() * point_ + motion.translation().template cast<T>();
        l.axis_ = motion.rotation().template cast<T>() * axis_;
        return l;
    }
    template <class U>
    Line3<U> cast() const {
        auto l = Line3<U>::from_raw(point_.template cast<U>(), axis_.template cast<U>());
        return bounded_ ? l.with_extents(U(t_min_), U(t_max_)) : l;
    }

    // ---- minimal solver -------------------------------------------------

    /// The line through two points; nothing (SampleDefect::Coincident) when
    /// they are closer than the coordinates' float resolution.
    static std::optional<Line3> from_points(const Vector3<T>& a_, const Vector3<T>& b_, SampleDefect* why = nullptr) {
        using R = detail::Refuse;
        const Eigen::Vector3d a = a_.template cast<double>(), b = b_.template cast<double>();
        if (!a.allFinite() || !b.allFinite()) return R::with<std::optional<Line3>>(SampleDefect::NonFinite, why);
        const Eigen::Vector3d d = b - a;
        const double l = d.norm();
        if (!(l > detail::float_resolution(std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()))))
            return R::with<std::optional<Line3>>(SampleDefect::Coincident, why);
        if (!std::isfinite(l)) return R::with<std::optional<Line3>>(SampleDefect::NonFinite, why);
        if (why) *why = SampleDefect::None;
        return from_raw((0.5 * (a + b)).cast<T>(), (d / l).cast<T>());
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Line3* out) {
        const auto l = from_points(view.point(sample[0]).template cast<T>(), view.point(sample[1]).template cast<T>());
        if (!l) return 0;
        out[0] = *l;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// |(p - p0) x a| for points [begin, begin + count); when bounded, the
    /// distance to the segment.
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float px = float(point_.x()), py = float(point_.y()), pz = float(point_.z());
        const float ax = float(axis_.x()), ay = float(axis_.y()), az = float(axis_.z());
        const float lo = float(t_min_), hi = float(t_max_);
        for (Index k = 0; k < count; ++k) {
            const Index i = begin + k;
            const float qx = pts(i, 0) - px, qy = pts(i, 1) - py, qz = pts(i, 2) - pz;
            const float cx = qy * az - qz * ay, cy = qz * ax - qx * az, cz = qx * ay - qy * ax;
            float d2 = cx * cx + cy * cy + cz * cz;
            if (bounded_) {
                const float t = qx * ax + qy * ay + qz * az;
                const float beyond = std::max({lo - t, t - hi, 0.f});
                d2 += beyond * beyond;
            }
            out[k] = std::sqrt(d2);
        }
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal refit -----------------------------------------------

    struct Fit {
        Line3 line;  ///< through the centroid, bounded by the densest run of the points along it
        /// Covariance of (shift along u, shift along v [m] at point(), tilt
        /// along u, tilt along v [rad]): shifts sigma^2 / N, tilts
        /// sigma^2 / (lambda_max - lambda_k), as Plane's normal.
        Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
        Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  ///< the basis of `covariance`
        double rms = 0.0;    ///< root-mean-square distance to the line
        double sigma = 0.0;  ///< per-coordinate noise, sqrt(SSR / (2 N - 4))
        std::size_t points = 0;
    };

    /// PCA; nothing for fewer than 2 points or all of them at one place.
    static std::optional<Fit> fit(const PointsRef& points) {
        const Eigen::Index n = points.rows();
        if (n < 2 || !points.allFinite()) return std::nullopt;
        const Eigen::Vector3d centroid = points.colwise().mean().transpose();
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d q = points.row(i).transpose() - centroid;
            scatter.noalias() += q * q.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
        if (eig.info() != Eigen::Success) return std::nullopt;
        const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
        if (!(lambda(2) > 0.0)) return std::nullopt;
        const Eigen::Vector3d a = eig.eigenvectors().col(2).normalized();
        if (!centroid.cast<T>().allFinite()) return std::nullopt;
        Fit f;
        f.points = std::size_t(n);
        const double ssr = lambda(0) + lambda(1);
        f.rms = std::sqrt(ssr / double(n));
        const double sigma2 = n > 2 ? ssr / double(2 * n - 4) : 0.0;
        f.sigma = std::sqrt(sigma2);
        f.u = eig.eigenvectors().col(0).normalized();
        f.v = a.cross(f.u);
        f.covariance(0, 0) = f.covariance(1, 1) = sigma2 / double(n);
        const double gap_u = lambda(2) - lambda(0), gap_v = lambda(2) - lambda(1);
        f.covariance(2, 2) = gap_u > 0 ? sigma2 / gap_u : std::numeric_limits<double>::infinity();
        f.covariance(3, 3) = gap_v > 0 ? sigma2 / gap_v : std::numeric_limits<double>::infinity();
        std::vector<double> along(static_cast<std::size_t>(n));
        for (Eigen::Index i = 0; i < n; ++i) along[std::size_t(i)] = (points.row(i).transpose() - centroid).dot(a);
        const auto [lo, hi] = detail::dense_range(along);
        f.line = from_raw(centroid.cast<T>(), a.cast<T>()).with_extents(T(lo), T(hi));
        return f;
    }
    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices) {
        Points3d p(Eigen::Index(indices.size()), 3);
        const auto& pts = view.points();
        for (std::size_t k = 0; k < indices.size(); ++k)
            for (int c = 0; c < 3; ++c) p(Eigen::Index(k), c) = double(pts(indices[k], c));
        return fit(p);
    }

    /// Engine hook: PCA on the inliers, direction oriented like the hint's.
    template <class View>
    static std::optional<Line3> refit(const View& view, const std::vector<Index>& inliers, const Line3& hint) {
        const auto f = fit(view, inliers);
        if (!f) return std::nullopt;
        if (f->line.axis().dot(hint.axis()) >= T(0)) return f->line;
        const Line3& l = f->line;
        return from_raw(l.point(), -l.axis()).with_extents(-l.extent_max(), -l.extent_min());
    }

private:
    Vector3<T> point_ = Vector3<T>::Zero();
    Vector3<T> axis_ = Vector3<T>::UnitZ();
    bool bounded_ = false;
    T t_min_ = T(0), t_max_ = T(0);
};

}  // namespace shapesac
