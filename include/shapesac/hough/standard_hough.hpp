// shapesac/hough/standard_hough.hpp — the standard 3-D Hough transform for
// planes (paper 000, Eq. 1; the baseline of its comparison table).
//
// Every point votes once in every direction cell (theta, phi) of a ball layout,
// for the rho bin of rho = n(theta, phi) . p (paper 000, Eq. 1, with paper
// 002's n of Eqs. 3-5); votes with rho outside [0, rho_max) are dropped, which
// counts each plane once (its other orientation has rho < 0). Peaks are the
// cells with at least peak_fraction of the highest count, strongest first; a
// peak within merge_angle and merge_rho of a peak already examined is the same
// plane's spread and is skipped. A peak's cell plane is refined like an RHT
// candidate (inliers among the unassigned points, PCA refits, constraint
// predicates); an accepted plane's inliers are assigned and their votes
// removed before the next peak is chosen (about one more voting pass in all).
//
// Cost: points x directions votes (10,314 directions with phi_num 90 and
// theta_num 180). The direction table is precomputed once; the rho of one
// direction for all voters is a single vectorised pass; max_points subsamples
// the voters (deterministically, by seed) while inliers are still collected
// from the whole cloud.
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
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::hough {

namespace detail {

/// The voters: all n points, or max_points of them drawn by a seeded partial
/// Fisher-Yates shuffle, ascending.
inline std::vector<Index> seeded_voters(Index n, std::size_t max_points, std::uint64_t seed) {
    std::vector<Index> voters(n);
    for (Index i = 0; i < n; ++i) voters[i] = i;
    if (max_points != 0 && max_points < n) {
        Random rng(seed);
        for (std::size_t k = 0; k < max_points; ++k) {
            const std::size_t j = k + rng.uniform_index(std::uint32_t(n - k));
            std::swap(voters[k], voters[j]);
        }
        voters.resize(max_points);
        std::sort(voters.begin(), voters.end());
    }
    return voters;
}

/// The cells with at least `floor_votes`, strongest first (ties: the lower
/// cell, so the order is fixed).
inline void peaks_above(const std::vector<std::uint32_t>& work, std::uint32_t floor_votes, std::vector<std::pair<std::uint32_t, Index>>& peaks) {
    peaks.clear();
    for (std::size_t c = 0; c < work.size(); ++c)
        if (work[c] >= floor_votes) peaks.emplace_back(work[c], Index(c));
    std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
}

/// The strongest peak whose plane is not within (merge_angle, merge_rho) of
/// a plane already examined (its neighbours are the same plane), or nothing.
inline std::optional<std::pair<std::uint32_t, Index>> first_new_peak(const std::vector<std::pair<std::uint32_t, Index>>& peaks,
                                                                    const BallLayout& layout, const std::vector<Plane<double>>& examined,
                                                                    double merge_angle, double merge_rho) {
    for (const auto& peak : peaks) {
        const Plane<double> p = layout.plane<double>(peak.second);
        bool near = false;
        for (const Plane<double>& e : examined)
            if (e.angle_to(p) <= merge_angle && e.offset_difference(p) <= merge_rho) {
                near = true;
                break;
            }
        if (!near) return peak;
    }
    return std::nullopt;
}

}  // namespace detail

struct StandardHoughOptions {
    StandardHoughOptions() { ball.rho_num = 100; }
    /// phiNum 90, thetaNum 180, rhoMax 5 as in paper 002, but 100 rho bins
    /// (5 cm): every point votes, so a fine rho costs nothing extra.
    BallOptions ball{};
    double peak_fraction = 0.2;   ///< a peak holds at least this share of the highest count
    std::size_t min_votes = 3;    ///< and at least this many votes
    double merge_angle = 5.0 * kPi / 180.0;  ///< radians: peaks closer than this ...
    double merge_rho = 0.1;       ///< ... and this (metres) are one plane
    std::size_t max_planes = 8;
    std::size_t max_rejected = 8; ///< peaks refused by the constraints before giving up
    std::size_t max_points = 0;   ///< voters: 0 = every point, else a seeded random subset
    double threshold = 0.05;      ///< inlier distance for the refit, metres
    std::size_t min_inliers = 3;
    std::size_t refit_rounds = 3; ///< a cell centre can be half a cell off: refit more than the RHT
    /// Wall-clock budget: checked before every direction's voting pass and
    /// every peak, so the call returns within it plus one such step, with
    /// StopReason::Deadline (and the planes found so far). Unset: no deadline.
    std::optional<double> time_budget_ms;

    void validate() const {
        ball.validate();
        if (!(peak_fraction > 0.0 && peak_fraction <= 1.0))
            shapesac::detail::throw_invalid("peak_fraction must be in (0, 1] (got " + std::to_string(peak_fraction) + ")");
        if (min_votes == 0) shapesac::detail::throw_invalid("min_votes must be >= 1 (got 0)");
        if (!(merge_angle >= 0.0) || !(merge_angle <= 0.5 * kPi))
            shapesac::detail::throw_invalid("merge_angle must be in [0, pi/2] radians (got " + std::to_string(merge_angle) + ")");
        if (!(merge_rho >= 0.0) || !std::isfinite(merge_rho))
            shapesac::detail::throw_invalid("merge_rho must be a finite distance >= 0 (got " + std::to_string(merge_rho) + ")");
        if (max_planes == 0) shapesac::detail::throw_invalid("max_planes must be >= 1 (got 0)");
        if (max_rejected == 0) shapesac::detail::throw_invalid("max_rejected must be >= 1 (got 0)");
        if (!(threshold > 0.0) || !std::isfinite(threshold))
            shapesac::detail::throw_invalid("threshold must be a finite distance > 0 (got " + std::to_string(threshold) + ")");
        if (time_budget_ms && !(*time_budget_ms >= 0.0))
            shapesac::detail::throw_invalid("time_budget_ms must be >= 0 (got " + std::to_string(*time_budget_ms) + ")");
    }
};

class StandardHough : public PlaneDetectorInterface<StandardHough> {
public:
    explicit StandardHough(StandardHoughOptions options = {}) : options_(std::move(options)), layout_(init(options_)) {
        const std::size_t d = layout_.directions();
        directions_.resize(Eigen::Index(d), 3);
        for (std::size_t k = 0; k < d; ++k) directions_.row(Eigen::Index(k)) = layout_.direction_centre(Index(k)).cast<float>().transpose();
    }

    const StandardHoughOptions& options() const noexcept { return options_; }
    const BallLayout& layout() const noexcept { return layout_; }

    /// The vote counts (directions() x rho_cells(), cell order of the layout)
    /// of the given points; what detect() peaks on.
    template <class Map>
    std::vector<std::uint32_t> vote(const BasicCloudView<Map>& view, const std::vector<Index>& voters) const {
        std::vector<std::uint32_t> counts(layout_.cells(), 0);
        accumulate(view, voters, counts, true);
        return counts;
    }

private:
    /// Adds (or removes) the votes of `voters`. Removal recomputes the same
    /// expression, so it hits the same bins; it never takes a count below 0.
    /// A rho within a float ulp of a bin edge may land in the neighbouring bin.
    /// With a `deadline` (a clock and its budget) the pass stops before the
    /// first direction that starts past it and returns false.
    template <class Map>
    bool accumulate(const BasicCloudView<Map>& view, const std::vector<Index>& voters, std::vector<std::uint32_t>& counts, bool add,
                    const Stopwatch* clock = nullptr, double budget_ms = 0.0) const {
        const Eigen::Index m = Eigen::Index(voters.size());
        if (m == 0) return true;
        Eigen::ArrayXf x(m), y(m), z(m), rho(m);
        Eigen::ArrayXi bin(m);
        for (Eigen::Index k = 0; k < m; ++k) {
            const Index i = voters[std::size_t(k)];
            x(k) = view.points()(i, 0);
            y(k) = view.points()(i, 1);
            z(k) = view.points()(i, 2);
        }
        const int rho_num = int(layout_.rho_cells());
        const float inv_step = float(1.0 / layout_.rho_step());
        const float top = float(rho_num) + 1.f;
        // Per direction: counts of the rho_num bins plus a sink for rho outside
        // [0, rho_max), so the inner loop has no branch.
        // Four interleaved histograms: neighbouring voters often share a bin,
        // and one histogram would chain every increment on the last one.
        const std::size_t stride = std::size_t(rho_num) + 1;
        std::vector<std::uint32_t> hist(4 * stride);
        for (Eigen::Index d = 0; d < directions_.rows(); ++d) {
            if (clock && clock->elapsed_ms() >= budget_ms) return false;
            // Paper 000, Eq. 1, for every voter at once, in bin units shifted by
            // one so that truncation is floor: bin = floor(rho / step), -1 below 0.
            rho = (x * directions_(d, 0) + y * directions_(d, 1) + z * directions_(d, 2)) * inv_step + 1.f;
            bin = rho.max(0.f).min(top).template cast<int>() - 1;
            bin = (bin < 0).select(rho_num, bin);  // below 0 -> sink; rho_max and above already hit rho_num
            std::fill(hist.begin(), hist.end(), 0u);
            std::uint32_t *h0 = hist.data(), *h1 = h0 + stride, *h2 = h1 + stride, *h3 = h2 + stride;
            Eigen::Index k = 0;
            for (; k + 4 <= m; k += 4) {
                ++h0[bin(k)];
                ++h1[bin(k + 1)];
                ++h2[bin(k + 2)];
                ++h3[bin(k + 3)];
            }
            for (; k < m; ++k) ++h0[bin(k)];
            std::uint32_t* row = counts.data() + std::size_t(d) * std::size_t(rho_num);
            for (int j = 0; j < rho_num; ++j) {
                const std::uint32_t v = h0[j] + h1[j] + h2[j] + h3[j];
                row[j] = add ? row[j] + v : row[j] - std::min(row[j], v);
            }
        }
        return true;
    }

    static BallLayout init(const StandardHoughOptions& o) {
        o.validate();
        return BallLayout(o.ball);
    }

    friend class PlaneDetectorInterface<StandardHough>;

    template <class Map, class C>
    HoughResult run(const BasicCloudView<Map>& view, std::uint64_t seed, const C& constraint, std::size_t wanted) const;

    StandardHoughOptions options_;
    BallLayout layout_;
    Eigen::Matrix<float, Eigen::Dynamic, 3> directions_;  // centre of every direction cell (the trig table)
};

template <class Map, class C>
HoughResult StandardHough::run(const BasicCloudView<Map>& view, std::uint64_t seed, const C& constraint, std::size_t wanted) const {
    const StandardHoughOptions& o = options_;
    Stopwatch clock;
    HoughResult out;
    const Index n = view.size();
    const auto finish = [&](StopReason reason, std::string message) {
        out.stop_reason = reason;
        out.message = std::move(message);
        out.elapsed_ms = clock.elapsed_ms();
        return out;
    };
    out.remaining_points = n;
    if (auto why = detail::unsearchable_cloud(view)) return finish(why->first, std::move(why->second));

    // Every voter votes once per direction (paper 000, Eq. 1).
    const std::vector<Index> voters = detail::seeded_voters(n, o.max_points, seed);
    out.iterations = voters.size();
    const Stopwatch* deadline = o.time_budget_ms ? &clock : nullptr;
    const double budget_ms = o.time_budget_ms.value_or(0.0);
    std::vector<std::uint32_t> counts(layout_.cells(), 0);
    if (!accumulate(view, voters, counts, true, deadline, budget_ms))
        return finish(StopReason::Deadline, "deadline reached while voting (" + std::to_string(voters.size()) + " voters, " +
                                                std::to_string(layout_.directions()) + " directions); no plane found");
    std::uint32_t best = 0;
    std::size_t total = 0;
    for (const std::uint32_t c : counts) {
        best = std::max(best, c);
        total += c;
    }
    out.votes = total;
    out.out_of_range = voters.size() * layout_.directions() - total;

    // Peaks above a fraction of the highest count, strongest first. After a
    // plane is taken its voters' votes are removed and the peaks recomputed,
    // so the spread of a big plane (tilted cells that cut it along a strip)
    // cannot pose as a plane.
    const auto floor_votes = std::max<std::uint32_t>(std::uint32_t(o.min_votes), std::uint32_t(std::ceil(o.peak_fraction * best)));
    std::vector<std::uint8_t> is_voter(n, 0);
    for (const Index v : voters) is_voter[v] = 1;
    std::vector<Index> remaining(n);
    for (Index i = 0; i < n; ++i) remaining[i] = i;
    std::vector<Index> inliers, scratch, accepted_inliers, unvote;
    std::vector<Plane<double>> examined;  // peaks already tried: their neighbours are the same plane
    std::vector<std::pair<std::uint32_t, Index>> peaks;
    std::vector<std::uint32_t> work = counts;
    std::size_t peak_cells = 0;
    double plane_start_ms = clock.elapsed_ms();
    bool deadline_reached = false;
    while (out.planes.size() < wanted && out.rejected_candidates < o.max_rejected && remaining.size() >= 3) {
        if (deadline && clock.elapsed_ms() >= budget_ms) {
            deadline_reached = true;
            break;
        }
        detail::peaks_above(work, floor_votes, peaks);
        if (out.candidates == 0) peak_cells = peaks.size();
        const auto pick = detail::first_new_peak(peaks, layout_, examined, o.merge_angle, o.merge_rho);
        if (!pick) break;
        const auto [votes, cell] = *pick;
        const Plane<double> cell_plane = layout_.plane<double>(cell);
        examined.push_back(cell_plane);
        ++out.candidates;
        ++out.statistics.scored_hypotheses;
        const Plane<float> candidate = cell_plane.cast<float>();
        std::optional<Plane<float>> accepted;
        if (check_hypothesis(constraint, candidate)) {
            std::size_t refits = 0;
            accepted = detail::refine_candidate(view, remaining, candidate, o.threshold, o.min_inliers, o.refit_rounds, constraint,
                                                inliers, scratch, accepted_inliers, refits);
            out.statistics.refits += refits;
        } else {
            ++out.statistics.rejected_hypotheses;
        }
        if (!accepted) {
            ++out.rejected_candidates;
            ++out.statistics.rejected_consensus;
            continue;
        }
        Result<Plane<float>> r = detail::accepted_plane(*accepted, accepted_inliers, votes);  // iterations: the peak's vote count
        detail::remove_sorted(remaining, accepted_inliers);
        unvote.clear();
        for (const Index i : accepted_inliers)
            if (is_voter[i]) unvote.push_back(i);
        // A removal cut short by the deadline leaves `work` stale; the loop stops at its next check.
        if (out.planes.size() + 1 < wanted) deadline_reached = !accumulate(view, unvote, work, false, deadline, budget_ms);
        const double now = clock.elapsed_ms();
        r.elapsed_ms = now - plane_start_ms;
        plane_start_ms = now;
        out.planes.push_back(std::move(r));
        if (deadline_reached) break;
    }
    out.remaining_points = remaining.size();
    const std::string summary = std::to_string(out.planes.size()) + " of " + std::to_string(wanted) + " planes from " +
                                std::to_string(out.candidates) + " peaks (" + std::to_string(peak_cells) + " cells >= " +
                                std::to_string(floor_votes) + " votes, highest " + std::to_string(best) + ")";
    if (out.planes.size() >= wanted) return finish(StopReason::Converged, summary);
    if (deadline_reached) return finish(StopReason::Deadline, summary + "; deadline reached");
    if (out.rejected_candidates >= o.max_rejected)
        return finish(StopReason::NoValidModel, summary + "; stopped after max_rejected = " + std::to_string(o.max_rejected) + " rejected peaks");
    if (remaining.size() < 3) return finish(StopReason::TooFewPoints, summary + "; fewer than 3 points left");
    return finish(StopReason::NoValidModel, summary + "; no further peak above " + std::to_string(floor_votes) + " votes");
}

}  // namespace shapesac::hough
