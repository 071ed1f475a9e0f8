// shapesac/consensus/scoring/score.hpp — what a scorer says about one hypothesis.
#pragma once

#include <cstddef>
#include <limits>

namespace shapesac {

/// Lower cost is better for every scorer (RANSAC's cost is minus the inlier count).
struct Score {
    double cost = std::numeric_limits<double>::infinity();
    std::size_t inliers = 0;   ///< points within the scorer's inlier threshold
    double inlier_threshold = 0.0;  ///< the distance that defines those inliers
    /// Points within the user's threshold: what the adaptive stopping rule
    /// counts. Equal to `inliers` except for LMedS, whose 2.5-sigma band is
    /// wide for a bad hypothesis and would stop the loop far too early.
    std::size_t support = 0;
    bool better_than(const Score& other) const noexcept { return cost < other.cost; }
};

/// What scorers learn about the data once per fit.
struct ScoringContext {
    std::size_t points = 0;
    std::size_t sample_size = 0;
    double threshold = 0.0;
    double bounding_diagonal = 0.0;  ///< length of the cloud's bounding-box diagonal
};

}  // namespace shapesac
