// shapesac/models/plane.hpp — the plane model n·p + d = 0 with |n| = 1.
//
// What the sample-consensus engine needs from a model: a minimal solver that
// may refuse a degenerate sample, a batch residual over the cloud (one
// vectorised pass, no per-point virtual call), and a non-minimal refit. The
// refit is PCA with centred double accumulation and also reports the
// parameters' covariance so a SLAM back end can use the plane as a landmark.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/kernels/plane_batch.hpp>
#include <shapesac/kernels/plane_distance.hpp>
#include <shapesac/kernels/plane_moments.hpp>
#include <shapesac/kernels/truncated_square.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

namespace shapesac {

template <class T>
class Plane {
public:
    using Scalar = T;
    static constexpr std::size_t kSampleSize = 3;   ///< points in a minimal sample
    static constexpr std::size_t kMaxSolutions = 1; ///< hypotheses per minimal sample
    static constexpr bool kNeedsNormals = false;

    /// Smallest sine of the angle at the sample's first point (between the two
    /// edges) that still counts as a triangle. Scale-free: the same test holds
    /// for millimetre and kilometre samples.
    static constexpr double kMinSampleSine = 1e-4;

    Plane() = default;

    /// n·p + offset = 0. The normal is normalised; a zero or non-finite normal throws.
    Plane(const Vector3<T>& normal, T offset) {
        const T length = normal.norm();
        if (!(length > T(0)) || !std::isfinite(double(length)) || !std::isfinite(double(offset)))
            detail::throw_invalid("Plane: the normal must be finite and non-zero");
        normal_ = normal / length;
        offset_ = offset / length;
    }

    /// The plane through `point` with normal `normal`.
    static Plane through(const Vector3<T>& point, const Vector3<T>& normal) {
        const Vector3<T> n = normal.normalized();
        return Plane(n, -n.dot(point));
    }

    const Vector3<T>& normal() const noexcept { return normal_; }
    T offset() const noexcept { return offset_; }
    /// (a, b, c, d) with a x + b y + c z + d = 0, as PCL prints planes.
    Eigen::Matrix<T, 4, 1> coefficients() const { return (Eigen::Matrix<T, 4, 1>() << normal_, offset_).finished(); }

    T signed_distance(const Vector3<T>& p) const noexcept { return normal_.dot(p) + offset_; }
    T distance(const Vector3<T>& p) const noexcept { return std::abs(signed_distance(p)); }
    Vector3<T> project(const Vector3<T>& p) const noexcept { return p - signed_distance(p) * normal_; }
    /// The point of the plane closest to the origin.
    Vector3<T> origin_foot() const noexcept { return -offset_ * normal_; }

    /// The same plane with the normal pointing the other way.
    Plane flipped() const noexcept { return from_raw(-normal_, -offset_); }
    /// Oriented so that n·v >= 0 (e.g. v = the direction to the camera).
    Plane oriented_toward(const Vector3<T>& v) const noexcept { return normal_.dot(v) < T(0) ? flipped() : *this; }

    /// The plane moved by a rigid motion: if q = R p + t then the image plane
    /// holds every q whose p was on this plane.
    template <class Isometry>
    Plane transformed(const Isometry& motion) const {
        const Matrix3<T> r = motion.rotation().template cast<T>();
        const Vector3<T> t = motion.translation().template cast<T>();
        const Vector3<T> n = r * normal_;
        return from_raw(n, offset_ - n.dot(t));
    }

    /// Angle between the planes' normals in [0, pi/2], ignoring orientation.
    T angle_to(const Plane& other) const noexcept { return angle_between_lines(normal_, other.normal_); }
    /// Angle between the normal and a direction in [0, pi/2], ignoring orientation.
    T angle_to_axis(const Vector3<T>& axis) const noexcept { return angle_between_lines(normal_, axis.normalized()); }
    /// Difference of offsets after orienting `other` like this plane.
    T offset_difference(const Plane& other) const noexcept {
        const Plane o = other.normal_.dot(normal_) < T(0) ? other.flipped() : other;
        return std::abs(offset_ - o.offset_);
    }

    template <class U>
    Plane<U> cast() const {
        return Plane<U>::from_raw(normal_.template cast<U>(), U(offset_));
    }

    /// Trusted constructor: `n` must already be unit length.
    static Plane from_raw(const Vector3<T>& n, T offset) noexcept {
        Plane p;
        p.normal_ = n;
        p.offset_ = offset;
        return p;
    }

