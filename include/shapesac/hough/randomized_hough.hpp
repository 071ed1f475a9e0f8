// shapesac/hough/randomized_hough.hpp — the Randomized Hough Transform for planes
// with a ball accumulator (Borrmann et al. 2011, Sec. 2.3; paper 002, Sec. IV-C/D
// and Table I).
//
// The loop:
//   draw three distinct remaining points whose pairwise distances lie in
//   [min_distance, max_distance] (and that pass the sample constraints) ->
//   the plane through them (Plane::from_points; degenerate triples are skipped)
//   -> hypothesis constraints (the cheapest rejection: a wall's vote never
//   enters the accumulator when only the ground is wanted) -> (rho, theta, phi)
//   -> one vote in the ball accumulator. When a cell reaches accum_max votes
//   its plane becomes a candidate: the inliers within `threshold` among the
//   remaining points, PCA refits (each kept only if it passes the hypothesis
//   constraints), and the final verdict of
//   every constraint (`accepts`) on the last candidate of that chain that
//   passes. An accepted plane's inliers leave the point set and the
//   accumulator is reset (touched cells only). A rejected candidate's inliers
//   are removed too by default, as paper 002 does ("delete the inlier points
//   from the falsely identified plane and retry").
// It ends on the wanted number of planes, too few points left, the iteration
// cap (triples drawn, over all planes), a deadline, or too many rejected
// candidates.
//
// The cell's plane is by default the mean of the votes that filled it: with
// Table I's 7 rho cells of 0.71 m the cell centre can lie 0.36 m from the
// plane, far outside a 5 cm inlier band. (CandidatePlane::CellCentre keeps
// Borrmann's representative; the PCA refits then have to pull it in.) Votes
// of two parallel planes that share a rho cell are averaged: choose rho_num so
// that rho_max / rho_num is below the spacing of parallel planes you need apart.
//
// Deterministic: one shapesac::Random seeded by the caller, drawn serially.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/hough/ball_accumulator.hpp>
#include <shapesac/hough/detail/refine.hpp>
#include <shapesac/hough/hough_result.hpp>
#include <shapesac/hough/plane_detector_interface.hpp>
#include <shapesac/hough/plane_parameters.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::hough {

/// What a full accumulator cell proposes as its plane.
enum class CandidatePlane {
    VoteMean,    ///< the mean normal and rho of the votes in the cell (default)
    CellCentre,  ///< the cell's centre (Borrmann's representative)
};

/// Defaults: paper 002, Table I (RHT column), with one plane wanted.
struct RhtOptions {
    BallOptions ball{};           ///< rhoNum 7, phiNum 90, thetaNum 180, rhoMax 5
    std::size_t accum_max = 10;   ///< accumMax: votes that make a cell a candidate
    std::size_t max_iterations = 10000;  ///< "Max. iterations": triples drawn, over all planes
    double threshold = 0.05;      ///< "Inlier threshold [m]"
    double min_distance = 0.0;    ///< minDist: smallest pairwise distance in a triple, metres
    double max_distance = std::numeric_limits<double>::max();  ///< maxDist (Table I: 1.8e308)
    std::size_t max_planes = 1;   ///< planes wanted
    std::size_t min_inliers = 3;  ///< a candidate with fewer inliers is rejected
    std::size_t max_rejected = 3; ///< stop after this many rejected candidates
    bool remove_rejected_inliers = true;  ///< paper 002: delete a false plane's inliers and retry
    CandidatePlane candidate = CandidatePlane::VoteMean;
    std::size_t refit_rounds = 2; ///< PCA refits of a candidate (0: return the cell's plane)
    std::optional<double> time_budget_ms;  ///< unset: no deadline

    void validate() const {
        ball.validate();
        if (accum_max == 0) shapesac::detail::throw_invalid("accum_max must be >= 1 (got 0)");
        if (accum_max > std::numeric_limits<std::uint32_t>::max() / 2)
            shapesac::detail::throw_invalid("accum_max must be < 2^31 (got " + std::to_string(accum_max) + ")");
        if (max_iterations == 0) shapesac::detail::throw_invalid("max_iterations must be >= 1 (got 0)");
        if (!(threshold > 0.0) || !std::isfinite(threshold))
            shapesac::detail::throw_invalid("threshold must be a finite distance > 0 (got " + std::to_string(threshold) + ")");
        if (!(min_distance >= 0.0) || !std::isfinite(min_distance))
            shapesac::detail::throw_invalid("min_distance must be a finite distance >= 0 (got " + std::to_string(min_distance) + ")");
        if (std::isnan(max_distance) || !(max_distance > 0.0))
            shapesac::detail::throw_invalid("max_distance must be > 0 (got " + std::to_string(max_distance) + ")");
        if (max_distance < min_distance)
            shapesac::detail::throw_invalid("max_distance must be >= min_distance (got max_distance " + std::to_string(max_distance) +
                                  " < min_distance " + std::to_string(min_distance) + ")");
        if (max_planes == 0) shapesac::detail::throw_invalid("max_planes must be >= 1 (got 0)");
        if (max_rejected == 0) shapesac::detail::throw_invalid("max_rejected must be >= 1 (got 0)");
        if (time_budget_ms && !(*time_budget_ms >= 0.0))
            shapesac::detail::throw_invalid("time_budget_ms must be >= 0 (got " + std::to_string(*time_budget_ms) + ")");
    }
};

