// ground_command.hpp — `shapesac ground`: paper 002's ground-plane normal of
// one LiDAR frame (pipelines/ground_normal.hpp).
#pragma once

#include "command.hpp"

#include <shapesac/pipelines/ground_normal.hpp>

#include <CLI/CLI.hpp>

#include <string>

namespace shapesac::cli {

class GroundCommand : public Command {
public:
    CLI::App* attach(CLI::App& parent);
    void validate() const override;
    CommandOutput run(const LoadedInput& input) const override;
    std::string summary(const nlohmann::json& doc) const override;

    std::string method = "ransac", filter = "geo", subcloud = "geo";
    std::string prev_normal_text, gravity_text;
    pipelines::GroundNormalOptions options;

private:
    pipelines::GroundNormalOptions resolved() const;
    /// The JSON's "reference": "gravity" (--gravity), "previous_normal"
    /// (--prev-normal alone) or "sensor_z" (neither: a level sensor).
    std::string reference_name() const;
};

}  // namespace shapesac::cli
