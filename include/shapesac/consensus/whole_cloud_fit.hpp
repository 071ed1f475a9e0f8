// shapesac/consensus/whole_cloud_fit.hpp — the two engines that draw no
// minimal samples, as the facades (the `shapesac fit` tool, the Python
// module) offer them beside the sample-consensus estimators:
//
//  * `lsq`: the least-squares model of every point (planes: PCA; cylinders:
//    an axis from the normals, then the geometric Levenberg-Marquardt fit),
//    its inliers the points within the threshold. The baseline a robust
//    estimator is compared with: it is what one outlier-free fit gives.
//  * `rht`: the randomized Hough transform of paper 002 (hough/randomized_hough.hpp)
//    with its accumulator sized to the cloud, so that every plane the cloud
//    can hold is counted.
//
// Each returns a Result as the sample-consensus engines do: the model, the
// inliers, a stop reason and, when nothing is found, a message saying why.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace shapesac {

/// The points of `cloud` whose distance to `model` is below `threshold`, ascending.
template <class Model>
std::vector<Index> points_within(const PointCloud& cloud, double threshold, const Model& model) {
    std::vector<Index> out;
    for (Index i = 0; i < cloud.size(); ++i)
        if (double(model.distance(cloud.point(i))) < threshold) out.push_back(i);
    return out;
}

/// Least-squares cylinder with no sample: the axis is the direction the
/// normals are most perpendicular to (smallest eigenvector of sum n n^T);
/// in the plane across it, the centre is the least-squares meeting point of
/// the normal lines and the radius the mean distance to it; then the
/// geometric Levenberg-Marquardt fit over every point. None without at least
/// 5 finite normals, or when the normal lines do not meet (a plane).
inline std::optional<Cylinder<double>> least_squares_cylinder(const PointCloud& cloud) {
    if (!cloud.has_normals()) return std::nullopt;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    std::size_t with_normal = 0;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d n = cloud.normal(i).cast<double>();
        if (!n.allFinite()) continue;
        scatter.noalias() += n * n.transpose();
        ++with_normal;
    }
    if (with_normal < 5) return std::nullopt;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d a = eig.eigenvectors().col(0).normalized();
    const auto [u, v] = shapesac::detail::complete_basis(a);
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d n = cloud.normal(i).cast<double>(), p = cloud.point(i).cast<double>();
        Eigen::Vector2d m(n.dot(u), n.dot(v));
        if (!m.allFinite() || !(m.norm() > 1e-6)) continue;
        m.normalize();
        const Eigen::Matrix2d across = Eigen::Matrix2d::Identity() - m * m.transpose();
        A += across;
        b += across * Eigen::Vector2d(p.dot(u), p.dot(v));
    }
    if (!(std::abs(A.determinant()) > 1e-12)) return std::nullopt;
    const Eigen::Vector2d c = A.ldlt().solve(b);
    double radius = 0;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d p = cloud.point(i).cast<double>();
        radius += (Eigen::Vector2d(p.dot(u), p.dot(v)) - c).norm();
    }
    radius /= double(cloud.size());
    if (!(radius > 0) || !std::isfinite(radius)) return std::nullopt;
    const Cylinder<double> initial(c.x() * u + c.y() * v, a, radius);
    Points3d pts(Eigen::Index(cloud.size()), 3);
    for (Index i = 0; i < cloud.size(); ++i) pts.row(Eigen::Index(i)) = cloud.point(i).cast<double>().transpose();
    const auto fit = Cylinder<double>::fit(pts, initial);
    if (!fit) return std::nullopt;
    return fit->cylinder;
}

/// `lsq` for planes: the PCA plane of every point; inliers within `threshold`.
inline Result<Plane<float>> least_squares_plane_result(const PointCloud& cloud, double threshold) {
    Result<Plane<float>> r;
    r.iterations = 1;
    if (const auto f = Plane<float>::fit_all(cloud.view())) {
        r.model = f->plane;
        r.inliers = points_within(cloud, threshold, f->plane);
        r.stop_reason = StopReason::Converged;
    } else {
        r.stop_reason = cloud.size() < 3 ? StopReason::TooFewPoints : StopReason::NoValidModel;
        r.message = "least squares: " + std::to_string(cloud.size()) + " points, fewer than 3 or all on a line";
    }
    return r;
}

/// `lsq` for cylinders (`Cyl`, e.g. `Cylinder<float, NormalAngleWithinDeg<20>>`):
/// least_squares_cylinder(); inliers within `threshold`.
template <class Cyl>
Result<Cyl> least_squares_cylinder_result(const PointCloud& cloud, double threshold) {
    Result<Cyl> r;
    r.iterations = 1;
    if (const auto c = least_squares_cylinder(cloud)) {
        r.model = c->template cast<float, typename Cyl::NormalTermType>();
        r.inliers = points_within(cloud, threshold, c->template cast<float>());
        r.stop_reason = StopReason::Converged;
    } else {
        r.stop_reason = cloud.size() < 5 ? StopReason::TooFewPoints : StopReason::NoValidModel;
        r.message = "least squares: no cylinder (fewer than 5 points, or the normals do not define an axis)";
    }
    return r;
}

/// `rht`: paper 002's randomized Hough transform, its accumulator reaching
/// every plane of the cloud (rho up to 1.01 x the farthest point's range),
/// at the sample-consensus engines' threshold and hypothesis cap.
template <class C = NoConstraint>
Result<Plane<float>> randomized_hough_plane(const PointCloud& cloud, double threshold, std::size_t max_iterations, std::uint64_t seed,
                                            const C& constraint = C{}) {
    hough::RhtOptions rho;
    rho.threshold = threshold;
    rho.max_iterations = max_iterations;
    double reach = 0;
    for (Index i = 0; i < cloud.size(); ++i) reach = std::max(reach, double(cloud.point(i).norm()));
    rho.ball.rho_max = std::max(rho.ball.rho_max, 1.01 * reach);
    const hough::RandomizedHough rht(rho);
    return rht.fit(cloud, seed, constraint);
}

}  // namespace shapesac
