// shapesac/adapters/ros_node_config.hpp — the ROS node's settings
// (adapters::NodeConfig) and how they are read from its parameters, named as
// the `shapesac` tool's flags with '-' written '_'. No ROS header; included
// by adapters/ros_node_core.hpp.
#pragma once

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <functional>
#include <locale>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace shapesac::adapters {

/// The node's `pipeline` parameter.
enum class NodePipeline {
    Plane,
    Table,
    Objects,
    Ground,
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    plane [[deprecated("use NodePipeline::Plane")]] = Plane,
    table [[deprecated("use NodePipeline::Table")]] = Table,
    objects [[deprecated("use NodePipeline::Objects")]] = Objects,
    ground [[deprecated("use NodePipeline::Ground")]] = Ground
};

inline const char* to_string(NodePipeline p) noexcept {
    switch (p) {
        case NodePipeline::Plane: return "plane";
        case NodePipeline::Table: return "table";
        case NodePipeline::Objects: return "objects";
        default: return "ground";
    }
}

inline NodePipeline node_pipeline_from_string(const std::string& s) {
    if (s == "plane") return NodePipeline::Plane;
    if (s == "table") return NodePipeline::Table;
    if (s == "objects") return NodePipeline::Objects;
    if (s == "ground") return NodePipeline::Ground;
    shapesac::detail::throw_invalid("parameter pipeline: unknown pipeline '" + s + "' (choose plane, table, objects or ground)");
}

/// Where the parameters come from: the ROS parameter server in the node, a
/// map in tests. `get` returns a parameter's value as text (numbers in any
/// notation, booleans as true/false), nothing when it is not set.
using NodeParameterSource = std::function<std::optional<std::string>(const std::string& name)>;

/// The plane pipeline: one plane by sample consensus (`shapesac fit --model plane`).
struct PlaneFitSettings {
    Estimator estimator = Estimator::Msac;  ///< the tool's default engine
    std::string refiner = "local_optimization";  ///< local_optimization, least_squares, none (as the tool)
    double threshold = 0.02;                 ///< metres: the tool's default, 3 sigma of a Kinect at 1.5 m
    double confidence = 0.99;
    std::size_t max_iterations = 10000;
    std::optional<Eigen::Vector3d> axis;     ///< with max_angle_deg: the normal within this angle of axis
    double max_angle_deg = 0.0;
};

/// The node's settings: the pipeline and its options, named as the tool's
/// flags with '-' written '_' (ROS names allow no '-'), with the tool's defaults.
struct NodeConfig {
    NodePipeline pipeline = NodePipeline::Objects;
    /// Per-frame budget, milliseconds. The plane pipeline stops its search
    /// within it (StopReason::Deadline); the other pipelines have no deadline
    /// of their own, so a frame over budget is reported (diagnostic level
    /// warn, "over_budget") and the latest-only slot keeps the node current.
    /// Unset: no budget.
    std::optional<double> time_budget_ms;
    PlaneFitSettings plane;
    pipelines::TabletopObjectsOptions objects;  ///< objects.table: the table pipeline's options
    pipelines::GroundNormalOptions ground;
    bool ground_gravity_given = false;  ///< `gravity` set (or an Imu arrived): reference "gravity"
    bool ground_prev_normal_given = false;
    std::uint64_t seed = 1;
};

/// The parameter names each pipeline reads (plus pipeline, time_budget_ms, seed).
inline std::vector<std::string> node_parameter_names(NodePipeline p) {
    std::vector<std::string> n{"pipeline", "time_budget_ms", "seed"};
    const std::vector<std::string> table{"engine", "threshold", "gravity", "pitch_min_deg", "pitch_max_deg", "height_min", "height_max"};
    switch (p) {
        case NodePipeline::Plane:
            n.insert(n.end(), {"engine", "refiner", "threshold", "confidence", "max_iterations", "axis", "max_angle_deg"});
            break;
        case NodePipeline::Table: n.insert(n.end(), table.begin(), table.end()); break;
        case NodePipeline::Objects:
            n.insert(n.end(), table.begin(), table.end());
            n.insert(n.end(), {"object_height_max", "min_inlier_share"});
            break;
        case NodePipeline::Ground:
            n.insert(n.end(), {"method", "filter", "sub_cloud", "sphere_radius", "subcloud_radius", "subcloud_height", "prev_normal", "gravity",
                               "max_inclination_deg", "threshold"});
            break;
    }
    return n;
}

