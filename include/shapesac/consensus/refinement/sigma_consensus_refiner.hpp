// shapesac/consensus/refinement/sigma_consensus_refiner.hpp — sigma-consensus++, MAGSAC++'s
// refinement (Barath, Noskova, Ivashechkin & Matas, CVPR 2020, §3 and
// Algorithm 2): iteratively reweighted least squares in which each point's
// weight is the MAGSAC++ weight marginalised over sigma in [0, sigma_max],
//     w(r) = E1(r^2 / 2 sigma_max^2) - E1(k^2 / 2),   r < k sigma_max,   else 0
// (the paper's Eq. 8 for nu = 1; see magsac_score.hpp). Each step refits the
// model to the weighted points of the band; the loop stops when the MAGSAC++
// cost of the refit no longer falls (so the result never scores worse than the
// hypothesis it started from) or after `iterations` steps.
//
// Weighted refit: planes by weighted PCA (the weighted centroid and scatter,
// normal = the smallest eigenvector). Models without a weighted solver
// (cylinders, cuboids) refit their own least squares to the points of the
// band whose residual is below k sigma_hat, sigma_hat the current scale
// estimate below: the same fixed point for Gaussian inliers, reached with
// hard weights.
//
// The noise scale reported as Result::sigma is the maximum-likelihood sigma of
// the residuals in the band under Torr & Zisserman's mixture (2000, §3): a
// half-normal inlier density plus a uniform outlier density on [0, band],
// found by EM; clutter inside the band does not inflate it. The final inliers
// are the points within k sigma_hat (99 % of the inliers at that sigma),
// capped at the band.
//
// Planes then take the maximum-likelihood plane of that mixture at the
// estimated sigma, by EM jointly in plane, sigma and share (mixture_em.hpp,
// which says why), and report its sigma.
//
// Used by the engine through its optional refine() hook (sample_consensus.hpp):
// instead of the final least-squares refit, after the loop.
#pragma once

#include <shapesac/consensus/refinement/contract.hpp>
#include <shapesac/consensus/refinement/mixture_em.hpp>
#include <shapesac/consensus/scoring/magsac_score.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <type_traits>
#include <vector>

namespace shapesac {

namespace detail {

template <class M>
struct is_plane_model : std::false_type {};
template <class T>
struct is_plane_model<Plane<T>> : std::true_type {};

/// sigma of the half-normal + uniform mixture on [0, band] by EM (see the file comment).
inline double mixture_sigma(const std::vector<float>& r, double band, double sigma_max) {
    if (r.empty()) return 0.0;
    double sigma = 0.5 * sigma_max, gamma = 0.5;
    const double out = 1.0 / band, c = 2.0 / std::sqrt(2.0 * 3.14159265358979323846);
    for (int it = 0; it < 30; ++it) {
        const double a = c / sigma, b = -0.5 / (sigma * sigma);
        double sp = 0.0, spr2 = 0.0;
        for (const float x : r) {
            const double in = gamma * a * std::exp(b * double(x) * double(x));
            const double p = in / (in + (1.0 - gamma) * out);
            sp += p;
            spr2 += p * double(x) * double(x);
        }
        if (!(sp > 0.0)) break;
        gamma = std::clamp(sp / double(r.size()), 1e-6, 1.0 - 1e-6);
        const double next = std::clamp(std::sqrt(spr2 / sp), 1e-6 * sigma_max, sigma_max);
        const bool done = std::abs(next - sigma) < 1e-4 * sigma;
        sigma = next;
        if (done) break;
    }
    return sigma;
}

}  // namespace detail

template <std::size_t Iterations = 100>
struct SigmaConsensusT {
    static constexpr const char* kName = "sigma_consensus";
    static constexpr bool kFinalRefit = false;  ///< refine() replaces the engine's final refit
    static constexpr std::size_t kLocalIterations = 0;

    /// IRLS steps at most. Each step is one pass over the cloud. With noise
    /// well below sigma_max the cost settles in 10-20 steps; with noise near
    /// sigma_max a tilted hypothesis's band turns towards the surface by a
    /// nearly constant factor per step (a linearly converging fixed point),
    /// which takes tens of steps; 100 bounds the cost at 100 passes.
    std::size_t iterations = Iterations;
    /// EM steps at most of the final maximum-likelihood plane (planes only,
    /// mixture_em.hpp; 0 leaves sigma-consensus++'s plane). One pass over the
    /// cloud each; from sigma-consensus++'s plane EM settles in 5-50 steps.
    std::size_t em_steps = 100;

    /// IRLS steps at most when a plane hypothesis becomes the best so far
    /// (refine_locally): local optimisation, as LO-RANSAC's, with MAGSAC++'s
    /// weights. A minimal sample from one cell of a local sampler tilts by
    /// degrees (3 points within ~10 cm, 5 mm of noise), so on a 1.5 m plane
    /// its band holds only a strip of the surface and ranks no higher than a
    /// smaller plane hit squarely; a few steps pull it onto the whole surface
    /// before it is compared. The first steps move the most.
    std::size_t local_iterations = 10;

