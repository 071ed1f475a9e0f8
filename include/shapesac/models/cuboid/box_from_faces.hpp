// shapesac/models/cuboid/box_from_faces.hpp — the later steps of a box refit
// (Cuboid::fit), once the points are assigned to faces: the rotation (one for
// all seen faces, so they stay exactly perpendicular: paper 003's constraint
// n1 · n2 = 0), the face offsets and extents, and the perpendicularity of
// normals fitted to the seen faces independently.
#pragma once

#include <shapesac/models/cuboid/face_assignment.hpp>
#include <shapesac/models/cylinder.hpp>  // Points3d, detail::complete_basis, detail::dense_range

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

namespace shapesac::detail {

/// The angle in [0, pi/2) that minimises the area of the axis-aligned bounding
/// rectangle of the 2-D points rotated by it (coarse-to-fine search): the
/// orientation of a rectangular face seen alone.
inline double min_area_rectangle_angle(const Eigen::Matrix<double, Eigen::Dynamic, 2>& p) {
    const auto area = [&](double th) {
        const double c = std::cos(th), s = std::sin(th);
        const Eigen::ArrayXd u = p.col(0).array() * c + p.col(1).array() * s;
        const Eigen::ArrayXd v = p.col(1).array() * c - p.col(0).array() * s;
        return (u.maxCoeff() - u.minCoeff()) * (v.maxCoeff() - v.minCoeff());
    };
    constexpr double kPi = 3.14159265358979323846;
    double best = 0.0, best_area = std::numeric_limits<double>::infinity();
    for (double step = kPi / 180.0, lo = 0.0, hi = kPi / 2; step > 1e-4; step /= 20.0) {
        for (double th = lo; th < hi; th += step) {
            const double a = area(th);
            if (a < best_area) {
                best_area = a;
                best = th;
            }
        }
        lo = best - step;
        hi = best + step;
    }
    return std::fmod(best + kPi / 2, kPi / 2);
}

/// Gauss-Newton on R <- R exp([w]x) over all seen faces at once: face j's
/// residual for point i is e_k · (q_i - mean_j), and rotating the frame by w
/// changes it by w · (e_k x (q_i - mean_j)). Upright: the yaw alone, from the
/// side faces (the top does not constrain it). `local` is scratch.
inline void refine_rotation_over_faces(const Points3d& points, const Eigen::Vector3d& origin, const BoxFaces& f, bool upright,
                                       Eigen::Matrix3d& r, Points3d& local) {
    const Eigen::Index n = points.rows();
    for (int it = 0; it < 6; ++it) {
        box_local_coordinates(points, origin, r, local);
        std::vector<Eigen::Vector3d> mean(f.planes.size(), Eigen::Vector3d::Zero());
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.label[std::size_t(i)] >= 0) mean[std::size_t(f.label[std::size_t(i)])] += local.row(i).transpose();
        for (std::size_t j = 0; j < f.planes.size(); ++j)
            if (f.count[j]) mean[j] /= double(f.count[j]);
        Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i) {
            if (!f.on_seen(i)) continue;
            const int k = f.axis_of(i);
            if (upright && k == 2) continue;  // the top does not constrain the yaw
            const Eigen::Vector3d w = local.row(i).transpose() - mean[std::size_t(f.label[std::size_t(i)])];
            Eigen::Vector3d jac = Eigen::Vector3d::Unit(k).cross(w);
            if (upright) jac = Eigen::Vector3d(0, 0, jac.z());
            h.noalias() += jac * jac.transpose();
            g += jac * w(k);
        }
        if (upright) h(0, 0) = h(1, 1) = 1.0;
        const Eigen::Vector3d step = -(h + 1e-12 * h.trace() * Eigen::Matrix3d::Identity()).ldlt().solve(g);
        if (!step.allFinite()) break;
        if (step.norm() > 0.0) r = r * Eigen::AngleAxisd(step.norm(), step.normalized()).toRotationMatrix();
        if (step.norm() < 1e-10) break;
    }
}

