// shapesac/consensus/options.hpp — the parameters every sample-consensus estimator shares.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/task_pool.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>

namespace shapesac {

struct ConsensusOptions {
    ConsensusOptions() = default;
    /// ConsensusOptions{0.02}: a 2 cm threshold, the rest by default.
    explicit ConsensusOptions(double threshold_m, double confidence_p = 0.99, std::size_t max_iterations_k = 10000)
        : threshold(threshold_m), confidence(confidence_p), max_iterations(max_iterations_k) {}

    /// Inlier distance in metres (for LMedS only the initial scale: its final
    /// inliers lie within 2.5 robust sigma). Required, > 0.
    double threshold = 0.0;
    /// Probability that at least one all-inlier sample was drawn when the
    /// adaptive rule stops; in (0, 1).
    double confidence = 0.99;
    /// Hard cap on hypotheses (every drawn sample counts, degenerate or not,
    /// so the loop always ends).
    std::size_t max_iterations = 10000;
    /// Wall-clock budget for real-time loops; the engine returns within it plus
    /// one hypothesis and reports StopReason::Deadline. Unset: no deadline.
    std::optional<double> time_budget_ms;
    /// Threads scoring hypotheses; the result never depends on this.
    unsigned threads = 1;
    /// Optional pool to run those threads on, shared by many fits (e.g. one
    /// per frame): its size replaces `threads`. Unset: the estimator keeps a
    /// pool of `threads` for all its fits.
    std::shared_ptr<TaskPool> pool;

    void validate() const {
        if (!(threshold > 0.0) || !std::isfinite(threshold))
            detail::throw_invalid("threshold must be a finite distance > 0 (got " + std::to_string(threshold) + ")");
        if (!(confidence > 0.0 && confidence < 1.0))
            detail::throw_invalid("confidence must be in (0, 1) (got " + std::to_string(confidence) + ")");
        if (max_iterations == 0) detail::throw_invalid("max_iterations must be >= 1 (got 0)");
        if (time_budget_ms && !(*time_budget_ms >= 0.0))
            detail::throw_invalid("time_budget_ms must be >= 0 (got " + std::to_string(*time_budget_ms) + ")");
        if (threads == 0) detail::throw_invalid("threads must be >= 1 (got 0)");
        if (threads > 256) detail::throw_invalid("threads must be <= 256 (got " + std::to_string(threads) + ")");
    }
};

}  // namespace shapesac
