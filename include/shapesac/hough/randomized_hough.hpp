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
#include <shapesac/hough/detail/run_steps.hpp>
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

/// Three distinct positions in `remaining` (of at least 3), drawn without
/// rejection loops: three draws from m, m - 1 and m - 2 positions.
inline std::array<Index, 3> draw_distinct_triple(Random& rng, const std::vector<Index>& remaining) {
    const auto m = std::uint32_t(remaining.size());
    std::uint32_t a = rng.uniform_index(m), b = rng.uniform_index(m - 1), c = rng.uniform_index(m - 2);
    if (b >= a) ++b;
    const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
    if (c >= lo) ++c;
    if (c >= hi) ++c;
    return {remaining[a], remaining[b], remaining[c]};
}

/// The counts of one RHT run beyond HoughResult's: those of the plane being
/// searched for (its Result's), and why triples cast no vote.
struct RhtTally {
    Statistics plane_stats;
    std::size_t plane_iterations = 0;
    double plane_start_ms = 0.0;
    std::size_t degenerate = 0, hypothesis_rejected = 0;

    void account(HoughResult& out, std::size_t Statistics::*field) {
        ++(plane_stats.*field);
        ++(out.statistics.*field);
    }
    std::string summary(const HoughResult& out, std::size_t wanted) const {
        return std::to_string(out.planes.size()) + " of " + std::to_string(wanted) + " planes found in " +
               std::to_string(out.iterations) + " triples (" + std::to_string(degenerate) + " degenerate, " +
               std::to_string(hypothesis_rejected) + " rejected before voting, " + std::to_string(out.out_of_range) +
               " beyond rho_max, " + std::to_string(out.rejected_candidates) + " candidates rejected)";
    }
};

/// One vote: the plane's normal oriented away from the origin (so rho >= 0,
/// plane_parameters.hpp), its rho and its accumulator cell.
struct RhtVote {
    Eigen::Vector3d normal;
    double rho;
    Index cell;
};

/// The vote of a sampled triple, or nothing (counted in `tally` / `out`) for
/// a triple outside the distance range [sqrt(min2), sqrt(max2)], one the
/// sample constraints refuse, a degenerate one, a plane the hypothesis
/// constraints refuse (the cheapest rejection: its vote never enters the
/// accumulator), or one beyond rho_max.
template <class View, class C>
std::optional<RhtVote> rht_vote(const View& view, const std::array<Index, 3>& sample, double min2, double max2, const C& constraint,
                                const BallLayout& layout, HoughResult& out, RhtTally& tally) {
    const Eigen::Vector3f pa = view.point(sample[0]), pb = view.point(sample[1]), pc = view.point(sample[2]);
    const double dab = double((pa - pb).squaredNorm()), dac = double((pa - pc).squaredNorm()), dbc = double((pb - pc).squaredNorm());
    if (dab < min2 || dac < min2 || dbc < min2 || dab > max2 || dac > max2 || dbc > max2 || !check_sample(constraint, view, sample.data(), 3)) {
        ++tally.degenerate;
        tally.account(out, &Statistics::degenerate_samples);
        return std::nullopt;
    }
    const auto plane = Plane<double>::from_points(pa.cast<double>(), pb.cast<double>(), pc.cast<double>());
    if (!plane) {
        ++tally.degenerate;
        tally.account(out, &Statistics::degenerate_samples);
        return std::nullopt;
    }
    if (!check_hypothesis(constraint, plane->cast<float>())) {
        ++tally.hypothesis_rejected;
        tally.account(out, &Statistics::rejected_hypotheses);
        return std::nullopt;
    }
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
        return std::nullopt;
    }
    return RhtVote{normal, rho, *cell};
}

