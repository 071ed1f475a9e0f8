// shapesac/models/sphere.hpp — the sphere |p - c| = r, r > 0.
//
// Balls on a table, spherical tank ends, the knob of a door. Two minimal
// solvers (the Solver parameter):
//  - SphereFromFourPoints: the circumsphere of 4 points (no normals);
//  - SphereFromPointsNormals: 2 points with normals, as Schnabel, Wahl &
//    Klein (2007, Sec. 4.1): the centre is the midpoint of the shortest
//    segment between the two normal lines, the radius the mean distance of
//    the points to it.
// Residual: | |p - c| - r | (the geometric distance, never |p - c|^2 - r^2,
// which weights points outside more than those inside, as for the cylinder);
// an optional normal-angle term as Cylinder's NormalTerm. Refit: Levenberg-
// Marquardt on (c, log r) from the hint, so r stays positive; fit() without a
// hint starts from the algebraic fit (the linear least squares of
// |p|^2 = 2 c.p + r^2 - |c|^2). RadiusRange (constraints/radius_range.hpp)
// applies as to every model with radius().
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/exact_sqrt.hpp>
#include <shapesac/models/cylinder.hpp>  // IgnoreNormals, NormalAngleWithinDeg, Points3d, detail::float_resolution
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
#include <vector>

namespace shapesac {

/// 4 points, no normals.
struct SphereFromFourPoints {
    static constexpr std::size_t kSampleSize = 4;
    static constexpr bool kNeedsNormals = false;
};
/// 2 points with their surface normals (Schnabel et al. 2007).
struct SphereFromPointsNormals {
    static constexpr std::size_t kSampleSize = 2;
    static constexpr bool kNeedsNormals = true;
};

template <class T, class Solver = SphereFromFourPoints, class NormalTerm = IgnoreNormals>
class Sphere {
public:
    using Scalar = T;
    using SolverType = Solver;
    using NormalTermType = NormalTerm;
    static constexpr std::size_t kSampleSize = Solver::kSampleSize;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = Solver::kNeedsNormals || NormalTerm::kEnabled;
    /// Smallest |det| / (product of the edge lengths from the first point) of
    /// the 4-point sample: the sine-like flatness of its tetrahedron. Four
    /// points on a 30-degree cap of a sphere give about 0.1; below 1e-3 the
    /// centre moves by more than the radius for a noise of 0.1 % of it.
    static constexpr double kMinVolumeSine = 1e-3;
    /// Smallest sine of an angle of a triangle of the sample (collinearity), as Plane.
    static constexpr double kMinTriangleSine = 1e-4;
    /// The two normals must be at least this far from parallel (radians): the
    /// centre is where their lines meet, ill-conditioned below ~2 degrees.
    static constexpr double kMinNormalAngle = 2.0 * 3.14159265358979323846 / 180.0;
    /// The two points' distances to the solved centre may differ by at most
    /// this factor (both lie on one sphere), as Cylinder.
    static constexpr double kMaxRadiusRatio = 3.0;

    Sphere() = default;
    Sphere(const Vector3<T>& center, T radius) {
        if (!center.allFinite()) detail::throw_invalid("Sphere: the centre must be finite");
        if (!(radius > T(0)) || !std::isfinite(double(radius)))
            detail::throw_invalid("Sphere: radius must be finite and > 0 (got " + std::to_string(double(radius)) + ")");
        center_ = center;
        radius_ = radius;
    }
    static Sphere from_raw(const Vector3<T>& c, T r) noexcept {
        Sphere s;
        s.center_ = c;
        s.radius_ = r;
        return s;
    }

    const Vector3<T>& center() const noexcept { return center_; }
    T radius() const noexcept { return radius_; }
    T signed_distance(const Vector3<T>& p) const noexcept { return (p - center_).norm() - radius_; }
    T distance(const Vector3<T>& p) const noexcept { return std::abs(signed_distance(p)); }

    template <class Isometry>
    Sphere transformed(const Isometry& motion) const {
        return from_raw(motion.rotation().template cast<T>() * center_ + motion.translation().template cast<T>(), radius_);
    }
    template <class U, class S2 = Solver, class N2 = NormalTerm>
    Sphere<U, S2, N2> cast() const {
        return Sphere<U, S2, N2>::from_raw(center_.template cast<U>(), U(radius_));
    }

