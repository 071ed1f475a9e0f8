// table_flags.hpp — the table-plane flags of `shapesac table` and `shapesac objects`.
#pragma once

#include <shapesac/io/result_json.hpp>
#include <shapesac/pipelines/table_plane.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>

namespace shapesac::cli {

struct TableFlags {
    std::string engine = "msac";
    std::string gravity_text;  ///< "X,Y,Z" in the camera frame
    pipelines::TablePlaneOptions options;

    void attach(CLI::App& app);
    /// The pipeline options with the flags applied (throws UsageError).
    pipelines::TablePlaneOptions resolved() const;
};

/// {"normal", "offset", "centroid", "inliers"} (normal toward the camera,
/// normal·p + offset = 0), or null when no table was found.
using io::table_json;

/// "table normal (...) offset ... m, N inliers" or "no table (why)".
std::string table_summary(const nlohmann::json& table, const nlohmann::json& doc);

}  // namespace shapesac::cli
