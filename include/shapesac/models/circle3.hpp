// shapesac/models/circle3.hpp — the circle in space: centre c, unit normal n
// (the circle's axis), radius r > 0: {p : (p - c).n = 0, |p - c| = r}.
//
// Rims of cups and bowls, wheels, pipe ends, manhole covers seen by a LiDAR.
// Minimal solver: the circumcircle of 3 points. Residual: with q = p - c,
// h = q.n and rho = |q x n|, the distance to the circle sqrt(h^2 + (rho - r)^2).
// Refit: Levenberg-Marquardt on (centre, normal tilt in the tangent plane of
// the unit sphere, log r) with the two residual components h and rho - r per
// point (smooth where the distance is not); fit() without a hint starts
// from the least-squares plane and Kasa's circle in it. RadiusRange and the
// axis constraints apply through radius() and axis().
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/circle2.hpp>
#include <shapesac/models/cylinder.hpp>  // Points3d, detail::complete_basis, detail::float_resolution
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

template <class T>
class Circle3 {
public:
    using Scalar = T;
    static constexpr std::size_t kSampleSize = 3;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;
    /// Smallest sine of every angle of the sample triangle (scale-free), as Circle2.
    static constexpr double kMinSampleSine = 1e-3;

    Circle3() = default;
    Circle3(const Vector3<T>& center, const Vector3<T>& normal, T radius) {
        const T len = normal.norm();
        if (!center.allFinite()) detail::throw_invalid("Circle3: the centre must be finite");
        if (!(len > T(0)) || !std::isfinite(double(len))) detail::throw_invalid("Circle3: the normal must be finite and non-zero");
        if (!(radius > T(0)) || !std::isfinite(double(radius)))
            detail::throw_invalid("Circle3: radius must be finite and > 0 (got " + std::to_string(double(radius)) + ")");
        center_ = center;
        normal_ = normal / len;
        radius_ = radius;
    }
    static Circle3 from_raw(const Vector3<T>& c, const Vector3<T>& unit_normal, T r) noexcept {
        Circle3 k;
        k.center_ = c;
        k.normal_ = unit_normal;
        k.radius_ = r;
        return k;
    }

    const Vector3<T>& center() const noexcept { return center_; }
    const Vector3<T>& normal() const noexcept { return normal_; }
    /// The normal, named as the cylinder's axis so axis constraints apply.
    const Vector3<T>& axis() const noexcept { return normal_; }
    T radius() const noexcept { return radius_; }

    T distance(const Vector3<T>& p) const noexcept {
        const Vector3<T> q = p - center_;
        const T h = q.dot(normal_), rho = q.cross(normal_).norm();
        return std::sqrt(h * h + (rho - radius_) * (rho - radius_));
    }
    T angle_to(const Circle3& other) const noexcept {
        return T(std::atan2(double(normal_.cross(other.normal_).norm()), std::abs(double(normal_.dot(other.normal_)))));
    }

    template <class Isometry>
    Circle3 transformed(const Isometry& motion) const {
        return from_raw(motion.rotation().template cast<T>() * center_ + motion.translation().template cast<T>(),
                        motion.rotation().template cast<T>() * normal_, radius_);
    }
    template <class U>
    Circle3<U> cast() const {
        return Circle3<U>::from_raw(center_.template cast<U>(), normal_.template cast<U>(), U(radius_));
    }

    // ---- minimal solver -------------------------------------------------