    /// sigma-consensus++ from `start`, then for planes the EM refit;
    /// `sigma_max` is the scorer's (magsac_score.hpp).
    template <class Model, class View>
    RefinedFit<Model> refine(const View& view, const Model& start, double sigma_max, Index block, float* buffer) const {
        RefinedFit<Model> out = irls(view, start, sigma_max, block, buffer, iterations);
        if constexpr (detail::is_plane_model<Model>::value) {
            // The maximum-likelihood plane at the estimated noise (mixture_em.hpp: why).
            if (em_steps > 0) {
                const MagsacScore loss = prepared_loss<Model>(view, sigma_max);
                const auto em = mixture_em_plane(view, out.model ? *out.model : start, loss.band(), out.sigma, em_steps, block, buffer);
                out.refits += em.steps;
                if (em.steps > 0) {
                    out.model = em.plane;
                    out.own_objective = true;
                }
                out.sigma = em.sigma;
                out.inlier_threshold = std::min(loss.band(), detail::MagsacConstants::kQuantile * em.sigma);
            }
        }
        return out;
    }

    /// sigma-consensus++ for at most local_iterations steps: the engine's
    /// local optimisation of each new best (its optional refine_locally hook).
    /// Planes only: a cuboid seen on three faces refitted to its band drifts
    /// along its unseen extents while its score rises (5 of 16 generated
    /// boxes ended 2-6 cm off centre), and cylinders need no help here.
    template <class Model, class View>
    RefinedFit<Model> refine_locally(const View& view, const Model& start, double sigma_max, Index block, float* buffer) const {
        if constexpr (detail::is_plane_model<Model>::value) {
            return irls(view, start, sigma_max, block, buffer, local_iterations);
        } else {
            (void)view, (void)start, (void)sigma_max, (void)block, (void)buffer;
            return RefinedFit<Model>{};
        }
    }

private:
    template <class Model, class View>
    static MagsacScore prepared_loss(const View& view, double sigma_max) {
        MagsacScore loss;
        loss.max_sigma = sigma_max;
        loss.prepare(ScoringContext{std::size_t(view.size()), Model::kSampleSize, sigma_max, 0.0});
        return loss;
    }

    /// The IRLS of sigma-consensus++, at most `steps` steps.
    template <class Model, class View>
    RefinedFit<Model> irls(const View& view, const Model& start, double sigma_max, Index block, float* buffer, std::size_t steps) const {
        using C = detail::MagsacConstants;
        const MagsacScore loss = prepared_loss<Model>(view, sigma_max);
        const double band = loss.band(), inv2s2 = 0.5 / (sigma_max * sigma_max);
        RefinedFit<Model> out;
        std::vector<Index> idx;
        std::vector<float> r;
        std::vector<double> w;
        // One pass: the cost of m, and the points of its band with their residuals.
        const auto pass = [&](const Model& m) {
            idx.clear();
            r.clear();
            MagsacScore::Accumulator acc;
            const Index n = view.size();
            for (Index begin = 0; begin < n; begin += block) {
                const Index count = std::min(block, n - begin);
                m.residuals(view, begin, count, buffer);
                loss.accumulate(acc, buffer, std::size_t(count), 0, Score{});
                for (Index i = 0; i < count; ++i)
                    if (double(buffer[i]) < band) {
                        idx.push_back(begin + i);
                        r.push_back(buffer[i]);
                    }
            }
            return acc.cost;
        };
        Model current = start;
        double cost = pass(current);
        double sigma = detail::mixture_sigma(r, band, sigma_max);
        bool moved = false;
        for (std::size_t it = 0; it < steps; ++it) {
            std::optional<Model> next;
            if constexpr (detail::is_plane_model<Model>::value) {
                w.resize(idx.size());
                for (std::size_t k = 0; k < idx.size(); ++k) w[k] = C::weight(double(r[k]) * double(r[k]) * inv2s2);
                next = detail::weighted_plane(view, idx, w, current);
            } else {
                const float cut = float(std::min(band, C::kQuantile * std::max(sigma, 1e-3 * sigma_max)));
                std::vector<Index> sub;
                for (std::size_t k = 0; k < idx.size(); ++k)
                    if (r[k] < cut) sub.push_back(idx[k]);
                if (sub.size() >= Model::kSampleSize) next = Model::refit(view, sub, current);
            }
            ++out.refits;
            if (!next) break;
            // Keep the step only if the MAGSAC++ cost falls; the pass refreshes the band for the next step.
            const std::vector<Index> keep_idx = idx;
            const std::vector<float> keep_r = r;
            const double next_cost = pass(*next);
            if (!(next_cost < cost)) {
                idx = keep_idx;
                r = keep_r;
                break;
            }
            const bool settled = cost - next_cost < 1e-7 * std::max(1.0, cost);
            current = *next;
            cost = next_cost;
            moved = true;
            sigma = detail::mixture_sigma(r, band, sigma_max);
            if (settled) break;
        }
        if (moved) out.model = current;
        out.sigma = sigma;
        out.inlier_threshold = std::min(band, C::kQuantile * sigma);
        return out;
    }
};
using SigmaConsensus = SigmaConsensusT<100>;

}  // namespace shapesac
