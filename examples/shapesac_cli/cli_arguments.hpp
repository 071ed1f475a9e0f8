// cli_arguments.hpp — the flags every input-reading subcommand shares, and
// the parsers for the comma-separated values of the command line.
#pragma once

#include <shapesac/io/read_input.hpp>

#include <shapesac/io/depth_image.hpp>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace shapesac::cli {

/// A wrong flag value found after parsing (exit code 2, like a CLI11 error).
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// INPUT..., --json, --output, --intrinsics, --depth-scale.
struct InputOptions {
    std::vector<std::string> inputs;
    bool json = false;
    std::string output;            ///< FILE.png or FILE.ply; empty: none
    std::string intrinsics_text;   ///< "FX,FY,CX,CY"; empty: Kinect v1
    double depth_scale = io::depth_scale_millimetres;

    io::PinholeIntrinsics intrinsics() const;
    /// The --output path for input k of n: the path itself for one input,
    /// "<stem>-<input stem><ext>" for several (one picture per input).
    std::string output_for(const std::string& input, std::size_t n_inputs) const;
    /// Throws UsageError on an --output that is neither .png nor .ply, or a bad --intrinsics.
    void validate() const;
};

void add_input_options(CLI::App& app, InputOptions& options);

/// "1,2,3" -> exactly `count` finite numbers; `flag` names the option in the error.
std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& flag);
Eigen::Vector3d parse_vector3(const std::string& text, const std::string& flag);
/// Like parse_vector3, and the vector must be non-zero; returned unit length.
Eigen::Vector3d parse_direction(const std::string& text, const std::string& flag);

/// Lower-case file extension with the dot (".png").
using io::lower_extension;

}  // namespace shapesac::cli
