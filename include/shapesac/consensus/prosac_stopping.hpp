// shapesac/consensus/prosac_stopping.hpp — PROSAC's own termination (Chum &
// Matas 2005, §2.2): among the top-n prefixes of the quality order, pick the
// termination length n* that minimises the samples needed, subject to
//  * non-randomness (Eq. 8-9): the support I_n within the top n must exceed
//    I_min(n), the count a wrong model would reach by chance with probability
//    below psi, each point being a chance inlier with probability beta;
//  * maximality (Eq. 10): k_n = log(eta) / log(1 - prod_j (I_n - j)/(n - j))
//    samples from the top n have been drawn.
// The loop stops once t >= k_{n*}; the sampler stops growing at n*.
#pragma once

#include <shapesac/consensus/progressive_sampler.hpp>
#include <shapesac/consensus/stopping.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace shapesac {

struct ProsacStopping {
    static constexpr const char* kName = "prosac";
    double beta = 0.05;  ///< probability that a random point supports a wrong model
    double psi = 0.05;   ///< significance of the non-randomness test

    /// I_min(n): smallest j with P(support >= j | random model) < psi, the
    /// binomial(n - m, beta) tail; exact for small n, normal approximation
    /// (with continuity correction) beyond 200 points.
    std::size_t min_support(std::size_t n, std::size_t m) const {
        if (n <= m) return n + 1;
        const std::size_t trials = n - m;
        if (trials > 200) {
            const double mean = double(trials) * beta, sd = std::sqrt(double(trials) * beta * (1 - beta));
            const double z = normal_quantile(1.0 - psi);
            return m + std::size_t(std::ceil(mean + z * sd + 0.5));
        }
        // Exact tail: accumulate P(X = i) from the top down.
        std::vector<double> pmf(trials + 1);
        const double lq = std::log1p(-beta), lp = std::log(beta);
        double log_choose = 0.0;
        for (std::size_t i = 0; i <= trials; ++i) {
            if (i > 0) log_choose += std::log(double(trials - i + 1)) - std::log(double(i));
            pmf[i] = std::exp(log_choose + double(i) * lp + double(trials - i) * lq);
        }
        double tail = 0.0;
        for (std::size_t i = trials + 1; i-- > 0;) {
            tail += pmf[i];
            if (tail >= psi) return m + i + 1;
        }
        return m;
    }

    template <class Ctx>
    std::size_t required(const Ctx& ctx) const {
        auto& s = *ctx.sampler;
        const std::size_t N = ctx.points, m = ctx.sample_size;
        // Support among the top n for every n: a histogram over ranks, then prefix sums on a
        // geometric grid of n (every 2 %), enough to place n* without an O(N) loop per n.
        std::vector<std::size_t> by_rank(N + 1, 0);
        for (const Index i : *ctx.inliers) ++by_rank[s.rank[i] + 1];
        std::size_t best_k = std::numeric_limits<std::size_t>::max(), best_n = N;
        std::size_t support = 0, next_n = std::max<std::size_t>(m + 1, 16);
        const double log_eta = std::log1p(-ctx.confidence);
        for (std::size_t n = 1; n <= N; ++n) {
            support += by_rank[n];
            if (n != next_n && n != N) continue;
            next_n = std::max(next_n + 1, std::size_t(double(next_n) * 1.02));
            if (support < min_support(n, m)) continue;  // non-randomness fails for this prefix
            double good = 1.0;
            for (std::size_t j = 0; j < m; ++j) good *= double(support > j ? support - j : 0) / double(n - j);
            std::size_t k;
            if (good >= 1.0) k = 1;
            else if (good <= 0.0) continue;
            else {
                const double kk = log_eta / std::log1p(-good);
                k = kk < 1e18 ? std::max<std::size_t>(1, std::size_t(std::ceil(kk))) : std::numeric_limits<std::size_t>::max();
            }
            if (k < best_k) {
                best_k = k;
                best_n = n;
            }
        }
        s.n_star = std::max<std::size_t>(best_n, m);
        return best_k;
    }

private:
    static double normal_quantile(double p) {
        // Acklam's rational approximation is overkill here; psi is a fixed small
        // significance, so bisect the complementary error function instead.
        double lo = -10, hi = 10;
        for (int i = 0; i < 100; ++i) {
            const double mid = 0.5 * (lo + hi);
            (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
    }
};

}  // namespace shapesac