namespace detail {

[[noreturn]] inline void bad_parameter(const std::string& name, const std::string& text, const std::string& expected) {
    shapesac::detail::throw_invalid("parameter " + name + ": '" + text + "' is not " + expected);
}

inline double parse_number(const std::string& name, const std::string& text) {
    std::istringstream in(text);
    in.imbue(std::locale::classic());
    double v = 0;
    if (!(in >> v) || !(in >> std::ws).eof() || !std::isfinite(v)) bad_parameter(name, text, "a finite number");
    return v;
}

/// "X,Y,Z" (or "[X, Y, Z]", as a ROS list arrives as text) to a unit vector.
inline Eigen::Vector3d parse_direction(const std::string& name, std::string text) {
    for (char& c : text)
        if (c == '[' || c == ']' || c == ',') c = ' ';
    std::istringstream in(text);
    in.imbue(std::locale::classic());
    Eigen::Vector3d v;
    if (!(in >> v.x() >> v.y() >> v.z()) || !(in >> std::ws).eof() || !v.allFinite() || !(v.norm() > 0))
        bad_parameter(name, text, "a non-zero direction X,Y,Z");
    return v.normalized();
}

}  // namespace detail

namespace detail {

/// The parameters as text, numbers and counts; a value that does not parse
/// throws naming its parameter.
class NodeParameterReader {
public:
    explicit NodeParameterReader(const NodeParameterSource& get) : get_(get) {}