    // ---- minimal solvers --------------------------------------------------

    /// The sphere through four points; nothing (and the defect in *why) when
    /// two coincide, three are collinear or all four are coplanar.
    static std::optional<Sphere> from_points(const Vector3<T>& a, const Vector3<T>& b, const Vector3<T>& c, const Vector3<T>& d,
                                             SampleDefect* why = nullptr) {
        using R = detail::Refuse;
        const Eigen::Vector3d p[4] = {a.template cast<double>(), b.template cast<double>(), c.template cast<double>(),
                                      d.template cast<double>()};
        double magnitude = 0.0;
        for (const auto& q : p) {
            if (!q.allFinite()) return R::with<std::optional<Sphere>>(SampleDefect::NonFinite, why);
            magnitude = std::max(magnitude, q.cwiseAbs().maxCoeff());
        }
        const double floor = detail::float_resolution(magnitude);
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j)
                if (!((p[i] - p[j]).norm() > floor)) return R::with<std::optional<Sphere>>(SampleDefect::Coincident, why);
        // No sphere holds three collinear points: every face must be a triangle.
        static constexpr int kFaces[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
        for (const auto& f : kFaces) {
            const Eigen::Vector3d u = p[f[1]] - p[f[0]], v = p[f[2]] - p[f[0]], w = p[f[2]] - p[f[1]];
            const double longest = std::max({u.norm(), v.norm(), w.norm()});
            if (!(u.cross(v).norm() > kMinTriangleSine * longest * longest))
                return R::with<std::optional<Sphere>>(SampleDefect::Collinear, why);
        }
        Eigen::Matrix3d m;
        Eigen::Vector3d rhs;
        double lengths = 1.0;
        for (int i = 0; i < 3; ++i) {
            const Eigen::Vector3d e = p[i + 1] - p[0];
            m.row(i) = e.transpose();
            rhs(i) = 0.5 * e.squaredNorm();
            lengths *= e.norm();
        }
        const double det = m.determinant();
        if (!(std::abs(det) > kMinVolumeSine * lengths)) return R::with<std::optional<Sphere>>(SampleDefect::Coplanar, why);
        const Eigen::Vector3d x = m.partialPivLu().solve(rhs);  // centre relative to the first point
        return finish(p[0] + x, x.norm(), why);
    }

