// shapesac/hough/hough_result.hpp — what the Hough engines return: one
// Result<Plane<float>> per plane (the same type the sample-consensus engine
// returns, so a pipeline can swap engines) plus why the extraction ended.
#pragma once

#include <shapesac/core/result.hpp>
#include <shapesac/models/plane.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace shapesac::hough {

struct HoughResult {
    /// In the order found; inliers are ascending indices into the input and
    /// disjoint between planes.
    std::vector<Result<Plane<float>>> planes;
    StopReason stop_reason = StopReason::NoValidModel;
    std::string message;          ///< why the extraction ended (always set)
    std::size_t iterations = 0;   ///< RHT: point triples drawn; standard HT: voting points
    double elapsed_ms = 0.0;
    Statistics statistics;        ///< totals over all planes
    std::size_t votes = 0;        ///< votes cast into the accumulator
    std::size_t out_of_range = 0; ///< planes farther than rho_max (not counted)
    std::size_t candidates = 0;   ///< cells that reached the vote threshold / peaks examined
    std::size_t rejected_candidates = 0;
    std::size_t remaining_points = 0;  ///< points not assigned to any plane at the end

    std::size_t size() const noexcept { return planes.size(); }
    bool empty() const noexcept { return planes.empty(); }

    /// The first plane found, or an empty Result carrying the stop reason and message.
    Result<Plane<float>> first() const {
        if (!planes.empty()) return planes.front();
        Result<Plane<float>> r;
        r.stop_reason = stop_reason;
        r.message = message;
        r.iterations = iterations;
        r.elapsed_ms = elapsed_ms;
        r.statistics = statistics;
        return r;
    }
};

}  // namespace shapesac::hough
