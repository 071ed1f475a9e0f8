// shapesac/pipelines/table_plane/plane_band.hpp — the full-resolution inlier
// test of the table plane, |n . p + d| < threshold, for the pixels of a run.
//
// After the estimator has chosen the table on the strided image, every pixel
// of the table's blocks is tested once against the plane (about 100 000 per
// VGA frame). Points ascend with their pixels, so four neighbouring pixels
// without a hole hold four consecutive points, tested together
// (kernels/plane_band.hpp). Any other group of four (a hole, or a cloud whose
// points are not in pixel order) goes through the scalar test. Both tests do
// the same float operations in the same order.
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
        : x_(x), y_(y), z_(z), nx_(nx), ny_(ny), nz_(nz), d_(d), threshold_(threshold) {}

    bool near(Index i) const { return std::abs(nx_ * x_[i] + ny_ * y_[i] + nz_ * z_[i] + d_) < threshold_; }

    /// Appends the points of `map[c_begin, c_end)` near the plane to `to` at
    /// `found` (map: point per pixel, -1 for a hole). `to` has room for one
    /// index per pixel of the run past `found`.
    void append_mapped(const std::int32_t* map, int c_begin, int c_end, Index* to, std::size_t& found) const {
        int c = c_begin;
        for (; c + 4 <= c_end; c += 4) {
            if (kernels::consecutive4(map + c)) {
                append4(Index(map[c]), to, found);
                continue;
            }
            for (int k = c; k < c + 4; ++k) append_one(map[k], to, found);
        }
        for (; c < c_end; ++c) append_one(map[c], to, found);
    }

    /// The same for a cloud without holes: pixel p holds point `first + p`.
    void append_dense(Index first, int c_begin, int c_end, Index* to, std::size_t& found) const {
        int c = c_begin;
        for (; c + 4 <= c_end; c += 4) append4(first + Index(c), to, found);
        for (; c < c_end; ++c) {
            const Index j = first + Index(c);
            to[found] = j;
            found += std::size_t(near(j));
        }
    }

private:
    void append_one(std::int32_t j, Index* to, std::size_t& found) const {
        const Index safe = Index(j < 0 ? 0 : j);  // a hole reads point 0 and is dropped
        to[found] = safe;
        found += std::size_t((j >= 0) & near(safe));
    }

    /// Points j0 .. j0 + 3: writes four indices (room for them is there), keeps the passing ones.
    void append4(Index j0, Index* to, std::size_t& found) const {
        found += kernels::append_near4(x_, y_, z_, j0, kernels::PlaneBandTest{nx_, ny_, nz_, d_, threshold_}, to + found);
    }

    const float *x_, *y_, *z_;
    float nx_, ny_, nz_, d_, threshold_;
};

}  // namespace shapesac::pipelines::detail
