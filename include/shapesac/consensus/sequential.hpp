// shapesac/consensus/sequential.hpp — several models from one cloud: fit,
// remove the inliers, fit again (the classic sequential RANSAC), until the
// wanted number, too few points, or a model below the minimum size.
#pragma once

#include <shapesac/consensus/sample_consensus.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace shapesac {

struct SequentialOptions {
    std::size_t max_models = 8;
    std::size_t min_inliers = 100;  ///< a model with fewer inliers ends the extraction (and is not returned)
};

template <class Model>
struct SequentialResult {
    std::vector<Result<Model>> models;  ///< inliers index the input cloud
    std::string stop_message;           ///< why extraction ended
    double elapsed_ms = 0.0;
};

/// Works with any SampleConsensus instantiation; round r uses seed + r.
template <class Engine, class Map, class C = NoConstraint>
SequentialResult<typename Engine::ModelType> extract_sequential(const Engine& engine, const BasicCloudView<Map>& view,
                                                                const SequentialOptions& options, std::uint64_t seed = 0,
                                                                const C& constraint = C{}) {
    using Model = typename Engine::ModelType;
    if (options.max_models == 0) detail::throw_invalid("max_models must be >= 1 (got 0)");
    Stopwatch clock;
    SequentialResult<Model> out;
    std::vector<Index> remaining(view.size());
    for (Index i = 0; i < view.size(); ++i) remaining[i] = i;
    PointMatrix points, normals;
    for (std::size_t round = 0; round < options.max_models; ++round) {
        if (remaining.size() < std::max<std::size_t>(Model::kSampleSize, options.min_inliers)) {
            out.stop_message = "too few points left (" + std::to_string(remaining.size()) + ")";
            break;
        }
        points.resize(Eigen::Index(remaining.size()), 3);
        if (view.has_normals()) normals.resize(Eigen::Index(remaining.size()), 3);
        for (std::size_t k = 0; k < remaining.size(); ++k) {
            points.row(Eigen::Index(k)) = view.points().row(remaining[k]);
            if (view.has_normals()) normals.row(Eigen::Index(k)) = view.normals().row(remaining[k]);
        }
        const CloudView sub = view.has_normals() ? view_of(points, normals) : view_of(points);
        const CloudView checked(sub.points(), view.has_normals() ? std::optional<PointsMap>(sub.normals()) : std::nullopt,
                                view.known_finite());
        Result<Model> r = engine.fit(checked, seed + round, constraint);
        if (!r.found()) {
            out.stop_message = "round " + std::to_string(round) + ": " + r.message;
            break;
        }
        if (r.inliers.size() < options.min_inliers) {
            out.stop_message = "round " + std::to_string(round) + ": best model has " + std::to_string(r.inliers.size()) +
                               " inliers, fewer than min_inliers " + std::to_string(options.min_inliers);
            break;
        }
        // Map inliers back and drop them from the remaining set (both ascending).
        std::vector<Index> kept;
        kept.reserve(remaining.size() - r.inliers.size());
        std::size_t next = 0;
        for (std::size_t k = 0; k < remaining.size(); ++k) {
            if (next < r.inliers.size() && r.inliers[next] == k) {
                r.inliers[next++] = remaining[k];
            } else {
                kept.push_back(remaining[k]);
            }
        }
        remaining.swap(kept);
        out.models.push_back(std::move(r));
        if (round + 1 == options.max_models) out.stop_message = "found max_models models";
    }
    out.elapsed_ms = clock.elapsed_ms();
    return out;
}

template <class Engine, class C = NoConstraint>
SequentialResult<typename Engine::ModelType> extract_sequential(const Engine& engine, const PointCloud& cloud,
                                                                const SequentialOptions& options, std::uint64_t seed = 0,
                                                                const C& constraint = C{}) {
    return extract_sequential(engine, cloud.view(), options, seed, constraint);
}

}  // namespace shapesac
