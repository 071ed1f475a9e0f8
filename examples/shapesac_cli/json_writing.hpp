// json_writing.hpp — writing the tool's JSON. The vocabulary itself (vectors
// as arrays, 3x3 matrices row-major, planes as {normal, offset} with
// normal·p + offset = 0, non-finite numbers as null, each pipeline's keys)
// is the library's shapesac/io/result_json.hpp, shared with the ROS node and
// the Python bindings.
#pragma once

#include <shapesac/io/result_json.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace shapesac::cli {

using io::matrix_json;
using io::number_json;
using io::plane_json;
using io::vec_json;

/// One document on one line of stdout (JSON Lines: several inputs, several lines).
void print_json_line(const nlohmann::json& doc);

/// "(+0.000 -0.866 +0.500)" for summaries; "null" members print as "-".
std::string format_vector(const nlohmann::json& v, int decimals = 3);

}  // namespace shapesac::cli
