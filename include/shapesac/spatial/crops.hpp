// shapesac/spatial/crops.hpp — the crops of paper 002 §IV-B.
//
// Every crop returns the ascending indices of the points it keeps; turn them
// into a cloud with PointCloud::select (which keeps normals, source indices
// and, for organized frames, the pixel map). "Within r" always means
// |p - c|^2 <= r^2, in both the geometrical and the kd-tree variants, so the
// two give the same answer.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace shapesac::spatial {

enum class Axis {
    X = 0,
    Y = 1,
    Z = 2,
    // The earlier spellings, kept for existing code.
    x [[deprecated("use Axis::X")]] = X,
    y [[deprecated("use Axis::Y")]] = Y,
    z [[deprecated("use Axis::Z")]] = Z
};

namespace detail {

inline void require_points(const PointCloud& cloud, const char* what) {
    if (cloud.empty()) shapesac::detail::throw_invalid(std::string(what) + ": the cloud is empty");
}

inline void require_finite(const Eigen::Vector3f& v, const char* name) {
    if (!v.allFinite()) shapesac::detail::throw_invalid(std::string(name) + " must be finite");
}

inline void require_radius(float r, const char* name) {
    shapesac::detail::require(r > 0.f && std::isfinite(r), name, "> 0 and finite", r);
}

}  // namespace detail

/// Pass-through: points whose coordinate along `axis` lies in [min, max]
/// (outside it when `negative`).
inline std::vector<Index> pass_through(const PointCloud& cloud, Axis axis, float min, float max, bool negative = false) {
    detail::require_points(cloud, "pass_through");
    if (!(min <= max) || std::isnan(min) || std::isnan(max))
        shapesac::detail::throw_invalid("pass_through: need min <= max (got min " + std::to_string(min) + ", max " +
                                        std::to_string(max) + ")");
    const auto c = cloud.points().col(int(axis));
    std::vector<Index> keep;
    keep.reserve(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) {
        const bool inside = c[i] >= min && c[i] <= max;
        if (inside != negative) keep.push_back(i);
    }
    return keep;
}

/// Paper 002 §IV-B1, geometrical approach: drop every point within r_fil of
/// `center` (the LiDAR origin in the paper), testing d^2 against r_fil^2.
inline std::vector<Index> remove_within_radius(const PointCloud& cloud, const Eigen::Vector3f& center, float r_fil) {
    detail::require_points(cloud, "remove_within_radius");
    detail::require_radius(r_fil, "r_fil");
    detail::require_finite(center, "center");
    const float r2 = r_fil * r_fil;
    const float q[3] = {center.x(), center.y(), center.z()};
    const auto& P = cloud.points();
    std::vector<Index> keep;
    keep.reserve(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i)
        if (detail::squared_distance(q, P(i, 0), P(i, 1), P(i, 2)) > r2) keep.push_back(i);
    return keep;
}

/// Paper 002 §IV-B1, kd-tree approach: one fixed-radius search around
/// `center`, then the complement. `tree` must index `cloud`.
inline std::vector<Index> remove_within_radius(const PointCloud& cloud, const KdTree& tree, const Eigen::Vector3f& center,
                                               float r_fil) {
    detail::require_points(cloud, "remove_within_radius");
    detail::require_radius(r_fil, "r_fil");
    detail::require_finite(center, "center");
    if (tree.size() != cloud.size()) shapesac::detail::throw_invalid("remove_within_radius: the kd-tree does not index this cloud");
    std::vector<char> drop(cloud.size(), 0);
    tree.for_each_in_radius(center, r_fil, [&drop](Index i, float) { drop[i] = 1; });
    std::vector<Index> keep;
    keep.reserve(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i)
        if (!drop[i]) keep.push_back(i);
    return keep;
}

/// Paper 002, Eq. 1: the point where the spherical robot of radius r_s
/// touches the ground, p_q = r_s * n, with n the ground normal of the last
/// iteration (pointing from the centre to the ground).
inline Eigen::Vector3f ground_contact_point(const Eigen::Vector3f& n, float r_s) {
    detail::require_finite(n, "n");
    detail::require_radius(r_s, "r_s");
    const float len = n.norm();
    if (!(len > 0.f)) shapesac::detail::throw_invalid("ground_contact_point: n must be non-zero");
    return r_s * n / len;
}

/// Paper 002, Eq. 2 (Fig. 4): the height-limited sphere around p_q. Keeps
/// p_i with |p_i - p_q|^2 <= r^2 and |(p_i - p_q) . n| <= h / 2; n is
/// normalised here.
inline std::vector<Index> height_limited_sphere(const PointCloud& cloud, const Eigen::Vector3f& p_q, const Eigen::Vector3f& n,
                                                float r, float h) {
    detail::require_points(cloud, "height_limited_sphere");
    detail::require_finite(p_q, "p_q");
    detail::require_finite(n, "n");
    detail::require_radius(r, "r");
    detail::require_radius(h, "h");
    const float len = n.norm();
    if (!(len > 0.f)) shapesac::detail::throw_invalid("height_limited_sphere: n must be non-zero");
    const Eigen::Vector3f u = n / len;
    const float r2 = r * r, half_h = 0.5f * h;
    const auto& P = cloud.points();
    std::vector<Index> keep;
    for (Index i = 0; i < cloud.size(); ++i) {
        const float dx = P(i, 0) - p_q.x(), dy = P(i, 1) - p_q.y(), dz = P(i, 2) - p_q.z();
        if (dx * dx + dy * dy + dz * dz <= r2 && std::abs(dx * u.x() + dy * u.y() + dz * u.z()) <= half_h) keep.push_back(i);
    }
    return keep;
}

/// Paper 002 §IV-B2, kd-tree approach: the k points nearest to p_q
/// (min(k, size) of them), ascending index. `tree` must index `cloud`.
inline std::vector<Index> k_nearest(const PointCloud& cloud, const KdTree& tree, const Eigen::Vector3f& p_q, Index k) {
    detail::require_points(cloud, "k_nearest");
    detail::require_finite(p_q, "p_q");
    if (k == 0) shapesac::detail::throw_invalid("k_nearest: k must be >= 1 (got 0)");
    if (tree.size() != cloud.size()) shapesac::detail::throw_invalid("k_nearest: the kd-tree does not index this cloud");
    std::vector<Index> idx = tree.knn(p_q, k).indices;
    std::sort(idx.begin(), idx.end());
    return idx;
}

/// Same, building the tree (use the overload above when querying repeatedly).
inline std::vector<Index> k_nearest(const PointCloud& cloud, const Eigen::Vector3f& p_q, Index k) {
    detail::require_points(cloud, "k_nearest");
    const KdTree tree(cloud);
    return k_nearest(cloud, tree, p_q, k);
}

}  // namespace shapesac::spatial
