// fit_command.hpp — `shapesac fit`: one plane, cylinder or cuboid by any
// engine of the library (the five sample-consensus estimators, the
// randomized Hough transform, plain least squares), with the direction and
// radius constraints of the command line.
#pragma once

#include "command.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace shapesac::cli {

struct FitOptions {
    std::string model;               ///< plane, cylinder, cuboid
    std::string engine = "msac";     ///< ransac msac mlesac lmeds prosac magsac rht lsq
    /// Sample-consensus engines: uniform, prosac, napsac, pnapsac; empty: the
    /// engine's own (PROSAC's for prosac, uniform otherwise).
    std::string sampler;
    /// none, bailout (the library's default: the bail-out test where the scorer allows it), sprt.
    std::string verify = "bailout";
    /// Sample-consensus planes: LO-RANSAC by default, because a wide plane's
    /// best minimal sample tilts within the inlier band, and local
    /// optimisation returns the inlier set the threshold allows.
    std::string refiner = "local_optimization";  ///< local_optimization, least_squares, none
    /// Inlier distance, metres; for magsac the largest noise sigma (sigma_max).
    /// Unset: 0.02, and for magsac MagsacScore::kDefaultMaxSigma (threshold_for).
    std::optional<double> threshold;
    double confidence = 0.99;
    std::size_t max_iterations = 10000;
    std::uint64_t seed = 1;
    std::string axis_text;           ///< "X,Y,Z"
    std::optional<double> max_angle_deg;
    std::optional<double> radius_min, radius_max;
    int normal_neighbours = 16;      ///< k of the k-nearest PCA normals (cylinder, when the input has none)
};

/// The threshold a fit runs at: the flag's, or the engine's default.
double threshold_for(const FitOptions& o, const std::string& engine);

class FitCommand : public Command {
public:
    /// Registers the subcommand and its flags on `parent`.
    CLI::App* attach(CLI::App& parent);
    void validate() const override;
    CommandOutput run(const LoadedInput& input) const override;
    std::string summary(const nlohmann::json& doc) const override;

    FitOptions options;
};

}  // namespace shapesac::cli