    // ---- minimal solver -------------------------------------------------

    /// The plane through three points, or nothing when they are coincident or
    /// collinear. Computed in double whatever T is. The test is on the sine of
    /// the angle between the edges a->b and a->c, scaled by their lengths, and
    /// on the edge lengths relative to the points' magnitude, so it rejects the
    /// same shapes at every scale.
    static std::optional<Plane> from_points(const Vector3<T>& a, const Vector3<T>& b, const Vector3<T>& c) {
        const Eigen::Vector3d pa = a.template cast<double>(), pb = b.template cast<double>(), pc = c.template cast<double>();
        const Eigen::Vector3d ab = pb - pa, ac = pc - pa, bc = pc - pb;
        const double lab = ab.norm(), lac = ac.norm(), lbc = bc.norm();
        // Edges shorter than four float ulps of the coordinates are noise, not geometry.
        const double magnitude = std::max({pa.cwiseAbs().maxCoeff(), pb.cwiseAbs().maxCoeff(), pc.cwiseAbs().maxCoeff()});
        const double ulp_floor = 4.0 * double(std::numeric_limits<float>::epsilon()) * magnitude;
        if (!(std::min({lab, lac, lbc}) > ulp_floor)) return std::nullopt;
        const Eigen::Vector3d cross = ab.cross(ac);
        const double cross_norm = cross.norm();
        // |ab x ac| = |ab||ac| sin(angle); use the largest angle's sine bound
        // through the two edges around the smallest angle: require every
        // triangle angle to be bounded away from 0 and pi.
        const double longest = std::max({lab, lac, lbc});
        const double sine_floor = kMinSampleSine * longest * longest;
        if (!(cross_norm > sine_floor) || !std::isfinite(cross_norm)) return std::nullopt;
        const Eigen::Vector3d n = cross / cross_norm;
        const double d = -n.dot((pa + pb + pc) / 3.0);
        // Solved in double, stored in T: points near FLT_MAX can give an
        // offset beyond T's range (found by fuzz_consensus), which is no plane.
        if (!std::isfinite(double(T(d)))) return std::nullopt;
        return from_raw(n.cast<T>(), T(d));
    }

    /// Engine hook: at most one hypothesis from sample[0..2].
    template <class View>
    static std::size_t solve(const View& view, const Index* sample, Plane* out) {
        const auto p = from_points(view.point(sample[0]).template cast<T>(), view.point(sample[1]).template cast<T>(),
                                   view.point(sample[2]).template cast<T>());
        if (!p) return 0;
        out[0] = *p;
        return 1;
    }

    // ---- residuals --------------------------------------------------------

    /// |n·p + d| for points [begin, begin + count) into out[0..count). With a
    /// CloudView the columns are contiguous and this is one vectorised pass.
    template <class View>
    void residuals(const View& view, Index begin, Index count, float* out) const {
        const auto& pts = view.points();
        const float nx = float(normal_.x()), ny = float(normal_.y()), nz = float(normal_.z()), d = float(offset_);
        if constexpr (View::MapType::InnerStrideAtCompileTime == 1) {
            const float* x = pts.data() + begin;
            kernels::plane_residuals(x, x + pts.outerStride(), x + 2 * pts.outerStride(), count, nx, ny, nz, d, out);
            return;
        }
        Eigen::Map<Eigen::ArrayXf> o(out, Eigen::Index(count));
        o = (pts.col(0).segment(begin, count).array() * nx + pts.col(1).segment(begin, count).array() * ny +
             pts.col(2).segment(begin, count).array() * nz + d)
                .abs();
    }

    /// Fused kernel for RANSAC's score: how many of points [begin, begin +
    /// count) lie strictly within `threshold`, in one pass without a buffer.
    /// Contiguous columns go to the dispatched kernel (kernels/plane_distance.hpp);
    /// strided views fall back to the Eigen expression.
    template <class View>
    std::size_t count_within(const View& view, Index begin, Index count, float threshold) const {
        const auto& pts = view.points();
        const float nx = float(normal_.x()), ny = float(normal_.y()), nz = float(normal_.z()), d = float(offset_);
        if constexpr (View::MapType::InnerStrideAtCompileTime == 1) {
            const float* x = pts.data() + begin;
            return kernels::count_near_plane(x, x + pts.outerStride(), x + 2 * pts.outerStride(), count, nx, ny, nz, d, threshold);
        } else {
            return std::size_t((((pts.col(0).segment(begin, count).array() * nx + pts.col(1).segment(begin, count).array() * ny +
                                  pts.col(2).segment(begin, count).array() * nz + d)
                                     .abs()) < threshold)
                                   .count());
        }
    }

