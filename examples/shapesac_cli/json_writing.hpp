// json_writing.hpp — the tool's JSON vocabulary: vectors as arrays, 3x3
// matrices row-major, planes as {normal, offset} with normal·p + offset = 0,
// non-finite numbers as null (JSON has no NaN or infinity).
#pragma once

#include <shapesac/models/plane.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <string>

namespace shapesac::cli {

nlohmann::json number_json(double v);
nlohmann::json vec_json(const Eigen::Vector3d& v);
inline nlohmann::json vec_json(const Eigen::Vector3f& v) { return vec_json(Eigen::Vector3d(v.cast<double>())); }
/// [[r00, r01, r02], [r10, ...], ...]: rows of the matrix.
nlohmann::json matrix_json(const Eigen::Matrix3d& m);
inline nlohmann::json matrix_json(const Eigen::Matrix3f& m) { return matrix_json(Eigen::Matrix3d(m.cast<double>())); }
/// {"normal": [3], "offset": d}.
nlohmann::json plane_json(const Plane<float>& plane);

/// One document on one line of stdout (JSON Lines: several inputs, several lines).
void print_json_line(const nlohmann::json& doc);

/// "(+0.000 -0.866 +0.500)" for summaries; "null" members print as "-".
std::string format_vector(const nlohmann::json& v, int decimals = 3);

}  // namespace shapesac::cli