namespace detail {

/// Running sums of the votes in one cell (for CandidatePlane::VoteMean).
struct VoteSum {
    double nx = 0, ny = 0, nz = 0, rho = 0;
    void add(const Eigen::Vector3d& n, double r) noexcept {
        nx += n.x();
        ny += n.y();
        nz += n.z();
        rho += r;
    }
};

}  // namespace detail

class RandomizedHough : public PlaneDetectorInterface<RandomizedHough> {
public:
    explicit RandomizedHough(RhtOptions options = {}) : options_(std::move(options)) { options_.validate(); }

    RhtOptions& options() noexcept { return options_; }
    const RhtOptions& options() const noexcept { return options_; }

private:
    friend class PlaneDetectorInterface<RandomizedHough>;

    template <class Map, class C>
    HoughResult run(const BasicCloudView<Map>& view, std::uint64_t seed, const C& constraint, std::size_t wanted) const;

    RhtOptions options_;
};

template <class Map, class C>
HoughResult RandomizedHough::run(const BasicCloudView<Map>& view, std::uint64_t seed, const C& constraint, std::size_t wanted) const {
    const RhtOptions& o = options_;
    o.validate();
    Stopwatch clock;
    HoughResult out;
    const Index n = view.size();
    const auto finish = [&](StopReason reason, std::string message) {
        out.stop_reason = reason;
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    };
    if (!view.known_finite()) {
        const auto [bad, first] = count_non_finite(view.points());
        if (bad)
            shapesac::detail::throw_invalid("points contain " + std::to_string(bad) + " non-finite rows (first at index " +
                                            std::to_string(first) + "); build a PointCloud from them, which drops such rows");
    }
    out.remaining_points = n;
    if (n < 3)
        return finish(StopReason::TooFewPoints, "the cloud has " + std::to_string(n) + " points; a plane needs 3");
    if (!(detail::bounding_extent(view.points()) > 0.0))
        return finish(StopReason::NoValidModel, "all " + std::to_string(n) + " points coincide; no plane is defined");

    BallAccumulator<detail::VoteSum> acc(o.ball);
    const BallLayout& layout = acc.layout();
    Random rng(seed);
    std::vector<Index> remaining(n);
    for (Index i = 0; i < n; ++i) remaining[i] = i;
    std::vector<Index> inliers, scratch, accepted_inliers;
    const double min2 = o.min_distance * o.min_distance;
    const double max2 = o.max_distance * o.max_distance;  // DBL_MAX^2 = inf: no upper bound
    const std::size_t floor_points = std::max<std::size_t>(3, o.min_inliers);
    Statistics plane_stats;
    std::size_t plane_iterations = 0;
    double plane_start_ms = 0.0;
    std::size_t degenerate = 0, hypothesis_rejected = 0;
    const auto account = [&](std::size_t Statistics::*field) {
        ++(plane_stats.*field);
        ++(out.statistics.*field);
    };

    const auto summary = [&] {
        return std::to_string(out.planes.size()) + " of " + std::to_string(wanted) + " planes found in " +
               std::to_string(out.iterations) + " triples (" + std::to_string(degenerate) + " degenerate, " +
               std::to_string(hypothesis_rejected) + " rejected before voting, " + std::to_string(out.out_of_range) +
               " beyond rho_max, " + std::to_string(out.rejected_candidates) + " candidates rejected)";
    };

    std::array<Index, 3> sample{};
    bool candidate_since_check = false;
    for (;;) {
        out.remaining_points = remaining.size();
        if (remaining.size() < floor_points)
            return finish(StopReason::TooFewPoints, summary() + "; " + std::to_string(remaining.size()) + " points left, fewer than " +
                                                        std::to_string(floor_points));
        if (out.iterations >= o.max_iterations) return finish(StopReason::MaxIterations, summary() + "; iteration cap reached");
        // The clock is read every 64 triples (a triple costs nanoseconds) and
        // after every candidate (which costs a pass over the remaining points),
        // so the call returns within the budget plus one candidate.
        if (o.time_budget_ms && ((out.iterations & 63u) == 0 || candidate_since_check)) {
            candidate_since_check = false;
            if (clock.elapsed_ms() >= *o.time_budget_ms) return finish(StopReason::Deadline, summary() + "; deadline reached");
        }

        // Three distinct positions in `remaining`, without rejection loops.
        const auto m = std::uint32_t(remaining.size());
        std::uint32_t a = rng.uniform_index(m), b = rng.uniform_index(m - 1), c = rng.uniform_index(m - 2);
        if (b >= a) ++b;
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        if (c >= lo) ++c;
        if (c >= hi) ++c;
        sample = {remaining[a], remaining[b], remaining[c]};
        ++out.iterations;
        ++plane_iterations;
        account(&Statistics::samples_drawn);

        const Eigen::Vector3f pa = view.point(sample[0]), pb = view.point(sample[1]), pc = view.point(sample[2]);
        const double dab = double((pa - pb).squaredNorm()), dac = double((pa - pc).squaredNorm()), dbc = double((pb - pc).squaredNorm());
        if (dab < min2 || dac < min2 || dbc < min2 || dab > max2 || dac > max2 || dbc > max2 ||
            !check_sample(constraint, view, sample.data(), 3)) {
            ++degenerate;
            account(&Statistics::degenerate_samples);
            continue;
        }
        const auto plane = Plane<double>::from_points(pa.cast<double>(), pb.cast<double>(), pc.cast<double>());
        if (!plane) {
            ++degenerate;
            account(&Statistics::degenerate_samples);
            continue;
        }
        if (!check_hypothesis(constraint, plane->cast<float>())) {
            ++hypothesis_rejected;
            account(&Statistics::rejected_hypotheses);
            continue;
        }
        // Oriented away from the origin so that rho >= 0 (plane_parameters.hpp).
        Eigen::Vector3d normal = plane->normal();
        double rho = -plane->offset();
        if (rho < 0.0) {
            normal = -normal;
            rho = -rho;
        }
        const auto [theta, phi] = angles_from_normal(normal);
        const std::optional<Index> cell = layout.cell_of(SphericalPlane{rho, theta, phi});
        if (!cell) {
            ++out.out_of_range;
            continue;
        }
        ++out.votes;
        auto& slot = acc.vote(*cell);
        slot.payload.add(normal, rho);
        if (slot.count < o.accum_max) continue;

        // A full cell: its plane is a candidate.
        ++out.candidates;
        candidate_since_check = true;
        account(&Statistics::scored_hypotheses);
        Plane<float> candidate;
        if (o.candidate == CandidatePlane::VoteMean) {
            const Eigen::Vector3d sum(slot.payload.nx, slot.payload.ny, slot.payload.nz);
            const double len = sum.norm();
            candidate = len > 0.0 ? Plane<float>::from_raw((sum / len).cast<float>(), float(-slot.payload.rho / double(slot.count)))
                                  : layout.plane<float>(*cell);
        } else {
            candidate = layout.plane<float>(*cell);
        }
        std::optional<Plane<float>> accepted;
        if (check_hypothesis(constraint, candidate)) {
            std::size_t refits = 0;
            accepted = detail::refine_candidate(view, remaining, candidate, o.threshold, o.min_inliers, o.refit_rounds, constraint,
                                                inliers, scratch, accepted_inliers, refits);
            plane_stats.refits += refits;
            out.statistics.refits += refits;
        } else {
            detail::collect_inliers(view, remaining, candidate, float(o.threshold), inliers);
        }
        if (accepted) {
            Result<Plane<float>> r;
            r.model = *accepted;
            r.inliers = accepted_inliers;
            r.score = -double(accepted_inliers.size());
            r.iterations = plane_iterations;
            r.stop_reason = StopReason::Converged;
            const double now = clock.elapsed_ms();
            r.elapsed_ms = now - plane_start_ms;
            r.statistics = plane_stats;
            detail::remove_sorted(remaining, accepted_inliers);
            out.planes.push_back(std::move(r));
            acc.reset();
            plane_start_ms = now;
            plane_iterations = 0;
            plane_stats = Statistics{};
            if (out.planes.size() >= wanted) {
                out.remaining_points = remaining.size();
                return finish(StopReason::Converged, summary());
            }
            continue;
        }
        ++out.rejected_candidates;
        account(&Statistics::rejected_consensus);
        if (o.remove_rejected_inliers) {
            detail::remove_sorted(remaining, inliers);
            acc.reset();
        } else {
            acc.erase(*cell);
        }
        if (out.rejected_candidates >= o.max_rejected) {
            out.remaining_points = remaining.size();
            return finish(StopReason::NoValidModel, summary() + "; stopped after max_rejected = " + std::to_string(o.max_rejected) + " rejected candidates");
        }
    }
}

}  // namespace shapesac::hough
