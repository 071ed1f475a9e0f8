// shapesac/hough/detail/refine.hpp — what both Hough engines do with a
// candidate plane: collect its inliers among the points still unassigned,
// refit by PCA, and judge it with the constraint predicates.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace shapesac::hough::detail {

/// The longest side of the points' bounding box (0 when all points coincide).
template <class Map>
double bounding_extent(const Map& points) {
    if (points.rows() == 0) return 0.0;
    const Eigen::Vector3f lo = points.colwise().minCoeff().transpose(), hi = points.colwise().maxCoeff().transpose();
    return double((hi - lo).maxCoeff());
}

/// Ascending `remaining` minus the ascending `removed`.
inline void remove_sorted(std::vector<Index>& remaining, const std::vector<Index>& removed) {
    if (removed.empty()) return;
    std::size_t out = 0, next = 0;
    for (std::size_t k = 0; k < remaining.size(); ++k) {
        const Index i = remaining[k];
        while (next < removed.size() && removed[next] < i) ++next;
        if (next < removed.size() && removed[next] == i) continue;
        remaining[out++] = i;
    }
    remaining.resize(out);
}

/// The points of `candidates` (ascending) within `threshold` of `plane`, ascending.
template <class View>
void collect_inliers(const View& view, const std::vector<Index>& candidates, const Plane<float>& plane, float threshold,
                     std::vector<Index>& out) {
    out.clear();
    const auto& pts = view.points();
    const float nx = plane.normal().x(), ny = plane.normal().y(), nz = plane.normal().z(), d = plane.offset();
    for (const Index i : candidates) {
        const float r = pts(i, 0) * nx + pts(i, 1) * ny + pts(i, 2) * nz + d;
        if (std::abs(r) < threshold) out.push_back(i);
    }
}

/// A candidate and its inliers, refitted by PCA up to `refit_rounds` times (a
/// refit that breaks a hypothesis constraint ends the chain): returns the last
/// plane of the chain that passes every constraint with at least `min_inliers`
/// inliers, its inliers in `accepted_inliers`, or nothing. `inliers` ends as
/// the chain's last inlier set either way (what a rejection removes). A refit
/// is kept even with fewer inliers than the coarse cell plane: a tilted cell
/// plane picks up stray points far away that the fitted plane rightly drops.
template <class View, class C>
std::optional<Plane<float>> refine_candidate(const View& view, const std::vector<Index>& remaining, const Plane<float>& start,
                                             double threshold, std::size_t min_inliers, std::size_t refit_rounds,
                                             const C& constraint, std::vector<Index>& inliers,
                                             std::vector<Index>& scratch, std::vector<Index>& accepted_inliers,
                                             std::size_t& refits) {
    const float t = float(threshold);
    std::optional<Plane<float>> accepted;
    Plane<float> model = start;
    collect_inliers(view, remaining, model, t, inliers);
    const auto verdict = [&](const Plane<float>& p, const std::vector<Index>& in) {
        return in.size() >= std::max<std::size_t>(min_inliers, 1) && accepts(constraint, p, Consensus<View>{view, in});
    };
    if (verdict(model, inliers)) {
        accepted = model;
        accepted_inliers = inliers;
    }
    for (std::size_t round = 0; round < refit_rounds && inliers.size() >= 3; ++round) {
        const auto fit = Plane<float>::fit(view, inliers);
        ++refits;
        if (!fit) break;
        const Plane<float> p = fit->plane.normal().dot(model.normal()) < 0.f ? fit->plane.flipped() : fit->plane;
        if (!check_hypothesis(constraint, p)) break;
        collect_inliers(view, remaining, p, t, scratch);
        if (scratch.size() < 3) break;
        const bool same = scratch == inliers;
        model = p;
        std::swap(inliers, scratch);
        if (verdict(model, inliers)) {
            accepted = model;
            accepted_inliers = inliers;
        }
        if (same) break;  // converged: the next PCA would give the same plane
    }
    return accepted;
}

}  // namespace shapesac::hough::detail
