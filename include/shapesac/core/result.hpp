// shapesac/core/result.hpp — what every engine returns.
//
// Failing to find a model is a Result, not an exception: `found()` is false and
// `stop_reason` plus `message` say why. Bad input (a negative threshold, NaN
// points in an unchecked view) throws InvalidArgument instead.
#pragma once

#include <shapesac/core/types.hpp>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace shapesac {

enum class StopReason {
    Converged,      ///< the stopping rule's confidence was reached
    MaxIterations,  ///< the hard iteration cap was hit first
    Deadline,       ///< the time budget ran out
    TooFewPoints,   ///< fewer points than a minimal sample (or than a constraint's minimum)
    NoValidModel,   ///< samples were drawn but no hypothesis passed the solver and the constraints
};

inline const char* to_string(StopReason reason) noexcept {
    switch (reason) {
        case StopReason::Converged: return "converged";
        case StopReason::MaxIterations: return "max_iterations";
        case StopReason::Deadline: return "deadline";
        case StopReason::TooFewPoints: return "too_few_points";
        case StopReason::NoValidModel: return "no_valid_model";
    }
    return "unknown";
}

/// Counts of where hypotheses went; useful when tuning constraints.
struct Statistics {
    std::size_t samples_drawn = 0;        ///< minimal samples taken
    std::size_t degenerate_samples = 0;   ///< rejected by the solver or a sample constraint
    std::size_t rejected_hypotheses = 0;  ///< rejected by a hypothesis constraint before scoring
    std::size_t scored_hypotheses = 0;    ///< scored against the cloud
    std::size_t early_exits = 0;          ///< scoring stopped once the hypothesis could not win
    std::size_t rejected_consensus = 0;   ///< best-so-far candidates refused after scoring and refit
    std::size_t refits = 0;
    std::size_t sprt_rejections = 0;      ///< hypotheses SPRT rejected (also counted as early exits)
};

template <class Model>
struct Result {
    std::optional<Model> model;   ///< empty when nothing was found
    std::vector<Index> inliers;   ///< ascending indices into the input
    double score = 0.0;           ///< the scorer's cost of the final model (lower is better)
    std::optional<double> sigma;  ///< the noise scale, metres, where the estimator estimates it (MAGSAC++)
    std::size_t iterations = 0;   ///< hypotheses generated
    StopReason stop_reason = StopReason::NoValidModel;
    std::string message;          ///< human-readable reason when nothing was found, else empty
    double elapsed_ms = 0.0;
    Statistics statistics;

    bool found() const noexcept { return model.has_value(); }
    explicit operator bool() const noexcept { return found(); }
    std::size_t inlier_count() const noexcept { return inliers.size(); }
};

/// Wall-clock stopwatch on the steady clock.
class Stopwatch {
public:
    Stopwatch() noexcept : start_(std::chrono::steady_clock::now()) {}
    double elapsed_ms() const noexcept {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
    }
    std::chrono::steady_clock::time_point start() const noexcept { return start_; }

private:
    std::chrono::steady_clock::time_point start_;
};

}  // namespace shapesac
