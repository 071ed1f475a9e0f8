// shapesac/pipelines/ground/ground_plane_identification.hpp — paper 002
// Sec. IV-A/C: the ground plane of a sub-cloud by one of four identifiers.
//
//   LSF     ordinary least squares in one axis. In the rolling sphere the
//           sensor frame has no fixed "up", so the axis is the prior normal:
//           h = a u + b v + c in the frame (u, v, prior), residuals along it.
//   PCA     the eigenvector of the smallest eigenvalue of the scatter.
//   RANSAC  the dominant plane (dist_thresh, probability_), then PCA on its
//           inliers (the paper's refit, [17]).
//   RHT     the randomized Hough transform with a ball accumulator; the normal
//           from the plane parameters by Eqs. 3-5.
//
// One call is one attempt; the pipeline checks the inclination and, for the
// detection methods, deletes a rejected plane's inliers and retries.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/hough/plane_parameters.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/ground/ground_options.hpp>

#include <shapesac/constraints/constraint.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines {

/// One plane identification: the plane (n . p + d = 0) and the inliers (for
/// the fitting methods: every point), or why there is none.
struct GroundPlaneAttempt {
    std::optional<Plane<double>> plane;
    std::vector<Index> inliers;
    std::string message;
};

namespace detail {

/// LSF along `axis`: minimises sum (h_i - a u_i - b v_i - c)^2 with h the
/// coordinate along the axis. Centred double sums; degenerate (all points on a
/// line seen along the axis) gives nothing.
inline std::optional<Plane<double>> least_squares_along(const PointCloud& cloud, const Eigen::Vector3d& axis) {
    const Index n = cloud.size();
    if (n < 3) return std::nullopt;
    const Eigen::Vector3d w = axis.normalized();
    const Eigen::Vector3d u = w.unitOrthogonal(), v = w.cross(u);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (Index i = 0; i < n; ++i) mean += cloud.point(i).cast<double>();
    mean /= double(n);
    double suu = 0, suv = 0, svv = 0, suh = 0, svh = 0;
    for (Index i = 0; i < n; ++i) {
        const Eigen::Vector3d q = cloud.point(i).cast<double>() - mean;
        const double a = q.dot(u), b = q.dot(v), h = q.dot(w);
        suu += a * a;
        suv += a * b;
        svv += b * b;
        suh += a * h;
        svh += b * h;
    }
    const double det = suu * svv - suv * suv;
    if (!(det > 1e-12 * (suu + svv) * (suu + svv)) || !(suu + svv > 0)) return std::nullopt;
    const double ga = (svv * suh - suv * svh) / det, gb = (suu * svh - suv * suh) / det;  // slopes dh/du, dh/dv
    const Eigen::Vector3d normal = (w - ga * u - gb * v).normalized();
    if (!normal.allFinite()) return std::nullopt;
    return Plane<double>::from_raw(normal, -normal.dot(mean));
}

/// The sphere touches the ground, so the ground plane lies r_s from the sensor
/// at the sphere's centre: ||d| - r_s| <= tolerance (checked on every
/// hypothesis, before it is scored). A plane tangent to curved ground away
/// from the contact point (a hill, a tunnel) lies closer than r_s.
struct SphereContact : Constraint<SphereContact> {
    double radius = 0.145, tolerance = 0.0;
    template <class M>
    bool accept_hypothesis(const M& plane) const {
        return std::abs(std::abs(double(plane.offset())) - radius) <= tolerance;
    }
};

inline std::vector<Index> all_indices(Index n) {
    std::vector<Index> all(n);
    for (Index i = 0; i < n; ++i) all[i] = i;
    return all;
}

}  // namespace detail

/// One attempt of `o.method` on `cloud`; `prior` is the prior normal (LSF's axis).
inline GroundPlaneAttempt identify_ground_plane(const PointCloud& cloud, const GroundNormalOptions& o, const Eigen::Vector3d& prior,
                                                std::uint64_t seed) {
    GroundPlaneAttempt out;
    if (cloud.size() < 3) {
        out.message = "the sub-cloud has " + std::to_string(cloud.size()) + " points; a plane needs 3";
        return out;
    }
    switch (o.method) {
        case GroundMethod::Lsf: {
            out.plane = detail::least_squares_along(cloud, prior);
            if (!out.plane) out.message = "LSF: the sub-cloud is degenerate (collinear or coincident points)";
            else out.inliers = detail::all_indices(cloud.size());
            return out;
        }
        case GroundMethod::Pca: {
            if (const auto fit = Plane<double>::fit_all(cloud.view())) {
                out.plane = fit->plane;
                out.inliers = detail::all_indices(cloud.size());
            } else {
                out.message = "PCA: the sub-cloud is degenerate (collinear or coincident points)";
            }
            return out;
        }
        case GroundMethod::Ransac: {
            const ConsensusOptions co(o.ransac_threshold, o.ransac_confidence, o.ransac_max_iterations);
            // LeastSquares refiner = PCA on the inliers (Plane::refit), then inliers re-selected.
            const Ransac<Plane<float>, LeastSquares> ransac(co);
            auto r = o.contact_tolerance ? ransac.fit(cloud, seed, detail::SphereContact{{}, o.sphere_radius, *o.contact_tolerance})
                                         : ransac.fit(cloud, seed);
            if (!r.found()) {
                out.message = "RANSAC: " + r.message;
                return out;
            }
            out.plane = r.model->cast<double>();
            out.inliers = std::move(r.inliers);
            return out;
        }
        case GroundMethod::Rht: {
            const hough::RandomizedHough rht(o.rht);
            auto r = o.contact_tolerance ? rht.fit(cloud, seed, detail::SphereContact{{}, o.sphere_radius, *o.contact_tolerance})
                                         : rht.fit(cloud, seed);
            if (!r.found()) {
                out.message = "RHT: " + r.message;
                return out;
            }
            // Eqs. 3-5: n from (theta, phi), the plane n . p = rho.
            const hough::SphericalPlane s = hough::to_spherical(*r.model);
            const Eigen::Vector3d normal = hough::normal_from_angles(s.theta, s.phi);
            out.plane = Plane<double>::from_raw(normal, -s.rho);
            out.inliers = std::move(r.inliers);
            return out;
        }
    }
    out.message = "unknown method";
    return out;
}

}  // namespace shapesac::pipelines
