// shapesac/models/cylinder/normal_equations.hpp — the Gauss-Newton normal
// equations of the cylinder's geometric least squares, sum over the points of
// (|(p - p0) x a| - r)^2, in the tangent coordinates of Cylinder::fit (tilt
// along u, tilt along v, shift along u, shift along v, log r).
#pragma once

#include <shapesac/models/detail/levenberg_marquardt.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <limits>

namespace shapesac::detail {

/// Per evaluation, a block of points at a time (the block's arrays stay
/// in L1): q = p - p0 and its coordinates in the orthonormal frame
/// (u, v, a) of the axis, t = q.a, qu = q.u, qv = q.v. The radial
/// vector w = q - t a has w.u = qu and w.v = qv (u, v are orthogonal to
/// a), so d = |w| = sqrt(qu^2 + qv^2) with no cancellation. The
/// residual is d - r and the Jacobian row is
/// (-t qu/d, -t qv/d, -qu/d, -qv/d, -r) in (tilt u, tilt v, shift u,
/// shift v, log r). A point on the axis (d = 0) has no radial direction
/// and is left out (mask 0). The plain loops vectorise (signed
/// offsets, no sqrt: Eigen's packed sqrt runs between them); the sums
/// are Eigen's reductions over each block, which sits in L1 (whole-cloud
/// arrays would cost an allocation per evaluation and one pass through
/// L2 per sum).
///
/// The n points are the columns xs, ys, zs; (u, v, a) is an orthonormal frame.
inline NormalEquations<5> cylinder_normal_equations(const double* xs, const double* ys, const double* zs, std::ptrdiff_t n,
                                                    const Eigen::Vector3d& p0, const Eigen::Vector3d& a, const Eigen::Vector3d& u,
                                                    const Eigen::Vector3d& v, double r) {
    NormalEquations<5> ne;
    constexpr std::ptrdiff_t kBlock = 256;
    alignas(16) double tb[kBlock], ub[kBlock], vb[kBlock], rb[kBlock], mb[kBlock], tub[kBlock], tvb[kBlock];
    // The 20 distinct sums: jtj's upper triangle has j0.j3 = j1.j2
    // (both t qu qv / d^2).
    double s_tutu = 0, s_tutv = 0, s_tvtv = 0, s_tuu = 0, s_tuv = 0, s_tvv = 0, s_uu = 0, s_uv = 0, s_vv = 0;
    double s_tu = 0, s_tv = 0, s_u = 0, s_v = 0, r_tu = 0, r_tv = 0, r_u = 0, r_v = 0, s_r = 0, s_rr = 0, s_m = 0;
    const double p0x = p0.x(), p0y = p0.y(), p0z = p0.z();
    const double ax = a.x(), ay = a.y(), az = a.z();
    const double ux = u.x(), uy = u.y(), uz = u.z(), vx = v.x(), vy = v.y(), vz = v.z();
    for (std::ptrdiff_t begin = 0; begin < std::ptrdiff_t(n); begin += kBlock) {
        const std::ptrdiff_t m = std::min<std::ptrdiff_t>(kBlock, std::ptrdiff_t(n) - begin);
        const double* x = xs + begin;
        const double* y = ys + begin;
        const double* z = zs + begin;
        for (std::ptrdiff_t k = 0; k < m; ++k) {
            const double qx = x[k] - p0x, qy = y[k] - p0y, qz = z[k] - p0z;
            const double qu = qx * ux + qy * uy + qz * uz, qv = qx * vx + qy * vy + qz * vz;
            const double d2 = qu * qu + qv * qv;
            tb[k] = qx * ax + qy * ay + qz * az;
            ub[k] = qu;
            vb[k] = qv;
            rb[k] = d2;
            mb[k] = d2 > 0.0 ? 1.0 : 0.0;
        }
        Eigen::Map<Eigen::ArrayXd> d(rb, m);
        d = d.sqrt();
        // The mask is read from memory: computed here from d, g++
        // folds it into the division as a branch and the loop stays
        // scalar ("control flow in loop").
        for (std::ptrdiff_t k = 0; k < m; ++k) {
            const double mask = mb[k];
            const double inv_d = mask / std::max(rb[k], std::numeric_limits<double>::min());
            const double wu = ub[k] * inv_d, wv = vb[k] * inv_d;
            ub[k] = wu;
            vb[k] = wv;
            tub[k] = tb[k] * wu;
            tvb[k] = tb[k] * wv;
            rb[k] = (rb[k] - r) * mask;
        }
        const Eigen::Map<const Eigen::ArrayXd> U(ub, m), V(vb, m), TU(tub, m), TV(tvb, m), R(rb, m), M(mb, m);
        s_tutu += (TU * TU).sum();
        s_tutv += (TU * TV).sum();
        s_tvtv += (TV * TV).sum();
        s_tuu += (TU * U).sum();
        s_tuv += (TU * V).sum();
        s_tvv += (TV * V).sum();
        s_uu += (U * U).sum();
        s_uv += (U * V).sum();
        s_vv += (V * V).sum();
        s_tu += TU.sum();
        s_tv += TV.sum();
        s_u += U.sum();
        s_v += V.sum();
        r_tu += (TU * R).sum();
        r_tv += (TV * R).sum();
        r_u += (U * R).sum();
        r_v += (V * R).sum();
        s_r += R.sum();
        s_rr += R.square().sum();
        s_m += M.sum();
    }
    // Rows 0-3 are -(t wu, t wv, wu, wv): (-x)(-y) = xy, (-x) r = -(x r), (-x)(-r) = x r.
    auto& j = ne.jtj;
    j(0, 0) = s_tutu;
    j(0, 1) = s_tutv;
    j(1, 1) = s_tvtv;
    j(0, 2) = s_tuu;
    j(1, 2) = s_tuv;
    j(2, 2) = s_uu;
    j(0, 3) = s_tuv;
    j(1, 3) = s_tvv;
    j(2, 3) = s_uv;
    j(3, 3) = s_vv;
    j(0, 4) = r * s_tu;
    j(1, 4) = r * s_tv;
    j(2, 4) = r * s_u;
    j(3, 4) = r * s_v;
    j(4, 4) = r * r * s_m;
    ne.jtr << -r_tu, -r_tv, -r_u, -r_v, -r * s_r;
    ne.cost = s_rr;
    ne.count = std::size_t(s_m);
    return ne;
}

}  // namespace shapesac::detail
