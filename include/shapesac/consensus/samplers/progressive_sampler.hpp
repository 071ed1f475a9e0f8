// shapesac/consensus/samplers/progressive_sampler.hpp — PROSAC's sampler (Chum & Matas,
// "Matching with PROSAC — Progressive Sample Consensus", CVPR 2005).
//
// Points are ordered by a user-supplied quality (higher = more likely an
// inlier: a matching score, or for depth sensors the inverse of the
// range-dependent noise). Samples are drawn from the top-n points, and n grows
// by the paper's growth function so that, after T_N samples, PROSAC has drawn
// the same samples RANSAC would, only in a better order:
//   T_n      = T_N * prod_{i=0}^{m-1} (n - i) / (N - i)           (Eq. 3)
//   T_{n+1}  = T_n * (n + 1) / (n + 1 - m)                         (Eq. 4)
//   T'_{n+1} = T'_n + ceil(T_{n+1} - T_n),  T'_m = 1               (Eq. 5)
// At sample t: if t = T'_n and n < n*, n grows by one; then, if T'_n < t the
// m points come from the top n, else m - 1 from the top n - 1 plus point n
// (Algorithm 1). n* is the termination length set by ProsacStopping.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/consensus/samplers/uniform_sampler.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace shapesac {

class ProgressiveSampler {
public:
    static constexpr const char* kName = "progressive";

    /// T_N: the number of samples after which PROSAC equals RANSAC (the paper uses 200,000).
    std::size_t growth_max_samples = 200000;

    /// Per-point quality, higher first; ties keep index order. Non-finite scores are an error.
    /// Sorted by a stable LSD radix sort on the floats' bits (3 passes of 11
    /// bits): O(N), a few milliseconds less than a comparison sort on a VGA frame.
    void set_quality(const std::vector<float>& quality) {
        const std::size_t n = quality.size();
        std::vector<std::uint32_t> keys(n);
        for (std::size_t i = 0; i < n; ++i) {
            if (!std::isfinite(quality[i]))
                detail::throw_invalid("PROSAC quality must be finite (index " + std::to_string(i) + " is " + std::to_string(quality[i]) + ")");
            std::uint32_t bits;
            std::memcpy(&bits, &quality[i], sizeof bits);
            if (quality[i] == 0.0f) bits = 0;  // -0 and +0 tie
            // Ascending-orderable bits, then inverted so that the sort is descending.
            keys[i] = ~detail::float_order_key(bits);
        }
        auto order = std::make_shared<std::vector<Index>>(detail::stable_order_by_key(std::move(keys)));
        order_ = std::move(order);
    }

    /// The points' order directly: order[0] is the best point. Must be a permutation.
    void set_order(std::vector<Index> order) {
        std::vector<bool> seen(order.size(), false);
        for (std::size_t k = 0; k < order.size(); ++k) {
            if (order[k] >= order.size() || seen[order[k]])
                detail::throw_invalid("PROSAC order must be a permutation of 0..N-1 (bad entry at position " + std::to_string(k) + ")");
            seen[order[k]] = true;
        }
        order_ = std::make_shared<std::vector<Index>>(std::move(order));
    }

    bool has_quality() const noexcept { return order_ != nullptr; }

    struct State {
        std::shared_ptr<const std::vector<Index>> order;
        std::vector<Index> rank;  ///< rank[i]: position of point i in the order
        Index points = 0;
        std::size_t m = 0;
        std::size_t n = 0;         ///< current subset size
        std::size_t n_star = 0;    ///< termination length (growth stops there)
        double t_n = 0.0;          ///< T_n
        double t_m = 0.0;          ///< T_m (where the growth started)
        std::size_t t_prime = 1;   ///< T'_n
        // Filled by ProsacStopping on its first call (per fit).
        std::vector<std::size_t> grid, grid_t_prime, grid_min_support, grid_support;
    };

    State start(Index points, std::size_t m) const {
        if (!order_) detail::throw_invalid("PROSAC needs a per-point quality: call sampler().set_quality(...) first");
        if (order_->size() != points)
            detail::throw_invalid("PROSAC quality has " + std::to_string(order_->size()) + " entries for " + std::to_string(points) +
                                  " points");
        State s;
        s.order = order_;
        s.rank.resize(points);
        for (Index k = 0; k < points; ++k) s.rank[(*order_)[k]] = k;
        s.points = points;
        s.m = m;
        s.n = m;
        s.n_star = points;
        // T_m = T_N * prod (m - i) / (N - i)
        double t = double(growth_max_samples);
        for (std::size_t i = 0; i < m; ++i) t *= double(m - i) / double(points - i);
        s.t_n = t;
        s.t_m = t;
        s.t_prime = 1;
        return s;
    }

    void draw(State& s, Random& rng, std::size_t iteration, Index* out) const {
        const std::size_t t = iteration + 1;  // the paper counts samples from 1
        if (t == s.t_prime && s.n < s.n_star && s.n < s.points) grow(s);
        else if (t > s.t_prime && s.n < s.n_star && s.n < s.points) {
            // T'_n can lag behind t (after n* was lowered and raised); catch up.
            while (t > s.t_prime && s.n < s.n_star && s.n < s.points) grow(s);
        }
        const auto& order = *s.order;
        if (s.t_prime < t || s.n >= s.points) {
            detail::draw_distinct(rng, Index(s.n), s.m, out);
        } else {
            detail::draw_distinct(rng, Index(s.n - 1), s.m - 1, out);
            out[s.m - 1] = Index(s.n - 1);
        }
        for (std::size_t k = 0; k < s.m; ++k) out[k] = order[out[k]];
    }

private:
    static void grow(State& s) {
        const double next = s.t_n * double(s.n + 1) / double(s.n + 1 - s.m);
        s.t_prime += std::size_t(std::ceil(next - s.t_n));
        s.t_n = next;
        ++s.n;
    }

    std::shared_ptr<const std::vector<Index>> order_;
};

}  // namespace shapesac
