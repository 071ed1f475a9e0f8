// shapesac/adapters/ros_node_core.hpp — everything of the ROS node but the
// subscription glue, with no ROS header: parameters, a latest-only frame
// slot, the worker thread, the pipelines, the outputs and the diagnostics.
// examples/ros/shapesac_node.cpp connects it to roscpp; a ROS 2 node needs
// only its own glue.
//
// Needs nlohmann-json (the JSON output, shapesac/io/result_json.hpp) and
// threads; header-only like the rest of the library.
//
//   adapters::NodeConfig cfg = adapters::node_config_from(params);   // throws naming the parameter
//   adapters::NodeCore core(cfg, [&](const adapters::NodeOutput& out) { publish(out); });
//   core.submit(adapters::point_cloud2_input(msg_ptr, frame_id, stamp));    // never blocks
//   core.set_imu_acceleration(a);                                          // sensor_msgs/Imu linear_acceleration
//
// Real-time behaviour: one frame is processed at a time in the worker
// thread; a frame that arrives while another waits replaces it (the waiting
// one counts as dropped), so the queue never grows and the result is always
// of the newest frame the node could take.
#pragma once

#include <shapesac/adapters/point_cloud2.hpp>
#include <shapesac/adapters/ros_node_config.hpp>  // NodeConfig, node_config_from
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/consensus/refinement/refiners.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/io/result_json.hpp>
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>
#include <shapesac/spatial/plane_hull.hpp>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace shapesac::adapters {

/// The stamp of a message header (ROS 1 and ROS 2 alike: seconds, nanoseconds).
struct NodeStamp {
    std::int64_t sec = 0;
    std::uint32_t nsec = 0;
    bool operator==(const NodeStamp& o) const noexcept { return sec == o.sec && nsec == o.nsec; }
};

/// One frame handed to the node. `decode` turns the message into a cloud in
/// the worker thread (so the subscription callback only stores a pointer) and
/// throws InvalidArgument naming what is wrong with the message.
struct NodeInput {
    std::string frame_id;
    NodeStamp stamp;
    std::function<io::CloudData()> decode;
    /// Gravity measured with this frame (the glue pairs Imu and cloud by
    /// stamp); unset: the latest set_imu_acceleration.
    std::optional<Eigen::Vector3d> gravity;
};

/// A frame from a PointCloud2-shaped message (sensor_msgs/PointCloud2 of ROS 1
/// or ROS 2), kept alive by its shared pointer (boost's in ROS 1, std's in
/// ROS 2) until the worker decodes it.
template <class MsgPtr>
NodeInput point_cloud2_input(MsgPtr msg, std::string frame_id, NodeStamp stamp) {
    NodeInput in;
    in.frame_id = std::move(frame_id);
    in.stamp = stamp;
    in.decode = [msg = std::move(msg)]() { return from_point_cloud2(*msg); };
    return in;
}

/// A marker of the result, in the input's frame (visualization_msgs/Marker's terms).
struct NodeMarker {
    enum class Type {
        LineStrip,
        Cylinder,
        Cube,
        // The earlier spellings, kept for existing code.
        line_strip [[deprecated("use NodeMarker::Type::LineStrip")]] = LineStrip,
        cylinder [[deprecated("use NodeMarker::Type::Cylinder")]] = Cylinder,
        cube [[deprecated("use NodeMarker::Type::Cube")]] = Cube
    };
    Type type = Type::Cube;
    std::string ns;  ///< "table", "cups", "boxes", "cylinders"
    int id = 0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< a cylinder's axis is its local z
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();                   ///< metres: diameter x, diameter y, length / box size; line width in x
    std::array<float, 4> rgba{1, 1, 1, 1};
    std::vector<Eigen::Vector3d> points;  ///< LineStrip: the closed table outline
};

