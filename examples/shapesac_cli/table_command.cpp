#include "table_command.hpp"

#include "cli_arguments.hpp"
#include "json_writing.hpp"

#include <cctype>
#include <cstdio>

namespace shapesac::cli {

void TableFlags::attach(CLI::App& app) {
    // The choices are the registry's: an estimator added there is offered here.
    app.add_option("--engine", engine, "plane estimator: " + BuiltinEstimators::choices() + " (default msac; prosac ranks points by 1/z^2)")
        ->check(CLI::IsMember(BuiltinEstimators::names(), CLI::ignore_case));
    app.add_option("--threshold", options.threshold, "table inlier distance, metres (default 0.02)")->check(CLI::PositiveNumber);
    app.add_option("--seed", options.seed, "random seed (default 1)");
    app.add_option("--gravity", gravity_text, "X,Y,Z: gravity in the camera frame (accelerometer); replaces the pitch range");
    app.add_option("--pitch-min-deg", options.pitch_min_deg, "camera pitched down at least this (default 20)")->check(CLI::Range(-90.0, 90.0));
    app.add_option("--pitch-max-deg", options.pitch_max_deg, "camera pitched down at most this (default 50)")->check(CLI::Range(-90.0, 90.0));
    app.add_option("--height-min", options.height_min, "camera at least this far above the table, metres (default 0.3)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--height-max", options.height_max, "camera at most this far above the table, metres (default 1.0)")
        ->check(CLI::NonNegativeNumber);
}

pipelines::TablePlaneOptions TableFlags::resolved() const {
    pipelines::TablePlaneOptions o = options;
    try {
        o.estimator = estimator_from_string(engine);
    } catch (const InvalidArgument& e) {
        throw UsageError(std::string("--engine: ") + e.what());
    }
    if (!gravity_text.empty()) o.gravity = parse_direction(gravity_text, "--gravity");
    try {
        o.validate();
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    return o;
}

std::string table_summary(const nlohmann::json& table, const nlohmann::json& doc) {
    if (table.is_null()) return "no table (" + doc.value("message", std::string("not found")) + ")";
    char buf[96];
    std::snprintf(buf, sizeof buf, " offset %+.4f m, %zu inliers, centroid ", table["offset"].is_number() ? table["offset"].get<double>() : NAN,
                  table["inliers"].get<std::size_t>());
    return "table normal " + format_vector(table["normal"]) + buf + format_vector(table["centroid"]);
}

CLI::App* TableCommand::attach(CLI::App& parent) {
    CLI::App* app = parent.add_subcommand("table", "the table plane of a depth frame (paper 000; JSON: table, time_ms)");
    flags.attach(*app);
    return app;
}

void TableCommand::validate() const { (void)flags.resolved(); }

CommandOutput TableCommand::run(const LoadedInput& input) const {
    const auto result = pipelines::detect_table_plane(input.cloud(), flags.resolved());
    nlohmann::json doc = io::table_result_json(result);
    doc["input"] = input.path.string();
    CommandOutput out{doc, Overlay(input.cloud().size())};
    out.overlay.mark(result.inliers, PointClass::Plane, 1);
    return out;
}

std::string TableCommand::summary(const nlohmann::json& doc) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, ", %.2f ms", doc["time_ms"].get<double>());
    return doc["input"].get<std::string>() + ": " + table_summary(doc["table"], doc) + buf;
}

std::unique_ptr<Command> add_table_command(CLI::App& parent) { return attach_command<TableCommand>(parent, "table"); }

}  // namespace shapesac::cli
