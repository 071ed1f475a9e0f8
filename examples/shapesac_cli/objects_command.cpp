#include "objects_command.hpp"

#include "cli_arguments.hpp"
#include "json_writing.hpp"

#include <cstdio>

namespace shapesac::cli {

CLI::App* ObjectsCommand::attach(CLI::App& parent) {
    CLI::App* app = parent.add_subcommand("objects", "cups and boxes on the table (paper 003; JSON: table, objects, time_ms)");
    table.attach(*app);
    app->add_option("--object-height-max", options.object_height_max, "T: objects are at most this tall, metres (default 0.30)")
        ->check(CLI::PositiveNumber);
    app->add_option("--min-inlier-share", options.min_inlier_share, "share of a region on the cup / box model (default 0.80)")
        ->check(CLI::Range(1e-6, 1.0));
    return app;
}

pipelines::TabletopObjectsOptions ObjectsCommand::resolved() const {
    pipelines::TabletopObjectsOptions o = options;
    o.table = table.resolved();
    o.seed = o.table.seed;  // one --seed for the whole pipeline
    try {
        o.validate();
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    return o;
}

void ObjectsCommand::validate() const { (void)resolved(); }

CommandOutput ObjectsCommand::run(const LoadedInput& input) const {
    const auto result = pipelines::detect_tabletop_objects(input.cloud(), resolved());
    nlohmann::json doc = io::objects_result_json(result);
    doc["input"] = input.path.string();
    CommandOutput out{std::move(doc), Overlay(input.cloud().size())};
    out.overlay.mark(result.table.inliers, PointClass::Plane, 1);
    std::uint32_t label = 2;
    for (const auto& o : result.objects)
        out.overlay.mark(o.indices, o.shape == pipelines::SolidShape::Cylinder ? PointClass::Cylinder : PointClass::Box, label++);
    for (const auto& o : result.unidentified) out.overlay.mark(o.indices, PointClass::Other, label++);
    return out;
}

std::string ObjectsCommand::summary(const nlohmann::json& doc) const {
    std::size_t cups = 0, boxes = 0, cylinders = 0;
    for (const auto& o : doc["objects"]) (o["label"] == "cup" ? cups : o["label"] == "box" ? boxes : cylinders)++;
    const std::size_t unidentified = doc.contains("unidentified") ? doc["unidentified"].size() : 0;
    char buf[160];
    std::snprintf(buf, sizeof buf, "; %zu cup(s), %zu box(es), %zu other cylinder(s), %zu unidentified, %.2f ms", cups, boxes, cylinders, unidentified,
                  doc["time_ms"].get<double>());
    std::string s = doc["input"].get<std::string>() + ": " + table_summary(doc["table"], doc) + buf;
    if (cups + boxes + cylinders == 0 && doc.contains("message")) s += " (" + doc["message"].get<std::string>() + ")";
    for (const auto& o : doc["objects"]) {
        char line[160];
        if (o["shape"] == "cylinder")
            std::snprintf(line, sizeof line, " radius %.3f m height %.3f m, %zu points", o["radius"].is_number() ? o["radius"].get<double>() : NAN,
                          o["height"].is_number() ? o["height"].get<double>() : NAN, o["points"].get<std::size_t>());
        else
            std::snprintf(line, sizeof line, ", %zu points", o["points"].get<std::size_t>());
        s += "\n  " + o["label"].get<std::string>() + " at " + format_vector(o["center"]) +
             (o["label"] == "box" ? " size " + format_vector(o["size"]) : std::string()) + line;
    }
    return s;
}

std::unique_ptr<Command> add_objects_command(CLI::App& parent) { return attach_command<ObjectsCommand>(parent, "objects"); }

}  // namespace shapesac::cli