enum class NodeLevel {
    Ok,
    Warn,
    Error,
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    ok [[deprecated("use NodeLevel::Ok")]] = Ok,
    warn [[deprecated("use NodeLevel::Warn")]] = Warn,
    error [[deprecated("use NodeLevel::Error")]] = Error
};

inline const char* to_string(NodeLevel l) noexcept { return l == NodeLevel::Ok ? "ok" : l == NodeLevel::Warn ? "warn" : "error"; }

/// What the node says about one frame, and its counters since it started.
struct NodeDiagnostics {
    NodeLevel level = NodeLevel::Ok;
    std::string message;       ///< what was wrong (error: the input; warn: over budget, nothing found)
    std::string stop_reason;   ///< plane: the engine's; table/objects: found / not_found; ground: found / failed; rejected
    double processing_ms = 0;  ///< decode + pipeline + outputs, in the worker
    std::optional<double> time_budget_ms;
    std::uint64_t received = 0;   ///< frames submitted
    std::uint64_t processed = 0;  ///< frames run through the pipeline
    std::uint64_t dropped = 0;    ///< frames replaced in the slot before the worker took them
    std::uint64_t rejected = 0;   ///< frames whose message was unusable
};

/// Everything the node publishes for one frame; frame_id and stamp are the input's.
struct NodeOutput {
    std::string frame_id;
    NodeStamp stamp;
    bool processed = false;  ///< false: the input was rejected (diagnostics say why); nothing else is set
    /// The tool's document for the pipeline (`shapesac <pipeline> --json`
    /// keys; plane: `shapesac fit --model plane`) plus "frame_id", "stamp"
    /// ([sec, nsec]) and "pipeline", in place of the tool's "input".
    std::string json;
    /// plane / table / objects' table / ground: n.p + d = 0, n toward the sensor.
    std::optional<Eigen::Vector4d> plane;
    std::vector<NodeMarker> markers;  ///< table outline, cylinders, boxes, unidentified objects (table and objects)
    /// The inlier points with a `label` channel: 1 the plane (table, ground
    /// band), 2.. the objects in the order of the JSON's "objects", then its "unidentified".
    PointCloud inliers;
    io::PointFields inlier_fields;
    NodeDiagnostics diagnostics;
};

namespace detail {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Copies `indices` of `cloud` into `out` with `label`.
inline void append_labelled(const PointCloud& cloud, const std::vector<Index>& indices, std::uint32_t label, std::vector<Eigen::Vector3f>& pts,
                            std::vector<std::uint32_t>& labels) {
    for (const Index i : indices) {
        if (i >= cloud.size()) continue;
        pts.push_back(cloud.point(i));
        labels.push_back(label);
    }
}

inline void set_inliers(NodeOutput& out, const std::vector<Eigen::Vector3f>& pts, std::vector<std::uint32_t> labels) {
    PointMatrix m(Eigen::Index(pts.size()), 3);
    for (std::size_t k = 0; k < pts.size(); ++k) m.row(Eigen::Index(k)) = pts[k].transpose();
    out.inliers = PointCloud(m);
    out.inlier_fields = io::PointFields{};
    out.inlier_fields.label = std::move(labels);
}

/// The table's convex outline (spatial::plane_hull) as a closed line strip.
inline std::optional<NodeMarker> table_outline(const PointCloud& cloud, const pipelines::TablePlaneResult& t) {
    if (!t.found() || t.inliers.size() < 3) return std::nullopt;
    const std::vector<Index>& pts = t.sampled_inliers.empty() ? t.inliers : t.sampled_inliers;
    const spatial::PlaneHull hull = spatial::plane_hull(cloud, pts, t.plane->normal(), t.plane->offset());
    if (hull.polygon_3d.size() < 3) return std::nullopt;
    NodeMarker m;
    m.type = NodeMarker::Type::LineStrip;
    m.ns = "table";
    m.scale = Eigen::Vector3d(0.01, 0, 0);  // a 1 cm line: visible at a table's distance, below a cup's size
    m.rgba = {0.9f, 0.1f, 0.1f, 1.0f};      // red, as the papers' figures and the tool's drawing
    for (const auto& p : hull.polygon_3d) m.points.push_back(p.cast<double>());
    m.points.push_back(m.points.front());
    return m;
}

inline NodeMarker object_marker(const pipelines::DetectedObject& o, int id) {
    NodeMarker m;
    m.id = id;
    m.position = o.center.cast<double>();
    if (o.shape == pipelines::SolidShape::Cylinder) {
        m.type = NodeMarker::Type::Cylinder;
        m.ns = o.label == pipelines::ObjectLabel::Cup ? "cups" : "cylinders";
        m.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), o.axis.cast<double>().normalized());
        m.scale = Eigen::Vector3d(2.0 * o.radius, 2.0 * o.radius, double(o.size.z()));
        m.rgba = {0.1f, 0.8f, 0.2f, 0.8f};  // green, as the tool's drawing
    } else {
        m.type = NodeMarker::Type::Cube;
        m.ns = "boxes";
        Eigen::Matrix3d r = o.rotation.cast<double>();
        if (r.determinant() < 0) r.col(2) = -r.col(2);  // a quaternion needs a proper rotation
        m.orientation = Eigen::Quaterniond(r).normalized();
        m.scale = o.size.cast<double>();
        m.rgba = {0.1f, 0.3f, 0.9f, 0.8f};  // blue
    }
    return m;
}