    /// Fused kernel for MSAC's score over contiguous columns: the truncated
    /// squares of points [begin, begin + count) and their inliers, equal to
    /// kernels::truncated_squares over residuals() (kernels/truncated_square.hpp).
    /// Strided views have no such member, and score through the buffer.
    template <class View, std::enable_if_t<View::MapType::InnerStrideAtCompileTime == 1, int> = 0>
    kernels::TruncatedSquares truncated_squares(const View& view, Index begin, Index count, float threshold, float threshold2) const {
        const auto& pts = view.points();
        const float* x = pts.data() + begin;
        return kernels::plane_truncated_squares(x, x + pts.outerStride(), x + 2 * pts.outerStride(), count, float(normal_.x()),
                                                float(normal_.y()), float(normal_.z()), float(offset_), threshold, threshold2);
    }

    /// count_within for four planes in one pass over the points
    /// (kernels/plane_batch.hpp): out[q] is planes[q]->count_within's count.
    template <class View>
    static void count_within4(const Plane* const* planes, const View& view, Index begin, Index count, float threshold,
                              std::size_t* out) {
        if constexpr (View::MapType::InnerStrideAtCompileTime == 1) {
            kernels::PlaneCoefficients c[4];
            for (int q = 0; q < 4; ++q)
                c[q] = {float(planes[q]->normal_.x()), float(planes[q]->normal_.y()), float(planes[q]->normal_.z()),
                        float(planes[q]->offset_)};
            const auto& pts = view.points();
            const float* x = pts.data() + begin;
            kernels::count_near_planes4(x, x + pts.outerStride(), x + 2 * pts.outerStride(), count, c, threshold, out);
        } else {
            for (int q = 0; q < 4; ++q) out[q] = planes[q]->count_within(view, begin, count, threshold);
        }
    }

    // ---- non-minimal refit -----------------------------------------------

    /// Least-squares plane (PCA) through the given points, with covariance.
    struct Fit;

    /// PCA over `indices` (all points when empty is *not* implied: pass them).
    /// Returns nothing for fewer than 3 points or a degenerate (line-like) set.
    template <class View>
    static std::optional<Fit> fit(const View& view, const std::vector<Index>& indices);

    /// PCA over every point of the view (the plain least-squares baseline).
    template <class View>
    static std::optional<Fit> fit_all(const View& view);

    /// Engine hook: refit on inliers, keeping the hint's orientation.
    template <class View>
    static std::optional<Plane> refit(const View& view, const std::vector<Index>& inliers, const Plane& hint) {
        auto f = fit(view, inliers);
        if (!f) return std::nullopt;
        return f->plane.normal().dot(hint.normal()) < T(0) ? f->plane.flipped() : f->plane;
    }

    // ---- streamed refit (no inlier list) ------------------------------------

    /// Centred first and second moments of a point set in a frame fixed by a
    /// hypothesis (see inlier_moments). Partial sets combine exactly in any
    /// grouping up to rounding, by the pairwise update of Chan, Golub & LeVeque
    /// (1979); the engine merges them in block order so the result does not
    /// depend on the thread count.
    struct InlierMoments {
        std::size_t count = 0;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  ///< sum (q - mean)(q - mean)^T
        void merge(const InlierMoments& other) {
            if (other.count == 0) return;
            if (count == 0) {
                *this = other;
                return;
            }
            const double na = double(count), nb = double(other.count), n = na + nb;
            const Eigen::Vector3d delta = other.mean - mean;
            mean += delta * (nb / n);
            scatter += other.scatter + delta * delta.transpose() * (na * nb / n);
            count += other.count;
        }
    };

