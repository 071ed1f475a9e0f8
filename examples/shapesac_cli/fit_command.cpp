#include "fit_command.hpp"

#include "cli_arguments.hpp"
#include "json_writing.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/refinement/refiners.hpp>
#include <shapesac/consensus/whole_cloud_fit.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/circle3.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/line3.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <type_traits>

namespace shapesac::cli {

namespace {

/// Cups are cylinders whose points' normals agree with the surface: a point
/// whose normal is more than 20 degrees off the radial direction is an
/// outlier (the project's mug test and PCL's tutorial use the same bound).
using CylinderModel = Cylinder<float, NormalAngleWithinDeg<20>>;
using BoxModel = Cuboid<float>;
/// Balls and cones by their 2- and 3-point solvers with normals, with the
/// cylinder's 20-degree normal test.
using SphereModel = Sphere<float, SphereFromPointsNormals, NormalAngleWithinDeg<20>>;
using ConeModel = Cone<float, NormalAngleWithinDeg<20>>;
using LineModel = Line3<float>;
using CircleModel = Circle3<float>;
/// The models whose solvers need normals (estimated when the input has none).
bool needs_normals(const std::string& model) { return model == "cylinder" || model == "sphere" || model == "cone"; }

/// A box with one of its three axes within `max_angle` of `axis` ("resting
/// on the floor": an axis near gravity). DirectionNearAxis needs a single
/// direction; a box has three.
struct BoxAxisNear : Constraint<BoxAxisNear> {
    Eigen::Vector3d axis;
    double max_angle;
    BoxAxisNear(const Eigen::Vector3d& a, double max_angle_rad) : axis(a.normalized()), max_angle(max_angle_rad) {}
    template <class M>
    bool accept_hypothesis(const M& box) const {
        for (int k = 0; k < 3; ++k)
            if (shapesac::detail::line_angle(box.rotation().col(k).template cast<double>(), axis) <= max_angle) return true;
        return false;
    }
};

/// PROSAC samples the best points first; without a sensor confidence in the
/// file the quality is 1/range^2: depth noise grows with the square of the
/// distance for the Kinect (Khoshelham & Elberink 2012) and stereo, so near
/// points are the trustworthy ones (paper 000 uses the same for its table).
std::vector<float> range_quality(const PointCloud& cloud) {
    std::vector<float> q(std::size_t(cloud.size()));
    for (Index i = 0; i < cloud.size(); ++i) {
        const float r2 = cloud.point(i).squaredNorm();
        q[i] = r2 > 0 ? 1.0f / r2 : 0.0f;
    }
    return q;
}

/// "model", "inliers", "iterations", "stop_reason" (and "message"): the
/// library's vocabulary (shapesac/io/result_json.hpp), shared with the ROS
/// node and the Python bindings.
template <class Model>
nlohmann::json result_json(const Result<Model>& r) {
    return io::fit_result_json(r);
}

/// What refines a winning hypothesis, as "refiner" in the JSON.
std::string refiner_name(const std::string& engine, const std::string& model, const std::string& plane_refiner) {
    if (engine == "lsq") return "none";  // the least-squares fit is the result
    if (engine == "rht") return "pca";   // RandomizedHough's two PCA refits
    if (engine == "magsac") return SigmaConsensus::kName;
    return model == "plane" ? plane_refiner : LeastSquares::kName;
}

PointClass class_of(const std::string& model) {
    return model == "plane" ? PointClass::Plane : model == "cylinder" ? PointClass::Cylinder : PointClass::Box;
}

}  // namespace

double threshold_for(const FitOptions& o, const std::string& engine) {
    // The generic 2 cm is 3 sigma of a Kinect at 1.5 m; MAGSAC++ reads the
    // threshold as an upper bound on the noise, and its default bound covers
    // the noisiest depth sensors at range (magsac_score.hpp).
    if (o.threshold) return *o.threshold;
    return engine == "magsac" ? MagsacScore::kDefaultMaxSigma : 0.02;
}

CLI::App* FitCommand::attach(CLI::App& parent) {
    CLI::App* app = parent.add_subcommand(
        "fit",
        "fit one plane, cylinder or cuboid (JSON: model, inliers, iterations, stop_reason, refiner, time_ms = the fit alone, "
        "total_ms = reading + normals + fit). Sample-consensus planes are refined by LO-RANSAC (local optimisation on every "
        "new best, then a least-squares refit; --refiner changes it); cylinders and cuboids by one least-squares refit on the final inliers");
    app->add_option("--model", options.model, "plane, cylinder, cuboid, sphere, cone, line (3-D) or circle (3-D)")
        ->required()
        ->check(CLI::IsMember({"plane", "cylinder", "cuboid", "sphere", "cone", "line", "circle"}));
    // The sample-consensus choices are the registry's (an estimator added
    // there is offered here), then the two engines outside the registry.
    std::vector<std::string> engines = RobustEstimators::names();
    engines.insert(engines.end(), {"rht", "lsq"});
    app->add_option("--engine", options.engine,
                    RobustEstimators::choices() +
                        " (refiner: LO-RANSAC for planes, least squares otherwise; magsac: sigma-consensus++), rht (planes; "
                        "its own two PCA refits) or lsq (planes, cylinders: every point); default msac")
        ->check(CLI::IsMember(engines, CLI::ignore_case));
    app->add_option("--sampler", options.sampler,
                    "sample-consensus engines: uniform, prosac (with ransac or prosac), napsac or pnapsac (local samples from a "
                    "voxel grid; pnapsac grows them towards uniform); default: the engine's own")
        ->check(CLI::IsMember({"uniform", "prosac", "napsac", "pnapsac"}, CLI::ignore_case));
    app->add_option("--verify", options.verify,
                    "sample-consensus engines: bailout (default: the bail-out test for ransac, prosac, msac on large clouds), "
                    "sprt (Wald's sequential test, any engine) or none")
        ->check(CLI::IsMember({"none", "bailout", "sprt"}, CLI::ignore_case));
    app->add_option("--refiner", options.refiner,
                    "sample-consensus planes: local_optimization (LO-RANSAC, default), least_squares (one refit on the final inliers, "
                    "the library's default) or none")
        ->check(CLI::IsMember({"local_optimization", "least_squares", "none"}));
    app->add_option("--threshold", options.threshold,
                    "inlier distance, metres (default 0.02); for --engine magsac the largest noise sigma expected, sigma_max "
                    "(default 0.05)")
        ->check(CLI::PositiveNumber);
    app->add_option("--confidence", options.confidence, "stopping confidence in (0, 1) (default 0.99)")->check(CLI::Range(1e-9, 1.0 - 1e-12));
    app->add_option("--max-iterations", options.max_iterations, "hypotheses at most (default 10000)")
        ->check(CLI::Range(std::size_t(1), std::size_t(100000000)));
    app->add_option("--seed", options.seed, "random seed (same input and seed, same result; default 1)");
    app->add_option("--axis", options.axis_text, "X,Y,Z: the plane's normal / the cylinder's axis / one box axis near this direction");
    app->add_option("--max-angle-deg", options.max_angle_deg, "with --axis: the largest angle to it, degrees")->check(CLI::Range(0.0, 90.0));
    app->add_option("--radius-min", options.radius_min, "cylinder: smallest radius, metres")->check(CLI::NonNegativeNumber);
    app->add_option("--radius-max", options.radius_max, "cylinder: largest radius, metres")->check(CLI::PositiveNumber);
    app->add_option("--normal-neighbours", options.normal_neighbours, "k of the k-nearest PCA normals when the input has none (default 16)")
        ->check(CLI::Range(3, 1000));
    return app;
}

void FitCommand::validate() const {
    const FitOptions& o = options;
    const bool axis = !o.axis_text.empty();
    if (axis != o.max_angle_deg.has_value()) throw UsageError("--axis and --max-angle-deg go together (give both or neither)");
    if (axis) (void)parse_direction(o.axis_text, "--axis");
    const bool radius = o.radius_min || o.radius_max;
    if (radius && o.model != "cylinder" && o.model != "sphere" && o.model != "circle")
        throw UsageError("--radius-min / --radius-max apply to --model cylinder, sphere or circle only");
    if (axis && o.model == "sphere") throw UsageError("--axis does not apply to --model sphere (a sphere has no direction)");
    if (o.radius_min && o.radius_max && *o.radius_min > *o.radius_max)
        throw UsageError("--radius-min (" + std::to_string(*o.radius_min) + ") exceeds --radius-max (" + std::to_string(*o.radius_max) + ")");
    std::string engine = o.engine;
    for (auto& ch : engine) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (engine == "rht" && o.model != "plane") throw UsageError("--engine rht fits planes only (paper 002's plane identifier)");
    if (engine == "lsq" && o.model != "plane" && o.model != "cylinder")
        throw UsageError("--engine lsq fits planes and cylinders only");
    if (engine == "lsq" && o.model == "cuboid")
        throw UsageError("--engine lsq fits planes and cylinders; a cuboid needs a sample-consensus engine to tell its faces apart");
    if (engine == "lsq" && (axis || radius)) throw UsageError("--engine lsq fits every point and takes no --axis or --radius constraint");
    if (o.refiner != LocalOptimization::kName && (o.model != "plane" || engine == "rht" || engine == "lsq"))
        throw UsageError("--refiner applies to planes by a sample-consensus engine (ransac, msac, mlesac, lmeds, prosac)");
    if (o.refiner != LocalOptimization::kName && engine == "magsac")
        throw UsageError("--engine magsac refines by sigma-consensus++ (its own IRLS); --refiner does not apply");
    if ((!o.sampler.empty() || o.verify != "bailout") && (engine == "rht" || engine == "lsq"))
        throw UsageError("--sampler and --verify apply to the sample-consensus engines (ransac, msac, mlesac, lmeds, prosac, magsac)");
    if (o.sampler == "prosac" && engine != "ransac" && engine != "prosac")
        throw UsageError("--sampler prosac goes with --engine ransac or prosac (PROSAC's stopping rule counts inliers)");
}

CommandOutput FitCommand::run(const LoadedInput& input) const {
    const FitOptions& o = options;
    std::string engine = o.engine;
    for (auto& ch : engine) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    const Stopwatch total_clock;
    nlohmann::json doc;
    doc["input"] = input.path.string();
    // The input's cloud is used in place; only a cylinder fit on a file
    // without normals needs a cloud of its own, to carry the estimated normals.
    std::optional<PointCloud> with_normals;
    if (needs_normals(o.model) && !input.cloud().has_normals()) {
        if (input.cloud().size() >= 3) {
            const Stopwatch normals_clock;
            spatial::KnnNormalOptions kn;
            kn.k = Index(std::min<Index>(Index(o.normal_neighbours), input.cloud().size()));
            if (kn.k >= 3) {
                with_normals = input.cloud();
                with_normals->set_normals(spatial::estimate_normals(*with_normals, kn).normals);
            }
            doc["normals"] = "estimated, k-nearest PCA, k = " + std::to_string(kn.k);
            doc["normals_ms"] = normals_clock.elapsed_ms();
        }
    } else if (needs_normals(o.model)) {
        doc["normals"] = "from the input";
    }
    const PointCloud& cloud = with_normals ? *with_normals : input.cloud();
    const double threshold = threshold_for(o, engine);
    doc["threshold"] = threshold;  // the flag's value, or the engine's default (magsac: sigma_max)
    const ConsensusOptions consensus(threshold, o.confidence, o.max_iterations);
    const bool axis = !o.axis_text.empty();
    const Eigen::Vector3d axis_dir = axis ? parse_direction(o.axis_text, "--axis") : Eigen::Vector3d::UnitZ();
    const double max_angle = axis ? deg_to_rad(*o.max_angle_deg) : 0.0;
    const bool radius = o.radius_min || o.radius_max;
    const double r_min = o.radius_min.value_or(0.0), r_max = o.radius_max.value_or(1e9);
    const bool prosac_order = o.sampler.empty() ? engine == "prosac" : o.sampler == "prosac";
    const std::vector<float> quality = prosac_order ? range_quality(cloud) : std::vector<float>{};
    // The default sampler and verification take fit_with's usual path (the same result as before these flags).
    const bool policies = !o.sampler.empty() || o.verify != "bailout" || engine == "magsac";
    const PolicyChoice choice{o.sampler.empty() ? SamplerChoice::Default : sampler_from_string(o.sampler), verification_from_string(o.verify)};
    std::vector<Index> inliers;

    // The constraint's type differs per combination of flags: one generic body.
    const auto consensus_fit = [&](auto model_tag, const auto& constraint) {
        using Model = typename decltype(model_tag)::type;
        Result<Model> r;
        if (policies) {
            const RobustEstimator e = robust_estimator_from_string(engine);
            if constexpr (std::is_same_v<Model, Plane<float>>)
                r = o.refiner == LeastSquares::kName ? fit_with<Model, LeastSquares>(e, choice, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality})
                    : o.refiner == NoRefit::kName    ? fit_with<Model, NoRefit>(e, choice, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality})
                                                      : fit_with<Model, LocalOptimization>(e, choice, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality});
            else
                r = fit_with<Model>(e, choice, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality});
        } else if constexpr (std::is_same_v<Model, Plane<float>>) {
            const Estimator e = estimator_from_string(engine);
            r = o.refiner == LeastSquares::kName ? fit_with<Model, LeastSquares>(e, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality})
                : o.refiner == NoRefit::kName    ? fit_with<Model, NoRefit>(e, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality})
                                                  : fit_with<Model, LocalOptimization>(e, cloud, consensus, o.seed, constraint, EstimatorInputs{&quality});
        } else {
            r = fit_with<Model>(estimator_from_string(engine), cloud, consensus, o.seed, constraint, EstimatorInputs{&quality});
        }
        inliers = r.inliers;
        return result_json(r);
    };
    const auto with_constraints = [&](auto model_tag) {
        using Model = typename decltype(model_tag)::type;
        if constexpr (std::is_same_v<Model, BoxModel>) {
            return axis ? consensus_fit(model_tag, BoxAxisNear(axis_dir, max_angle)) : consensus_fit(model_tag, NoConstraint{});
        } else if constexpr (std::is_same_v<Model, SphereModel>) {
            return radius ? consensus_fit(model_tag, RadiusRange(r_min, r_max)) : consensus_fit(model_tag, NoConstraint{});
        } else if constexpr (std::is_same_v<Model, CylinderModel> || std::is_same_v<Model, CircleModel>) {
            if (axis && radius) return consensus_fit(model_tag, DirectionNearAxis(axis_dir, max_angle) && RadiusRange(r_min, r_max));
            if (radius) return consensus_fit(model_tag, RadiusRange(r_min, r_max));
            return axis ? consensus_fit(model_tag, DirectionNearAxis(axis_dir, max_angle)) : consensus_fit(model_tag, NoConstraint{});
        } else {
            return axis ? consensus_fit(model_tag, DirectionNearAxis(axis_dir, max_angle)) : consensus_fit(model_tag, NoConstraint{});
        }
    };
    nlohmann::json fit;
    const Stopwatch fit_clock;  // from here to the result: "time_ms"
    if (engine == "rht") {
        const Result<Plane<float>> r = axis ? randomized_hough_plane(cloud, threshold, o.max_iterations, o.seed, DirectionNearAxis(axis_dir, max_angle))
                                            : randomized_hough_plane(cloud, threshold, o.max_iterations, o.seed);
        inliers = r.inliers;
        fit = result_json(r);
    } else if (engine == "lsq") {
        if (o.model == "plane") {
            const Result<Plane<float>> r = least_squares_plane_result(cloud, threshold);
            inliers = r.inliers;
            fit = result_json(r);
        } else {
            const Result<CylinderModel> r = least_squares_cylinder_result<CylinderModel>(cloud, threshold);
            inliers = r.inliers;
            fit = result_json(r);
        }
    } else if (o.model == "plane") {
        fit = with_constraints(std::common_type<Plane<float>>{});
    } else if (o.model == "cylinder") {
        fit = with_constraints(std::common_type<CylinderModel>{});
    } else if (o.model == "sphere") {
        fit = with_constraints(std::common_type<SphereModel>{});
    } else if (o.model == "cone") {
        fit = with_constraints(std::common_type<ConeModel>{});
    } else if (o.model == "line") {
        fit = with_constraints(std::common_type<LineModel>{});
    } else if (o.model == "circle") {
        fit = with_constraints(std::common_type<CircleModel>{});
    } else {
        fit = with_constraints(std::common_type<BoxModel>{});
    }
    const double fit_ms = fit_clock.elapsed_ms();
    doc.update(fit);
    doc["engine"] = engine;
    doc["refiner"] = refiner_name(engine, o.model, o.refiner);
    doc["time_ms"] = fit_ms;
    doc["total_ms"] = input.load_ms + total_clock.elapsed_ms();
    CommandOutput out{doc, Overlay(input.cloud().size())};
    out.overlay.mark(inliers, class_of(o.model), 1);
    return out;
}

