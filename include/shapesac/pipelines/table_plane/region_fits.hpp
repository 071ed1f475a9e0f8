// shapesac/pipelines/table_plane/region_fits.hpp — the rows of paper 000's
// Table 1 as one function each, applied to one region of voxel centroids:
// the baseline (PROSAC, no constraints), least squares, the 3-D Hough
// transform, the estimators with the constraints inside, and Algorithm 3.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/stopping/adaptive_stopping.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/pipelines/table_plane/approach.hpp>
#include <shapesac/pipelines/table_plane/options.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace shapesac::pipelines::detail {

/// The most hypotheses a uniform sampler needs on a region of voxels with
/// these weights (points per voxel) when the table must hold at least
/// `min_support` points. Such a table covers at least v voxels, v the fewest
/// heaviest voxels that reach min_support, so its inlier share is at least
/// v / n, and any plane the constraints accept has at least that share: the
/// adaptive rule (consensus/stopping/adaptive_stopping.hpp, Fischler & Bolles 1981) would stop
/// it by k(v / n) anyway. A region where no hypothesis passes (a wall, the
/// floor) stops there instead of at max_iterations: with probability
/// `confidence` it would have drawn an all-table sample by then. The result
/// is the same whenever an acceptable plane is found within the cap.
inline std::size_t table_iteration_cap(const std::vector<Index>& weight, double min_support, std::size_t sample_size,
                                       double confidence, std::size_t max_iterations) {
    if (weight.empty()) return max_iterations;
    // The heaviest voxels first, by a count per weight (weights are small integers).
    const Index heaviest = *std::max_element(weight.begin(), weight.end());
    std::vector<std::size_t> voxels_of_weight(std::size_t(heaviest) + 1, 0);
    for (const Index w : weight) ++voxels_of_weight[w];
    double support = 0;
    std::size_t fewest = 0;
    for (Index w = heaviest; w > 0 && support < min_support; --w) {
        const std::size_t c = voxels_of_weight[w];
        if (c == 0) continue;
        // Only as many of this weight as still needed.
        const std::size_t needed = std::size_t(std::ceil((min_support - support) / double(w)));
        const std::size_t taken = std::min(c, needed);
        fewest += taken;
        support += double(taken) * double(w);
    }
    if (support < min_support) return max_iterations;  // no table fits here: the constraint refuses every plane anyway
    const std::size_t k = shapesac::detail::required_samples(double(fewest) / double(weight.size()), sample_size, confidence);
    return std::max<std::size_t>(1, std::min(max_iterations, k));
}

/// Algorithm 3's t-th repetition on region c is seeded seed + c + kRepeatSeedStride t:
/// a prime stride beyond any frame's count of table-sized regions (at most
/// 1 / min_scene_share, 20 at the default), so no repetition reuses another
/// region's seed.
inline constexpr std::uint64_t kRepeatSeedStride = 977;

/// A region's plane candidate: the plane and the points its inlier voxels stand for.
struct TableCandidate {
    Plane<float> plane;
    double support = 0;  ///< the points the inlier voxels stand for
};

/// What every approach of Table 1 is given for one region.
struct RegionFit {
    const TablePlaneOptions& options;
    const TableGeometry& geometry;
    const ConsensusOptions& consensus;
    const PointCloud& region;           ///< voxel centroids
    const std::vector<Index>& weight;   ///< points per centroid
    const std::vector<float>& quality;  ///< PROSAC's order
    double region_weight;
    double scene_weight;
    double min_points;
    std::uint64_t seed;
    std::size_t& fits;  ///< plane fits (estimator runs) so far

    /// The points a set of the region's voxels stands for.
    double support_of(const std::vector<Index>& inliers) const {
        double w = 0;
        for (const Index k : inliers) w += double(weight[k]);
        return w;
    }
    /// Paper 000's constraints on a finished plane: enough points, the geometry.
    bool passes(const Plane<float>& plane, double support) const { return support >= min_points && geometry.accept_hypothesis(plane); }
    /// The same inside an estimator: the geometry on every hypothesis, the
    /// support on the consensus of a new best.
    auto constraints() const {
        const auto enough = consensus_constraint(
            [this](const Plane<float>&, const Consensus<CloudView>& cons) { return support_of(cons.inliers) >= min_points; });
        return geometry && enough;
    }
};

/// PROSAC's quality: the Kinect's depth noise grows as z^2 (Khoshelham &
/// Elberink 2012), so the nearest points are sampled first. Only the order
/// matters to PROSAC; 1/z^2 names the reason.
inline std::vector<float> nearest_first_quality(const PointCloud& region) {
    std::vector<float> quality(region.size());
    for (Index i = 0; i < region.size(); ++i) {
        const float z = region.point(i).z();
        quality[i] = z > 0 ? 1.0f / (z * z) : 0.0f;
    }
    return quality;
}

/// Table 1, baseline: the largest plane by PROSAC, whatever it is.
inline std::optional<TableCandidate> fit_baseline(const RegionFit& f) {
    ++f.fits;
    const auto r = fit_with<Plane<float>, LocalOptimization>(Estimator::Prosac, f.region, f.consensus, f.seed, NoConstraint{},
                                                             EstimatorInputs{&f.quality});
    if (!r.found()) return std::nullopt;
    return TableCandidate{*r.model, f.support_of(r.inliers)};
}

