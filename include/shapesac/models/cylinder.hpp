// shapesac/models/cylinder.hpp — the cylinder |(p - p0) x a| = r, |a| = 1, r > 0,
// optionally bounded along the axis by extents [t_min, t_max] from its inliers.
//
// Paper 003 finds cups as cylinders. PCL's cylinder is the model our users
// know; its faults, and what this model does instead:
//  - residual: | dist(p, axis) - r |, never d^2 - r^2 (which weights points
//    outside the surface more than those inside and biases r upwards);
//  - refit: Levenberg-Marquardt on (axis tilt in the tangent plane of the
//    unit sphere, axis shift, log r): the axis stays unit and r > 0 (PCL's
//    unconstrained refit can return negative radii or leave the radius range);
//  - normals: an optional angle test with its own threshold (the NormalTerm
//    parameter) that makes a point an outlier when its normal deviates from
//    the surface normal by more than the angle, instead of adding radians to
//    metres as PCL's normal_distance_weight does;
//  - degeneracy: scale-free tests (the angle between the sample normals, edge
//    lengths relative to the coordinates' float resolution).
// The minimal solver takes 2 points with normals. For a cup standing on a
// table (known axis) see upright_cylinder.hpp.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/scratch_buffer.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/cylinder_distance.hpp>
#include <shapesac/models/detail/fused_scoring.hpp>
#include <shapesac/models/cylinder/dense_range.hpp>
#include <shapesac/models/cylinder/normal_equations.hpp>
#include <shapesac/models/detail/levenberg_marquardt.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

/// N x 3 points in double.
using Points3d = Eigen::Matrix<double, Eigen::Dynamic, 3>;
/// Read-only N x 3 double points: a Points3d, or a map of scratch memory
/// (bound without a copy).
using PointsRef = Eigen::Ref<const Points3d>;

/// Residuals ignore the normals (the solver still needs them).
struct IgnoreNormals {
    static constexpr bool kEnabled = false;
    static constexpr double kMaxAngleRad = 0.0;
};

/// A point whose normal is more than MaxAngleDeg from the surface normal
/// (sign ignored) gets residual +inf: an outlier for every scorer, whatever the
/// distance threshold. Degrees only here, at the user's edge.
template <int MaxAngleDeg>
struct NormalAngleWithinDeg {
    static_assert(MaxAngleDeg > 0 && MaxAngleDeg < 90, "the normal angle threshold must be in (0, 90) degrees");
    static constexpr bool kEnabled = true;
    static constexpr double kMaxAngleRad = MaxAngleDeg * 3.14159265358979323846 / 180.0;
};

template <class T, class NormalTerm = IgnoreNormals>
class Cylinder {
public:
    using Scalar = T;
    using NormalTermType = NormalTerm;
    static constexpr std::size_t kSampleSize = 2;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = true;
    /// The sample normals must be at least this far from parallel (radians):
    /// the axis is their cross product, ill-conditioned below ~2 degrees.
    static constexpr double kMinNormalAngle = 2.0 * 3.14159265358979323846 / 180.0;
    /// The two points' distances to the solved axis may differ by at most this
    /// factor (a cheap consistency test: both must lie on the same circle).
    static constexpr double kMaxRadiusRatio = 3.0;

    Cylinder() = default;

    /// Throws on a non-finite point, a zero axis or a radius that is not > 0.
    Cylinder(const Vector3<T>& point, const Vector3<T>& axis, T radius) {
        const T len = axis.norm();
        if (!point.allFinite()) detail::throw_invalid("Cylinder: the axis point must be finite");
        if (!(len > T(0)) || !std::isfinite(double(len))) detail::throw_invalid("Cylinder: the axis must be finite and non-zero");
        if (!(radius > T(0)) || !std::isfinite(double(radius)))
            detail::throw_invalid("Cylinder: radius must be finite and > 0 (got " + std::to_string(double(radius)) + ")");
        point_ = point;
        axis_ = axis / len;
        radius_ = radius;
    }

    static Cylinder from_raw(const Vector3<T>& point, const Vector3<T>& unit_axis, T radius) noexcept {
        Cylinder c;
        c.point_ = point;
        c.axis_ = unit_axis;
        c.radius_ = radius;
        return c;
    }

    const Vector3<T>& point() const noexcept { return point_; }
    const Vector3<T>& axis() const noexcept { return axis_; }
    T radius() const noexcept { return radius_; }

