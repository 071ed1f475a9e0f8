// shapesac/models/cylinder/dense_range.hpp — how far a cylinder's inliers
// reach: along its axis (the densest run of their positions) and across it
// (the largest distance to its surface).
#pragma once

#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/scratch_buffer.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstddef>
#include <utility>
#include <vector>

namespace shapesac::detail {

/// Two unit vectors completing `a` (unit) to a right-handed orthonormal basis;
/// a deterministic function of `a`.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> complete_basis(const Eigen::Vector3d& a) {
    const Eigen::Vector3d helper = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = a.cross(helper).normalized();
    return {u, a.cross(u)};
}
inline double float_resolution(double magnitude) { return 4.0 * double(std::numeric_limits<float>::epsilon()) * magnitude; }

/// The range [lo, hi] of the densest run of `t` (sorted in place): runs are
/// split at gaps wider than 50 times the median gap (or 5 % of the central
/// span), and the run holding the most values wins. The extents of a cup along its axis, without the stray
/// points that lie on the infinite surface far above or below it.
template <class F>
inline std::pair<F, F> dense_range(std::vector<F>& t) {
    if (t.empty()) return {F(0), F(0)};
    sort_finite(t);
    if (t.size() < 3) return {t.front(), t.back()};
    thread_local std::vector<F> gaps;  // keeps its memory (see sort_finite)
    gaps.resize(t.size() - 1);
    for (std::size_t i = 0; i + 1 < t.size(); ++i) gaps[i] = t[i + 1] - t[i];
    // The median gap by the same radix sort (the same element nth_element
    // selects, without its branchy partitions: 6 % of a mug fit).
    sort_finite(gaps);
    // The gap scale must not collapse when many values coincide (a box face
    // seen edge-on piles up at one coordinate): at least 5 % of the central
    // 90 % of the values' span.
    const F span = t[t.size() * 95 / 100] - t[t.size() * 5 / 100];
    const F split = std::max(F(50) * gaps[gaps.size() / 2], F(0.05) * span);
    std::size_t best_lo = 0, best_len = 0, lo = 0;
    for (std::size_t i = 1; i <= t.size(); ++i) {
        if (i == t.size() || t[i] - t[i - 1] > split) {
            if (i - lo > best_len) {
                best_lo = lo;
                best_len = i - lo;
            }
            lo = i;
        }
    }
    trim_vector(gaps);
    return {t[best_lo], t[best_lo + best_len - 1]};
}
/// The largest | dist(p, axis) - r | of the points to the infinite surface of
/// the cylinder (p0, unit a, r), normals ignored, in double: with (u, v) the
/// basis completing the axis, dist^2 = ((p - p0).u)^2 + ((p - p0).v)^2. Two
/// plain loops (the squared distances, then the packed sqrt), without the
/// n x 2 temporary an Eigen product would allocate.
inline double largest_surface_distance(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& points, const Eigen::Vector3d& p0,
                                       const Eigen::Vector3d& a, double r) {
    if (points.rows() == 0) return 0.0;
    const auto [u, v] = complete_basis(a);
    const double ux = u.x(), uy = u.y(), uz = u.z(), vx = v.x(), vy = v.y(), vz = v.z();
    const double* x = points.col(0).data();
    const double* y = points.col(1).data();
    const double* z = points.col(2).data();
    constexpr std::ptrdiff_t kBlock = 256;
    alignas(16) double d2[kBlock];
    double largest = 0.0;
    const std::ptrdiff_t n = std::ptrdiff_t(points.rows());
    for (std::ptrdiff_t begin = 0; begin < n; begin += kBlock) {
        const std::ptrdiff_t m = std::min(kBlock, n - begin);
        for (std::ptrdiff_t k = 0; k < m; ++k) {
            const double qx = x[begin + k] - p0.x(), qy = y[begin + k] - p0.y(), qz = z[begin + k] - p0.z();
            const double qu = qx * ux + qy * uy + qz * uz, qv = qx * vx + qy * vy + qz * vz;
            d2[k] = qu * qu + qv * qv;
        }
        Eigen::Map<Eigen::ArrayXd> d(d2, m);
        largest = std::max(largest, (d.sqrt() - r).abs().maxCoeff());
    }
    return largest;
}

}  // namespace shapesac::detail
