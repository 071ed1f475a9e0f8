// shapesac/pipelines/tabletop/sphere_rival.hpp — is a cup or a box a ball?
//
// A ball on the table has a circle for its silhouette, and the band of it a
// camera sees lies within a Kinect's inlier distance of a cylinder whose
// radius is a little smaller than the ball's: the cup's tests (paper 003,
// Algorithm 2: height, radius, an 80 % inlier share) and the wall's arc pass,
// and paper 003 has no other shape to compare with. So a cylinder stands only
// where it explains its points better than the best sphere does: the two
// models' MSAC costs (Torr & Zisserman 2000, the truncated quadratic) on the
// same points with the same inlier distance, the rule that already chooses
// between a cup and a box (paper_check.hpp). A ball, a bowl's outside or an
// orange loses the cylinder; a cup, a can or a tin, whose wall is straight
// along its axis and whose lid or rim is flat, keeps it.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/pipelines/tabletop/options.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace shapesac::pipelines::tabletop {

struct SphereRival {
    double cost = 1.0;  ///< mean of min(d, threshold)^2 / threshold^2 over the points (1: no sphere)
    double radius = 0.0;
};

/// Samples enough to draw, with probability `confidence`, one all-inlier
/// 4-point sample of a sphere that beats a model of cost `cost`: every point
/// off the sphere adds 1 to its cost, so such a sphere holds at least 1 - cost
/// of the points (the engine's adaptive count, Fischler & Bolles 1981). At most `cap`.
inline std::size_t samples_to_beat(double cost, double confidence, std::size_t cap) {
    return std::min(cap, shapesac::detail::required_samples(1.0 - cost, Sphere<float>::kSampleSize, confidence));
}

/// The best sphere through `q` (rows x, y, z in any frame) by MSAC, sampled to
/// find one of cost below `to_beat` (at most `o.max_iterations`, hypotheses
/// from at most `o.max_fit_points` rows), and its cost over every row.
template <class Derived>
SphereRival sphere_rival(const Eigen::MatrixBase<Derived>& q, double threshold, double to_beat, const TabletopObjectsOptions& o,
                         std::uint64_t seed) {
    SphereRival out;
    const Eigen::Index n = q.rows();
    if (n < 4) return out;
    // Hypotheses from an even stride through the rows (as strided_rows), copied once.
    const Eigen::Index m = std::min<Eigen::Index>(n, Eigen::Index(o.max_fit_points));
    PointMatrix sample(m, 3);
    for (Eigen::Index k = 0; k < m; ++k) sample.row(k) = q.row(k * n / m).template cast<float>();
    const ConsensusOptions co(threshold, o.confidence, samples_to_beat(to_beat, o.confidence, o.max_iterations));
    const auto r = Msac<Sphere<float>>(co).fit(view_of(sample), seed);
    if (!r.found()) return out;
    const Eigen::Vector3d c = r.model->center().template cast<double>();
    const double rad = double(r.model->radius());
    const double t2 = threshold * threshold;
    double cost = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const double d = (q.row(i).transpose().template cast<double>() - c).norm() - rad;
        cost += std::min(d * d, t2);
    }
    out.cost = cost / (t2 * double(n));
    out.radius = rad;
    return out;
}

/// True (and `why`) when a sphere explains `q` at least as well as the model of cost `model_cost`.
template <class Derived>
bool sphere_explains_better(const Eigen::MatrixBase<Derived>& q, double threshold, double model_cost, const TabletopObjectsOptions& o,
                            std::uint64_t seed, std::string& why) {
    const SphereRival s = sphere_rival(q, threshold, model_cost, o, seed);
    if (s.cost > model_cost) return false;
    why = "a sphere of radius " + std::to_string(s.radius) + " m explains it better (cost " + std::to_string(s.cost) +
          " against " + std::to_string(model_cost) + "): a ball or a bowl";
    return true;
}

}  // namespace shapesac::pipelines::tabletop
