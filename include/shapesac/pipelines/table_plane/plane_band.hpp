// shapesac/pipelines/table_plane/plane_band.hpp — the full-resolution inlier
// test of the table plane, |n . p + d| < threshold, for the pixels of a run.
//
// After the estimator has chosen the table on the strided image, every pixel
// of the table's blocks is tested once against the plane (about 100 000 per
// VGA frame). Points ascend with their pixels, so neighbouring pixels without
// a hole hold consecutive points, tested 4, 8 or 16 at a time on the target
// the CPU runs (kernels/plane_band.hpp, one dispatch per run). Any other group
// of four (a hole, or a cloud whose points are not in pixel order) goes
// through the scalar test. All of them do the same float operations in the
// same order, so the inliers are the same on every target.
#pragma once

#include <shapesac/core/types.hpp>
#include <shapesac/kernels/plane_band.hpp>

#include <cmath>
#include <cstdint>

namespace shapesac::pipelines::detail {

/// The points of a cloud's coordinate columns within `threshold` of a plane.
class PlaneBand {
public:
    PlaneBand(const float* x, const float* y, const float* z, float nx, float ny, float nz, float d, float threshold)
        : x_(x), y_(y), z_(z), band_{nx, ny, nz, d, threshold} {}

    bool near(Index i) const { return std::abs(band_.nx * x_[i] + band_.ny * y_[i] + band_.nz * z_[i] + band_.d) < band_.threshold; }

    /// Appends the points of `map[c_begin, c_end)` near the plane to `to` at
    /// `found` (map: point per pixel, -1 for a hole). `to` has room for one
    /// index per pixel of the run past `found`.
    void append_mapped(const std::int32_t* map, int c_begin, int c_end, Index* to, std::size_t& found) const {
        found += kernels::append_near_mapped(x_, y_, z_, map, c_begin, c_end, band_, to + found);
    }

    /// The same for a cloud without holes: pixel p holds point `first + p`.
    void append_dense(Index first, int c_begin, int c_end, Index* to, std::size_t& found) const {
        found += kernels::append_near_dense(x_, y_, z_, first, c_begin, c_end, band_, to + found);
    }

private:
    const float *x_, *y_, *z_;
    kernels::PlaneBandTest band_;
};

}  // namespace shapesac::pipelines::detail
