// shapesac/consensus/samplers/napsac_sampler.hpp — NAPSAC's sampler (Nasuto & Craddock,
// "NAPSAC: High noise, high dimensional robust estimation — it's in the bag",
// BMVC 2002; Myatt, Torr, Nasuto, Bishop & Craddock, BMVC 2002): the first
// point of a minimal sample is drawn uniformly, the others from its spatial
// neighbourhood. Inliers of a surface lie close to each other while clutter
// fills a volume, so a neighbourhood of an inlier holds a far larger inlier
// share than the cloud: a structure of 2 % of the points, which uniform
// sampling finds in 1 of 0.02^-3 = 125,000 plane samples, is found after
// about 1 / 0.02 / w_local^2 samples (w_local the inlier share of its cells).
//
// Neighbourhoods are the cells of a voxel grid (shapesac/spatial/voxel_grid.hpp:
// one O(N) radix pass per fit), as in the grid-based NAPSAC of Barath et al.
// (2020): a cell of side `cell_size` instead of the paper's hypersphere of
// that radius. A first point whose cell holds fewer than m points is redrawn
// (8 tries), then the sample is drawn uniformly.
#pragma once

#include <shapesac/consensus/samplers/uniform_sampler.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace shapesac {

namespace detail {

/// One grid layer: each point's cell, and each cell's points (ascending) in CSR form.
struct NeighbourCells {
    std::vector<Index> cell_of;
    std::vector<Index> offsets;  ///< cells + 1 entries
    std::vector<Index> members;
    Index count(Index cell) const noexcept { return offsets[cell + 1] - offsets[cell]; }
    const Index* begin(Index cell) const noexcept { return members.data() + offsets[cell]; }
};

/// The largest side of the view's bounding box (the scale the default cells follow).
template <class View>
double largest_side(const View& view) {
    if (view.empty()) return 0.0;
    const Eigen::Vector3f lo = view.points().colwise().minCoeff().transpose(), hi = view.points().colwise().maxCoeff().transpose();
    return double((hi - lo).maxCoeff());
}

/// The cells of side `cell` over the view, from the library's voxel grid.
template <class View>
std::shared_ptr<const NeighbourCells> neighbour_cells(const View& view, double cell) {
    auto out = std::make_shared<NeighbourCells>();
    spatial::VoxelGridOptions vo;
    vo.leaf_size = Eigen::Vector3f::Constant(float(cell));
    spatial::VoxelGrid grid(vo);
    spatial::VoxelGridResult res;
    if constexpr (std::is_same_v<View, CloudView>) {
        grid.apply(view, res);
    } else {
        const PointMatrix copy = view.points();  // a strided view: one contiguous copy for the grid
        grid.apply(CloudView(PointsMap(copy.data(), copy.rows(), 3), std::nullopt, true), res);
    }
    const std::size_t cells = res.counts.size();
    out->cell_of = std::move(res.voxel_of);
    out->offsets.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) out->offsets[c + 1] = out->offsets[c] + res.counts[c];
    out->members.resize(out->cell_of.size());
    std::vector<Index> fill(out->offsets.begin(), out->offsets.end() - 1);
    for (Index i = 0; i < Index(out->cell_of.size()); ++i) out->members[fill[out->cell_of[i]]++] = i;
    return out;
}

/// m distinct points of `cell`, the first being `first` (a member of it).
inline void draw_in_cell(const NeighbourCells& g, Index cell, Index first, Random& rng, std::size_t m, Index* out) {
    const Index n = g.count(cell);
    const Index* pts = g.begin(cell);
    out[0] = first;
    for (std::size_t k = 1; k < m; ++k) {
        bool fresh = false;
        while (!fresh) {
            out[k] = pts[rng.uniform_index(n)];
            fresh = true;
            for (std::size_t j = 0; j < k; ++j) fresh = fresh && out[j] != out[k];
        }
    }
}

}  // namespace detail

struct NapsacSampler {
    static constexpr const char* kName = "napsac";

    /// Side of a neighbourhood cell, metres; 0 (the default): the largest side
    /// of the cloud's bounding box / `divisions`.
    double cell_size = 0.0;
    /// 16 cells along the longest side (Barath et al.'s finest NAPSAC grid):
    /// a structure a sixteenth of the scene across still fills whole cells.
    int divisions = 16;

    struct State {
        std::shared_ptr<const detail::NeighbourCells> cells;
        Index points = 0;
        std::size_t sample_size = 0;
    };

    template <class View>
    State start(const View& view, std::size_t m) const {
        if (cell_size < 0.0 || !std::isfinite(cell_size))
            detail::throw_invalid("NAPSAC: cell_size must be >= 0 (0 follows the cloud's size; got " + std::to_string(cell_size) + ")");
        if (divisions < 1) detail::throw_invalid("NAPSAC: divisions must be >= 1 (got " + std::to_string(divisions) + ")");
        const double side = cell_size > 0.0 ? cell_size : std::max(detail::largest_side(view) / double(divisions), 1e-6);
        return State{detail::neighbour_cells(view, side), view.size(), m};
    }

    void draw(State& s, Random& rng, std::size_t /*iteration*/, Index* out) const {
        const auto& g = *s.cells;
        for (int attempt = 0; attempt < 8; ++attempt) {
            const Index c = Index(rng.uniform_index(s.points));
            const Index cell = g.cell_of[c];
            if (std::size_t(g.count(cell)) >= s.sample_size) {
                detail::draw_in_cell(g, cell, c, rng, s.sample_size, out);
                return;
            }
        }
        detail::draw_distinct(rng, s.points, s.sample_size, out);
    }
};

}  // namespace shapesac
