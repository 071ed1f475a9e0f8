// shapesac/consensus/samplers/progressive_napsac_sampler.hpp — Progressive NAPSAC
// (Barath, Noskova, Ivashechkin & Matas, "MAGSAC++, a fast, reliable and
// accurate robust estimator", CVPR 2020, §4): local samples first, growing
// towards global sampling.
//
// Two growths, as in the paper:
//  * each point's neighbourhood grows with the number of times it was the
//    first point of a sample: overlapping grids of ever coarser cells (here
//    16, 8, 4 and 2 cells along the longest side of the cloud), the h-th
//    time a point is drawn first its sample comes from its cell in layer h
//    (the last layer from then on; a cell with fewer than m points is
//    skipped for the next coarser one). The layers follow the paper's
//    implementation; the finest is NAPSAC's (napsac_sampler.hpp). On a
//    cloud of 10^5 points or more few points are drawn first twice in 10^4
//    samples, so nearly every local sample comes from the finest layer, and
//    its cell size sets how far a minimal sample tilts: in bench_robust.cpp's
//    clutter scenes (a 1.5 m plane of 2 % of the points in a 4 m room, 5 mm
//    of noise), 12 cm cells (32 across) gave a sample within 3 degrees of the
//    plane half as often as 25 cm cells (16 across). The paper grows the neighbourhood by
//    PROSAC's growth function over the distance-ordered neighbours; on a grid
//    the neighbourhood can only take the cells' sizes, so it steps a layer;
//  * the sampling blends into global (uniform, RANSAC's) sampling: sample t
//    is global with probability min(1, t / global_after), so a structure that
//    is not local (a plane spread thinly over the whole scene) is still found
//    as RANSAC would find it, and after global_after samples P-NAPSAC is RANSAC.
// The first point is drawn uniformly (the paper draws it by PROSAC's order
// where a quality exists; use ProgressiveSampler for quality-ordered data).
#pragma once

#include <shapesac/consensus/samplers/napsac_sampler.hpp>

#include <cstdint>
#include <vector>

namespace shapesac {

struct ProgressiveNapsacSampler {
    static constexpr const char* kName = "pnapsac";

    /// Cells along the longest side per layer, finest first.
    std::vector<int> layers{16, 8, 4, 2};
    /// Samples after which every sample is global: the default iteration cap
    /// (ConsensusOptions::max_iterations), so a fit that runs to the cap has
    /// spent its later half mostly on RANSAC's samples.
    std::size_t global_after = 10000;

    struct State {
        std::vector<std::shared_ptr<const detail::NeighbourCells>> layers;
        std::vector<std::uint8_t> hits;  ///< times each point was a first point (saturating)
        Index points = 0;
        std::size_t sample_size = 0;
    };

    template <class View>
    State start(const View& view, std::size_t m) const {
        if (layers.empty()) detail::throw_invalid("P-NAPSAC: at least one grid layer is needed");
        for (const int d : layers)
            if (d < 1) detail::throw_invalid("P-NAPSAC: every layer needs >= 1 cell along the longest side (got " + std::to_string(d) + ")");
        if (global_after == 0) detail::throw_invalid("P-NAPSAC: global_after must be >= 1");
        State s;
        const double side = std::max(detail::largest_side(view), 1e-6);
        for (const int d : layers) s.layers.push_back(detail::neighbour_cells(view, side / double(d)));
        s.hits.assign(view.size(), 0);
        s.points = view.size();
        s.sample_size = m;
        return s;
    }

    void draw(State& s, Random& rng, std::size_t iteration, Index* out) const {
        const double global = std::min(1.0, double(iteration) / double(global_after));
        if (rng.uniform01() < global) {
            detail::draw_distinct(rng, s.points, s.sample_size, out);
            return;
        }
        const Index c = Index(rng.uniform_index(s.points));
        const std::size_t h = s.hits[c];
        if (s.hits[c] < 255) ++s.hits[c];
        for (std::size_t l = std::min(h, s.layers.size() - 1); l < s.layers.size(); ++l) {
            const auto& g = *s.layers[l];
            const Index cell = g.cell_of[c];
            if (std::size_t(g.count(cell)) >= s.sample_size) {
                detail::draw_in_cell(g, cell, c, rng, s.sample_size, out);
                return;
            }
        }
        detail::draw_distinct(rng, s.points, s.sample_size, out);
    }
};

/// Uniform, NAPSAC or P-NAPSAC chosen at run time (command lines).
enum class SamplerKind { Uniform, Napsac, ProgressiveNapsac };

struct AnySampler {
    static constexpr const char* kName = "any";
    SamplerKind kind = SamplerKind::Uniform;
    NapsacSampler napsac;
    ProgressiveNapsacSampler pnapsac;

    struct State {
        SamplerKind kind = SamplerKind::Uniform;
        UniformSampler::State uniform;
        NapsacSampler::State napsac;
        ProgressiveNapsacSampler::State pnapsac;
    };

    template <class View>
    State start(const View& view, std::size_t m) const {
        State s;
        s.kind = kind;
        s.uniform = UniformSampler{}.start(view.size(), m);
        if (kind == SamplerKind::Napsac) s.napsac = napsac.start(view, m);
        if (kind == SamplerKind::ProgressiveNapsac) s.pnapsac = pnapsac.start(view, m);
        return s;
    }

    void draw(State& s, Random& rng, std::size_t iteration, Index* out) const {
        switch (s.kind) {
            case SamplerKind::Napsac: napsac.draw(s.napsac, rng, iteration, out); return;
            case SamplerKind::ProgressiveNapsac: pnapsac.draw(s.pnapsac, rng, iteration, out); return;
            case SamplerKind::Uniform: break;
        }
        UniformSampler{}.draw(s.uniform, rng, iteration, out);
    }
};

}  // namespace shapesac
