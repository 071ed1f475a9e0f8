// shapesac/consensus/engine/block_passes.hpp — passes over the cloud in blocks,
// in parallel, with results that do not depend on the threads.
//
// A pass runs a function on every block of SampleConsensus::kBlock points,
// groups of blocks claimed by the pool's threads; whatever it computes is
// stored per block and combined in block order afterwards, so every thread
// count gives the serial result bit for bit. The inlier marks are one such
// result: a block's inliers as bits and their count, expanded into ascending
// indices at prefix-sum offsets (engine/inlier_mask.hpp).
#pragma once

#include <shapesac/consensus/engine/inlier_mask.hpp>
#include <shapesac/core/task_pool.hpp>
#include <shapesac/core/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shapesac::detail {

/// A cloud of n points cut into blocks of `block` (a multiple of 64).
class BlockGrid {
public:
    BlockGrid(Index n, Index block, TaskPool* pool) : n_(n), block_(block), pool_(pool) {}

    Index points() const noexcept { return n_; }
    Index block() const noexcept { return block_; }
    std::size_t blocks() const noexcept { return (std::size_t(n_) + block_ - 1) / block_; }
    std::size_t words_per_block() const noexcept { return std::size_t(block_) / 64; }

    /// Runs f(block, begin, count, worker) for every block, in groups of
    /// blocks claimed by the pool's threads (serially without one). Whatever
    /// f computes per block must not depend on the worker.
    template <class F>
    void for_blocks(F&& f) const {
        constexpr std::size_t kGroup = 8;
        const std::size_t groups = (blocks() + kGroup - 1) / kGroup;
        const auto run_group = [&](std::size_t g, unsigned worker) {
            for (std::size_t b = g * kGroup; b < std::min(blocks(), (g + 1) * kGroup); ++b) {
                const Index begin = Index(b) * block_;
                f(b, begin, std::min(block_, n_ - begin), worker);
            }
        };
        if (pool_) pool_->parallel_for(groups, run_group);
        else
            for (std::size_t g = 0; g < groups; ++g) run_group(g, 0);
    }

private:
    Index n_;
    Index block_;
    TaskPool* pool_;
};

/// Inliers marked as bits per block, then expanded into ascending indices.
class InlierMarks {
public:
    void prepare(const BlockGrid& grid) {
        marks_.resize(grid.blocks() * grid.words_per_block());
        counts_.resize(grid.blocks());
    }

    /// Marks block b's points whose residual (in buf) is below t; stores the count.
    void mark(const BlockGrid& grid, std::size_t b, const float* buf, Index count, float t) {
        counts_[b] = mark_below(buf, count, t, marks_.data() + b * grid.words_per_block());
    }

    /// The marked points as ascending indices (block offsets from the counts).
    /// The list is allocated once, at its final size, which keeps the peak
    /// memory of a large fit at one list.
    void expand(const BlockGrid& grid, std::vector<Index>& out) {
        const std::size_t blocks = grid.blocks();
        offsets_.resize(blocks);
        std::size_t total = 0;
        for (std::size_t b = 0; b < blocks; ++b) {
            offsets_[b] = total;
            total += counts_[b];
        }
        out.resize(total);
        grid.for_blocks([&](std::size_t b, Index begin, Index count, unsigned) {
            if (counts_[b]) expand_mask(marks_.data() + b * grid.words_per_block(), count, begin, out.data() + offsets_[b]);
        });
    }

private:
    std::vector<std::uint64_t> marks_;  ///< block / 64 words per block
    std::vector<Index> counts_;
    std::vector<std::size_t> offsets_;
};

}  // namespace shapesac::detail
