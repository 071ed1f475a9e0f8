// input_loading.hpp — one INPUT file to a cloud, whatever its format
// (shapesac/io/read_input.hpp), timed for the JSON's load time.
#pragma once

#include <shapesac/io/read_input.hpp>

#include <string>

namespace shapesac::cli {

using io::InputFormat;
using io::input_format_of;

/// A loaded input (io::InputFrame) and how long reading it took.
struct LoadedInput : io::InputFrame {
    double load_ms = 0.0;
};

/// Reads `path` (io::read_input); throws ParseError / InvalidArgument with
/// the file name and the defect.
LoadedInput load_input(const std::string& path, const io::PinholeIntrinsics& intrinsics, double depth_scale);

}  // namespace shapesac::cli