    /// Bounded: extents [t_min, t_max] along the axis, measured from point().
    bool bounded() const noexcept { return bounded_; }
    T extent_min() const noexcept { return t_min_; }
    T extent_max() const noexcept { return t_max_; }
    T length() const noexcept { return bounded_ ? t_max_ - t_min_ : std::numeric_limits<T>::infinity(); }
    Vector3<T> bottom() const noexcept { return point_ + t_min_ * axis_; }
    Vector3<T> top() const noexcept { return point_ + t_max_ * axis_; }
    Cylinder with_extents(T t_min, T t_max) const {
        if (!(t_min <= t_max) || !std::isfinite(double(t_min)) || !std::isfinite(double(t_max)))
            detail::throw_invalid("Cylinder::with_extents: need finite t_min <= t_max");
        Cylinder c = *this;
        c.bounded_ = true;
        c.t_min_ = t_min;
        c.t_max_ = t_max;
        return c;
    }
    Cylinder unbounded() const noexcept {
        Cylinder c = *this;
        c.bounded_ = false;
        c.t_min_ = c.t_max_ = T(0);
        return c;
    }

    T distance_to_axis(const Vector3<T>& p) const noexcept { return (p - point_).cross(axis_).norm(); }
    /// | dist(p, axis) - r | (the residual).
    T distance(const Vector3<T>& p) const noexcept { return std::abs(distance_to_axis(p) - radius_); }
    /// Distance to the finite lateral surface (the infinite one when unbounded).
    T bounded_distance(const Vector3<T>& p) const noexcept {
        const T radial = distance_to_axis(p) - radius_;
        if (!bounded_) return std::abs(radial);
        const T t = (p - point_).dot(axis_);
        const T beyond = t < t_min_ ? t_min_ - t : (t > t_max_ ? t - t_max_ : T(0));
        return std::sqrt(radial * radial + beyond * beyond);
    }
    /// Unsigned angle between the axes, in [0, pi/2].
    T angle_to(const Cylinder& other) const noexcept {
        return T(std::atan2(double(axis_.cross(other.axis_).norm()), std::abs(double(axis_.dot(other.axis_)))));
    }

    /// The cylinder moved by a rigid motion (q = R p + t).
    template <class Isometry>
    Cylinder transformed(const Isometry& motion) const {
        const Matrix3<T> r = motion.rotation().template cast<T>();
        const Vector3<T> t = motion.translation().template cast<T>();
        Cylinder c = *this;
        c.point_ = r * point_ + t;
        c.axis_ = r * axis_;
        return c;
    }

    template <class U, class N2 = NormalTerm>
    Cylinder<U, N2> cast() const {
        auto c = Cylinder<U, N2>::from_raw(point_.template cast<U>(), axis_.template cast<U>(), U(radius_));
        return bounded_ ? c.with_extents(U(t_min_), U(t_max_)) : c;
    }

    // ---- minimal solver -------------------------------------------------