    /// The sphere of two points with normals; nothing (and the defect) when the
    /// points coincide, the normals are (nearly) parallel, or the two points'
    /// distances to the centre disagree.
    static std::optional<Sphere> from_points_normals(const Vector3<T>& p1_, const Vector3<T>& n1_, const Vector3<T>& p2_,
                                                     const Vector3<T>& n2_, SampleDefect* why = nullptr) {
        using R = detail::Refuse;
        const Eigen::Vector3d p1 = p1_.template cast<double>(), p2 = p2_.template cast<double>();
        Eigen::Vector3d n1 = n1_.template cast<double>(), n2 = n2_.template cast<double>();
        const double l1 = n1.norm(), l2 = n2.norm();
        if (!p1.allFinite() || !p2.allFinite() || !(l1 > 0) || !(l2 > 0) || !std::isfinite(l1) || !std::isfinite(l2))
            return R::with<std::optional<Sphere>>(SampleDefect::NonFinite, why);
        n1 /= l1;
        n2 /= l2;
        const double magnitude = std::max(p1.cwiseAbs().maxCoeff(), p2.cwiseAbs().maxCoeff());
        if (!((p2 - p1).norm() > detail::float_resolution(magnitude))) return R::with<std::optional<Sphere>>(SampleDefect::Coincident, why);
        // Closest points of the lines p1 + s n1 and p2 + t n2.
        const double b = n1.dot(n2), den = 1.0 - b * b;
        if (!(den >= std::pow(std::sin(kMinNormalAngle), 2))) return R::with<std::optional<Sphere>>(SampleDefect::ParallelNormals, why);
        const Eigen::Vector3d w = p1 - p2;
        const double d = n1.dot(w), e = n2.dot(w);
        const double s = (b * e - d) / den, t = (e - b * d) / den;
        const Eigen::Vector3d centre = 0.5 * ((p1 + s * n1) + (p2 + t * n2));
        const double r1 = (p1 - centre).norm(), r2 = (p2 - centre).norm();
        if (!(std::max(r1, r2) <= kMaxRadiusRatio * std::min(r1, r2))) return R::with<std::optional<Sphere>>(SampleDefect::Inconsistent, why);
        return finish(centre, 0.5 * (r1 + r2), why);
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Sphere* out) {
        std::optional<Sphere> s;
        const auto p = [&](int k) { return view.point(sample[k]).template cast<T>().eval(); };
        if constexpr (Solver::kSampleSize == 4) {
            s = from_points(p(0), p(1), p(2), p(3));
        } else {
            const auto n = [&](int k) { return view.normal(sample[k]).template cast<T>().eval(); };
            s = from_points_normals(p(0), n(0), p(1), n(1));
        }
        if (!s) return 0;
        out[0] = *s;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// | |p - c| - r | for points [begin, begin + count); with the normal term,
    /// +inf where the point's normal is further than the angle from the
    /// radial direction (or not finite).
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float cx = float(center_.x()), cy = float(center_.y()), cz = float(center_.z()), r = float(radius_);
        Eigen::Map<Eigen::ArrayXf> o(out, Eigen::Index(count));
        const auto qx = pts.col(0).segment(begin, count).array() - cx;
        const auto qy = pts.col(1).segment(begin, count).array() - cy;
        const auto qz = pts.col(2).segment(begin, count).array() - cz;
        o = qx.square() + qy.square() + qz.square();
        kernels::sqrt_in_place(out, count);  // exact: the same bits wherever `out` lies
        if constexpr (NormalTerm::kEnabled) {
            const auto& nrm = view.normals();
            const float cos_max = float(std::cos(NormalTerm::kMaxAngleRad));
            constexpr float inf = std::numeric_limits<float>::infinity();
            for (Index k = 0; k < count; ++k) {
                const Index i = begin + k;
                const float dot = nrm(i, 0) * (pts(i, 0) - cx) + nrm(i, 1) * (pts(i, 1) - cy) + nrm(i, 2) * (pts(i, 2) - cz);
                const float dist = out[k];
                out[k] = std::abs(dot) >= cos_max * dist ? std::abs(dist - r) : inf;
            }
        } else {
            o = (o - r).abs();
        }
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal fits -------------------------------------------------

    struct Fit {
        Sphere sphere;
        /// Covariance of (c_x, c_y, c_z, r): sigma^2 (J^T J)^-1 at the solution.
        Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
        double rms = 0.0;
        double sigma = 0.0;  ///< sqrt(SSR / (N - 4))
        std::size_t points = 0;
        int iterations = 0;
        bool converged = false;
        double radius_stddev() const { return std::sqrt(covariance(3, 3)); }
    };

    /// Linear least squares of |p|^2 = 2 c.p + k (k = r^2 - |c|^2), centred
    /// and scaled; nothing for fewer than 4 points or coplanar ones.
    static std::optional<Sphere<double>> fit_algebraic(const PointsRef& points) {
        const Eigen::Index n = points.rows();
        if (n < 4 || !points.allFinite()) return std::nullopt;
        const Eigen::RowVector3d mean = points.colwise().mean();
        const Points3d q = points.rowwise() - mean;
        const double scale = std::sqrt(q.rowwise().squaredNorm().mean());
        if (!(scale > 0.0)) return std::nullopt;
        Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
        Eigen::Vector4d atb = Eigen::Vector4d::Zero();
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector3d x = q.row(i).transpose() / scale;
            const Eigen::Vector4d row(2 * x.x(), 2 * x.y(), 2 * x.z(), 1.0);
            ata.noalias() += row * row.transpose();
            atb.noalias() += row * x.squaredNorm();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(ata);
        if (!(eig.eigenvalues()(0) > 1e-10 * eig.eigenvalues()(3))) return std::nullopt;  // coplanar: rank 3
        const Eigen::Vector4d sol = ata.ldlt().solve(atb);
        const double r2 = sol.head<3>().squaredNorm() + sol(3);
        if (!(r2 > 0.0) || !std::isfinite(r2)) return std::nullopt;
        return Sphere<double>::from_raw(sol.head<3>() * scale + mean.transpose(), std::sqrt(r2) * scale);
    }

    /// Geometric least squares from `initial`, parameters (c, log r).
    static std::optional<Fit> fit_geometric(const PointsRef& points, const Sphere<double>& initial, int max_iterations = 30) {
        const Eigen::Index n = points.rows();
        if (n < 4 || !points.allFinite() || !(initial.radius() > 0.0)) return std::nullopt;
        using State = Eigen::Vector4d;  // (cx, cy, cz, log r)
        const auto evaluate = [&](const State& s) {
            detail::NormalEquations<4> ne;
            const double r = std::exp(s(3));
            for (Eigen::Index i = 0; i < n; ++i) {
                const Eigen::Vector3d d = points.row(i).transpose() - s.head<3>();
                const double dist = d.norm();
                if (!(dist > 0.0)) continue;  // a point at the centre has no direction
                ne.add(Eigen::Vector4d(-d.x() / dist, -d.y() / dist, -d.z() / dist, -r), dist - r);
            }
            return ne;
        };
        const auto retract = [](const State& s, const Eigen::Vector4d& delta) -> State { return s + delta; };
        const State start(initial.center().x(), initial.center().y(), initial.center().z(), std::log(initial.radius()));
        const auto lm = detail::levenberg_marquardt<4>(start, evaluate, retract, max_iterations, 1e-10);
        const double r = std::exp(lm.state(3));
        const Eigen::Vector3d c = lm.state.template head<3>();
        if (!lm.state.allFinite() || !(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        if (!c.cast<T>().allFinite() || !(T(r) > T(0)) || !std::isfinite(double(T(r)))) return std::nullopt;
        Fit f;
        f.sphere = from_raw(c.cast<T>(), T(r));
        f.points = lm.at_solution.count;
        const double ssr = lm.at_solution.cost;
        f.rms = std::sqrt(ssr / double(std::max<std::size_t>(f.points, 1)));
        const double sigma2 = f.points > 4 ? ssr / double(f.points - 4) : 0.0;
        f.sigma = std::sqrt(sigma2);
        Eigen::Matrix4d cov = detail::covariance_from_normal_equations<4>(lm.at_solution.jtj, sigma2);
        cov.row(3) *= r;  // from log r to r: dr = r d(log r)
        cov.col(3) *= r;
        f.covariance = cov;
        f.iterations = lm.iterations;
        f.converged = lm.converged;
        return f;
    }

    /// The algebraic fit, then the geometric one from it.
    static std::optional<Fit> fit(const PointsRef& points) {
        const auto a = fit_algebraic(points);
        if (!a) return std::nullopt;
        return fit_geometric(points, *a);
    }
    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices) {
        return fit(detail::gather_points(view, indices));
    }

    /// Engine hook: the geometric refit on the inliers, started at the hint.
    template <class View>
    static std::optional<Sphere> refit(const View& view, const std::vector<Index>& inliers, const Sphere& hint) {
        const auto f = fit_geometric(detail::gather_points(view, inliers), hint.template cast<double, SphereFromFourPoints, IgnoreNormals>());
        if (!f) return std::nullopt;
        return f->sphere;
    }

private:
    static std::optional<Sphere> finish(const Eigen::Vector3d& c, double r, SampleDefect* why) {
        if (!(r > 0.0) || !std::isfinite(r) || !c.allFinite() || !c.cast<T>().allFinite() || !std::isfinite(double(T(r))) ||
            !(T(r) > T(0)))
            return detail::Refuse::with<std::optional<Sphere>>(SampleDefect::NonFinite, why);
        if (why) *why = SampleDefect::None;
        return from_raw(c.cast<T>(), T(r));
    }

    Vector3<T> center_ = Vector3<T>::Zero();
    T radius_ = T(1);
};

}  // namespace shapesac