/// An object that is neither cuboid nor cylinder: its footprint's box, up from the table.
inline NodeMarker unidentified_marker(const pipelines::UnidentifiedObject& o, int id) {
    NodeMarker m;
    m.id = id;
    m.position = o.center.cast<double>();
    m.type = NodeMarker::Type::Cube;
    m.ns = "unidentified";
    Eigen::Matrix3d r = o.rotation.cast<double>();
    if (r.determinant() < 0) r.col(2) = -r.col(2);
    m.orientation = Eigen::Quaterniond(r).normalized();
    m.scale = o.size.cast<double>();
    m.rgba = {0.9f, 0.75f, 0.15f, 0.6f};  // yellow, as the tool's drawing
    return m;
}

}  // namespace detail

/// The pipelines behind the node. `process` is synchronous and deterministic
/// (same frame, same settings, same output but the times); the worker calls it.
class NodeCore {
public:
    using Sink = std::function<void(const NodeOutput&)>;

    /// Starts the worker thread; `sink` is called from it, once per frame taken.
    NodeCore(NodeConfig config, Sink sink) : config_(std::move(config)), sink_(std::move(sink)) {
        worker_ = std::thread([this] { run(); });
    }
    ~NodeCore() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        if (worker_.joinable()) worker_.join();
    }
    NodeCore(const NodeCore&) = delete;
    NodeCore& operator=(const NodeCore&) = delete;

    const NodeConfig& config() const noexcept { return config_; }

    /// Hands a frame to the worker and returns at once. A frame still waiting
    /// in the slot is replaced and counted as dropped.
    void submit(NodeInput input) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            ++counters_.received;
            if (pending_) ++counters_.dropped;
            pending_ = std::move(input);
        }
        wake_.notify_all();
    }

    /// The accelerometer of a sensor_msgs/Imu in the cloud's frame: at rest it
    /// reads the reaction to gravity (REP 145: +9.81 m/s^2 up), so gravity is
    /// -a/|a|. Used by the ground pipeline (paper 002's IMU) and the table
    /// pipelines (in place of the pitch window) from the next frame on. The
    /// sensor's own acceleration is taken as small against g. Returns false
    /// (and ignores it) for a zero or non-finite reading.
    bool set_imu_acceleration(const Eigen::Vector3d& a) {
        if (!a.allFinite() || !(a.norm() > 1e-6)) return false;
        std::lock_guard<std::mutex> lock(mutex_);
        imu_gravity_ = -a.normalized();
        return true;
    }

    /// The counters now (the last frame's other fields).
    NodeDiagnostics counters() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return counters_;
    }

    /// Blocks until no frame waits and none is being processed, or `timeout` passes.
    bool wait_idle(std::chrono::milliseconds timeout) {
        std::unique_lock<std::mutex> lock(mutex_);
        return idle_.wait_for(lock, timeout, [this] { return !pending_ && !busy_; });
    }

    /// Runs one frame through the pipeline (the worker's body; public for
    /// tests and for callers without a thread). Counters are not touched.
    NodeOutput process(const NodeInput& input, const std::optional<Eigen::Vector3d>& imu_gravity = std::nullopt) const {
        const auto t0 = std::chrono::steady_clock::now();
        NodeOutput out;
        out.frame_id = input.frame_id;
        out.stamp = input.stamp;
        out.diagnostics.time_budget_ms = config_.time_budget_ms;
        io::CloudData data;
        try {
            if (!input.decode) shapesac::detail::throw_invalid("the frame has no message");
            data = input.decode();
        } catch (const std::exception& e) {
            return rejected(std::move(out), e.what(), t0);
        }
        const PointCloud& cloud = data.cloud;
        if (cloud.size() == 0) return rejected(std::move(out), "the cloud has no finite x/y/z point (empty, or NaN everywhere)", t0);
        nlohmann::json doc;
        switch (config_.pipeline) {
            case NodePipeline::Plane: doc = run_plane(cloud, out); break;
            case NodePipeline::Table: doc = run_table(cloud, out, imu_gravity); break;
            case NodePipeline::Objects: doc = run_objects(cloud, out, imu_gravity); break;
            case NodePipeline::Ground: doc = run_ground(cloud, out, imu_gravity); break;
        }
        doc["frame_id"] = out.frame_id;
        doc["stamp"] = nlohmann::json::array({out.stamp.sec, out.stamp.nsec});
        doc["pipeline"] = to_string(config_.pipeline);
        out.json = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        out.processed = true;
        out.diagnostics.processing_ms = detail::ms_since(t0);
        if (config_.time_budget_ms && out.diagnostics.processing_ms > *config_.time_budget_ms) {
            out.diagnostics.level = NodeLevel::Warn;
            out.diagnostics.message = "over budget: " + std::to_string(out.diagnostics.processing_ms) + " ms > time_budget_ms " +
                                      std::to_string(*config_.time_budget_ms) + (out.diagnostics.message.empty() ? "" : "; " + out.diagnostics.message);
        }
        return out;
    }

