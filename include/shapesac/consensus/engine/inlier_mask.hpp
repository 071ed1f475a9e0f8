// shapesac/consensus/engine/inlier_mask.hpp — inliers as a bit mask, then as indices.
//
// Collecting inliers in parallel needs each block's output offset before it
// is written. The engine therefore marks a block's inliers as bits (one pass
// over the points, any thread) and counts them, takes the prefix sum of the
// counts, and expands the bits into ascending indices at those offsets
// (reading 1 bit per point instead of 12 bytes). Both steps are kernels
// (kernels/bit_mask.hpp) with SIMD compare-to-mask and compress where the
// target has them; their scalar references give the same bits and indices.
#pragma once

#include <shapesac/kernels/bit_mask.hpp>

namespace shapesac::detail {

using kernels::expand_mask;
using kernels::mark_below;
using kernels::popcount64;

}  // namespace shapesac::detail
