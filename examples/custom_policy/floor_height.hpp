// floor_height.hpp — a user-defined model in one file: the height of a
// horizontal plane z = h in a gravity-aligned frame.
//
// A mobile robot knows "up" from its IMU, so its floor or a table top is one
// number: a single point is a minimal sample, and the engine's sampling needs
// far fewer hypotheses than for a free plane (w instead of w^3 per sample).
// The members are the model contract (include/shapesac/models/contract.hpp).
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/types.hpp>

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace custom {

struct FloorHeight {
    static constexpr std::size_t kSampleSize = 1;
    static constexpr std::size_t kMaxSolutions = 1;
    static constexpr bool kNeedsNormals = false;

    double height = 0.0;  ///< metres, along the frame's z axis (up)

    /// One point gives the height.
    template <class View>
    static std::size_t solve(const View& view, const shapesac::Index* sample, FloorHeight* out) {
        const float z = view.points()(sample[0], 2);
        if (!std::isfinite(z)) return 0;
        out->height = double(z);
        return 1;
    }

    /// |z - h| of points [begin, begin + count).
    template <class View>
    void residuals(const View& view, shapesac::Index begin, shapesac::Index count, float* out) const {
        const auto z = view.points().col(2);
        const float h = float(height);
        for (shapesac::Index i = 0; i < count; ++i) out[i] = std::abs(z(begin + i) - h);
    }

    /// The least-squares height of the inliers: their mean z.
    template <class View>
    static std::optional<FloorHeight> refit(const View& view, const std::vector<shapesac::Index>& inliers, const FloorHeight&) {
        if (inliers.empty()) return std::nullopt;
        double sum = 0.0;
        for (const shapesac::Index i : inliers) sum += double(view.points()(i, 2));
        return FloorHeight{sum / double(inliers.size())};
    }
};

}  // namespace custom
