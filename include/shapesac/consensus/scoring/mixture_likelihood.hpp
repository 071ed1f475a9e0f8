// shapesac/consensus/scoring/mixture_likelihood.hpp — MLESAC's score (Torr & Zisserman
// 2000, §3): the negative log-likelihood of the residuals under a mixture of
// Gaussian inliers and uniform outliers,
//     p(r) = gamma * 2 N(r; 0, sigma) + (1 - gamma) / v,       r = |residual| in [0, v]
// with the mixing weight gamma found by EM for each hypothesis (their Eqs. 12-15).
//
// Unlike PCL (which derives sigma from the spread of the whole cloud), sigma
// comes from the user's threshold (the 95 % band: sigma = t / 1.96) or, with
// `estimate_sigma`, is re-estimated in the same EM from the hypothesis's own
// residuals. The outlier range v is the diagonal of the data's bounding box.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>
#include <shapesac/core/error.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>

namespace shapesac {

struct MixtureLikelihood {
    static constexpr bool kNeedsAllResiduals = true;
    static constexpr const char* kName = "mlesac";

    int em_iterations = 8;
    bool estimate_sigma = false;

    struct Accumulator {};

    void prepare(const ScoringContext& ctx) {
        if (em_iterations < 1) detail::throw_invalid("MixtureLikelihood: em_iterations must be >= 1 (got " + std::to_string(em_iterations) + ")");
        threshold_ = ctx.threshold;
        sigma0_ = ctx.threshold / 1.96;
        // The outlier range must exceed the inlier band or the mixture is meaningless.
        range_ = std::max(ctx.bounding_diagonal, 10.0 * ctx.threshold);
        cutoff_ = float(3.0 * ctx.threshold);
    }

    bool accumulate(Accumulator&, const float*, std::size_t, std::size_t, const Score&) const { return true; }

    /// EM over the residuals (reordered in place: residuals beyond 3 t, whose
    /// inlier density is negligible, are counted analytically).
    Score finish(const Accumulator&, float* r, std::size_t n) const {
        const auto near_end = std::partition(r, r + n, [this](float x) { return x < cutoff_; });
        const std::size_t near = std::size_t(near_end - r), far = n - near;
        if (!estimate_sigma) return finish_fixed_sigma(r, near, far);
        const double log_out_density = -std::log(range_);
        double gamma = 0.5, sigma = sigma0_;
        const double sigma_min = threshold_ / 20.0, sigma_max = threshold_;
        for (int it = 0; it < em_iterations; ++it) {
            const double a = 2.0 / (sigma * std::sqrt(2.0 * 3.14159265358979323846)), b = -0.5 / (sigma * sigma);
            const double out = (1.0 - gamma) / range_;
            double sum_p = 0.0, sum_pr2 = 0.0;
            for (std::size_t i = 0; i < near; ++i) {
                const double x = r[i];
                const double in = gamma * a * std::exp(b * x * x);
                const double p = in / (in + out);
                sum_p += p;
                sum_pr2 += p * x * x;
            }
            gamma = std::clamp(sum_p / double(n), 1e-6, 1.0 - 1e-6);
            if (estimate_sigma && sum_p > 0) sigma = std::clamp(std::sqrt(sum_pr2 / sum_p), sigma_min, sigma_max);
        }
        const double a = 2.0 / (sigma * std::sqrt(2.0 * 3.14159265358979323846)), b = -0.5 / (sigma * sigma);
        double log_likelihood = double(far) * (std::log(1.0 - gamma) + log_out_density);
        std::size_t inliers = 0;
        for (std::size_t i = 0; i < near; ++i) {
            const double x = r[i];
            log_likelihood += std::log(gamma * a * std::exp(b * x * x) + (1.0 - gamma) / range_);
            inliers += x < threshold_;
        }
        return Score{-log_likelihood, inliers, threshold_, inliers};
    }

private:
    /// The same EM and likelihood when sigma is fixed (the default): then the
    /// Gaussian factor exp(-r^2 / 2 sigma^2) of each point does not change
    /// between EM steps, so it is computed once per point (vectorised, in
    /// float, in place of the residual) instead of once per point per step —
    /// the steps only rescale it by gamma. Sums are taken in double.
    Score finish_fixed_sigma(float* r, std::size_t near, std::size_t far) const {
        const std::size_t n = near + far;
        const double sigma = sigma0_;
        const double a = 2.0 / (sigma * std::sqrt(2.0 * 3.14159265358979323846)), b = -0.5 / (sigma * sigma);
        Eigen::Map<Eigen::ArrayXf> e(r, Eigen::Index(near));
        const auto inliers = std::size_t((e < float(threshold_)).count());
        e = (e.square() * float(b)).exp();  // exp(b r^2), r < 3 t: no underflow
        double gamma = 0.5;
        for (int it = 0; it < em_iterations; ++it) {
            const float in = float(gamma * a), out = float((1.0 - gamma) / range_);
            const double sum_p = (e * in / (e * in + out)).template cast<double>().sum();
            gamma = std::clamp(sum_p / double(n), 1e-6, 1.0 - 1e-6);
        }
        const double log_out_density = -std::log(range_);
        double log_likelihood = double(far) * (std::log(1.0 - gamma) + log_out_density);
        log_likelihood += (e * float(gamma * a) + float((1.0 - gamma) / range_)).log().template cast<double>().sum();
        return Score{-log_likelihood, inliers, threshold_, inliers};
    }

    double threshold_ = 0.0, sigma0_ = 0.0, range_ = 1.0;
    float cutoff_ = 0.f;
};

}  // namespace shapesac
