// shapesac/pipelines/scene_shapes/search.hpp — the steps of the scene
// detector's search (see ../scene_shapes.hpp): the options' check, the normals
// and the working set, the unassigned points with their scoring subset, and
// one batch of localised samples scored on that subset (Schnabel et al. 2007,
// Sec. 4.3 and 4.5).
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/pipelines/scene_shapes/cells.hpp>
#include <shapesac/pipelines/scene_shapes/types.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace shapesac::scene_shapes_detail {

/// Throws on invalid options.
inline void validate(const SceneShapesOptions& options) {
    if (!(options.threshold > 0) || !std::isfinite(options.threshold))
        detail::throw_invalid("SceneShapesOptions: threshold must be finite and > 0 metres (got " + std::to_string(options.threshold) + ")");
    if (!(options.confidence > 0 && options.confidence < 1))
        detail::throw_invalid("SceneShapesOptions: confidence must be in (0, 1) (got " + std::to_string(options.confidence) + ")");
    if (!(options.connectivity >= 0) || !std::isfinite(options.connectivity))
        detail::throw_invalid("SceneShapesOptions: connectivity must be finite and >= 0 metres (got " + std::to_string(options.connectivity) + ")");
    if (options.connectivity_pixels < 0 || options.connectivity_pixels > 16)
        detail::throw_invalid("SceneShapesOptions: connectivity_pixels must be in [0, 16] (got " + std::to_string(options.connectivity_pixels) + ")");
    if (options.min_points < 3) detail::throw_invalid("SceneShapesOptions: min_points must be >= 3 (got " + std::to_string(options.min_points) + ")");
    if (!(options.planes || options.cylinders || options.spheres || options.cones))
        detail::throw_invalid("SceneShapesOptions: enable at least one shape type");
}

/// The input's normals, or kNN PCA ones (`estimated` set); nothing, with
/// `why` set, when the cloud has none and too few points to estimate them.
inline std::optional<PointMatrix> scene_normals(const PointCloud& input, const SceneShapesOptions& options, bool& estimated, std::string& why) {
    if (input.has_normals()) return input.normals();
    if (input.size() < options.normal_neighbours) {
        why = "the cloud has no normals and too few points (" + std::to_string(input.size()) + ") to estimate them from " +
              std::to_string(options.normal_neighbours) + " neighbours";
        return std::nullopt;
    }
    spatial::KnnNormalOptions kn;
    kn.k = options.normal_neighbours;
    estimated = true;
    return spatial::estimate_normals(input, kn).normals;
}

/// The working set: the points (of n) with a finite normal.
inline std::vector<Index> points_with_normals(const PointMatrix& normals, Index n) {
    std::vector<Index> working;
    for (Index i = 0; i < n; ++i)
        if (normals.row(i).allFinite() && normals.row(i).squaredNorm() > 0.5f) working.push_back(i);
    return working;
}

/// The points not yet assigned (indices, points, unit normals) and the random
/// subset of them that candidates are scored on (Sec. 4.5).
struct UnassignedPoints {
    std::vector<Index> remaining;
    PointMatrix rem_p, rem_n, sub_p, sub_n;

    /// Drops the assigned points, then draws a new scoring subset of
    /// `subset` points (with replacement) from `rng`.
    void rebuild(const PointCloud& input, const PointMatrix& normals, const std::vector<char>& assigned, std::size_t subset, Random& rng) {
        std::vector<Index> kept;
        for (const Index i : remaining)
            if (!assigned[std::size_t(i)]) kept.push_back(i);
        remaining.swap(kept);
        rem_p.resize(Eigen::Index(remaining.size()), 3);
        rem_n.resize(Eigen::Index(remaining.size()), 3);
        for (std::size_t k = 0; k < remaining.size(); ++k) {
            rem_p.row(Eigen::Index(k)) = input.points().row(remaining[k]);
            rem_n.row(Eigen::Index(k)) = normals.row(remaining[k]).normalized();
        }
        const std::size_t s = std::min(subset, remaining.size());
        sub_p.resize(Eigen::Index(s), 3);
        sub_n.resize(Eigen::Index(s), 3);
        for (std::size_t k = 0; k < s; ++k) {
            const std::size_t j = rng.uniform_index(std::uint32_t(remaining.size()));
            sub_p.row(Eigen::Index(k)) = rem_p.row(Eigen::Index(j));
            sub_n.row(Eigen::Index(k)) = rem_n.row(Eigen::Index(j));
        }
    }
};

/// The best candidate of a batch and its inlier count on the scoring subset.
struct BatchBest {
    std::optional<AnyModel> model;
    double score = 0.0;
};

/// The M hypothesis of the sample `sv` (3 points with normals), if its own
/// points agree with it (normals included), scored on `sub`; kept in `best`
/// when it scores higher. `r` holds sub.size() residuals.
template <class M>
void consider_hypothesis(const CloudView& sv, const CloudView& sub, float threshold, std::vector<float>& r, BatchBest& best) {
    const Index idx[3] = {0, 1, 2};
    M m[1];
    if (M::solve(sv, idx, m) == 0) return;
    const AnyModel any(m[0]);
    float own[3];
    residuals(any, sv, 0, Index(M::kSampleSize), own);
    for (std::size_t k = 0; k < M::kSampleSize; ++k)
        if (!(own[k] < threshold)) return;
    residuals(any, sub, 0, sub.size(), r.data());
    std::size_t score = 0;
    for (Index k = 0; k < sub.size(); ++k) score += r[std::size_t(k)] < threshold ? 1 : 0;
    if (double(score) > best.score) {
        best.score = double(score);
        best.model = any;
    }
}

/// One batch of localised samples (Sec. 4.3), one hypothesis per enabled type
/// from each, scored on `sub`; counts the samples in `samples` and
/// `since_success`.
inline BatchBest best_of_batch(const PointCloud& input, const PointMatrix& normals, const SampleCells& cells, const std::vector<char>& assigned,
                               const CloudView& sub, const SceneShapesOptions& options, float threshold, Random& rng, std::vector<float>& r,
                               std::size_t& samples, std::size_t& since_success) {
    BatchBest best;
    for (std::size_t b = 0; b < options.batch && samples < options.max_samples; ++b, ++samples, ++since_success) {
        Index sample[3];
        if (!cells.draw(rng, assigned, sample)) continue;
        PointMatrix sp(3, 3), sn(3, 3);
        for (int k = 0; k < 3; ++k) {
            sp.row(k) = input.points().row(sample[k]);
            sn.row(k) = normals.row(sample[k]).normalized();
        }
        const CloudView sv = view_of(sp, sn);
        if (options.planes) consider_hypothesis<PlaneM>(sv, sub, threshold, r, best);
        if (options.cylinders) consider_hypothesis<CylinderM>(sv, sub, threshold, r, best);
        if (options.spheres) consider_hypothesis<SphereM>(sv, sub, threshold, r, best);
        if (options.cones) consider_hypothesis<ConeM>(sv, sub, threshold, r, best);
    }
    return best;
}

}  // namespace shapesac::scene_shapes_detail
