// shapesac/consensus/scoring/magsac_score.hpp — MAGSAC++'s score (Barath, Noskova,
// Ivashechkin & Matas, "MAGSAC++, a fast, reliable and accurate robust
// estimator", CVPR 2020): the quality of a hypothesis marginalised over the
// noise scale sigma in [0, sigma_max] instead of being tied to one threshold.
//
// A residual r of an inlier with noise sigma follows a chi distribution with
// nu degrees of freedom; for the point-to-surface distances of every model
// here the noise acts along the surface normal only, so nu = 1 (a half-normal).
// With sigma uniform on [0, sigma_max] the paper's loss (its Eq. 7) becomes,
// with x = r^2 / (2 sigma_max^2) and x_k = k^2 / 2,
//     rho(r) = sigma_max / sqrt(2 pi) * [ (1 - e^-x) + x (E1(x) - E1(x_k)) ],   r <= k sigma_max
//     rho(r) = rho(k sigma_max),                                             beyond,
// since for nu = 1 the lower incomplete gamma gamma(1, x) = 1 - e^-x and the
// upper Gamma(0, x) = E1(x), the exponential integral. k = 2.576 is the 0.99
// quantile of the half-normal (the paper takes the 0.99 quantile of chi_nu).
// rho grows monotonically (rho'(r) / r = E1(x) - E1(x_k) >= 0, the IRLS weight
// of sigma-consensus++, sigma_consensus_refiner.hpp), so partial sums only
// grow and a hypothesis exits early exactly as under MSAC.
//
// ConsensusOptions::threshold is sigma_max, the largest noise sigma the fit
// considers: an upper bound, not a band to tune. The loss saturates at
// k * threshold; inliers (for the stopping rule and SPRT) are the points
// within that band.
#pragma once

#include <shapesac/consensus/scoring/contract.hpp>
#include <shapesac/core/error.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace shapesac {

namespace detail {

/// E1(x) = integral_x^inf e^-t / t dt for x > 0 (Abramowitz & Stegun 5.1.11
/// series below 1, the Lentz continued fraction 5.1.22 above).
inline double exponential_integral_e1(double x) {
    if (!(x > 0.0)) return INFINITY;
    if (x <= 1.0) {
        constexpr double kEuler = 0.57721566490153286061;
        double sum = 0.0, term = 1.0;
        for (int n = 1; n < 60; ++n) {
            term *= -x / double(n);
            const double add = -term / double(n);
            sum += add;
            if (std::abs(add) < 1e-17 * std::abs(sum)) break;
        }
        return -kEuler - std::log(x) + sum;
    }
    // Continued fraction e^-x / (x + 1 / (1 + 1 / (x + 2 / (1 + 2 / (x + ...))))) via modified Lentz.
    double b = x + 1.0, c = 1e300, d = 1.0 / b, h = d;
    for (int i = 1; i < 200; ++i) {
        const double a = -double(i) * double(i);
        b += 2.0;
        d = 1.0 / (a * d + b);
        c = b + a / c;
        const double del = c * d;
        h *= del;
        if (std::abs(del - 1.0) < 1e-16) break;
    }
    return h * std::exp(-x);
}

/// MAGSAC++'s constants for nu = 1.
struct MagsacConstants {
    /// 0.99 quantile of the half-normal |N(0, 1)|: the band k sigma_max holds 99 % of the inliers at sigma_max.
    static constexpr double kQuantile = 2.5758293035489;
    static double x_k() { return 0.5 * kQuantile * kQuantile; }
    /// rho(r) / rho(k sigma_max) for x = r^2 / (2 sigma_max^2) in [0, x_k].
    static double normalised_loss(double x) {
        const double xk = x_k();
        if (x >= xk) return 1.0;
        const double in = (1.0 - std::exp(-x)) + (x > 0.0 ? x * (exponential_integral_e1(x) - exponential_integral_e1(xk)) : 0.0);
        return in / (1.0 - std::exp(-xk));
    }
    /// The IRLS weight rho'(r) / r up to a constant: E1(x) - E1(x_k), 0 beyond the band.
    /// x is clamped below at 1e-8 (r = 1.4e-4 sigma_max), where E1 is finite.
    static double weight(double x) {
        const double xk = x_k();
        if (x >= xk) return 0.0;
        return exponential_integral_e1(std::max(x, 1e-8)) - exponential_integral_e1(xk);
    }
};

}  // namespace detail

