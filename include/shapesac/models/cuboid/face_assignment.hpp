// shapesac/models/cuboid/face_assignment.hpp — the first steps of a box refit
// (Cuboid::fit): every point to its nearest face plane (paper 003: "a point
// belongs to the cuboid model if it belongs to the nearest plane"), points
// beyond the densest run along an axis to no face, and which faces are seen.
#pragma once

#include <shapesac/models/cylinder.hpp>  // Points3d, detail::dense_range

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace shapesac::detail {

/// A candidate face plane in the box frame: q(axis) = offset.
struct BoxFacePlane {
    int axis;
    double offset;
};

/// When a face counts as seen (the Cuboid's kMinFace* constants).
struct SeenFaceLimits {
    std::size_t min_points;
    double min_fraction;
    double min_spread;
    double min_share;
};

/// The face planes of a box and the points' assignment to them.
struct BoxFaces {
    std::vector<BoxFacePlane> planes;
    std::vector<int> label;          ///< per point: its face plane, -1 for none
    std::vector<std::size_t> count;  ///< per face plane: its points
    std::vector<char> seen;          ///< per face plane: seen (mark_seen_faces)
    std::array<bool, 3> axis_seen{false, false, false};

    /// Two planes per axis at -half and +half when bounded; one plane per
    /// axis through the corner for a hypothesis.
    void set_planes(bool bounded, const Eigen::Vector3d& half) {
        planes.clear();
        for (int k = 0; k < 3; ++k) {
            if (bounded) {
                planes.push_back({k, -half(k)});
                planes.push_back({k, half(k)});
            } else {
                planes.push_back({k, 0.0});
            }
        }
    }
    bool on_seen(Eigen::Index i) const { return label[std::size_t(i)] >= 0 && seen[std::size_t(label[std::size_t(i)])]; }
    int axis_of(Eigen::Index i) const { return planes[std::size_t(label[std::size_t(i)])].axis; }
};

/// The points in the box frame: rows (p - origin)^T r.
inline void box_local_coordinates(const Points3d& points, const Eigen::Vector3d& origin, const Eigen::Matrix3d& r, Points3d& local) {
    local = (points.rowwise() - origin.transpose()) * r;
}

/// Every point to its nearest face plane.
inline void assign_nearest_faces(const Points3d& local, BoxFaces& f) {
    const Eigen::Index n = local.rows();
    f.count.assign(f.planes.size(), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
        f.label[std::size_t(i)] = -1;
        int best = 0;
        double best_d = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < f.planes.size(); ++j) {
            const double d = std::abs(local(i, f.planes[j].axis) - f.planes[j].offset);
            if (d < best_d) {
                best_d = d;
                best = int(j);
            }
        }
        f.label[std::size_t(i)] = best;
        ++f.count[std::size_t(best)];
    }
}

/// The face planes are infinite and hold stray points far from the faces;
/// keep the densest run along every axis (never a trim by the current box:
/// it would freeze an extent that is too short).
inline void drop_beyond_dense_runs(const Points3d& local, BoxFaces& f) {
    const Eigen::Index n = local.rows();
    std::array<std::pair<double, double>, 3> range;
    for (int k = 0; k < 3; ++k) {
        std::vector<double> along;
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.label[std::size_t(i)] >= 0) along.push_back(local(i, k));
        range[std::size_t(k)] = detail::dense_range(along);
        const double margin = 0.02 * (range[std::size_t(k)].second - range[std::size_t(k)].first);
        range[std::size_t(k)].first -= margin;
        range[std::size_t(k)].second += margin;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
        int& l = f.label[std::size_t(i)];
        if (l < 0) continue;
        for (int k = 0; k < 3; ++k)
            if (local(i, k) < range[std::size_t(k)].first || local(i, k) > range[std::size_t(k)].second) {
                --f.count[std::size_t(l)];
                l = -1;
                break;
            }
    }
}

/// Which faces are seen: enough points spread over a patch, not a strip along
/// an edge (compared with the spread of all the points). Returns the number
/// of axes with a seen face; 0 when none (or no point is on a face).
inline int mark_seen_faces(const Points3d& local, BoxFaces& f, const SeenFaceLimits& limits) {
    const Eigen::Index n = local.rows();
    Eigen::Vector3d all_sum = Eigen::Vector3d::Zero(), all_sq = Eigen::Vector3d::Zero();
    std::size_t all = 0;
    for (Eigen::Index i = 0; i < n; ++i)
        if (f.label[std::size_t(i)] >= 0) {
            const Eigen::Vector3d q = local.row(i).transpose();
            all_sum += q;
            all_sq += q.cwiseProduct(q);
            ++all;
        }
    if (all == 0) return 0;
    const Eigen::Vector3d all_mean = all_sum / double(all);
    const Eigen::Vector3d all_std = (all_sq / double(all) - all_mean.cwiseProduct(all_mean)).cwiseMax(0.0).cwiseSqrt();
    f.seen.assign(f.planes.size(), 0);
    for (std::size_t j = 0; j < f.planes.size(); ++j) {
        if (f.count[j] < std::max(limits.min_points, std::size_t(limits.min_fraction * double(all)))) continue;
        const int k = f.planes[j].axis;
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
        for (Eigen::Index i = 0; i < n; ++i)
            if (f.label[std::size_t(i)] == int(j)) {
                const Eigen::Vector3d q = local.row(i).transpose();
                sum += q;
                sq.noalias() += q * q.transpose();
            }
        const Eigen::Vector3d mean = sum / double(f.count[j]);
        const Eigen::Matrix3d cov = sq / double(f.count[j]) - mean * mean.transpose();
        // Flatness against the face's own best plane (PCA), not the
        // hypothesis's plane, which a minimal sample leaves a little tilted.
        const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues().cwiseMax(0.0);
        const double off = std::sqrt(lambda(0));
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        const double s1 = std::sqrt(std::max(cov(k1, k1), 0.0)), s2 = std::sqrt(std::max(cov(k2, k2), 0.0));
        f.seen[j] = std::min(s1, s2) >= limits.min_spread * off && s1 >= limits.min_share * all_std(k1) &&
                    s2 >= limits.min_share * all_std(k2) && std::min(s1, s2) > 0.0;
    }
    f.axis_seen = {false, false, false};
    for (std::size_t j = 0; j < f.planes.size(); ++j)
        if (f.seen[j]) f.axis_seen[std::size_t(f.planes[j].axis)] = true;
    return int(f.axis_seen[0]) + int(f.axis_seen[1]) + int(f.axis_seen[2]);
}

}  // namespace shapesac::detail