/// One face direction seen: its normal by PCA (z when upright), the in-plane
/// orientation from the minimum-area rectangle.
inline void rotation_from_one_face(const Points3d& points, const BoxFaces& f, bool upright, Eigen::Matrix3d& r) {
    const Eigen::Index n = points.rows();
    const int k = upright ? 2 : int(std::find(f.axis_seen.begin(), f.axis_seen.end(), true) - f.axis_seen.begin());
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < n; ++i)
        if (f.on_seen(i) && f.axis_of(i) == k) rows.push_back(i);
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    if (!upright) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto i : rows) mean += points.row(i).transpose();
        mean /= double(rows.size());
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (const auto i : rows) {
            const Eigen::Vector3d d = points.row(i).transpose() - mean;
            scatter.noalias() += d * d.transpose();
        }
        normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
        if (normal.dot(r.col(k)) < 0) normal = -normal;
    }
    const auto [b1, b2] = complete_basis(normal);
    Eigen::Matrix<double, Eigen::Dynamic, 2> flat(Eigen::Index(rows.size()), 2);
    for (std::size_t m = 0; m < rows.size(); ++m) {
        const Eigen::Vector3d p = points.row(rows[m]).transpose();
        flat(Eigen::Index(m), 0) = p.dot(b1);
        flat(Eigen::Index(m), 1) = p.dot(b2);
    }
    const double th = min_area_rectangle_angle(flat);
    const Eigen::Vector3d ea = std::cos(th) * b1 + std::sin(th) * b2;
    r.col(k) = normal;
    r.col((k + 1) % 3) = ea;
    r.col((k + 2) % 3) = normal.cross(ea);
}

/// The third axis exactly vertical, the first horizontal (a box resting on the table).
inline void keep_third_axis_vertical(Eigen::Matrix3d& r) {
    Eigen::Vector3d x = r.col(0);
    x.z() = 0.0;
    x.normalize();
    r.col(0) = x;
    r.col(1) = Eigen::Vector3d::UnitZ().cross(x);
    r.col(2) = Eigen::Vector3d::UnitZ();
}

/// The box's span [lo, hi] in the frame of `local`: each face plane's offset
/// is its points' mean position; along axis k the faces spanning it give the
/// extent (the densest run of their projections: stray points beyond the
/// edges fall away), and a seen face fixes the end it is nearer to.
inline void box_span(const Points3d& local, const BoxFaces& f, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
    const Eigen::Index n = local.rows();
    std::vector<double> offset(f.planes.size(), 0.0);
    for (Eigen::Index i = 0; i < n; ++i)
        if (f.label[std::size_t(i)] >= 0) offset[std::size_t(f.label[std::size_t(i)])] += local(i, f.axis_of(i));
    for (std::size_t j = 0; j < f.planes.size(); ++j)
        if (f.count[j]) offset[j] /= double(f.count[j]);
    for (int k = 0; k < 3; ++k) {
        std::vector<double> along;
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.on_seen(i) && f.axis_of(i) != k) along.push_back(local(i, k));
        std::vector<double> faces;
        for (std::size_t j = 0; j < f.planes.size(); ++j)
            if (f.seen[j] && f.planes[j].axis == k) faces.push_back(offset[j]);
        double a, b;
        if (along.empty()) {  // no other face spans this axis: a flat box at the face
            double m = 0.0;
            for (const double x : faces) m += x;
            a = b = faces.empty() ? 0.0 : m / double(faces.size());
        } else {
            std::tie(a, b) = dense_range(along);
            for (const double x : faces) {
                if (std::abs(x - a) <= std::abs(x - b)) a = x;
                else b = x;
            }
            if (a > b) std::swap(a, b);
        }
        lo(k) = a;
        hi(k) = b;
    }
}

/// The number of seen faces, and the largest deviation from 90 degrees
/// between normals fitted to them independently (PCA), over the pairs that
/// are nearer perpendicular than parallel.
inline std::pair<int, double> seen_faces_perpendicularity(const Points3d& points, const BoxFaces& f) {
    constexpr double kPi = 3.14159265358979323846;
    const Eigen::Index n = points.rows();
    int faces = 0;
    std::vector<Eigen::Vector3d> normals;
    for (std::size_t j = 0; j < f.seen.size(); ++j) {
        if (!f.seen[j]) continue;
        ++faces;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.label[std::size_t(i)] == int(j)) mean += points.row(i).transpose();
        mean /= double(f.count[j]);
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.label[std::size_t(i)] == int(j)) {
                const Eigen::Vector3d d = points.row(i).transpose() - mean;
                scatter.noalias() += d * d.transpose();
            }
        normals.push_back(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0));
    }
    double worst = 0.0;
    for (std::size_t a = 0; a < normals.size(); ++a)
        for (std::size_t b = a + 1; b < normals.size(); ++b) {
            const double angle = std::atan2(normals[a].cross(normals[b]).norm(), std::abs(normals[a].dot(normals[b])));
            if (angle > kPi / 4) worst = std::max(worst, std::abs(kPi / 2 - angle));  // a perpendicular pair
        }
    return {faces, worst};
}

}  // namespace shapesac::detail
