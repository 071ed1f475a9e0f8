#include "ground_command.hpp"

#include "cli_arguments.hpp"
#include "json_writing.hpp"

#include <algorithm>
#include <cstdio>

namespace shapesac::cli {

CLI::App* GroundCommand::attach(CLI::App& parent) {
    CLI::App* app = parent.add_subcommand(
        "ground", "the ground plane's normal of a LiDAR frame (paper 002; JSON: normal, inclination_deg, reference, failed, inliers, time_ms, total_ms)");
    app->add_option("--method", method, "plane identifier: lsf, pca, ransac (+ PCA refit) or rht (default ransac)");
    app->add_option("--filter", filter, "pre-filter: none, geo or kdtree (default geo)");
    app->add_option("--sub-cloud", subcloud, "sub-cloud around p_q: geo (Eq. 2) or knn (default geo)");
    app->add_option("--sphere-radius", options.sphere_radius, "r_s: sensor to ground, metres (default 0.145)")->check(CLI::PositiveNumber);
    app->add_option("--subcloud-radius", options.subcloud_radius, "r of Eq. 2's height-limited sphere around p_q, metres (default 2.0)")
        ->check(CLI::PositiveNumber);
    app->add_option("--subcloud-height", options.subcloud_height, "h of Eq. 2's height-limited sphere, metres (default 0.2)")
        ->check(CLI::PositiveNumber);
    app->add_option("--prev-normal", prev_normal_text,
                    "X,Y,Z: the previous frame's normal, away from the ground (default 0,0,1); without --gravity the inclination "
                    "is judged against it (\"reference\": \"previous_normal\")");
    app->add_option("--gravity", gravity_text,
                    "X,Y,Z: gravity in the sensor frame, e.g. from an IMU; the inclination is judged against -gravity (\"reference\": \"gravity\"). "
                    "With neither flag the sensor is taken as level: gravity 0,0,-1 (\"reference\": \"sensor_z\")");
    app->add_option("--max-inclination-deg", options.max_inclination_deg, "alpha_max: largest angle to the reference direction, degrees (default 45)")
        ->check(CLI::Range(0.0, 180.0));
    app->add_option("--threshold", options.ransac_threshold, "RANSAC inlier distance, metres (default 0.01)")->check(CLI::PositiveNumber);
    app->add_option("--seed", options.seed, "random seed (default 1)");
    return app;
}

pipelines::GroundNormalOptions GroundCommand::resolved() const {
    pipelines::GroundNormalOptions o = options;
    try {
        o.method = pipelines::from_string<pipelines::GroundMethod>(method);
        o.filter = pipelines::from_string<pipelines::GroundFilter>(filter);
        o.subcloud = pipelines::from_string<pipelines::GroundSubCloud>(subcloud);
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    if (!prev_normal_text.empty()) o.prev_normal = parse_direction(prev_normal_text, "--prev-normal");
    if (!gravity_text.empty()) o.gravity = parse_direction(gravity_text, "--gravity");
    // Without gravity the sensor frame's -z means nothing on a rolling sphere:
    // the previous normal is the only reference the frame has (paper 002's
    // tracker). With neither flag, both defaults say the same: a level sensor.
    o.reference = gravity_text.empty() && !prev_normal_text.empty() ? pipelines::InclinationReference::PreviousNormal
                                                                     : pipelines::InclinationReference::Gravity;
    try {
        o.validate();
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    return o;
}

void GroundCommand::validate() const { (void)resolved(); }

std::string GroundCommand::reference_name() const { return io::ground_reference_name(!gravity_text.empty(), !prev_normal_text.empty()); }

CommandOutput GroundCommand::run(const LoadedInput& input) const {
    const Stopwatch clock;
    const pipelines::GroundNormalOptions o = resolved();
    const auto r = pipelines::estimate_ground_normal(input.cloud(), o);
    nlohmann::json doc = io::ground_result_json(r, o.method, reference_name());
    doc["input"] = input.path.string();
    doc["total_ms"] = input.load_ms + clock.elapsed_ms();
    CommandOutput out{doc, Overlay(input.cloud().size())};
    if (!r.failed) {
        // The pipeline reports a count, not indices: the drawing shows the
        // points of the whole frame on the found plane (within the inlier band, at least 2 cm).
        const double band = std::max(o.ransac_threshold, 0.02);
        std::vector<Index> on_plane;
        for (Index i = 0; i < input.cloud().size(); ++i)
            if (std::abs(r.normal.dot(input.cloud().point(i).cast<double>()) + r.offset) < band) on_plane.push_back(i);
        out.overlay.mark(on_plane, PointClass::Plane, 1);
    }
    return out;
}

std::string GroundCommand::summary(const nlohmann::json& doc) const {
    char buf[160];
    if (doc["failed"].get<bool>()) {
        std::snprintf(buf, sizeof buf, ", %.2f ms", doc["time_ms"].get<double>());
        return doc["input"].get<std::string>() + ": ground " + doc["method"].get<std::string>() + " failed: " + doc.value("message", std::string()) + buf;
    }
    std::snprintf(buf, sizeof buf, " inclination %.2f deg (%s), %zu inliers of %zu in the sub-cloud, %.2f ms",
                  doc["inclination_deg"].is_number() ? doc["inclination_deg"].get<double>() : NAN, doc["reference"].get<std::string>().c_str(), doc["inliers"].get<std::size_t>(),
                  doc["subcloud_points"].get<std::size_t>(), doc["time_ms"].get<double>());
    return doc["input"].get<std::string>() + ": ground normal " + format_vector(doc["normal"]) + buf;
}

std::unique_ptr<Command> add_ground_command(CLI::App& parent) { return attach_command<GroundCommand>(parent, "ground"); }

}  // namespace shapesac::cli
