// shapesac/pipelines/scene_shapes.hpp — every plane, cylinder, sphere and cone
// of a scene, each point given to at most one of them.
//
// After Schnabel, Wahl & Klein, "Efficient RANSAC for point-cloud shape
// detection" (Computer Graphics Forum 26(2), 2007), the method of CGAL's
// Shape_detection::Efficient_RANSAC:
//  1. localised sampling (Sec. 4.3): the first point of a minimal sample is
//     drawn from the unassigned points, the others from the cell of a voxel
//     grid that holds it (our stand-in for the octree; a level, i.e. a cell
//     size, is drawn at random per sample), so a sample lies on one surface
//     far more often than a uniform one on a cluttered scene;
//  2. one hypothesis per enabled shape type from each sample, by the models'
//     own minimal solvers with normals (models/plane.hpp, cylinder.hpp,
//     sphere.hpp, cone.hpp); a point is an inlier when it is within the
//     distance threshold and its normal within 20 degrees of the surface's;
//  3. candidates are scored on a random subset of the unassigned points
//     (Sec. 4.5, one subset instead of the paper's cascade) and only the best
//     of a batch is verified on all of them: inliers, the model's least-squares
//     refit, inliers again, and the largest connected component of its support
//     on a grid of the connectivity cell (Sec. 4.4, a voxel grid in space in
//     place of the paper's bitmap in the shape's parameter space);
//  4. a curved shape whose support a plane explains (90 % of it within the
//     threshold) becomes that plane, a cone that a cylinder explains that
//     cylinder: the cheapest shape is kept where it is as good;
//  5. the search stops when a shape of min_points points would have been
//     sampled with the given confidence (Sec. 4.2, Eq. 2 with the localised
//     draw probability of Sec. 4.3) since the last shape was accepted;
//  6. the final assignment: each point goes to the shape with the smallest
//     residual among those it is an inlier of and whose support it touches
//     (its connectivity cell or a neighbouring one), so the first, big shape
//     does not keep the strip it shares with a later, small one; shapes left
//     with fewer than min_points points are dropped.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/pipelines/scene_shapes/assignment.hpp>
#include <shapesac/pipelines/scene_shapes/cells.hpp>
#include <shapesac/pipelines/scene_shapes/types.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace shapesac {