struct MagsacScore {
    static constexpr bool kNeedsAllResiduals = false;
    static constexpr const char* kName = "magsac";
    /// The normalised loss of each point lies in [0, 1]: the bail-out test applies.
    static constexpr BailOutStatistic kBailOut = BailOutStatistic::BoundedCost;

    /// sigma_max in metres; 0 takes ConsensusOptions::threshold (the default).
    double max_sigma = 0.0;
    /// A bound for depth sensors when the noise is not known: 5 cm, the depth
    /// noise of a Kinect-class camera near the end of its range (sigma_z =
    /// 1.43e-3 z^2 m gives 3.6 cm at 5 m; Khoshelham & Elberink 2012), and of
    /// time-of-flight and stereo cameras at range. The command line's default
    /// for --engine magsac. The final EM refit works at the estimated sigma,
    /// so a loose bound costs time, not accuracy (mixture_em.hpp).
    static constexpr double kDefaultMaxSigma = 0.05;

    struct Accumulator {
        double cost = 0.0;
        std::size_t inliers = 0;
    };

    void prepare(const ScoringContext& ctx) {
        if (max_sigma < 0.0 || !std::isfinite(max_sigma))
            detail::throw_invalid("MagsacScore: max_sigma must be >= 0 (0 takes the threshold; got " + std::to_string(max_sigma) + ")");
        sigma_max_ = max_sigma > 0.0 ? max_sigma : ctx.threshold;
        band_ = float(detail::MagsacConstants::kQuantile * sigma_max_);
        scale_ = float(kTable) / band_;
        table_ = &loss_table();
    }

    /// The loss from a table over r / band (4096 steps, linear between them:
    /// the interpolation error is below 1e-6 of the outlier loss).
    bool accumulate(Accumulator& acc, const float* residuals, std::size_t count, std::size_t /*remaining*/, const Score& best) const {
        const float* tab = table_->data();
        float sum = 0.f;
        std::size_t in = 0;
        for (std::size_t i = 0; i < count; ++i) {
            const float u = residuals[i] * scale_;
            if (u < float(kTable)) {
                const int j = int(u);
                const float f = u - float(j);
                sum += tab[j] + f * (tab[j + 1] - tab[j]);
                ++in;
            } else {
                sum += 1.f;
            }
        }
        acc.cost += double(sum);
        acc.inliers += in;
        return acc.cost < best.cost;
    }

    Score finish(const Accumulator& acc, float*, std::size_t) const { return Score{acc.cost, acc.inliers, double(band_), acc.inliers}; }

    /// sigma_max and the band k sigma_max of the current fit (after prepare).
    double sigma_max() const noexcept { return sigma_max_; }
    double band() const noexcept { return double(band_); }
    /// The largest per-point term of the normalised loss.
    static constexpr double cost_bound() noexcept { return 1.0; }

private:
    static constexpr int kTable = 4096;
    static const std::array<float, kTable + 2>& loss_table() {
        static const std::array<float, kTable + 2> table = [] {
            std::array<float, kTable + 2> t{};
            const double xk = detail::MagsacConstants::x_k();
            for (int i = 0; i <= kTable; ++i) {
                const double u = double(i) / double(kTable);
                t[std::size_t(i)] = float(detail::MagsacConstants::normalised_loss(xk * u * u));
            }
            t[kTable + 1] = 1.f;
            return t;
        }();
        return table;
    }

    double sigma_max_ = 0.0;
    float band_ = 0.f, scale_ = 0.f;
    const std::array<float, kTable + 2>* table_ = nullptr;
};

}  // namespace shapesac