    std::optional<std::string> text(const char* name) const { return get_ ? get_(name) : std::nullopt; }
    /// A finite number into `field` when set.
    template <class F>
    void number(const char* name, F& field) const {
        if (const auto t = text(name)) field = static_cast<std::decay_t<F>>(parse_number(name, *t));
    }
    /// A whole number >= 0 into `field` when set.
    template <class F>
    void count(const char* name, F& field) const {
        if (const auto t = text(name)) {
            const double v = parse_number(name, *t);
            if (v < 0 || v != std::floor(v) || v > 1e15) bad_parameter(name, *t, "a whole number >= 0");
            field = static_cast<std::decay_t<F>>(v);
        }
    }
    /// The `engine` parameter, `dflt` when unset.
    Estimator estimator(const char* dflt) const {
        const std::string e = text("engine").value_or(dflt);
        try {
            return estimator_from_string(e);
        } catch (const InvalidArgument& err) {
            shapesac::detail::throw_invalid(std::string("parameter engine: ") + err.what());
        }
    }

private:
    const NodeParameterSource& get_;
};

/// options.validate(), its message prefixed "parameters: ".
template <class Options>
void validate_parameters(Options& options) {
    try {
        options.validate();
    } catch (const InvalidArgument& err) {
        shapesac::detail::throw_invalid(std::string("parameters: ") + err.what());
    }
}

/// The plane pipeline's parameters (`shapesac fit --model plane`).
inline void read_plane_settings(const NodeParameterReader& r, PlaneFitSettings& p) {
    p.estimator = r.estimator("msac");
    if (const auto t = r.text("refiner")) {
        if (*t != "local_optimization" && *t != "least_squares" && *t != "none")
            bad_parameter("refiner", *t, "local_optimization, least_squares or none");
        p.refiner = *t;
    }
    r.number("threshold", p.threshold);
    r.number("confidence", p.confidence);
    r.count("max_iterations", p.max_iterations);
    if (const auto t = r.text("axis")) p.axis = parse_direction("axis", *t);
    const auto angle = r.text("max_angle_deg");
    if (p.axis.has_value() != angle.has_value()) shapesac::detail::throw_invalid("parameters axis and max_angle_deg go together (set both or neither)");
    if (angle) p.max_angle_deg = parse_number("max_angle_deg", *angle);
    if (!(p.threshold > 0)) bad_parameter("threshold", std::to_string(p.threshold), "> 0");
    if (!(p.confidence > 0 && p.confidence < 1)) bad_parameter("confidence", std::to_string(p.confidence), "in (0, 1)");
    if (p.max_iterations < 1) bad_parameter("max_iterations", "0", ">= 1");
    if (!(p.max_angle_deg >= 0 && p.max_angle_deg <= 90)) bad_parameter("max_angle_deg", std::to_string(p.max_angle_deg), "in [0, 90]");
}

/// The table and objects pipelines' parameters; one seed for the whole
/// pipeline, as the tool's --seed.
inline void read_objects_settings(const NodeParameterReader& r, std::uint64_t seed, pipelines::TabletopObjectsOptions& o) {
    pipelines::TablePlaneOptions& t = o.table;
    t.estimator = r.estimator("msac");
    r.number("threshold", t.threshold);
    if (const auto g = r.text("gravity")) t.gravity = parse_direction("gravity", *g);
    r.number("pitch_min_deg", t.pitch_min_deg);
    r.number("pitch_max_deg", t.pitch_max_deg);
    r.number("height_min", t.height_min);
    r.number("height_max", t.height_max);
    t.seed = seed;
    r.number("object_height_max", o.object_height_max);
    r.number("min_inlier_share", o.min_inlier_share);
    o.seed = seed;
    validate_parameters(o);
}

/// The ground pipeline's parameters.
inline void read_ground_settings(const NodeParameterReader& r, NodeConfig& c) {
    pipelines::GroundNormalOptions& g = c.ground;
    try {
        if (const auto t = r.text("method")) g.method = pipelines::ground_method_from_string(*t);
        if (const auto t = r.text("filter")) g.filter = pipelines::ground_filter_from_string(*t);
        if (const auto t = r.text("sub_cloud")) g.subcloud = pipelines::ground_subcloud_from_string(*t);
    } catch (const InvalidArgument& err) {
        shapesac::detail::throw_invalid(std::string("parameters: ") + err.what());
    }
    r.number("sphere_radius", g.sphere_radius);
    r.number("subcloud_radius", g.subcloud_radius);
    r.number("subcloud_height", g.subcloud_height);
    if (const auto t = r.text("prev_normal")) {
        g.prev_normal = parse_direction("prev_normal", *t);
        c.ground_prev_normal_given = true;
    }
    if (const auto t = r.text("gravity")) {
        g.gravity = parse_direction("gravity", *t);
        c.ground_gravity_given = true;
    }
    r.number("max_inclination_deg", g.max_inclination_deg);
    r.number("threshold", g.ransac_threshold);
    g.seed = c.seed;
    // As the tool: without gravity the previous normal is the only reference a rolling sensor has.
    g.reference = !c.ground_gravity_given && c.ground_prev_normal_given ? pipelines::InclinationReference::PreviousNormal
                                                                      : pipelines::InclinationReference::Gravity;
    validate_parameters(g);
}

}  // namespace detail

/// The settings from `get`; a bad or out-of-range value throws InvalidArgument
/// naming the parameter. Defaults are the library's (the tool's) defaults.
inline NodeConfig node_config_from(const NodeParameterSource& get) {
    NodeConfig c;
    const detail::NodeParameterReader r(get);
    if (const auto t = r.text("pipeline")) c.pipeline = node_pipeline_from_string(*t);
    if (const auto t = r.text("time_budget_ms")) {
        const double v = detail::parse_number("time_budget_ms", *t);
        if (!(v > 0)) detail::bad_parameter("time_budget_ms", *t, "> 0 (leave it unset for no budget)");
        c.time_budget_ms = v;
    }
    r.count("seed", c.seed);
    switch (c.pipeline) {
        case NodePipeline::Plane: detail::read_plane_settings(r, c.plane); break;
        case NodePipeline::Table:
        case NodePipeline::Objects: detail::read_objects_settings(r, c.seed, c.objects); break;
        case NodePipeline::Ground: detail::read_ground_settings(r, c); break;
    }
    return c;
}

}  // namespace shapesac::adapters