/// Table 1, least squares: one plane through every point of the region, then the constraints.
inline std::optional<TableCandidate> fit_least_squares(const RegionFit& f) {
    ++f.fits;
    const auto fit = Plane<float>::fit_all(f.region.view());
    if (!fit) return std::nullopt;
    std::vector<Index> inliers;
    for (Index i = 0; i < f.region.size(); ++i)
        if (fit->plane.distance(f.region.point(i)) < float(f.options.threshold)) inliers.push_back(i);
    const double support = f.support_of(inliers);
    if (!f.passes(fit->plane, support)) return std::nullopt;
    return TableCandidate{fit->plane, support};
}

/// Table 1, 3-D Hough: paper 000 Eq. 1 over a 4-degree direction ball and
/// 2 cm rho bins reaching past the highest camera; peaks refused by the
/// constraints are skipped (StandardHough::max_rejected).
inline std::optional<TableCandidate> fit_hough(const RegionFit& f) {
    ++f.fits;
    hough::StandardHoughOptions ho;
    ho.ball.phi_num = 45;
    ho.ball.theta_num = 90;
    ho.ball.rho_max = std::max(1.0, f.options.height_max + 0.5);
    ho.ball.rho_num = std::size_t(std::ceil(ho.ball.rho_max / 0.02));
    ho.threshold = f.options.threshold;
    ho.max_planes = 1;
    ho.max_points = f.options.hough_voters;
    const auto r = hough::StandardHough(ho).fit(f.region.view(), f.seed, f.constraints());
    if (!r.found()) return std::nullopt;
    return TableCandidate{*r.model, f.support_of(r.inliers)};
}

/// Table 1, PROSAC + constraints: paper 000 Algorithm 3, lines 5-19. A region
/// of >= pc of the scene may hold table and wall together: PROSAC is repeated
/// until its plane satisfies the constraints. Running it again on the same
/// points would return the same plane, so each repetition drops the inliers
/// of the refused plane (sequential extraction).
inline std::optional<TableCandidate> fit_prosac_algorithm3(const RegionFit& f) {
    const bool repeat = f.region_weight >= f.options.repeat_region_share * f.scene_weight;
    std::vector<Index> remaining(f.region.size());
    for (Index i = 0; i < f.region.size(); ++i) remaining[i] = i;
    const std::size_t tries = repeat ? f.options.max_repeats : 1;
    for (std::size_t t = 0; t < tries; ++t) {
        const PointCloud part = f.region.select(remaining);
        std::vector<float> part_quality(remaining.size());
        for (std::size_t k = 0; k < remaining.size(); ++k) part_quality[k] = f.quality[remaining[k]];
        ++f.fits;
        const auto r = fit_with<Plane<float>, LocalOptimization>(Estimator::Prosac, part, f.consensus, f.seed + kRepeatSeedStride * t,
                                                                 NoConstraint{}, EstimatorInputs{&part_quality});
        if (!r.found()) break;
        std::vector<Index> inliers(r.inliers.size());
        for (std::size_t k = 0; k < inliers.size(); ++k) inliers[k] = remaining[r.inliers[k]];
        const double support = f.support_of(inliers);
        if (f.passes(*r.model, support)) return TableCandidate{*r.model, support};
        std::vector<char> taken(f.region.size(), 0);
        for (const Index k : inliers) taken[k] = 1;
        std::vector<Index> rest;
        double rest_weight = 0;
        for (const Index k : remaining)
            if (!taken[k]) {
                rest.push_back(k);
                rest_weight += double(f.weight[k]);
            }
        if (rest_weight < f.min_points || rest.size() < 3) break;
        remaining.swap(rest);
    }
    return std::nullopt;
}

/// Table 1, RANSAC, MLESAC, MSAC, PROSAC (and LMedS) with the constraints
/// inside the estimator: a hypothesis that cannot be the table is never scored.
inline std::optional<TableCandidate> fit_constrained(const RegionFit& f, Estimator e) {
    ++f.fits;
    // Uniform samplers: no more hypotheses than the table's least share of
    // this region needs (table_iteration_cap).
    ConsensusOptions region_consensus = f.consensus;
    if (e == Estimator::Ransac || e == Estimator::Msac || e == Estimator::Mlesac)
        region_consensus.max_iterations =
            table_iteration_cap(f.weight, f.min_points, Plane<float>::kSampleSize, f.options.confidence, f.consensus.max_iterations);
    const auto r = fit_with<Plane<float>, LocalOptimization>(e, f.region, region_consensus, f.seed, f.constraints(),
                                                             EstimatorInputs{&f.quality});
    if (!r.found()) return std::nullopt;
    return TableCandidate{*r.model, f.support_of(r.inliers)};
}

/// One row of Table 1 on one region.
inline std::optional<TableCandidate> fit_region(TableApproach approach, const RegionFit& f) {
    switch (approach) {
        case TableApproach::Baseline: return fit_baseline(f);
        case TableApproach::LeastSquares: return fit_least_squares(f);
        case TableApproach::Hough: return fit_hough(f);
        case TableApproach::ProsacAlgorithm3: return fit_prosac_algorithm3(f);
        default: return fit_constrained(f, estimator_inside(approach));
    }
}

/// A plane that cuts obliquely through a surface outside the window (a table
/// seen from higher than height_max, the floor just beyond it) can satisfy the
/// constraints with the strip of points it crosses. The least-squares plane
/// of that strip is the surface's own and leaves the window: not the table.
inline bool cuts_obliquely(const TableCandidate& candidate, const RegionFit& f) {
    std::vector<Index> near;
    for (Index i = 0; i < f.region.size(); ++i)
        if (candidate.plane.distance(f.region.point(i)) < float(f.options.threshold)) near.push_back(i);
    const auto fit = Plane<float>::fit(f.region.view(), near);
    return fit && !f.geometry.accept_hypothesis(fit->plane);
}

}  // namespace shapesac::pipelines::detail