/// A full cell's plane: the mean of its votes (CandidatePlane::VoteMean) or
/// the cell's centre.
inline Plane<float> full_cell_plane(const BallAccumulator<VoteSum>::Slot& slot, const BallLayout& layout, Index cell, CandidatePlane kind) {
    if (kind == CandidatePlane::VoteMean) {
        const Eigen::Vector3d sum(slot.payload.nx, slot.payload.ny, slot.payload.nz);
        const double len = sum.norm();
        return len > 0.0 ? Plane<float>::from_raw((sum / len).cast<float>(), float(-slot.payload.rho / double(slot.count)))
                         : layout.plane<float>(cell);
    }
    return layout.plane<float>(cell);
}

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
    const auto finish = [&](StopReason reason, std::string message) {
        out.stop_reason = reason;
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    };
    const Index n = view.size();
    out.remaining_points = n;
    if (auto why = detail::unsearchable_cloud(view)) return finish(why->first, std::move(why->second));

    BallAccumulator<detail::VoteSum> acc(o.ball);
    const BallLayout& layout = acc.layout();
    Random rng(seed);
    std::vector<Index> remaining(n);
    for (Index i = 0; i < n; ++i) remaining[i] = i;
    std::vector<Index> inliers, scratch, accepted_inliers;
    const double min2 = o.min_distance * o.min_distance;
    const double max2 = o.max_distance * o.max_distance;  // DBL_MAX^2 = inf: no upper bound
    const std::size_t floor_points = std::max<std::size_t>(3, o.min_inliers);
    detail::RhtTally tally;
    bool candidate_since_check = false;
    for (;;) {
        out.remaining_points = remaining.size();
        if (remaining.size() < floor_points)
            return finish(StopReason::TooFewPoints, tally.summary(out, wanted) + "; " + std::to_string(remaining.size()) +
                                                        " points left, fewer than " + std::to_string(floor_points));
        if (out.iterations >= o.max_iterations) return finish(StopReason::MaxIterations, tally.summary(out, wanted) + "; iteration cap reached");
        // The clock is read every 64 triples (a triple costs nanoseconds) and
        // after every candidate (which costs a pass over the remaining points),
        // so the call returns within the budget plus one candidate.
        if (o.time_budget_ms && ((out.iterations & 63u) == 0 || candidate_since_check)) {
            candidate_since_check = false;
            if (clock.elapsed_ms() >= *o.time_budget_ms) return finish(StopReason::Deadline, tally.summary(out, wanted) + "; deadline reached");
        }

        // A triple, its plane and its vote.
        const std::array<Index, 3> sample = detail::draw_distinct_triple(rng, remaining);
        ++out.iterations;
        ++tally.plane_iterations;
        tally.account(out, &Statistics::samples_drawn);
        const std::optional<detail::RhtVote> vote = detail::rht_vote(view, sample, min2, max2, constraint, layout, out, tally);
        if (!vote) continue;
        ++out.votes;
        auto& slot = acc.vote(vote->cell);
        slot.payload.add(vote->normal, vote->rho);
        if (slot.count < o.accum_max) continue;

        // A full cell: its plane is a candidate, refined on the remaining points.
        ++out.candidates;
        candidate_since_check = true;
        tally.account(out, &Statistics::scored_hypotheses);
        const Plane<float> candidate = detail::full_cell_plane(slot, layout, vote->cell, o.candidate);
        std::optional<Plane<float>> accepted;
        if (check_hypothesis(constraint, candidate)) {
            std::size_t refits = 0;
            accepted = detail::refine_candidate(view, remaining, candidate, o.threshold, o.min_inliers, o.refit_rounds, constraint,
                                                inliers, scratch, accepted_inliers, refits);
            tally.plane_stats.refits += refits;
            out.statistics.refits += refits;
        } else {
            detail::collect_inliers(view, remaining, candidate, float(o.threshold), inliers);
        }
        if (accepted) {
            // Its inliers leave the point set; the accumulator starts afresh.
            Result<Plane<float>> r = detail::accepted_plane(*accepted, accepted_inliers, tally.plane_iterations);
            const double now = clock.elapsed_ms();
            r.elapsed_ms = now - tally.plane_start_ms;
            r.statistics = tally.plane_stats;
            detail::remove_sorted(remaining, accepted_inliers);
            out.planes.push_back(std::move(r));
            acc.reset();
            tally.plane_start_ms = now;
            tally.plane_iterations = 0;
            tally.plane_stats = Statistics{};
            if (out.planes.size() >= wanted) {
                out.remaining_points = remaining.size();
                return finish(StopReason::Converged, tally.summary(out, wanted));
            }
            continue;
        }
        // A rejected candidate: paper 002 deletes its inliers and retries.
        ++out.rejected_candidates;
        tally.account(out, &Statistics::rejected_consensus);
        if (o.remove_rejected_inliers) {
            detail::remove_sorted(remaining, inliers);
            acc.reset();
        } else {
            acc.erase(vote->cell);
        }
        if (out.rejected_candidates >= o.max_rejected) {
            out.remaining_points = remaining.size();
            return finish(StopReason::NoValidModel, tally.summary(out, wanted) + "; stopped after max_rejected = " + std::to_string(o.max_rejected) +
                                                        " rejected candidates");
        }
    }
}

}  // namespace shapesac::hough