    /// The cylinder through two points with their surface normals: the axis is
    /// n1 x n2; in the plane orthogonal to it, the normal lines through the
    /// points meet on the axis. Nothing when the normals are (nearly)
    /// parallel, the points coincide, or the points' radii disagree.
    static std::optional<Cylinder> from_points_normals(const Vector3<T>& p1_, const Vector3<T>& n1_, const Vector3<T>& p2_,
                                                       const Vector3<T>& n2_) {
        const Eigen::Vector3d p1 = p1_.template cast<double>(), p2 = p2_.template cast<double>();
        Eigen::Vector3d n1 = n1_.template cast<double>(), n2 = n2_.template cast<double>();
        const double l1 = n1.norm(), l2 = n2.norm();
        if (!(l1 > 0) || !(l2 > 0) || !p1.allFinite() || !p2.allFinite() || !std::isfinite(l1) || !std::isfinite(l2)) return std::nullopt;
        n1 /= l1;
        n2 /= l2;
        const double magnitude = std::max(p1.cwiseAbs().maxCoeff(), p2.cwiseAbs().maxCoeff());
        if (!((p2 - p1).norm() > detail::float_resolution(magnitude))) return std::nullopt;
        const Eigen::Vector3d cross = n1.cross(n2);
        const double s = cross.norm();
        if (!(s >= std::sin(kMinNormalAngle))) return std::nullopt;
        const Eigen::Vector3d a = cross / s;
        // Make the normals exactly orthogonal to the axis (they are, up to rounding).
        n1 = (n1 - n1.dot(a) * a).normalized();
        n2 = (n2 - n2.dot(a) * a).normalized();
        const Eigen::Vector3d b = (p2 - p2.dot(a) * a) - (p1 - p1.dot(a) * a);
        const double c = n1.dot(n2), det = 1.0 - c * c;
        const double s1 = (n1.dot(b) - c * n2.dot(b)) / det, s2 = (c * n1.dot(b) - n2.dot(b)) / det;
        const double r1 = std::abs(s1), r2 = std::abs(s2);
        const double r = 0.5 * (r1 + r2);
        if (!(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        if (std::max(r1, r2) > kMaxRadiusRatio * std::min(r1, r2)) return std::nullopt;
        const Eigen::Vector3d on_axis = (p1 - p1.dot(a) * a) + s1 * n1 + (0.5 * (p1 + p2)).dot(a) * a;
        // Beyond T's range the cast would give an infinite model (fuzz_consensus).
        if (!on_axis.cast<T>().allFinite() || !(T(r) > T(0)) || !std::isfinite(double(T(r)))) return std::nullopt;
        return from_raw(on_axis.cast<T>(), a.cast<T>(), T(r));
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Cylinder* out) {
        const auto c = from_points_normals(view.point(sample[0]).template cast<T>(), view.normal(sample[0]).template cast<T>(),
                                           view.point(sample[1]).template cast<T>(), view.normal(sample[1]).template cast<T>());
        if (!c) return 0;
        out[0] = *c;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// | |(p - p0) x a| - r | for points [begin, begin + count) (unbounded;
    /// a bounded cylinder measures to its finite lateral surface, as
    /// bounded_distance); with the normal term, +inf where the point's normal
    /// is further than the angle from the radial direction (or not finite).
    /// The kernel (kernels/cylinder_distance.hpp) gives the same bits on
    /// every CPU: correctly rounded square roots, no FMA contraction.
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float* x = pts.col(0).data() + begin;
        const float* y = pts.col(1).data() + begin;
        const float* z = pts.col(2).data() + begin;
        const kernels::CylinderCoefficients c{float(point_.x()), float(point_.y()), float(point_.z()), float(axis_.x()), float(axis_.y()),
                                              float(axis_.z()),  float(radius_),    bounded_,          float(t_min_),    float(t_max_)};
        if constexpr (NormalTerm::kEnabled) {
            const auto& nrm = view.normals();
            const float cos_max = float(std::cos(NormalTerm::kMaxAngleRad));
            kernels::cylinder_residuals_facing(x, y, z, nrm.col(0).data() + begin, nrm.col(1).data() + begin, nrm.col(2).data() + begin,
                                               count, c, cos_max * cos_max, out);
        } else {
            kernels::cylinder_residuals(x, y, z, count, c, out);
        }
    }

private:
    static constexpr Eigen::Index kFirstSolvePoints = 2048;  ///< refit(): points of the first solve
    /// fit_unbounded() stops after a step that lowers the cost by at most
    /// this fraction. Gauss-Newton converges linearly on a noisy surface (each
    /// step 20-100x shorter than the last on the mug scene), so after such a
    /// step the solution moves by well under a micrometre or microradian,
    /// hundreds of times below the fit's own standard errors; the 1e-12 of
    /// the generic loop would add evaluations that change nothing a user can
    /// see.
    static constexpr double kRefitRelativeDecrease = 1e-6;

public:
    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal refit -----------------------------------------------

    /// Points gathered into scratch memory, read-only.
    using PointsMap = Eigen::Map<const Points3d>;

    struct Fit {
        Cylinder cylinder;  ///< bounded by the densest run of the points' positions along the axis
        /// Covariance of (tilt along u, tilt along v [rad], axis shift along u,
        /// shift along v [m], radius [m]) at point() = the foot of the points'
        /// centroid: sigma^2 (J^T J)^-1 at the solution.
        Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();
        Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  ///< the tangent basis of `covariance`
        /// The solution's axis point and unit axis in double, before the cast to T.
        Eigen::Vector3d solved_point = Eigen::Vector3d::Zero(), solved_axis = Eigen::Vector3d::UnitZ();
        double rms = 0.0;
        double sigma = 0.0;  ///< sqrt(SSR / (N - 5))
        std::size_t points = 0;
        int iterations = 0;
        bool converged = false;
        /// Standard deviation of the radius and of the axis direction (radians).
        double radius_stddev() const { return std::sqrt(covariance(4, 4)); }
        double axis_stddev() const { return std::sqrt(covariance(0, 0) + covariance(1, 1)); }
    };

    /// Geometric least squares of | |(p - p0) x a| - r | from `initial`.
    static std::optional<Fit> fit(const PointsRef& points, const Cylinder& initial, int max_iterations = 30) {
        auto f = fit_unbounded(points, initial, max_iterations);
        if (f && !bound_by_points(points, *f)) return std::nullopt;
        return f;
    }

    /// The refit without the extents (the axial range of the points, a sort):
    /// refit()'s intermediate solutions need only the infinite surface.
    static std::optional<Fit> fit_unbounded(const PointsRef& points, const Cylinder& initial, int max_iterations = 30) {
        const Eigen::Index n = points.rows();
        if (n < 5 || !points.allFinite()) return std::nullopt;
        const Eigen::Vector3d centroid = points.colwise().mean().transpose();
        struct State {
            Eigen::Vector3d p0, a;
            double log_r;
        };
        const auto recentre = [&](State s) {
            s.p0 += (centroid - s.p0).dot(s.a) * s.a;
            return s;
        };
        // The normal equations at s (models/cylinder/normal_equations.hpp).
        const auto evaluate = [&](const State& s) {
            const auto [u, v] = detail::complete_basis(s.a);
            return detail::cylinder_normal_equations(points.col(0).data(), points.col(1).data(), points.col(2).data(),
                                                     std::ptrdiff_t(n), s.p0, s.a, u, v, std::exp(s.log_r));
        };
        const auto retract = [&](const State& s, const Eigen::Matrix<double, 5, 1>& dx) {
            const auto [u, v] = detail::complete_basis(s.a);
            State next;
            next.a = (s.a + dx(0) * u + dx(1) * v).normalized();
            next.p0 = s.p0 + dx(2) * u + dx(3) * v;
            next.log_r = s.log_r + dx(4);
            return recentre(next);
        };
        const Eigen::Vector3d a0 = initial.axis().template cast<double>().normalized();
        if (!a0.allFinite() || !(initial.radius() > T(0))) return std::nullopt;
        const State start = recentre(State{initial.point().template cast<double>(), a0, std::log(double(initial.radius()))});
        const auto lm = detail::levenberg_marquardt<5>(start, evaluate, retract, max_iterations, kRefitRelativeDecrease);
        const State& s = lm.state;
        const double r = std::exp(s.log_r);
        if (!s.p0.allFinite() || !s.a.allFinite() || !(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        // Solved in double, stored in T: a solution beyond T's range (points near
        // FLT_MAX, found by fuzz_consensus) would become infinite in the cast.
        if (!s.p0.template cast<T>().allFinite() || !(T(r) > T(0)) || !std::isfinite(double(T(r)))) return std::nullopt;

        Fit f;
        f.cylinder = from_raw(s.p0.template cast<T>(), s.a.template cast<T>(), T(r));
        f.solved_point = s.p0;
        f.solved_axis = s.a;
        f.points = std::size_t(lm.at_solution.count);
        const double ssr = lm.at_solution.cost;
        f.rms = std::sqrt(ssr / double(std::max<std::size_t>(f.points, 1)));
        const double sigma2 = f.points > 5 ? ssr / double(f.points - 5) : 0.0;
        f.sigma = std::sqrt(sigma2);
        std::tie(f.u, f.v) = detail::complete_basis(s.a);
        const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(lm.at_solution.jtj);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
            Eigen::Matrix<double, 5, 5> cov = sigma2 * ldlt.solve(Eigen::Matrix<double, 5, 5>::Identity());
            // From log r to r: d r = r d(log r).
            cov.row(4) *= r;
            cov.col(4) *= r;
            f.covariance = cov;
        } else {
            f.covariance.setConstant(std::numeric_limits<double>::infinity());
        }
        f.iterations = lm.iterations;
        f.converged = lm.converged;
        return f;
    }

    /// Bounds f's cylinder by the densest run of the points' positions along
    /// its axis (detail::dense_range); false when that range leaves T's range.
    static bool bound_by_points(const PointsRef& points, Fit& f) {
        const Eigen::Vector3d& p0 = f.solved_point;
        const Eigen::Vector3d& a = f.solved_axis;
        // In T: the extents are stored in T, and a float sort is 3 radix
        // passes where a double one is 8. (A position beyond T's range
        // becomes infinite, still ordered, and is refused below.)
        // A plain loop over the columns (Eigen's rowwise difference times a
        // ran scalar through the stack, 14 % of a mug fit).
        const std::ptrdiff_t n = std::ptrdiff_t(points.rows());
        thread_local std::vector<T> along;  // keeps its memory (core/scratch_buffer.hpp)
        along.resize(static_cast<std::size_t>(n));
        const double* x = points.col(0).data();
        const double* y = points.col(1).data();
        const double* z = points.col(2).data();
        const double px = p0.x(), py = p0.y(), pz = p0.z(), ax = a.x(), ay = a.y(), az = a.z();
        T* out = along.data();
        for (std::ptrdiff_t i = 0; i < n; ++i) out[i] = T((x[i] - px) * ax + (y[i] - py) * ay + (z[i] - pz) * az);
        const auto [t_min, t_max] = detail::dense_range(along);
        detail::trim_vector(along);
        if (!std::isfinite(double(T(t_min))) || !std::isfinite(double(T(t_max)))) return false;
        f.cylinder = f.cylinder.with_extents(T(t_min), T(t_max));
        return true;
    }

    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices, const Cylinder& initial) {
        return fit(gather(view, indices), initial);
    }

    /// Engine hook: the geometric refit on the inliers, started at the hint;
    /// then twice more on the points of the view within the inliers' largest
    /// residual of the refitted (unbounded) cylinder. A minimal-sample
    /// hypothesis with a tilted axis selects a tilted subset of the surface
    /// (on a short, wide cylinder the tilt stays inside the band), and a least
    /// squares fit on that subset alone reproduces the tilt.
    template <class View>
    static std::optional<Cylinder> refit(const View& view, const std::vector<Index>& inliers, const Cylinder& hint) {
        // Every array lives in this thread's RefitScratch: no allocation, and
        // no page faults, once the first refit has sized it.
        RefitScratch& scratch = refit_scratch();
        const struct TrimOnReturn {
            RefitScratch& s;
            ~TrimOnReturn() { s.trim(); }
        } trim_on_return{scratch};
        // Only the solution returned is bounded (one sort of its points'
        // positions along the axis, not one per pass).
        PointsMap points = gather_into(scratch.points, view, inliers);
        // The first solve starts at a minimal-sample hypothesis; its first
        // steps need no more than an evenly strided subset of the inliers
        // (the grown sets below refine it on every point, from near the
        // optimum, in fewer steps), so the costly early steps of the solve
        // from a rough start touch only the subset.
        std::optional<Fit> f;
        bool on_all = true;  // whether f was solved on every point of `points`
        if (points.rows() > 2 * kFirstSolvePoints) {
            f = fit_unbounded(strided(points, scratch.subset), hint);
            on_all = !f;
        }
        if (!f) f = fit_unbounded(points, hint);
        const auto bounded = [&]() -> std::optional<Cylinder> {
            if (f && !on_all) {
                // No grown set was solved: the subset's solution, polished on all points.
                if (auto all = fit_unbounded(points, f->cylinder)) f = all;
                on_all = true;
            }
            if (!f || !bound_by_points(points, *f)) return std::nullopt;
            return f->cylinder;
        };
        if (!f || inliers.empty()) return bounded();
        const float band = float(largest_distance(points, hint));
        const Index n = view.size();
        std::vector<float>& r = scratch.residuals;
        r.resize(std::size_t(std::min<Index>(n, 4096)));
        std::vector<Index>& grown = scratch.grown;
        std::vector<Index>& previous = scratch.previous;
        previous.clear();
        for (int pass = 0; pass < 2; ++pass) {
            const Cylinder current = f->cylinder.unbounded();
            grown.clear();
            for (Index begin = 0; begin < n; begin += Index(r.size())) {
                const Index count = std::min<Index>(Index(r.size()), n - begin);
                current.residuals(view, begin, count, r.data());
                for (Index k = 0; k < count; ++k)
                    if (r[k] <= band) grown.push_back(begin + k);
            }
            if (grown.size() < inliers.size() / 2) break;
            // The same points as the last pass: f is already their fit (a
            // second solve from it would only confirm it).
            if (pass > 0 && grown == previous) break;
            const PointsMap grown_points = gather_into(scratch.grown_points, view, grown);
            // The first grown set only decides the second: like the first
            // solve, it is solved on an evenly strided subset (the second
            // is solved on every point, or bounded() polishes on them).
            const bool subset = pass == 0 && grown_points.rows() > 2 * kFirstSolvePoints;
            auto again = subset ? fit_unbounded(strided(grown_points, scratch.subset), current) : fit_unbounded(grown_points, current);
            if (!again) break;
            f = again;
            on_all = !subset;
            // The grown set becomes the current one (the buffers trade places).
            scratch.points.swap(scratch.grown_points);
            new (&points) PointsMap(grown_points.data(), grown_points.rows(), 3);  // Eigen's way to re-seat a Map
            previous.swap(grown);
        }
        return bounded();
    }

    /// Every (rows / kFirstSolvePoints)-th row: between kFirstSolvePoints
    /// and 2 kFirstSolvePoints rows of a larger set, spread over all of it,
    /// in `buffer`.
    static PointsMap strided(const PointsRef& points, detail::ScratchBuffer<double>& buffer) {
        const Eigen::Index stride = std::max<Eigen::Index>(1, points.rows() / kFirstSolvePoints);
        const Eigen::Index rows = points.rows() / stride;
        double* out = buffer.get(std::size_t(3 * std::max<Eigen::Index>(rows, 1)));
        for (int c = 0; c < 3; ++c) {
            const double* in = points.col(c).data();
            for (Eigen::Index k = 0; k < rows; ++k) out[c * rows + k] = in[k * stride];
        }
        return PointsMap(out, rows, 3);
    }

    /// The largest | dist(p, axis) - r | of the points to c's infinite surface.
    static double largest_distance(const PointsRef& points, const Cylinder& c) {
        return detail::largest_surface_distance(points, c.point().template cast<double>(), c.axis().template cast<double>().normalized(),
                                                double(c.radius()));
    }

    template <class View>
    static Points3d gather(const View& view, const std::vector<Index>& indices) {
        Points3d p(Eigen::Index(indices.size()), 3);
        const auto& pts = view.points();
        for (std::size_t k = 0; k < indices.size(); ++k)
            for (int c = 0; c < 3; ++c) p(Eigen::Index(k), c) = double(pts(indices[k], c));
        return p;
    }

private:
    /// refit()'s arrays, one set per thread, kept between calls (see
    /// core/scratch_buffer.hpp): allocated per refit, they were freed to the
    /// top of the heap, given back to the kernel and page-faulted again on
    /// the next refit.
    struct RefitScratch {
        detail::ScratchBuffer<double> points, grown_points, subset;  ///< column-major n x 3
        std::vector<Index> grown, previous;
        std::vector<float> residuals;
        /// Each array keeps at most detail::kKeptScratchBytes after a refit.
        void trim() noexcept {
            for (auto* b : {&points, &grown_points, &subset}) b->trim(detail::kKeptScratchBytes);
            detail::trim_vector(grown);
            detail::trim_vector(previous);
        }
    };
    static RefitScratch& refit_scratch() {
        thread_local RefitScratch scratch;
        return scratch;
    }

    /// The indexed points, in double, column-major in `buffer`.
    template <class View>
    static PointsMap gather_into(detail::ScratchBuffer<double>& buffer, const View& view, const std::vector<Index>& indices) {
        const std::size_t n = indices.size();
        double* out = buffer.get(3 * std::max<std::size_t>(n, 1));
        const auto& pts = view.points();
        for (std::size_t k = 0; k < n; ++k)
            for (int c = 0; c < 3; ++c) out[std::size_t(c) * n + k] = double(pts(indices[k], c));
        return PointsMap(out, Eigen::Index(n), 3);
    }

private:
    Vector3<T> point_ = Vector3<T>::Zero();
    Vector3<T> axis_ = Vector3<T>::UnitZ();
    T radius_ = T(1);
    bool bounded_ = false;
    T t_min_ = T(0), t_max_ = T(0);
};

}  // namespace shapesac
