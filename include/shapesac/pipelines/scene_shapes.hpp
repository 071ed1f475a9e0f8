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
#include <shapesac/pipelines/scene_shapes/cell_grid.hpp>
#include <shapesac/pipelines/scene_shapes/cells.hpp>
#include <shapesac/pipelines/scene_shapes/search.hpp>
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
    sd::validate(options);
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
    if (!Plane<float>::fit_all(input.view()))
        return done("all points lie on one line: no surface (plane, cylinder, sphere or cone) is defined; fit a 3-D line instead");
    std::string why;
    const std::optional<PointMatrix> has_normals = sd::scene_normals(input, options, out.normals_estimated, why);
    if (!has_normals) return done(why);
    const PointMatrix& normals = *has_normals;
    const std::vector<Index> working = sd::points_with_normals(normals, input.size());
    if (working.size() < options.min_points)
        return done("only " + std::to_string(working.size()) + " points have a normal (the estimate needs a surface around each point), fewer than min_points");

    const float threshold = float(options.threshold);
    // Connectivity (Sec. 4.4): pixel neighbours on a depth image, a voxel
    // grid of a few sample spacings otherwise (or when a cell is given).
    const bool by_pixels = options.connectivity <= 0 && options.connectivity_pixels > 0 && input.is_organized();
    const double cell = by_pixels ? 0.0 : options.connectivity > 0 ? options.connectivity : 3.0 * sd::median_spacing(input, options.seed);
    out.connectivity = cell;
    out.connectivity_pixels = by_pixels ? options.connectivity_pixels : 0;
    const sd::SampleCells cells(input, working);
    const sd::CellGrid grid = by_pixels ? sd::CellGrid::image(input, working, options.connectivity_pixels) : sd::CellGrid(input.points(), working, cell);
    Random rng(options.seed);
    std::vector<char> assigned(std::size_t(input.size()), 0);
    std::vector<sd::AnyModel> found;
    std::vector<std::vector<Index>> found_inliers;
    std::size_t since_success = 0;
    sd::UnassignedPoints un;
    un.remaining = working;
    un.rebuild(input, normals, assigned, options.score_subset, rng);
    const int types = int(options.planes) + int(options.cylinders) + int(options.spheres) + int(options.cones);
    std::vector<float> r(options.score_subset);
    while (un.remaining.size() >= options.min_points && out.samples < options.max_samples) {
        // Eq. 2 with the localised probability of Sec. 4.3: a minimal sample
        // (3 points) lies on a shape of n points with P = n / (N d 2^(k-1)).
        const double p = double(options.min_points) / (double(un.remaining.size()) * double(cells.levels()) * 4.0);
        const double needed = std::log(1.0 - options.confidence) / std::log1p(-std::min(p, 0.5));
        if (double(since_success) * types >= needed) break;
        const CloudView sub = view_of(un.sub_p, un.sub_n);
        sd::BatchBest best = sd::best_of_batch(input, normals, cells, assigned, sub, options, threshold, rng, r, out.samples, since_success);
        if (!best.model) continue;
        // Too few on the subset to reach min_points on all remaining points.
        const double expected = best.score * double(un.remaining.size()) / double(std::max<Eigen::Index>(sub.size(), 1));
        if (expected < 0.5 * double(options.min_points)) continue;
        // Verification on every remaining point.
        const sd::Candidates at{un.rem_p, un.rem_n, un.remaining, grid};
        auto support = sd::verify(*best.model, at, threshold);
        if (support.size() < options.min_points) continue;
        // Cheapest type first where it explains the same support.
        sd::prefer_simpler(*best.model, at, support, threshold, options);
        if (support.size() < options.min_points) continue;
        std::vector<Index> global;
        global.reserve(support.size());
        for (const Index k : support) {
            global.push_back(un.remaining[std::size_t(k)]);
            assigned[std::size_t(un.remaining[std::size_t(k)])] = 1;
        }
        found.push_back(*best.model);
        found_inliers.push_back(std::move(global));
        since_success = 0;
        un.rebuild(input, normals, assigned, options.score_subset, rng);
    }
    sd::final_assignment(input, normals, working, found, found_inliers, threshold, grid, options.min_points, out);
    out.elapsed_ms = clock.elapsed_ms();
    if (out.shapes.empty() && out.message.empty()) out.message = "no shape with at least " + std::to_string(options.min_points) + " points";
    return out;
}

}  // namespace shapesac