private:
    NodeOutput rejected(NodeOutput out, const std::string& why, std::chrono::steady_clock::time_point t0) const {
        out.processed = false;
        out.diagnostics.level = NodeLevel::Error;
        out.diagnostics.message = "frame rejected: " + why;
        out.diagnostics.stop_reason = "rejected";
        out.diagnostics.processing_ms = detail::ms_since(t0);
        return out;
    }

    nlohmann::json run_plane(const PointCloud& cloud, NodeOutput& out) const {
        const PlaneFitSettings& p = config_.plane;
        ConsensusOptions consensus(p.threshold, p.confidence, p.max_iterations);
        consensus.time_budget_ms = config_.time_budget_ms;
        // PROSAC's quality without a sensor confidence: 1/range^2 (the tool's
        // choice; depth noise grows with z^2, Khoshelham & Elberink 2012).
        std::vector<float> quality;
        if (p.estimator == Estimator::Prosac) {
            quality.resize(std::size_t(cloud.size()));
            for (Index i = 0; i < cloud.size(); ++i) {
                const float r2 = cloud.point(i).squaredNorm();
                quality[std::size_t(i)] = r2 > 0 ? 1.0f / r2 : 0.0f;
            }
        }
        const EstimatorInputs inputs{&quality};
        const auto fit = [&](const auto& constraint) {
            if (p.refiner == LeastSquares::kName) return fit_with<Plane<float>, LeastSquares>(p.estimator, cloud, consensus, config_.seed, constraint, inputs);
            if (p.refiner == NoRefit::kName) return fit_with<Plane<float>, NoRefit>(p.estimator, cloud, consensus, config_.seed, constraint, inputs);
            return fit_with<Plane<float>, LocalOptimization>(p.estimator, cloud, consensus, config_.seed, constraint, inputs);
        };
        const Result<Plane<float>> r = p.axis ? fit(DirectionNearAxis(*p.axis, p.max_angle_deg * 3.14159265358979323846 / 180.0)) : fit(NoConstraint{});
        nlohmann::json doc = io::fit_result_json(r);
        doc["engine"] = to_string(p.estimator);
        doc["refiner"] = p.refiner;
        doc["threshold"] = p.threshold;  // the tool's key: the value the fit ran at
        out.diagnostics.stop_reason = to_string(r.stop_reason);
        if (r.found()) {
            Plane<float> pl = *r.model;
            if (pl.offset() < 0) pl = pl.flipped();  // toward the sensor, as the other pipelines
            out.plane = Eigen::Vector4d(pl.normal().x(), pl.normal().y(), pl.normal().z(), pl.offset());
            std::vector<Eigen::Vector3f> pts;
            std::vector<std::uint32_t> labels;
            detail::append_labelled(cloud, r.inliers, 1, pts, labels);
            detail::set_inliers(out, pts, std::move(labels));
        } else {
            out.diagnostics.level = NodeLevel::Warn;
            out.diagnostics.message = "no plane: " + r.message;
        }
        return doc;
    }

    pipelines::TablePlaneOptions table_options(const std::optional<Eigen::Vector3d>& imu_gravity) const {
        pipelines::TablePlaneOptions t = config_.objects.table;
        if (imu_gravity) t.gravity = *imu_gravity;
        return t;
    }

    void table_outputs(const PointCloud& cloud, const pipelines::TablePlaneResult& t, NodeOutput& out, std::vector<Eigen::Vector3f>& pts,
                       std::vector<std::uint32_t>& labels) const {
        if (!t.found()) return;
        out.plane = Eigen::Vector4d(t.plane->normal().x(), t.plane->normal().y(), t.plane->normal().z(), t.plane->offset());
        if (auto m = detail::table_outline(cloud, t)) out.markers.push_back(std::move(*m));
        detail::append_labelled(cloud, t.inliers, 1, pts, labels);
    }

    nlohmann::json run_table(const PointCloud& cloud, NodeOutput& out, const std::optional<Eigen::Vector3d>& imu_gravity) const {
        const auto r = pipelines::detect_table_plane(cloud, table_options(imu_gravity));
        std::vector<Eigen::Vector3f> pts;
        std::vector<std::uint32_t> labels;
        table_outputs(cloud, r, out, pts, labels);
        detail::set_inliers(out, pts, std::move(labels));
        out.diagnostics.stop_reason = r.found() ? "found" : "not_found";
        if (!r.found()) {
            out.diagnostics.level = NodeLevel::Warn;
            out.diagnostics.message = "no table: " + r.message;
        }
        return io::table_result_json(r);
    }

    nlohmann::json run_objects(const PointCloud& cloud, NodeOutput& out, const std::optional<Eigen::Vector3d>& imu_gravity) const {
        pipelines::TabletopObjectsOptions o = config_.objects;
        o.table = table_options(imu_gravity);
        const auto r = pipelines::detect_tabletop_objects(cloud, o);
        std::vector<Eigen::Vector3f> pts;
        std::vector<std::uint32_t> labels;
        table_outputs(cloud, r.table, out, pts, labels);
        std::uint32_t label = 2;
        int id = 0;
        for (const auto& obj : r.objects) {
            detail::append_labelled(cloud, obj.indices, label++, pts, labels);
            out.markers.push_back(detail::object_marker(obj, id++));
        }
        for (const auto& u : r.unidentified) {
            detail::append_labelled(cloud, u.indices, label++, pts, labels);
            out.markers.push_back(detail::unidentified_marker(u, id++));
        }
        detail::set_inliers(out, pts, std::move(labels));
        out.diagnostics.stop_reason = !r.table.found() ? "not_found" : r.objects.empty() ? "no_objects" : "found";
        if (!r.table.found()) {
            out.diagnostics.level = NodeLevel::Warn;
            out.diagnostics.message = "no table: " + r.table.message;
        }
        return io::objects_result_json(r);
    }

    nlohmann::json run_ground(const PointCloud& cloud, NodeOutput& out, const std::optional<Eigen::Vector3d>& imu_gravity) const {
        pipelines::GroundNormalOptions o = config_.ground;
        bool gravity_given = config_.ground_gravity_given;
        if (imu_gravity) {
            o.gravity = *imu_gravity;
            o.reference = pipelines::InclinationReference::Gravity;
            gravity_given = true;
            // Without a previous normal the best prior a single frame has is
            // -gravity: the ground is level to within alpha_max (paper 002's
            // tracker starts from the same).
            if (!config_.ground_prev_normal_given) o.prev_normal = -*imu_gravity;
        }
        const auto r = pipelines::estimate_ground_normal(cloud, o);
        out.diagnostics.stop_reason = r.failed ? "failed" : "found";
        if (r.failed) {
            out.diagnostics.level = NodeLevel::Warn;
            out.diagnostics.message = "no ground: " + r.message;
        } else {
            out.plane = Eigen::Vector4d(r.normal.x(), r.normal.y(), r.normal.z(), r.offset);
            // The pipeline reports a count, not indices: the points of the frame
            // within the inlier band (at least 2 cm), as the tool's drawing.
            const double band = std::max(o.ransac_threshold, 0.02);
            std::vector<Eigen::Vector3f> pts;
            std::vector<std::uint32_t> labels;
            for (Index i = 0; i < cloud.size(); ++i)
                if (std::abs(r.normal.dot(cloud.point(i).cast<double>()) + r.offset) < band) {
                    pts.push_back(cloud.point(i));
                    labels.push_back(1);
                }
            detail::set_inliers(out, pts, std::move(labels));
        }
        return io::ground_result_json(r, o.method, io::ground_reference_name(gravity_given, config_.ground_prev_normal_given));
    }

    void run() {
        std::unique_lock<std::mutex> lock(mutex_);
        for (;;) {
            wake_.wait(lock, [this] { return stop_ || pending_; });
            if (stop_) return;
            NodeInput input = std::move(*pending_);
            pending_.reset();
            busy_ = true;
            const std::optional<Eigen::Vector3d> gravity = input.gravity ? input.gravity : imu_gravity_;
            lock.unlock();
            NodeOutput out = process(input, gravity);
            lock.lock();
            if (out.processed) ++counters_.processed;
            else ++counters_.rejected;
            NodeDiagnostics& d = out.diagnostics;
            d.received = counters_.received;
            d.processed = counters_.processed;
            d.dropped = counters_.dropped;
            d.rejected = counters_.rejected;
            lock.unlock();
            if (sink_) sink_(out);
            lock.lock();
            busy_ = false;
            if (!pending_) idle_.notify_all();
        }
    }

    NodeConfig config_;
    Sink sink_;
    mutable std::mutex mutex_;
    std::condition_variable wake_, idle_;
    std::optional<NodeInput> pending_;
    std::optional<Eigen::Vector3d> imu_gravity_;
    NodeDiagnostics counters_;
    bool busy_ = false;
    bool stop_ = false;
    std::thread worker_;
};

}  // namespace shapesac::adapters
