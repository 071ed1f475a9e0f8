// shapesac/consensus/refinement/mixture_em.hpp — the maximum-likelihood plane
// under Torr & Zisserman's inlier/outlier mixture (MLESAC, CVIU 78, 2000, §3):
// inlier residuals Gaussian N(0, sigma^2) along the normal, outliers uniform
// across the band [-B, B], inlier share gamma. EM (Dempster, Laird & Rubin
// 1977), jointly in the plane, sigma and gamma:
//   E-step: each point of the band gets its posterior of being an inlier,
//       p = gamma phi_sigma(r) / (gamma phi_sigma(r) + (1 - gamma) / 2B);
//   M-step: the plane minimising sum p r^2 (weighted PCA: the Gaussian part of
//       the log-likelihood is the weighted squared distance), then
//       sigma^2 = sum p r^2 / sum p and gamma = sum p / n_band.
//
// Why it follows sigma-consensus++ (sigma_consensus_refiner.hpp): MAGSAC++'s
// weight is marginalised over sigma in [0, sigma_max], a weight that grows
// without bound as r -> 0 whatever the actual noise. Where the noise is well
// below sigma_max that is what makes MAGSAC++ accurate; where it is near
// sigma_max the points nearest the current plane, outliers of the band among
// them, hold the fixed point where it is (the band's outliers are spread
// evenly about the current plane, not the true one). EM weighs by the noise
// it estimates instead, so the bound can be set for the noisiest sensor with
// no loss at the quietest: with sigma_max = 5 cm, the median angle error at
// 1 mm of noise and 90 % outliers falls from 0.084 to 0.007 degrees, and at
// 20 mm 19 of 20 planes become 20 of 20 (benchmarks/bench_robust.cpp).
//
// Planes only: the other models have no weighted solver (their refiner cuts
// the band at k sigma instead, sigma_consensus_refiner.hpp).
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace shapesac {

namespace detail {

/// Weighted PCA plane through the weighted centroid (double sums); the normal
/// keeps the side of `hint`'s. Empty when fewer than 3 points or the weighted
/// points lie on a line.
template <class T, class View>
std::optional<Plane<T>> weighted_plane(const View& view, const std::vector<Index>& idx, const std::vector<double>& w, const Plane<T>& hint) {
    double sw = 0.0;
    Eigen::Vector3d ref = view.point(idx.empty() ? 0 : idx[0]).template cast<double>(), mean = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < idx.size(); ++k) {
        sw += w[k];
        mean += w[k] * (view.point(idx[k]).template cast<double>() - ref);
    }
    if (idx.size() < 3 || !(sw > 0.0)) return std::nullopt;
    mean /= sw;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < idx.size(); ++k) {
        const Eigen::Vector3d d = view.point(idx[k]).template cast<double>() - ref - mean;
        scatter.noalias() += w[k] * d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
    if (es.info() != Eigen::Success) return std::nullopt;
    const Eigen::Vector3d ev = es.eigenvalues();
    if (!(ev(1) > 1e-12 * ev(2))) return std::nullopt;  // the weighted points lie on a line
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.dot(hint.normal().template cast<double>()) < 0.0) n = -n;
    return Plane<T>::through((ref + mean).template cast<T>(), n.template cast<T>());
}

}  // namespace detail

/// The EM's answer: the plane and the noise scale it settled on.
template <class T>
struct MixtureFit {
    Plane<T> plane;
    double sigma = 0.0;    ///< the inliers' noise, metres
    double gamma = 0.0;    ///< the inlier share of the band
    std::size_t steps = 0; ///< EM steps taken (one pass over the cloud each)
};

/// EM from `start` over the points within `band` of the current plane (the
/// band moves with it). `sigma` starts the noise scale. Stops when a step
/// turns the normal by less than 1e-6 rad and moves the plane by less than
/// 1e-6 band, or after `max_steps`. `block` and `buffer` as the engine's
/// scoring passes (buffer holds `block` floats).
template <class T, class View>
MixtureFit<T> mixture_em_plane(const View& view, const Plane<T>& start, double band, double sigma, std::size_t max_steps, Index block,
                               float* buffer) {
    constexpr double kInvSqrt2Pi = 0.39894228040143267794;
    MixtureFit<T> out{start, std::clamp(sigma, 1e-6 * band, 0.5 * band), 0.5, 0};
    const double outlier_density = 1.0 / (2.0 * band);
    std::vector<Index> idx;
    std::vector<double> r2, w;
    const Index n = view.size();
    for (; out.steps < max_steps; ++out.steps) {
        idx.clear();
        r2.clear();
        for (Index begin = 0; begin < n; begin += block) {
            const Index count = std::min(block, n - begin);
            out.plane.residuals(view, begin, count, buffer);
            for (Index i = 0; i < count; ++i)
                if (double(buffer[i]) < band) {
                    idx.push_back(begin + i);
                    r2.push_back(double(buffer[i]) * double(buffer[i]));
                }
        }
        // E-step, and the scale and share of the M-step.
        const double a = out.gamma * kInvSqrt2Pi / out.sigma, b = -0.5 / (out.sigma * out.sigma);
        const double c = (1.0 - out.gamma) * outlier_density;
        w.resize(idx.size());
        double sp = 0.0, spr2 = 0.0;
        for (std::size_t k = 0; k < idx.size(); ++k) {
            const double in = a * std::exp(b * r2[k]);
            w[k] = in / (in + c);
            sp += w[k];
            spr2 += w[k] * r2[k];
        }
        if (!(sp > 0.0)) break;
        out.gamma = std::clamp(sp / double(idx.size()), 1e-6, 1.0 - 1e-6);
        out.sigma = std::clamp(std::sqrt(spr2 / sp), 1e-6 * band, 0.5 * band);
        // The plane of the M-step.
        const std::optional<Plane<T>> next = detail::weighted_plane(view, idx, w, out.plane);
        if (!next) break;
        const Eigen::Vector3d n0 = out.plane.normal().template cast<double>(), n1 = next->normal().template cast<double>();
        const double turn = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
        const double shift = std::abs(double(next->offset()) - double(out.plane.offset()));
        out.plane = *next;
        if (turn < 1e-6 && shift < 1e-6 * band) {
            ++out.steps;
            break;
        }
    }
    return out;
}

}  // namespace shapesac