std::string FitCommand::summary(const nlohmann::json& doc) const {
    char tail[160];
    std::snprintf(tail, sizeof tail, "%zu inliers, %zu iterations (%s), %.2f ms", doc["inliers"].get<std::size_t>(),
                  doc["iterations"].get<std::size_t>(), doc["stop_reason"].get<std::string>().c_str(), doc["time_ms"].get<double>());
    const std::string head = doc["input"].get<std::string>() + ": " + doc["engine"].get<std::string>() + " ";
    const auto& m = doc["model"];
    if (m.is_null()) return head + "found no " + options.model + ": " + doc.value("message", std::string()) + "; " + tail;
    std::string s = head + m["type"].get<std::string>();
    char buf[160];
    if (m["type"] == "plane") {
        std::snprintf(buf, sizeof buf, " offset %+.4f m", m["offset"].is_number() ? m["offset"].get<double>() : NAN);
        s += " normal " + format_vector(m["normal"]) + buf;
    } else if (m["type"] == "cylinder") {
        std::snprintf(buf, sizeof buf, " radius %.4f m", m["radius"].is_number() ? m["radius"].get<double>() : NAN);
        s += " axis " + format_vector(m["axis"]) + " through " + format_vector(m["axis_point"]) + buf;
    } else if (m["type"] == "sphere" || m["type"] == "circle") {
        std::snprintf(buf, sizeof buf, " radius %.4f m", m["radius"].is_number() ? m["radius"].get<double>() : NAN);
        s += " center " + format_vector(m["center"]) + (m.contains("normal") ? " normal " + format_vector(m["normal"]) : std::string()) + buf;
    } else if (m["type"] == "cone") {
        std::snprintf(buf, sizeof buf, " half-angle %.2f deg", m["half_angle_deg"].is_number() ? m["half_angle_deg"].get<double>() : NAN);
        s += " apex " + format_vector(m["apex"]) + " axis " + format_vector(m["axis"]) + buf;
    } else if (m["type"] == "line") {
        s += " through " + format_vector(m["point"]) + " direction " + format_vector(m["direction"]);
    } else {
        s += " center " + format_vector(m["center"]) + " size " + (m["size"].is_null() ? std::string("unbounded") : format_vector(m["size"]));
    }
    return s + ", " + tail;
}

std::unique_ptr<Command> add_fit_command(CLI::App& parent) { return attach_command<FitCommand>(parent, "fit"); }

}  // namespace shapesac::cli
