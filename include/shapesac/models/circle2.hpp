// shapesac/models/circle2.hpp — the 2-D circle |p - c| = r, r > 0.
//
// Paper 003 (GetLocationCup) locates a cup on the table by fitting a circle
// to the cup's points projected onto the table plane. As an engine model the
// circle reads the x and y columns of the view and ignores z: move the cloud
// into the table frame first (models/table_frame.hpp, paper 003 Step 3), where
// z is the height above the table. Fits:
//   from_points     the circumcircle of 3 points (the minimal solver)
//   fit_algebraic   Kasa's linear fit (Kasa 1976): min sum (|p|^2 + D x + E y + F)^2;
//                   fast, but biased towards small radii on short arcs
//   fit_geometric   Levenberg-Marquardt on the geometric residual |p - c| - r
//                   over (c, log r), so r stays positive; with covariance
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/exact_sqrt.hpp>
#include <shapesac/models/detail/fused_scoring.hpp>
#include <shapesac/models/detail/levenberg_marquardt.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace shapesac {

template <class T>
using Vector2 = Eigen::Matrix<T, 2, 1>;

/// N x 2 points in double (what the fits take).
using Points2d = Eigen::Matrix<double, Eigen::Dynamic, 2>;

template <class T>
class Circle2 {
public:
    using Scalar = T;
    static constexpr std::size_t kSampleSize = 3;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;
    /// Smallest sine of every angle of the sample triangle (scale-free, as Plane).
    static constexpr double kMinSampleSine = 1e-3;

    Circle2() = default;
    Circle2(const Vector2<T>& center, T radius) : center_(center), radius_(radius) {
        if (!center.allFinite()) detail::throw_invalid("Circle2: center must be finite");
        if (!(radius > T(0)) || !std::isfinite(double(radius)))
            detail::throw_invalid("Circle2: radius must be finite and > 0 (got " + std::to_string(double(radius)) + ")");
    }

    const Vector2<T>& center() const noexcept { return center_; }
    T radius() const noexcept { return radius_; }
    T signed_distance(const Vector2<T>& p) const noexcept { return (p - center_).norm() - radius_; }
    T distance(const Vector2<T>& p) const noexcept { return std::abs(signed_distance(p)); }

    template <class U>
    Circle2<U> cast() const {
        return Circle2<U>::from_raw(center_.template cast<U>(), U(radius_));
    }
    static Circle2 from_raw(const Vector2<T>& c, T r) noexcept {
        Circle2 out;
        out.center_ = c;
        out.radius_ = r;
        return out;
    }

    // ---- minimal solver -------------------------------------------------

    /// The circle through three points, or nothing when they are coincident
    /// or (nearly) collinear: every angle of the triangle must have a sine of
    /// at least kMinSampleSine, so the test is the same at every scale.
    static std::optional<Circle2> from_points(const Vector2<T>& a, const Vector2<T>& b, const Vector2<T>& c) {
        const Eigen::Vector2d pa = a.template cast<double>(), pb = b.template cast<double>(), pc = c.template cast<double>();
        const Eigen::Vector2d ab = pb - pa, ac = pc - pa, bc = pc - pb;
        const double lab = ab.norm(), lac = ac.norm(), lbc = bc.norm();
        const double magnitude = std::max({pa.cwiseAbs().maxCoeff(), pb.cwiseAbs().maxCoeff(), pc.cwiseAbs().maxCoeff()});
        const double ulp_floor = 4.0 * double(std::numeric_limits<float>::epsilon()) * magnitude;
        if (!(std::min({lab, lac, lbc}) > ulp_floor)) return std::nullopt;
        const double cross = ab.x() * ac.y() - ab.y() * ac.x();  // twice the signed area
        // 2 area = l1 l2 sin(angle between them); the smallest angle is opposite
        // the shortest edge, bounded through the two longest edges.
        const double longest = std::max({lab, lac, lbc});
        if (!(std::abs(cross) > kMinSampleSine * longest * longest) || !std::isfinite(cross)) return std::nullopt;
        // Circumcentre relative to a: solves 2 [ab; ac] x = [|ab|^2; |ac|^2].
        const double d = 2.0 * cross;
        const Eigen::Vector2d x((ac.y() * lab * lab - ab.y() * lac * lac) / d, (ab.x() * lac * lac - ac.x() * lab * lab) / d);
        const double r = x.norm();
        if (!(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        return from_raw((pa + x).cast<T>(), T(r));
    }

    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Circle2* out) {
        const auto p = [&](int k) { return Vector2<T>(T(view.point(sample[k]).x()), T(view.point(sample[k]).y())); };
        const auto c = from_points(p(0), p(1), p(2));
        if (!c) return 0;
        out[0] = *c;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// | |(x, y) - c| - r | for points [begin, begin + count).
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float cx = float(center_.x()), cy = float(center_.y()), r = float(radius_);
        Eigen::Map<Eigen::ArrayXf> o(out, Eigen::Index(count));
        o = (pts.col(0).segment(begin, count).array() - cx).square() + (pts.col(1).segment(begin, count).array() - cy).square();
        kernels::sqrt_in_place(out, count);  // exact: the same bits wherever `out` lies
        o = (o - r).abs();
    }

    SHAPESAC_FUSED_SCORING_FROM_RESIDUALS

    // ---- non-minimal fits -------------------------------------------------

    struct Fit {
        Circle2<T> circle;
        /// Covariance of (c_x, c_y, r): sigma^2 (J^T J)^-1 at the solution
        /// (geometric fit); for the algebraic fit the same formula evaluated at
        /// its solution.
        Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
        double rms = 0.0;    ///< root-mean-square geometric residual
        double sigma = 0.0;  ///< noise estimate sqrt(SSR / (N - 3))
        std::size_t points = 0;
        int iterations = 0;
        bool converged = true;
    };

    /// Kasa's algebraic fit, centred and scaled for conditioning. Nothing for
    /// fewer than 3 points or collinear ones.
    static std::optional<Fit> fit_algebraic(const Points2d& points) {
        const Eigen::Index n = points.rows();
        if (n < 3 || !points.allFinite()) return std::nullopt;
        const Eigen::RowVector2d mean = points.colwise().mean();
        const Points2d q = points.rowwise() - mean;
        const double scale = std::sqrt(q.rowwise().squaredNorm().mean());
        if (!(scale > 0.0)) return std::nullopt;
        Eigen::Matrix<double, Eigen::Dynamic, 3> a(n, 3);
        a.col(0) = q.col(0) / scale;
        a.col(1) = q.col(1) / scale;
        a.col(2).setOnes();
        const Eigen::VectorXd b = -(a.col(0).array().square() + a.col(1).array().square()).matrix();
        const Eigen::Matrix3d ata = a.transpose() * a;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ata);
        // Collinear points make the design rank 2.
        if (!(eig.eigenvalues()(0) > 1e-10 * eig.eigenvalues()(2))) return std::nullopt;
        const Eigen::Vector3d def = ata.ldlt().solve(a.transpose() * b);
        const Eigen::Vector2d c(-def(0) / 2.0, -def(1) / 2.0);
        const double r2 = c.squaredNorm() - def(2);
        if (!(r2 > 0.0) || !std::isfinite(r2)) return std::nullopt;
        const Eigen::Vector2d center = c * scale + mean.transpose();
        return finish(points, center, std::sqrt(r2) * scale, 0, true);
    }

