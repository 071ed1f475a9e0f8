// simulate_command.hpp — `shapesac simulate`: simulated datasets with exact
// ground truth (sim/dataset_writer.hpp; the format is docs/simulator.md).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace shapesac::cli {

class SimulateCommand {
public:
    CLI::App* attach(CLI::App& parent);
    /// Writes the dataset and prints what was written; returns the exit code.
    int run() const;

    std::string kind = "tabletop";
    std::uint64_t count = 1;
    std::uint64_t seed = 1;
    std::string out;
    bool no_pcd = false, no_png = false, json = false;
};

}  // namespace shapesac::cli
