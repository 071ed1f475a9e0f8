// shapesac/consensus/stopping/prosac_stopping.hpp — PROSAC's own termination (Chum &
// Matas 2005, §2.2): among the top-n prefixes of the quality order, pick the
// termination length n* that minimises the samples needed, subject to
//  * non-randomness (Eq. 8-9): the support I_n within the top n must exceed
//    I_min(n), the count a wrong model would reach by chance with probability
//    below psi, each point being a chance inlier with probability beta;
//  * maximality (Eq. 10): k_n = log(eta) / log(1 - prod_j (I_n - j)/(n - j))
//    samples from the top n have been drawn (counting the samples drawn while
//    the sampler was within the top n, T'_n of Eq. 5).
// The loop stops once that holds for some n; the sampler stops growing at n*.
#pragma once

#include <shapesac/consensus/samplers/progressive_sampler.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace shapesac {

struct ProsacStopping {
    static constexpr const char* kName = "prosac";
    static constexpr bool kNeedsInliers = true;  ///< reads the best model's inlier list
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

    /// Smallest termination length considered, as a share of N. Chum & Matas
    /// search every n; with spatially clustered quality (depth-based noise
    /// models rank the nearest points first) a tiny top-n prefix passes the
    /// non-randomness test trivially and stops the loop on a local plane, so
    /// by default n* is at least a quarter of the cloud. 0 gives the paper's rule.
    double min_prefix_share = 0.5;

    template <class Ctx>
    std::size_t required(const Ctx& ctx) const {
        auto& s = *ctx.sampler;
        const std::size_t N = ctx.points, m = ctx.sample_size, t = ctx.iteration;
        if (s.grid.empty()) build_grid(s, N, m);
        // Support within each top-n prefix of the grid: bin the inliers' ranks
        // (O(inliers), no pass over all N points per new best).
        std::vector<std::size_t>& support = s.grid_support;
        support.assign(s.grid.size(), 0);
        for (const Index i : *ctx.inliers) {
            const std::size_t position = std::size_t(s.rank[i]) + 1;  // 1-based place in the order
            const auto bin = std::lower_bound(s.grid.begin(), s.grid.end(), position) - s.grid.begin();
            if (std::size_t(bin) < support.size()) ++support[std::size_t(bin)];
        }
        for (std::size_t j = 1; j < support.size(); ++j) support[j] += support[j - 1];

        std::size_t best_total = std::numeric_limits<std::size_t>::max(), best_n = N;
        const double log_eta = std::log1p(-ctx.confidence);
        for (std::size_t j = 0; j < s.grid.size(); ++j) {
            const std::size_t n = s.grid[j], I_n = support[j];
            if (I_n < s.grid_min_support[j]) continue;  // non-randomness (Eq. 9) fails for this prefix
            double good = 1.0;
            for (std::size_t k = 0; k < m; ++k) good *= double(I_n > k ? I_n - k : 0) / double(n - k);
            if (good <= 0.0) continue;
            // Maximality (Eq. 10): k_n samples from U_n.
            std::size_t k_n = 1;
            if (good < 1.0) {
                const double kk = log_eta / std::log1p(-good);
                if (!(kk < 1e18)) continue;
                k_n = std::max<std::size_t>(1, std::size_t(std::ceil(kk)));
            }
            // Samples drawn from U_n so far: all of them while the sampler was
            // within n, i.e. up to T'_n; later ones only while it still is.
            const std::size_t drawn_from_n = std::min<std::size_t>(t, s.grid_t_prime[j]);
            std::size_t total;
            if (k_n <= drawn_from_n) total = t;
            else if (n >= s.n) total = t + (k_n - drawn_from_n);  // future samples still come from U_n
            else continue;                                          // the sampler has moved past n
            if (total < best_total) {
                best_total = total;
                best_n = n;
            }
        }
        if (best_n >= s.n) s.n_star = std::max<std::size_t>(best_n, m);
        return best_total;
    }

private:
    /// The prefixes n examined (geometric, every 2 %, from n_min to N), with
    /// I_min(n) and T'_n (Eq. 5) for each, once per fit.
    template <class State>
    void build_grid(State& s, std::size_t N, std::size_t m) const {
        const std::size_t n_min = std::min(N, std::max<std::size_t>(m + 1, std::size_t(min_prefix_share * double(N))));
        double t_n = s.t_m, t_prime = 1.0;
        std::size_t next = std::max<std::size_t>(n_min, std::min<std::size_t>(N, 16));
        for (std::size_t n = m + 1; n <= N; ++n) {
            const double grown = t_n * double(n) / double(n - m);
            t_prime += std::ceil(grown - t_n);
            t_n = grown;
            if (n == next || n == N) {
                s.grid.push_back(n);
                s.grid_t_prime.push_back(std::size_t(std::min(t_prime, 1e18)));
                s.grid_min_support.push_back(min_support(n, m));
                next = std::max(next + 1, std::size_t(double(next) * 1.02));
            }
        }
    }

    static double normal_quantile(double p) {
        // Called once per new best with a fixed psi: bisection on erfc is plenty.
        double lo = -10, hi = 10;
        for (int i = 0; i < 100; ++i) {
            const double mid = 0.5 * (lo + hi);
            (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
    }
};

}  // namespace shapesac