    /// The circle through three points; nothing (and the defect) when two
    /// coincide or the three are (nearly) collinear.
    static std::optional<Circle3> from_points(const Vector3<T>& a_, const Vector3<T>& b_, const Vector3<T>& c_, SampleDefect* why = nullptr) {
        using R = detail::Refuse;
        const Eigen::Vector3d a = a_.template cast<double>(), b = b_.template cast<double>(), c = c_.template cast<double>();
        if (!a.allFinite() || !b.allFinite() || !c.allFinite()) return R::with<std::optional<Circle3>>(SampleDefect::NonFinite, why);
        const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
        const double lab = ab.norm(), lac = ac.norm(), lbc = bc.norm();
        const double magnitude = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
        if (!(std::min({lab, lac, lbc}) > detail::float_resolution(magnitude))) return R::with<std::optional<Circle3>>(SampleDefect::Coincident, why);
        const Eigen::Vector3d n = ab.cross(ac);
        const double nn = n.norm();
        const double longest = std::max({lab, lac, lbc});
        if (!(nn > kMinSampleSine * longest * longest)) return R::with<std::optional<Circle3>>(SampleDefect::Collinear, why);
        // Circumcentre: a + (|ac|^2 (n x ab) + |ab|^2 (ac x n)) / (2 |n|^2).
        const Eigen::Vector3d x = (lac * lac * n.cross(ab) + lab * lab * ac.cross(n)) / (2.0 * nn * nn);
        const double r = x.norm();
        const Eigen::Vector3d centre = a + x;
        if (!(r > 0.0) || !std::isfinite(r) || !centre.cast<T>().allFinite() || !(T(r) > T(0)))
            return R::with<std::optional<Circle3>>(SampleDefect::NonFinite, why);
        if (why) *why = SampleDefect::None;
        return from_raw(centre.cast<T>(), (n / nn).cast<T>(), T(r));
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Circle3* out) {
        const auto k = from_points(view.point(sample[0]).template cast<T>(), view.point(sample[1]).template cast<T>(),
                                   view.point(sample[2]).template cast<T>());
        if (!k) return 0;
        out[0] = *k;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// sqrt(h^2 + (rho - r)^2) for points [begin, begin + count).
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float px = float(center_.x()), py = float(center_.y()), pz = float(center_.z());
        const float nx = float(normal_.x()), ny = float(normal_.y()), nz = float(normal_.z()), r = float(radius_);
        for (Index k = 0; k < count; ++k) {
            const Index i = begin + k;
            const float qx = pts(i, 0) - px, qy = pts(i, 1) - py, qz = pts(i, 2) - pz;
            const float h = qx * nx + qy * ny + qz * nz;
            const float cx = qy * nz - qz * ny, cy = qz * nx - qx * nz, cz = qx * ny - qy * nx;
            const float dr = std::sqrt(cx * cx + cy * cy + cz * cz) - r;
            out[k] = std::sqrt(h * h + dr * dr);
        }
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal fits -------------------------------------------------

    struct Fit {
        Circle3 circle;
        /// Covariance of (c_x, c_y, c_z [m], normal tilt along u, along v
        /// [rad], r [m]): sigma^2 (J^T J)^-1 at the solution.
        Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  ///< the tangent basis of the tilts
        double rms = 0.0;    ///< root-mean-square distance to the circle
        double sigma = 0.0;  ///< per-component noise, sqrt(SSR / (2 N - 6))
        std::size_t points = 0;
        int iterations = 0;
        bool converged = false;
        double radius_stddev() const { return std::sqrt(covariance(5, 5)); }
    };

    /// Geometric least squares from `initial`.
    static std::optional<Fit> fit_geometric(const PointsRef& points, const Circle3<double>& initial, int max_iterations = 30) {
        const Eigen::Index n = points.rows();
        if (n < 3 || !points.allFinite() || !(initial.radius() > 0.0)) return std::nullopt;
        struct State {
            Eigen::Vector3d c, n;
            double log_r;
        };
        const auto evaluate = [&](const State& s) {
            detail::NormalEquations<6> ne;
            const auto [u, v] = detail::complete_basis(s.n);
            const double r = std::exp(s.log_r);
            for (Eigen::Index i = 0; i < n; ++i) {
                const Eigen::Vector3d q = points.row(i).transpose() - s.c;
                const double h = q.dot(s.n);
                const Eigen::Vector3d w = q - h * s.n;
                const double rho = w.norm();
                if (!(rho > 0.0)) continue;  // on the axis: no radial direction
                const Eigen::Vector3d e = w / rho;
                const double qu = q.dot(u), qv = q.dot(v);
                Eigen::Matrix<double, 6, 1> jh, jr;
                jh << -s.n, qu, qv, 0.0;
                jr << -e, -h * qu / rho, -h * qv / rho, -r;
                ne.add(jh, h);
                ne.add(jr, rho - r);
            }
            return ne;
        };
        const auto retract = [](const State& s, const Eigen::Matrix<double, 6, 1>& dx) {
            const auto [u, v] = detail::complete_basis(s.n);
            return State{s.c + dx.template head<3>(), (s.n + dx(3) * u + dx(4) * v).normalized(), s.log_r + dx(5)};
        };
        const State start{initial.center(), initial.normal().normalized(), std::log(initial.radius())};
        const auto lm = detail::levenberg_marquardt<6>(start, evaluate, retract, max_iterations, 1e-10);
        const State& s = lm.state;
        const double r = std::exp(s.log_r);
        if (!s.c.allFinite() || !s.n.allFinite() || !(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        if (!s.c.template cast<T>().allFinite() || !(T(r) > T(0)) || !std::isfinite(double(T(r)))) return std::nullopt;
        Fit f;
        f.circle = from_raw(s.c.template cast<T>(), s.n.template cast<T>(), T(r));
        f.points = lm.at_solution.count / 2;
        const double ssr = lm.at_solution.cost;
        f.rms = std::sqrt(ssr / double(std::max<std::size_t>(f.points, 1)));
        const double sigma2 = f.points > 3 ? ssr / double(2 * f.points - 6) : 0.0;
        f.sigma = std::sqrt(sigma2);
        std::tie(f.u, f.v) = detail::complete_basis(s.n);
        Eigen::Matrix<double, 6, 6> cov = detail::covariance_from_normal_equations<6>(lm.at_solution.jtj, sigma2);
        cov.row(5) *= r;  // from log r to r
        cov.col(5) *= r;
        f.covariance = cov;
        f.iterations = lm.iterations;
        f.converged = lm.converged;
        return f;
    }

    /// The least-squares plane of the points, Kasa's circle in it, then the
    /// geometric fit; nothing for fewer than 3 points or collinear ones.
    static std::optional<Fit> fit(const PointsRef& points) {
        const Eigen::Index n = points.rows();
        if (n < 3 || !points.allFinite()) return std::nullopt;
        const Eigen::Vector3d centroid = points.colwise().mean().transpose();
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d q = points.row(i).transpose() - centroid;
            scatter.noalias() += q * q.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
        if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 1e-12 * eig.eigenvalues()(2))) return std::nullopt;
        const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
        const auto [u, v] = detail::complete_basis(normal);
        Points2d flat(n, 2);
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d q = points.row(i).transpose() - centroid;
            flat.row(i) << q.dot(u), q.dot(v);
        }
        const auto k = Circle2<double>::fit_algebraic(flat);
        if (!k) return std::nullopt;
        const Eigen::Vector3d c = centroid + k->circle.center().x() * u + k->circle.center().y() * v;
        return fit_geometric(points, Circle3<double>::from_raw(c, normal, k->circle.radius()));
    }
    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices) {
        return fit(detail::gather_points(view, indices));
    }

    /// Engine hook: the geometric refit on the inliers, started at the hint.
    template <class View>
    static std::optional<Circle3> refit(const View& view, const std::vector<Index>& inliers, const Circle3& hint) {
        const auto f = fit_geometric(detail::gather_points(view, inliers), hint.template cast<double>());
        if (!f) return std::nullopt;
        return f->circle;
    }

private:
    Vector3<T> center_ = Vector3<T>::Zero();
    Vector3<T> normal_ = Vector3<T>::UnitZ();
    T radius_ = T(1);
};

}  // namespace shapesac
