// shapesac/region/plane_extraction.hpp — plane extraction from detected regions, paper 001 §III-D.
//
// SPD's posture is local (three vectors around one point), so each region's
// plane is corrected by RANSAC on the region's own points (the paper's steps
// 1-4; our Ransac<Plane<float>> with its least-squares refit), and the
// region's edge is its convex hull on that plane (point density varies with
// distance, the hull does not). On an organized frame the hull is taken over
// the region's boundary pixels only: a pixel whose 8 neighbours are all in
// the region lies inside their hull, and the pixel-to-plane map preserves
// that, so the hull is the same at a fraction of the cost.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/pixel_grid.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace shapesac::region {

struct ExtractionOptions {
    double ransac_threshold = 0.01;    ///< metres: posture-correction inlier distance
    double ransac_confidence = 0.99;
    std::size_t ransac_max_iterations = 200;
    bool convex_hull = true;
    bool hull_from_boundary = true;    ///< organized frames: hull the boundary pixels only

    void validate() const {
        using shapesac::detail::require;
        if (!(ransac_threshold > 0.0) || !std::isfinite(ransac_threshold))
            require(false, "ExtractionOptions::ransac_threshold", "a finite distance > 0", ransac_threshold);
        if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0))
            require(false, "ExtractionOptions::ransac_confidence", "in (0, 1)", ransac_confidence);
        if (ransac_max_iterations == 0) shapesac::detail::throw_invalid("ExtractionOptions::ransac_max_iterations must be >= 1 (got 0)");
    }
};

/// One extracted plane.
struct ExtractedPlane {
    Result<Plane<float>> result;          ///< posture-corrected plane; inliers index the cloud
    std::optional<spatial::PlaneHull> hull;
};

/// Posture correction and hull of one region (`region` indexes `cloud`).
/// `grid` (organized frames; may be null) enables the boundary-pixel hull.
inline ExtractedPlane extract_plane(const PointCloud& cloud, const std::vector<Index>& region, const ExtractionOptions& options,
                                    std::uint64_t seed, const PixelGrid* grid = nullptr) {
    options.validate();
    if (region.empty()) shapesac::detail::throw_invalid("extract_plane: the region is empty");
    if (grid && grid->points() != cloud.size()) shapesac::detail::throw_invalid("extract_plane: the pixel grid belongs to another cloud");
    ExtractedPlane out;
    Stopwatch clock;
    PointMatrix sub(Eigen::Index(region.size()), 3);
    const auto& pts = cloud.points();
    for (std::size_t k = 0; k < region.size(); ++k) {
        if (region[k] >= cloud.size()) shapesac::detail::throw_invalid("extract_plane: region index out of range");
        sub.row(Eigen::Index(k)) = pts.row(region[k]);
    }
    Ransac<Plane<float>> ransac(ConsensusOptions(options.ransac_threshold, options.ransac_confidence, options.ransac_max_iterations));
    out.result = ransac.fit(view_of(sub), seed);
    for (auto& i : out.result.inliers) i = region[i];  // back to cloud indices (ascending when region is)
    // The library's Hough convention (as SPD): n . p = rho >= 0, so offset <= 0.
    if (out.result.model && out.result.model->offset() > 0.f) out.result.model = out.result.model->flipped();
    if (out.result.found() && options.convex_hull && !out.result.inliers.empty()) {
        const Plane<float>& plane = *out.result.model;
        std::vector<Index> hull_points;
        if (grid && options.hull_from_boundary) {
            // Boundary inliers: an inlier with a neighbour pixel that is not an inlier.
            std::vector<std::uint8_t> inlier(cloud.size(), 0);
            for (const Index i : out.result.inliers) inlier[i] = 1;
            for (const Index i : out.result.inliers) {
                const int row = grid->row_of(i), col = grid->col_of(i);
                bool boundary = false;
                for (int dr = -1; dr <= 1 && !boundary; ++dr)
                    for (int dc = -1; dc <= 1 && !boundary; ++dc) {
                        const std::int32_t j = grid->at(row + dr, col + dc);
                        boundary = j < 0 || !inlier[std::size_t(j)];
                    }
                if (boundary) hull_points.push_back(i);
            }
        }
        out.hull = spatial::plane_hull(cloud.view(), hull_points.empty() ? out.result.inliers : hull_points, plane.normal(), plane.offset());
    }
    out.result.elapsed_ms = clock.elapsed_ms();
    return out;
}

}  // namespace shapesac::region
