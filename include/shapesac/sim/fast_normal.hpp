// shapesac/sim/fast_normal.hpp — cheap standard normal samples for sensor noise.
//
// A VGA frame needs 300k noise samples; Box-Muller (Random::normal) costs a
// log, a sqrt and a sin/cos pair per two samples and dominated the render
// time. Here one 32-bit draw picks one of 1024 equal-probability bins of the
// standard normal and a position inside it (linear inverse CDF between the
// bin's quantiles): about 2 ns a sample. The two tail bins (|z| > 3.1) are
// uniform with the exact conditional mean of the tail, so mean and variance
// match N(0, 1) to about 1e-4 (tests check the measured sigma).
#pragma once

#include <shapesac/core/random.hpp>

#include <array>
#include <cmath>

namespace shapesac::sim::detail {

/// Inverse of the standard normal CDF: Acklam's rational approximation
/// (relative error < 1.2e-9), refined by one Halley step on erfc.
inline double inverse_normal_cdf(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                               1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                               6.680131188771972e+01,  -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                               -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
    const double plow = 0.02425;
    double x;
    if (p < plow) {
        const double q = std::sqrt(-2 * std::log(p));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else if (p <= 1 - plow) {
        const double q = p - 0.5, r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    } else {
        const double q = std::sqrt(-2 * std::log(1 - p));
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
    const double u = e * std::sqrt(2 * 3.14159265358979323846) * std::exp(x * x / 2);
    return x - u / (1 + x * u / 2);
}

class FastNormalTable {
public:
    static constexpr int kBins = 1024;

    static const FastNormalTable& instance() {
        static const FastNormalTable table;
        return table;
    }

    /// One N(0, 1) sample from one 32-bit draw.
    double sample(Random& rng) const noexcept {
        const std::uint32_t u = rng.next_u32();
        const std::uint32_t bin = u >> 22;                       // top 10 bits
        const double frac = double(u & 0x3fffffu) * (1.0 / 4194304.0) + (0.5 / 4194304.0);
        return q_[bin] + frac * (q_[bin + 1] - q_[bin]);
    }

private:
    FastNormalTable() {
        for (int i = 1; i < kBins; ++i) q_[std::size_t(i)] = inverse_normal_cdf(double(i) / kBins);
        // Tail bin [a, q1] uniform with the tail's conditional mean m: a = 2 m - q1,
        // m = -phi(q1) / Phi(q1) = -phi(q1) * kBins.
        const double q1 = q_[1];
        const double m = -std::exp(-q1 * q1 / 2) / std::sqrt(2 * 3.14159265358979323846) * kBins;
        q_[0] = 2 * m - q1;
        q_[kBins] = -q_[0];
    }
    std::array<double, kBins + 1> q_{};
};

inline double fast_normal(Random& rng) noexcept { return FastNormalTable::instance().sample(rng); }

}  // namespace shapesac::sim::detail
