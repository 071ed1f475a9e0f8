// shapesac/hough/detail/run_steps.hpp — what both Hough engines do before
// and after their voting: refuse non-finite input, say why a cloud holds no
// plane to search for, and record an accepted plane as a Result.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/hough/detail/refine.hpp>
#include <shapesac/models/plane.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::hough::detail {

/// Why no plane can be searched for: non-finite rows throw (a PointCloud
/// drops them); fewer than 3 points or all coincident give a stop reason and
/// its message; nothing when the search can start.
template <class View>
std::optional<std::pair<StopReason, std::string>> unsearchable_cloud(const View& view) {
    const Index n = view.size();
    shapesac::detail::require_finite(view);
    if (n < 3) return std::make_pair(StopReason::TooFewPoints, "the cloud has " + std::to_string(n) + " points; a plane needs 3");
    if (!(bounding_extent(view.points()) > 0.0))
        return std::make_pair(StopReason::NoValidModel, "all " + std::to_string(n) + " points coincide; no plane is defined");
    return std::nullopt;
}

/// An accepted plane as a Result (score: minus its inlier count); the caller
/// sets its time and statistics.
inline Result<Plane<float>> accepted_plane(const Plane<float>& plane, const std::vector<Index>& inliers, std::size_t iterations) {
    Result<Plane<float>> r;
    r.model = plane;
    r.inliers = inliers;
    r.score = -double(inliers.size());
    r.iterations = iterations;
    r.stop_reason = StopReason::Converged;
    return r;
}

}  // namespace shapesac::hough::detail