/// Finds the shapes of `cloud` (normals used when it has them, estimated by
/// kNN PCA otherwise). Never throws on a degenerate cloud: the result's
/// message says what was wrong; throws on invalid options.
inline SceneShapesResult detect_scene_shapes(const PointCloud& input, const SceneShapesOptions& options = {}) {
    namespace sd = scene_shapes_detail;
    using sd::AnyModel;
    if (!(options.threshold > 0) || !std::isfinite(options.threshold))
        detail::throw_invalid("SceneShapesOptions: threshold must be finite and > 0 metres (got " + std::to_string(options.threshold) + ")");
    if (!(options.confidence > 0 && options.confidence < 1))
        detail::throw_invalid("SceneShapesOptions: confidence must be in (0, 1) (got " + std::to_string(options.confidence) + ")");
    if (options.min_points < 3) detail::throw_invalid("SceneShapesOptions: min_points must be >= 3 (got " + std::to_string(options.min_points) + ")");
    if (!(options.planes || options.cylinders || options.spheres || options.cones))
        detail::throw_invalid("SceneShapesOptions: enable at least one shape type");
    const Stopwatch clock;
    SceneShapesResult out;
    out.label.assign(std::size_t(input.size()), -1);
    const auto done = [&](std::string message) {
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    };
    if (input.empty()) return done("the cloud is empty");
    if (std::size_t(input.size()) < options.min_points)
        return done("the cloud has " + std::to_string(input.size()) + " points, fewer than min_points " + std::to_string(options.min_points));
    // A cloud on one line (a single scan line, a cable) has no surface: neither
    // normals nor any of these shapes are defined.
    {
        const auto f = Plane<float>::fit_all(input.view());
        if (!f) return done("all points lie on one line: no surface (plane, cylinder, sphere or cone) is defined; fit a 3-D line instead");
    }
    // Normals: the input's, or kNN PCA ones.
    PointMatrix normals;
    if (input.has_normals()) {
        normals = input.normals();
    } else {
        if (input.size() < options.normal_neighbours)
            return done("the cloud has no normals and too few points (" + std::to_string(input.size()) + ") to estimate them from " +
                        std::to_string(options.normal_neighbours) + " neighbours");
        spatial::KnnNormalOptions kn;
        kn.k = options.normal_neighbours;
        normals = spatial::estimate_normals(input, kn).normals;
        out.normals_estimated = true;
    }
    // The working set: points with a finite normal.
    std::vector<Index> working;
    for (Index i = 0; i < input.size(); ++i)
        if (normals.row(i).allFinite() && normals.row(i).squaredNorm() > 0.5f) working.push_back(i);
    if (working.size() < options.min_points)
        return done("only " + std::to_string(working.size()) + " points have a normal (the estimate needs a surface around each point), fewer than min_points");

    const float threshold = float(options.threshold);
    const double cell = options.connectivity > 0 ? options.connectivity : 3.0 * scene_shapes_detail::median_spacing(input, options.seed);
    out.connectivity = cell;
    const scene_shapes_detail::SampleCells cells(input, working);
    Random rng(options.seed);
    std::vector<char> assigned(std::size_t(input.size()), 0);
    std::vector<AnyModel> found;
    std::vector<std::vector<Index>> found_inliers;

    std::size_t since_success = 0;
    std::vector<Index> remaining = working;
    PointMatrix rem_p, rem_n, sub_p, sub_n;
    const auto rebuild = [&]() {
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
        const std::size_t s = std::min(options.score_subset, remaining.size());
        sub_p.resize(Eigen::Index(s), 3);
        sub_n.resize(Eigen::Index(s), 3);
        for (std::size_t k = 0; k < s; ++k) {
            const std::size_t j = rng.uniform_index(std::uint32_t(remaining.size()));
            sub_p.row(Eigen::Index(k)) = rem_p.row(Eigen::Index(j));
            sub_n.row(Eigen::Index(k)) = rem_n.row(Eigen::Index(j));
        }
    };
    rebuild();
    const int types = int(options.planes) + int(options.cylinders) + int(options.spheres) + int(options.cones);
    std::vector<float> r(options.score_subset);
    while (remaining.size() >= options.min_points && out.samples < options.max_samples) {
        // Eq. 2 with the localised probability of Sec. 4.3: a minimal sample
        // (3 points) lies on a shape of n points with P = n / (N d 2^(k-1)).
        const double p = double(options.min_points) / (double(remaining.size()) * double(cells.levels()) * 4.0);
        const double needed = std::log(1.0 - options.confidence) / std::log1p(-std::min(p, 0.5));
        if (double(since_success) * types >= needed) break;
        const CloudView sub = view_of(sub_p, sub_n);
        std::optional<AnyModel> best;
        double best_score = 0.0;
        for (std::size_t b = 0; b < options.batch && out.samples < options.max_samples; ++b, ++out.samples, ++since_success) {
            Index sample[3];
            if (!cells.draw(rng, assigned, sample)) continue;
            PointMatrix sp(3, 3), sn(3, 3);
            for (int k = 0; k < 3; ++k) {
                sp.row(k) = input.points().row(sample[k]);
                sn.row(k) = normals.row(sample[k]).normalized();
            }
            const CloudView sv = view_of(sp, sn);
            const Index idx[3] = {0, 1, 2};
            const auto consider = [&](auto tag) {
                using M = typename decltype(tag)::type;
                M m[1];
                if (M::solve(sv, idx, m) == 0) return;
                const AnyModel any(m[0]);
                // The sample's own points must agree with the model (normals included).
                float own[3];
                sd::residuals(any, sv, 0, Index(M::kSampleSize), own);
                for (std::size_t k = 0; k < M::kSampleSize; ++k)
                    if (!(own[k] < threshold)) return;
                sd::residuals(any, sub, 0, sub.size(), r.data());
                std::size_t score = 0;
                for (Index k = 0; k < sub.size(); ++k) score += r[std::size_t(k)] < threshold ? 1 : 0;
                if (double(score) > best_score) {
                    best_score = double(score);
                    best = any;
                }
            };
            if (options.planes) consider(std::common_type<sd::PlaneM>{});
            if (options.cylinders) consider(std::common_type<sd::CylinderM>{});
            if (options.spheres) consider(std::common_type<sd::SphereM>{});
            if (options.cones) consider(std::common_type<sd::ConeM>{});
        }
        if (!best) continue;
        // Too few on the subset to reach min_points on all remaining points.
        const double expected = best_score * double(remaining.size()) / double(std::max<Eigen::Index>(sub.size(), 1));
        if (expected < 0.5 * double(options.min_points)) continue;
        // Verification on every remaining point.
        auto support = sd::verify(*best, rem_p, rem_n, threshold, cell);
        if (support.size() < options.min_points) continue;
        // Cheapest type first where it explains the same support.
        sd::prefer_simpler(*best, rem_p, rem_n, support, threshold, cell, options);
        if (support.size() < options.min_points) continue;
        std::vector<Index> global;
        global.reserve(support.size());
        for (const Index k : support) {
            global.push_back(remaining[std::size_t(k)]);
            assigned[std::size_t(remaining[std::size_t(k)])] = 1;
        }
        found.push_back(*best);
        found_inliers.push_back(std::move(global));
        since_success = 0;
        rebuild();
    }
    sd::final_assignment(input, normals, working, found, found_inliers, threshold, cell, options.min_points, out);
    out.elapsed_ms = clock.elapsed_ms();
    if (out.shapes.empty() && out.message.empty()) out.message = "no shape with at least " + std::to_string(options.min_points) + " points";
    return out;
}

}  // namespace shapesac
