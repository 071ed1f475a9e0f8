#include "shapes_command.hpp"

#include "cli_arguments.hpp"
#include "json_writing.hpp"

#include <shapesac/io/result_json.hpp>
#include <shapesac/pipelines/scene_shapes.hpp>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace shapesac::cli {

namespace {

class ShapesCommand : public Command {
public:
    CLI::App* attach(CLI::App& parent) {
        CLI::App* app = parent.add_subcommand(
            "shapes",
            "every plane, cylinder, sphere and cone of the scene, each point in at most one (Schnabel et al. 2007's efficient "
            "RANSAC; JSON: shapes [type, the fit command's model keys, inliers, bounds, rms], unassigned, normals, time_ms)");
        app->add_option("--models", models, "comma-separated shape types: plane, cylinder, sphere, cone (default all four)");
        app->add_option("--min-points", options.min_points, "points a shape needs at least (default 200)")
            ->check(CLI::Range(std::size_t(3), std::size_t(1) << 40));
        app->add_option("--threshold", options.threshold, "inlier distance, metres (default 0.01)")->check(CLI::PositiveNumber);
        app->add_option("--connectivity", options.connectivity,
                        "connectivity cell, metres (default: pixel neighbours on an organized input, 3 x the median nearest-neighbour "
                        "spacing otherwise; a value > 0 uses this voxel cell on every input)")
            ->check(CLI::NonNegativeNumber);
        app->add_option("--connectivity-pixels", options.connectivity_pixels,
                        "on an organized input: points within this many pixels are neighbours (default 2; 0: the voxel cell)")
            ->check(CLI::Range(0, 16));
        app->add_option("--seed", options.seed, "random seed (same input and seed, same result; default 1)");
        app->add_option("--normal-neighbours", options.normal_neighbours, "k of the k-nearest PCA normals when the input has none (default 16)")
            ->check(CLI::Range(3, 1000));
        return app;
    }

    SceneShapesOptions resolved() const {
        SceneShapesOptions o = options;
        o.planes = o.cylinders = o.spheres = o.cones = false;
        std::stringstream in(models);
        std::string item;
        while (std::getline(in, item, ',')) {
            if (item == "plane") o.planes = true;
            else if (item == "cylinder") o.cylinders = true;
            else if (item == "sphere") o.spheres = true;
            else if (item == "cone") o.cones = true;
            else throw UsageError("--models: unknown shape '" + item + "' (choose from plane, cylinder, sphere, cone)");
        }
        if (!(o.planes || o.cylinders || o.spheres || o.cones)) throw UsageError("--models: name at least one shape type");
        return o;
    }

    void validate() const override { (void)resolved(); }

    CommandOutput run(const LoadedInput& input) const override {
        const SceneShapesResult r = detect_scene_shapes(input.cloud(), resolved());
        nlohmann::json doc;
        doc["input"] = input.path.string();
        nlohmann::json shapes = nlohmann::json::array();
        for (const SceneShape& s : r.shapes) {
            nlohmann::json j = std::visit([](const auto& m) { return io::model_json(m); }, s.model);
            j["inliers"] = s.inliers.size();
            j["rms"] = io::number_json(s.rms);
            j["bounds"] = {{"min", io::vec_json(s.bounds_min)}, {"max", io::vec_json(s.bounds_max)}};
            shapes.push_back(std::move(j));
        }
        std::size_t unassigned = 0;
        for (const int l : r.label) unassigned += l < 0 ? 1 : 0;
        doc["shapes"] = std::move(shapes);
        doc["unassigned"] = unassigned;
        doc["normals"] = r.normals_estimated ? "estimated, k-nearest PCA, k = " + std::to_string(options.normal_neighbours) : "from the input";
        doc["connectivity"] = io::number_json(r.connectivity);
        doc["connectivity_pixels"] = r.connectivity_pixels;
        doc["samples"] = r.samples;
        doc["time_ms"] = r.elapsed_ms;
        if (!r.message.empty()) doc["message"] = r.message;
        CommandOutput out{std::move(doc), Overlay(input.cloud().size())};
        for (std::size_t k = 0; k < r.shapes.size(); ++k) {
            const SceneShapeType t = r.shapes[k].type;
            out.overlay.mark(r.shapes[k].inliers, t == SceneShapeType::Plane ? PointClass::Plane : t == SceneShapeType::Cylinder ? PointClass::Cylinder : PointClass::Box,
                             std::uint32_t(k + 1));
        }
        return out;
    }

    std::string summary(const nlohmann::json& doc) const override {
        char buf[160];
        std::snprintf(buf, sizeof buf, ": %zu shape(s), %zu point(s) unassigned, %.2f ms", doc["shapes"].size(), doc["unassigned"].get<std::size_t>(),
                      doc["time_ms"].get<double>());
        std::string s = doc["input"].get<std::string>() + buf;
        if (doc.contains("message")) s += " (" + doc["message"].get<std::string>() + ")";
        for (const auto& j : doc["shapes"]) {
            char line[200];
            const std::string type = j["type"].get<std::string>();
            if (type == "plane")
                std::snprintf(line, sizeof line, " normal %s offset %+.4f m", format_vector(j["normal"]).c_str(), j["offset"].is_number() ? j["offset"].get<double>() : NAN);
            else if (type == "cylinder")
                std::snprintf(line, sizeof line, " axis %s radius %.4f m", format_vector(j["axis"]).c_str(), j["radius"].is_number() ? j["radius"].get<double>() : NAN);
            else if (type == "sphere")
                std::snprintf(line, sizeof line, " centre %s radius %.4f m", format_vector(j["center"]).c_str(), j["radius"].is_number() ? j["radius"].get<double>() : NAN);
            else
                std::snprintf(line, sizeof line, " apex %s axis %s half-angle %.1f deg", format_vector(j["apex"]).c_str(), format_vector(j["axis"]).c_str(),
                              j["half_angle_deg"].is_number() ? j["half_angle_deg"].get<double>() : NAN);
            s += "\n  " + type + line + ", " + std::to_string(j["inliers"].get<std::size_t>()) + " points";
        }
        return s;
    }

    std::string models = "plane,cylinder,sphere,cone";
    SceneShapesOptions options;
};

}  // namespace

std::unique_ptr<Command> add_shapes_command(CLI::App& parent) { return attach_command<ShapesCommand>(parent, "shapes"); }

}  // namespace shapesac::cli