    /// Geometric least squares from `initial` (e.g. the algebraic fit or a
    /// RANSAC hypothesis). Parameters (c_x, c_y, log r): r > 0 always.
    static std::optional<Fit> fit_geometric(const Points2d& points, const Circle2<double>& initial, int max_iterations = 30) {
        const Eigen::Index n = points.rows();
        if (n < 3 || !points.allFinite()) return std::nullopt;
        using State = Eigen::Vector3d;  // (cx, cy, log r)
        const auto evaluate = [&](const State& s) {
            detail::NormalEquations<3> ne;
            const double r = std::exp(s(2));
            for (Eigen::Index i = 0; i < n; ++i) {
                const Eigen::Vector2d d = points.row(i).transpose() - s.head<2>();
                const double dist = d.norm();
                if (!(dist > 0.0)) continue;  // a point at the centre has no direction
                ne.add(Eigen::Vector3d(-d.x() / dist, -d.y() / dist, -r), dist - r);
            }
            return ne;
        };
        const auto retract = [](const State& s, const Eigen::Vector3d& delta) -> State { return s + delta; };
        const State start(initial.center().x(), initial.center().y(), std::log(initial.radius()));
        const auto lm = detail::levenberg_marquardt<3>(start, evaluate, retract, max_iterations);
        const double r = std::exp(lm.state(2));
        if (!lm.state.allFinite() || !(r > 0.0) || !std::isfinite(r)) return std::nullopt;
        auto f = finish(points, lm.state.template head<2>(), r, lm.iterations, lm.converged);
        return f;
    }

    /// Algebraic fit, then the geometric refinement from it.
    static std::optional<Fit> fit(const Points2d& points) {
        const auto a = fit_algebraic(points);
        if (!a) return std::nullopt;
        return fit_geometric(points, a->circle.template cast<double>());
    }

    /// Engine hook: geometric refit on the inliers' (x, y), started at the hint.
    template <class View>
    static std::optional<Circle2> refit(const View& view, const std::vector<Index>& inliers, const Circle2& hint) {
        const auto f = fit_geometric(gather_xy(view, inliers), hint.template cast<double>(), 30);
        if (!f) return std::nullopt;
        return f->circle;
    }

    template <class View>
    static Points2d gather_xy(const View& view, const std::vector<Index>& indices) {
        Points2d p(Eigen::Index(indices.size()), 2);
        const auto& pts = view.points();
        for (std::size_t k = 0; k < indices.size(); ++k) {
            p(Eigen::Index(k), 0) = double(pts(indices[k], 0));
            p(Eigen::Index(k), 1) = double(pts(indices[k], 1));
        }
        return p;
    }

private:
    /// Residual statistics and covariance sigma^2 (J^T J)^-1 in (cx, cy, r).
    static std::optional<Fit> finish(const Points2d& points, const Eigen::Vector2d& c, double r, int iterations, bool converged) {
        const Eigen::Index n = points.rows();
        Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
        double ssr = 0.0;
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::Vector2d d = points.row(i).transpose() - c;
            const double dist = d.norm();
            if (!(dist > 0.0)) continue;
            const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
            jtj.noalias() += j * j.transpose();
            ssr += (dist - r) * (dist - r);
        }
        Fit f;
        f.circle = Circle2<T>::from_raw(c.cast<T>(), T(r));
        f.points = std::size_t(n);
        f.rms = std::sqrt(ssr / double(n));
        const double sigma2 = n > 3 ? ssr / double(n - 3) : 0.0;
        f.sigma = std::sqrt(sigma2);
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(jtj);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive())
            f.covariance = sigma2 * ldlt.solve(Eigen::Matrix3d::Identity());
        else
            f.covariance.setConstant(std::numeric_limits<double>::infinity());
        f.iterations = iterations;
        f.converged = converged;
        return f;
    }

    Vector2<T> center_ = Vector2<T>::Zero();
    T radius_ = T(1);
};

}  // namespace shapesac
