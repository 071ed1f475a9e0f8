// shapesac/consensus/samplers/uniform_sampler.hpp — RANSAC's sampler: m distinct points
// uniformly at random (Fischler & Bolles 1981).
#pragma once

#include <shapesac/consensus/samplers/contract.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>

#include <cstddef>

namespace shapesac {

namespace detail {
/// Draws m distinct indices uniformly from [offset, offset + n); m is tiny.
inline void draw_distinct(Random& rng, Index n, std::size_t m, Index* out, Index offset = 0) {
    for (std::size_t k = 0; k < m; ++k) {
        bool fresh = false;
        while (!fresh) {
            out[k] = offset + rng.uniform_index(n);
            fresh = true;
            for (std::size_t j = 0; j < k; ++j) fresh = fresh && out[j] != out[k];
        }
    }
}
}  // namespace detail

struct UniformSampler {
    static constexpr const char* kName = "uniform";

    struct State {
        Index points = 0;
        std::size_t sample_size = 0;
    };

    State start(Index points, std::size_t sample_size) const { return State{points, sample_size}; }

    /// Sample `iteration` (0-based) into out[0..m).
    void draw(State& s, Random& rng, std::size_t /*iteration*/, Index* out) const {
        detail::draw_distinct(rng, s.points, s.sample_size, out);
    }
};

}  // namespace shapesac