    /// Moments of the points of [begin, begin + count) whose residual (as
    /// residuals() computes it, so the set is exactly the one the engine
    /// collects) is below `threshold`, in this plane's frame (e1, e2, n):
    /// coordinates (a, b, u) with u the signed distance. In that frame the
    /// out-of-plane terms are small, so float sums over a chunk of 512 points
    /// lose nothing that matters, and each chunk is added in double; points are
    /// taken relative to the block's first point, so a cloud far from the
    /// origin loses nothing to cancellation either.
    template <class View>
    InlierMoments inlier_moments(const View& view, Index begin, Index count, float threshold) const;

    /// Engine hook: the least-squares plane of moments taken in `frame`'s frame
    /// (by frame.inlier_moments), oriented like `frame`; nothing for fewer than
    /// 3 points or a line-like set.
    static std::optional<Plane> refit_from_moments(const InlierMoments& moments, const Plane& frame);

    /// The least-squares Fit (plane, covariance, rms) of the points whose
    /// moments were taken in `frame`'s frame: the same as fit() over those
    /// points, from one streamed pass instead of an index list.
    static std::optional<Fit> fit_from_moments(const InlierMoments& moments, const Plane& frame);

private:
    static T angle_between_lines(const Vector3<T>& a, const Vector3<T>& b) noexcept {
        // atan2 of |a x b| and |a·b| is accurate near 0 and pi/2, unlike acos.
        return T(std::atan2(double(a.cross(b).norm()), std::abs(double(a.dot(b)))));
    }

    template <class Accumulate>
    static std::optional<Fit> fit_impl(std::size_t n, Accumulate&& for_each_point);
    /// PCA from a centroid and the centred scatter of n points (world frame).
    static std::optional<Fit> fit_from_scatter(std::size_t n, const Eigen::Vector3d& centroid, const Eigen::Matrix3d& scatter);
    /// Rows e1, e2, n: an orthonormal frame whose third axis is the normal.
    Eigen::Matrix3d frame_rows() const {
        const Eigen::Vector3d n = normal_.template cast<double>().normalized();
        // Gram-Schmidt against the axis least aligned with n (stable for every n).
        Eigen::Index k = 0;
        n.cwiseAbs().minCoeff(&k);
        const Eigen::Vector3d e1 = (Eigen::Vector3d::Unit(k) - n * n(k)).normalized();
        Eigen::Matrix3d r;
        r.row(0) = e1.transpose();
        r.row(1) = n.cross(e1).transpose();
        r.row(2) = n.transpose();
        return r;
    }

