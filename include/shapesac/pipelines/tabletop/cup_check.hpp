// shapesac/pipelines/tabletop/cup_check.hpp — paper 003, Algorithm 2 lines
// 4-8: is a region a cup, i.e. a cylinder standing on the table?
//
// In the table frame (z up, the table at z = 0) a standing cup is an upright
// cylinder: a circle in x, y (its location B on the table, Fig. 4) extruded
// from z = 0 to the region's height (point A). ProcedureFitCylinder is an
// MSAC fit of models/upright_cylinder.hpp to the region's side (the points
// below the rim band, so the top of a closed cup cannot pull the circle);
// ProcedureCheckCup then asks for the height and radius limits and an inlier
// share >= t_inlier, where a point is an inlier when it lies within the
// threshold of the cup's surface: the side wall, or the disc at the top
// (a full cup, or the simulator's closed cylinder). Paper 003 fits a circle
// rather than an ellipse to the projection (Fig. 5: an ellipse through a
// partial view grows too large).
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/models/upright_cylinder.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>
#include <shapesac/pipelines/tabletop/region.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::pipelines::tabletop {

struct CupFit {
    Circle2<double> circle;  ///< centre on the table (x, y) and radius
    double height = 0.0;     ///< z of the rim above the table
    double inlier_share = 0.0;
    double cost = 0.0;  ///< mean of min(d, threshold)^2 / threshold^2 over the region (MSAC's cost)
};

/// `q`: the region in the table frame; `height`: its robust top; `threshold`:
/// the inlier distance at the region's depth. Nothing (and `why`) when the
/// region is not a cup.
inline std::optional<CupFit> check_cup(const PointMatrix& q, double height, double threshold, const TabletopObjectsOptions& o,
                                       std::uint64_t seed, std::string& why) {
    if (height < o.cup_height_min || height > o.cup_height_max) {
        why = "height " + std::to_string(height) + " m outside the cup range";
        return std::nullopt;
    }
    // The side: points below the rim band (all points when too few remain).
    const double rim = height - 2.0 * threshold;
    PointMatrix side(q.rows(), 3);
    Eigen::Index m = 0;
    for (Eigen::Index i = 0; i < q.rows(); ++i)
        if (q(i, 2) < rim) side.row(m++) = q.row(i);
    if (m >= 10)
        side.conservativeResize(m, 3);
    else
        side = q;
    side = strided_rows(side, o.max_fit_points);
    ConsensusOptions co(threshold, o.confidence, o.max_iterations);
    // The radius limits inside the estimator: a hypothesis outside them is
    // never scored (and a refit that leaves them is discarded).
    const RadiusRange radius(o.cup_radius_min, o.cup_radius_max);
    const auto r = Msac<UprightCylinder<float>>(co).fit(view_of(side), seed, radius);
    if (!r.found()) {
        why = "no circle with radius in [" + std::to_string(o.cup_radius_min) + ", " + std::to_string(o.cup_radius_max) + "] m";
        return std::nullopt;
    }
    const Circle2<double> circle = r.model->circle().cast<double>();
    // ProcedureCheckCup: the share of the whole region on the cup's surface.
    const double cx = circle.center().x(), cy = circle.center().y(), rad = circle.radius();
    std::size_t on_surface = 0;
    double cost = 0;
    // sqrt(a^2 + b^2), not std::hypot: metre-scale values neither overflow nor
    // underflow, and hypot's care costs more than the rest of the loop.
    const auto length = [](double a, double b) { return std::sqrt(a * a + b * b); };
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const double rho = length(double(q(i, 0)) - cx, double(q(i, 1)) - cy);
        const double z = double(q(i, 2));
        // Distance to the closed surface: the wall up to the rim, the disc at the top.
        const double to_wall = length(rho - rad, std::max(0.0, z - height));
        const double to_top = length(std::max(0.0, rho - rad), z - height);
        const double d = std::min(to_wall, to_top);
        if (d <= threshold) ++on_surface;
        cost += std::min(d * d, threshold * threshold);
    }
    // The wall must be seen around a good part of the circle: a camera sees
    // about half a standing cup's wall (less from steep above, where the top
    // fills in), while a short straight piece of noise (a wall, a box's
    // edge) is only ever a short arc of a circle with a cup's radius.
    constexpr int kBins = 36;
    bool bin_seen[kBins] = {};
    for (Eigen::Index i = 0; i < q.rows(); ++i) {
        const double dx = double(q(i, 0)) - cx, dy = double(q(i, 1)) - cy;
        if (std::abs(length(dx, dy) - rad) > threshold || double(q(i, 2)) > height - threshold) continue;
        constexpr double kTwoPi = 6.283185307179586;
        const int b = int((std::atan2(dy, dx) / kTwoPi + 0.5) * kBins);
        bin_seen[std::min(kBins - 1, std::max(0, b))] = true;
    }
    const int seen = int(std::count(bin_seen, bin_seen + kBins, true));
    const double arc_deg = 360.0 * seen / kBins;
    if (arc_deg < o.cup_min_arc_deg) {
        why = "the wall is seen over " + std::to_string(int(arc_deg)) + " degrees only";
        return std::nullopt;
    }
    CupFit fit;
    fit.cost = cost / (threshold * threshold * double(q.rows()));
    fit.circle = circle;
    fit.height = height;
    fit.inlier_share = double(on_surface) / double(q.rows());
    if (fit.inlier_share < o.min_inlier_share) {
        why = "cylinder inlier share " + std::to_string(fit.inlier_share) + " below " + std::to_string(o.min_inlier_share);
        return std::nullopt;
    }
    return fit;
}

}  // namespace shapesac::pipelines::tabletop