    Vector3<T> normal_ = Vector3<T>::UnitZ();
    T offset_ = T(0);
};

template <class T>
struct Plane<T>::Fit {
    Plane<T> plane;
    Eigen::Vector3d centroid;
    /// Covariance of (n_x, n_y, n_z, d) for the plane's own (normal, offset).
    /// Normal part: sigma^2 * sum_k e_k e_k^T / (lambda_k - lambda_0) over the
    /// two in-plane eigenvectors of the centred scatter (the inverse Hessian of
    /// the squared-distance cost on the unit sphere); offset: d = -n·c, so
    /// Var(d) = c^T Cov(n) c + sigma^2 / N and Cov(n, d) = -Cov(n) c.
    Eigen::Matrix4d covariance;
    double rms = 0.0;        ///< root-mean-square point-to-plane distance
    double sigma = 0.0;      ///< noise estimate sqrt(SSR / (N - 3))
    std::size_t points = 0;
    /// Eigenvalues of the centred scatter / N, ascending (lambda_0 is the
    /// mean squared residual; lambda_0 / sum is the "curvature").
    Eigen::Vector3d eigenvalues;
};

template <class T>
template <class Accumulate>
std::optional<typename Plane<T>::Fit> Plane<T>::fit_impl(std::size_t n, Accumulate&& for_each_point) {
    if (n < 3) return std::nullopt;
    // One pass in double over points taken relative to a reference point of
    // the set (the first one), so a plane far from the origin (UTM
    // coordinates, a 1 km LiDAR map) loses nothing to cancellation:
    // scatter = sum q q^T - n qbar qbar^T with q = p - reference.
    bool first = true;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero(), sum = Eigen::Vector3d::Zero();
    double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
    for_each_point([&](const Eigen::Vector3d& p) {
        if (first) {
            reference = p;
            first = false;
        }
        const double x = p.x() - reference.x(), y = p.y() - reference.y(), z = p.z() - reference.z();
        sum.x() += x;
        sum.y() += y;
        sum.z() += z;
        sxx += x * x;
        sxy += x * y;
        sxz += x * z;
        syy += y * y;
        syz += y * z;
        szz += z * z;
    });
    const Eigen::Vector3d mean = sum / double(n);
    const Eigen::Vector3d centroid = reference + mean;
    Eigen::Matrix3d scatter;
    scatter << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
    scatter -= double(n) * mean * mean.transpose();
    return fit_from_scatter(n, centroid, scatter);
}

template <class T>
std::optional<typename Plane<T>::Fit> Plane<T>::fit_from_scatter(std::size_t n, const Eigen::Vector3d& centroid,
                                                                  const Eigen::Matrix3d& scatter) {
    if (n < 3 || !scatter.allFinite() || !centroid.allFinite()) return std::nullopt;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    if (eig.info() != Eigen::Success) return std::nullopt;
    const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending
    // A line-like set has two vanishing eigenvalues: no plane is defined.
    if (!(lambda(1) > 1e-12 * lambda(2)) || !(lambda(2) > 0.0)) return std::nullopt;
    const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    const double d = -normal.dot(centroid);
    if (!std::isfinite(double(T(d)))) return std::nullopt;  // beyond T's range, as in from_points

    Fit f;
    f.plane = from_raw(normal.cast<T>(), T(d));
    f.centroid = centroid;
    f.points = n;
    f.eigenvalues = lambda / double(n);
    f.rms = std::sqrt(lambda(0) / double(n));
    const double sigma2 = n > 3 ? lambda(0) / double(n - 3) : 0.0;
    f.sigma = std::sqrt(sigma2);
    Eigen::Matrix3d cov_n = Eigen::Matrix3d::Zero();
    for (int k = 1; k < 3; ++k) {
        const Eigen::Vector3d e = eig.eigenvectors().col(k);
        cov_n.noalias() += e * e.transpose() * (sigma2 / (lambda(k) - lambda(0)));
    }
    f.covariance.setZero();
    f.covariance.template topLeftCorner<3, 3>() = cov_n;
    const Eigen::Vector3d cross = -cov_n * centroid;
    f.covariance.template topRightCorner<3, 1>() = cross;
    f.covariance.template bottomLeftCorner<1, 3>() = cross.transpose();
    f.covariance(3, 3) = centroid.dot(cov_n * centroid) + sigma2 / double(n);
    return f;
}

template <class T>
template <class View>
typename Plane<T>::InlierMoments Plane<T>::inlier_moments(const View& view, Index begin, Index count, float threshold) const {
    constexpr Index kChunk = 512;
    InlierMoments out;
    if (count <= 0) return out;
    const auto& pts = view.points();
    const Eigen::Matrix3d rows = frame_rows();
    const Eigen::Matrix3f rf = rows.cast<float>();
    // The block's first point, in double, and its frame coordinates.
    const Eigen::Vector3d ref(double(pts(begin, 0)), double(pts(begin, 1)), double(pts(begin, 2)));
    Eigen::Vector3d ref_frame = rows * ref;
    ref_frame.z() = normal_.template cast<double>().dot(ref) + double(offset_);  // signed distance of the reference
    const float rx = float(ref.x()), ry = float(ref.y()), rz = float(ref.z()), ru = float(ref_frame.z());
    alignas(64) float r[kChunk];
    std::size_t inside = 0;
    double s[3] = {0, 0, 0}, ss[6] = {0, 0, 0, 0, 0, 0};  // a b u; aa ab au bb bu uu
    // One fused pass per chunk into kernels::kMomentLanes independent partial
    // sums per moment (kernels/plane_moments.hpp): the lanes are what lets it
    // vectorise without reassociating a float sum, and each point is read once.
    constexpr std::ptrdiff_t kLanes = kernels::kMomentLanes;
    kernels::MomentFrame frame{{rf(0, 0), rf(0, 1), rf(0, 2), rf(1, 0), rf(1, 1), rf(1, 2), rf(2, 0), rf(2, 1), rf(2, 2)}, rx, ry, rz, ru};
    const kernels::PlaneOfMoments plane{float(normal_.x()), float(normal_.y()), float(normal_.z()), float(offset_)};
    for (Index off = 0; off < count; off += kChunk) {
        const Index c = std::min(kChunk, count - off);
        float acc[kernels::kMomentSums][kLanes] = {};  // a b u aa ab au bb bu uu, and the count
        // Column pointers and signed offsets: with Index (32-bit unsigned)
        // arithmetic g++ loads each lane on its own.
        const std::ptrdiff_t step = pts.innerStride();
        const float* px = pts.data() + std::ptrdiff_t(begin + off) * step;
        const float* py = px + pts.outerStride();
        const float* pz = py + pts.outerStride();
        const std::ptrdiff_t n_chunk = std::ptrdiff_t(c), whole = n_chunk - n_chunk % kLanes;
        if constexpr (View::MapType::InnerStrideAtCompileTime == 1) {
            // Contiguous columns: the residuals computed in the same pass;
            // only the chunk's tail (fewer than 8 points) goes through r.
            kernels::moment_lanes_fused(px, py, pz, whole, plane, threshold, frame, acc);
            if (whole < n_chunk) residuals(view, begin + off + Index(whole), Index(n_chunk - whole), r + whole);
        } else {
            residuals(view, begin + off, c, r);
            kernels::scalar::moment_lanes(px, py, pz, step, r, whole, threshold, frame, acc);
        }
        for (std::ptrdiff_t i = whole; i < n_chunk; ++i) kernels::scalar::add_moment_point(px, py, pz, i * step, r[i], threshold, frame, acc, 0);
        double chunk[10];
        for (int k = 0; k < 10; ++k) {
            float total = 0.f;
            for (std::ptrdiff_t lane = 0; lane < kLanes; ++lane) total += acc[k][lane];
            chunk[k] = double(total);
        }
        inside += std::size_t(chunk[9]);
        for (int k = 0; k < 3; ++k) s[k] += chunk[k];
        for (int k = 0; k < 6; ++k) ss[k] += chunk[3 + k];
    }
    if (inside == 0) return out;
    const double n = double(inside);
    const Eigen::Vector3d mean_local(s[0] / n, s[1] / n, s[2] / n);
    Eigen::Matrix3d raw;
    raw << ss[0], ss[1], ss[2], ss[1], ss[3], ss[4], ss[2], ss[4], ss[5];
    out.count = inside;
    // u was measured from the plane (ru added), a and b from the reference.
    out.mean = Eigen::Vector3d(ref_frame.x() + mean_local.x(), ref_frame.y() + mean_local.y(), mean_local.z());
    out.scatter = raw - n * mean_local * mean_local.transpose();
    return out;
}

template <class T>
std::optional<typename Plane<T>::Fit> Plane<T>::fit_from_moments(const InlierMoments& moments, const Plane& frame) {
    if (moments.count < 3) return std::nullopt;
    const Eigen::Matrix3d rows = frame.frame_rows();
    // Frame coordinates (a, b, u) -> world: p = R^T (a, b, 0) + u n - d n.
    const Eigen::Vector3d n = rows.row(2).transpose();
    const Eigen::Vector3d centroid = rows.transpose() * Eigen::Vector3d(moments.mean.x(), moments.mean.y(), 0.0) +
                                     (moments.mean.z() - double(frame.offset())) * n;
    const Eigen::Matrix3d scatter = rows.transpose() * moments.scatter * rows;
    return fit_from_scatter(moments.count, centroid, scatter);
}

template <class T>
std::optional<Plane<T>> Plane<T>::refit_from_moments(const InlierMoments& moments, const Plane& frame) {
    const auto f = fit_from_moments(moments, frame);
    if (!f) return std::nullopt;
    return f->plane.normal().dot(frame.normal()) < T(0) ? f->plane.flipped() : f->plane;
}

template <class T>
template <class View>
std::optional<typename Plane<T>::Fit> Plane<T>::fit(const View& view, const std::vector<Index>& indices) {
    const auto& pts = view.points();
    return fit_impl(indices.size(), [&](auto&& visit) {
        for (const Index i : indices) visit(Eigen::Vector3d(double(pts(i, 0)), double(pts(i, 1)), double(pts(i, 2))));
    });
}

template <class T>
template <class View>
std::optional<typename Plane<T>::Fit> Plane<T>::fit_all(const View& view) {
    const auto& pts = view.points();
    const Eigen::Index n = pts.rows();
    return fit_impl(std::size_t(n), [&](auto&& visit) {
        for (Eigen::Index i = 0; i < n; ++i) visit(Eigen::Vector3d(double(pts(i, 0)), double(pts(i, 1)), double(pts(i, 2))));
    });
}

}  // namespace shapesac
