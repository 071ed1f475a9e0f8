// The ROS node's core without ROS: parameters with the tool's names and
// defaults, the pipelines on simulated frames (their JSON is the tool's
// vocabulary, checked against the ground truth), bad messages, the
// latest-only slot and the IMU's gravity.
#include "io_test_support.hpp"

// The core writes JSON: without nlohmann-json there is nothing to test.
#if __has_include(<nlohmann/json.hpp>)
#include <shapesac/adapters/ros_node_core.hpp>
#include <shapesac/sim/dataset.hpp>

#include <nlohmann/json.hpp>

#include <future>
#include <map>

using namespace shapesac;
using namespace shapesac::adapters;

namespace {

// Same member names and types as sensor_msgs/PointField and PointCloud2.
struct Field {
    std::string name;
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;
    std::uint32_t count = 0;
};
struct Cloud2 {
    std::uint32_t height = 0, width = 0;
    std::vector<Field> fields;
    bool is_bigendian = false;
    std::uint32_t point_step = 0, row_step = 0;
    std::vector<std::uint8_t> data;
    bool is_dense = false;
};

NodeParameterSource params(std::map<std::string, std::string> m) {
    return [m = std::move(m)](const std::string& name) -> std::optional<std::string> {
        const auto it = m.find(name);
        if (it == m.end()) return std::nullopt;
        return it->second;
    };
}

NodeInput input_of(const PointCloud& cloud, int sec) {
    auto msg = std::make_shared<Cloud2>();
    to_point_cloud2(cloud, io::PointFields{}, *msg);
    return point_cloud2_input(std::shared_ptr<const Cloud2>(msg), "sensor", NodeStamp{sec, 500});
}

NodeInput input_of(Cloud2 msg, int sec) { return point_cloud2_input(std::make_shared<const Cloud2>(std::move(msg)), "sensor", NodeStamp{sec, 0}); }

/// A 1 m x 1 m patch of the plane z = 1, 40 x 40 points.
PointCloud plane_patch() {
    PointMatrix p(1600, 3);
    for (int i = 0; i < 1600; ++i) p.row(i) << float(i % 40) / 40.f - 0.5f, float(i / 40) / 40.f - 0.5f, 1.0f;
    return PointCloud(p);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

nlohmann::json without(nlohmann::json j, std::initializer_list<const char*> keys) {
    for (const char* k : keys) j.erase(k);
    return j;
}

}  // namespace

TEST_CASE("ros node: parameters have the tool's names and defaults; a bad value names its parameter") {
    const NodeConfig d = node_config_from(params({}));
    CHECK(d.pipeline == NodePipeline::Objects);
    CHECK(d.objects.table.threshold == 0.02);
    CHECK(d.objects.table.estimator == Estimator::Msac);
    CHECK(d.objects.object_height_max == 0.30);
    CHECK(!d.time_budget_ms);

    const NodeConfig g = node_config_from(params({{"pipeline", "ground"}, {"gravity", "[0, 0, -2]"}, {"threshold", "0.02"}, {"seed", "7"}}));
    CHECK(g.ground.ransac_threshold == 0.02);
    CHECK(g.ground.gravity.isApprox(-Eigen::Vector3d::UnitZ()));
    CHECK(g.ground_gravity_given);
    CHECK(g.ground.seed == 7);

    const NodeConfig p = node_config_from(params({{"pipeline", "plane"}, {"engine", "prosac"}, {"time_budget_ms", "25"}}));
    CHECK(p.plane.estimator == Estimator::Prosac);
    CHECK(p.plane.threshold == 0.02);
    CHECK(*p.time_budget_ms == 25.0);

    const auto fails_naming = [](std::map<std::string, std::string> m, const std::string& name) {
        try {
            (void)node_config_from(params(std::move(m)));
        } catch (const InvalidArgument& e) {
            CHECK_MESSAGE(std::string(e.what()).find(name) != std::string::npos, e.what());
            return;
        }
        FAIL("no error for " << name);
    };
    fails_naming({{"pipeline", "shapes3"}}, "pipeline");
    fails_naming({{"threshold", "two cm"}}, "threshold");
    fails_naming({{"engine", "magic"}}, "engine");
    fails_naming({{"pipeline", "ground"}, {"gravity", "0,0,0"}}, "gravity");
    fails_naming({{"pipeline", "ground"}, {"method", "best"}}, "method");
    fails_naming({{"pipeline", "plane"}, {"axis", "0,0,1"}}, "max_angle_deg");
    fails_naming({{"time_budget_ms", "-1"}}, "time_budget_ms");
    fails_naming({{"pitch_min_deg", "70"}}, "pitch");
}

TEST_CASE("ros node: a simulated Kinect frame gives the tool's objects document, markers and labelled inliers") {
    const sim::DatasetSample s = sim::make_sample(sim::DatasetKind::Tabletop, 1, 0, 1);
    const NodeConfig cfg = node_config_from(params({{"pipeline", "objects"}}));
    const NodeCore core(cfg, nullptr);
    const NodeOutput out = core.process(input_of(s.cloud, 42));
    REQUIRE(out.processed);
    CHECK(out.frame_id == "sensor");
    CHECK(out.stamp == NodeStamp{42, 500});
    const nlohmann::json doc = nlohmann::json::parse(out.json);
    CHECK(doc["frame_id"] == "sensor");
    CHECK(doc["stamp"] == nlohmann::json::array({42, 500}));
    CHECK(doc["pipeline"] == "objects");
    // The same keys and values as `shapesac objects --json` (the library run directly).
    const auto direct = pipelines::detect_tabletop_objects(s.cloud, cfg.objects);
    CHECK(without(doc, {"frame_id", "stamp", "pipeline", "time_ms"}) == without(io::objects_result_json(direct), {"time_ms"}));
    // Against the truth: the table normal within 2 degrees, every object near a true one.
    REQUIRE(s.truth.table_plane);
    REQUIRE(out.plane);
    CHECK(angle_deg(out.plane->head<3>(), s.truth.table_plane->normal) < 2.0);
    REQUIRE(!direct.objects.empty());
    for (const auto& o : direct.objects) {
        double nearest = 1e9;
        for (const auto& t : s.truth.objects) nearest = std::min(nearest, (t.centre - o.center.cast<double>()).norm());
        CHECK(nearest < 0.05);
    }
    REQUIRE(out.markers.size() == 1 + direct.objects.size());
    CHECK(out.markers[0].type == NodeMarker::Type::LineStrip);
    CHECK(out.markers[0].points.size() >= 4);
    CHECK(out.markers[0].points.front() == out.markers[0].points.back());
    // Inliers: the table's (label 1), then each object's (2, 3, ...).
    std::size_t expected = direct.table.inliers.size();
    for (const auto& o : direct.objects) expected += o.indices.size();
    CHECK(std::size_t(out.inliers.size()) == expected);
    REQUIRE(out.inlier_fields.label.size() == expected);
    CHECK(out.inlier_fields.label.front() == 1);
    CHECK(out.inlier_fields.label.back() == std::uint32_t(1 + direct.objects.size()));
    CHECK(out.diagnostics.level == NodeLevel::Ok);
    CHECK(out.diagnostics.stop_reason == "found");
}

TEST_CASE("ros node: bad messages are rejected with a diagnostic naming the defect and the node keeps serving") {
    std::vector<NodeOutput> outs;
    std::mutex m;
    NodeCore core(node_config_from(params({{"pipeline", "plane"}})), [&](const NodeOutput& o) {
        std::lock_guard<std::mutex> lock(m);
        outs.push_back(o);
    });
    const std::vector<std::pair<Cloud2, std::string>> bad = [] {
        std::vector<std::pair<Cloud2, std::string>> b;
        b.push_back({Cloud2{}, "no finite"});  // empty
        Cloud2 no_xyz;
        to_point_cloud2(plane_patch(), io::PointFields{}, no_xyz);
        for (auto& f : no_xyz.fields) f.name = "u" + f.name;
        b.push_back({no_xyz, "x, y and z"});
        PointMatrix nan = PointMatrix::Constant(100, 3, std::numeric_limits<float>::quiet_NaN());
        Cloud2 nan_only;
        to_point_cloud2(PointCloud(PointMatrix(0, 3)), io::PointFields{}, nan_only);
        nan_only.width = 100;
        nan_only.height = 1;
        nan_only.row_step = nan_only.point_step * 100;
        nan_only.data.assign(std::size_t(nan_only.row_step), 0);
        for (std::size_t k = 0; k + 4 <= nan_only.data.size(); k += 4) std::memcpy(&nan_only.data[k], &nan(0, 0), 4);
        b.push_back({nan_only, "no finite"});
        Cloud2 wide;
        to_point_cloud2(plane_patch(), io::PointFields{}, wide);
        wide.width = 4000000000u;  // absurd: the data holds 1600 points
        b.push_back({wide, "exceeds"});
        return b;
    }();
    for (std::size_t k = 0; k < bad.size(); ++k) {
        core.submit(input_of(bad[k].first, int(k)));
        REQUIRE(core.wait_idle(std::chrono::seconds(20)));  // one at a time: none is dropped
    }
    core.submit(input_of(plane_patch(), 9));
    REQUIRE(core.wait_idle(std::chrono::seconds(20)));
    std::lock_guard<std::mutex> lock(m);
    REQUIRE(outs.size() == bad.size() + 1);
    for (std::size_t k = 0; k < bad.size(); ++k) {
        CHECK(!outs[k].processed);
        CHECK(outs[k].diagnostics.level == NodeLevel::Error);
        CHECK(outs[k].diagnostics.stop_reason == "rejected");
        CHECK_MESSAGE(outs[k].diagnostics.message.find(bad[k].second) != std::string::npos, outs[k].diagnostics.message);
        CHECK(outs[k].json.empty());
    }
    const NodeOutput& last = outs.back();
    REQUIRE(last.processed);
    REQUIRE(last.plane);
    CHECK(angle_deg(last.plane->head<3>(), -Eigen::Vector3d::UnitZ()) < 0.5);  // toward the sensor at the origin
    CHECK(std::abs((*last.plane)(3) - 1.0) < 1e-3);
    CHECK(last.inliers.size() == 1600);
    CHECK(last.diagnostics.rejected == 4);
    CHECK(last.diagnostics.processed == 1);
    CHECK(last.diagnostics.dropped == 0);
    CHECK(nlohmann::json::parse(last.json)["model"]["type"] == "plane");
}

TEST_CASE("ros node: a frame that arrives while one waits replaces it (latest-only slot)") {
    std::vector<NodeStamp> seen;
    std::mutex m;
    NodeCore core(node_config_from(params({{"pipeline", "plane"}})), [&](const NodeOutput& o) {
        std::lock_guard<std::mutex> lock(m);
        seen.push_back(o.stamp);
    });
    std::promise<void> started, release;
    std::shared_future<void> go = release.get_future().share();
    NodeInput first = input_of(plane_patch(), 1);
    auto decode = first.decode;
    first.decode = [&started, go, decode]() {
        started.set_value();
        go.wait();  // the worker is busy with frame 1 while 2 and 3 arrive
        return decode();
    };
    core.submit(std::move(first));
    started.get_future().wait();
    core.submit(input_of(plane_patch(), 2));
    core.submit(input_of(plane_patch(), 3));  // replaces 2
    release.set_value();
    REQUIRE(core.wait_idle(std::chrono::seconds(20)));
    std::lock_guard<std::mutex> lock(m);
    REQUIRE(seen.size() == 2);
    CHECK(seen[0].sec == 1);
    CHECK(seen[1].sec == 3);
    const NodeDiagnostics c = core.counters();
    CHECK(c.received == 3);
    CHECK(c.dropped == 1);
    CHECK(c.processed == 2);
}

TEST_CASE("ros node: the ground pipeline takes gravity from the Imu's acceleration") {
    const sim::LidarSequence seq = sim::lidar_run_sequence(5, 0, 4);  // experiment A, a flat hallway
    const sim::DatasetSample s = sim::make_lidar_sample(seq, 2, 5, 2);
    REQUIRE(s.truth.ground_normal);
    NodeCore core(node_config_from(params({{"pipeline", "ground"}})), nullptr);
    CHECK(!core.set_imu_acceleration(Eigen::Vector3d::Zero()));
    // REP 145: at rest the accelerometer reads +g against gravity.
    const Eigen::Vector3d accel = -9.81 * s.truth.gravity;
    const NodeOutput out = core.process(input_of(s.cloud, 1), -accel.normalized());
    REQUIRE(out.processed);
    const nlohmann::json doc = nlohmann::json::parse(out.json);
    CHECK(doc["reference"] == "gravity");
    CHECK(doc["failed"] == false);
    REQUIRE(out.plane);
    CHECK(angle_deg(out.plane->head<3>(), *s.truth.ground_normal) < 1.0);
    // Without it the sensor is taken as level: the rolling sphere's frame is not.
    const NodeOutput level = core.process(input_of(s.cloud, 1));
    CHECK(nlohmann::json::parse(level.json)["reference"] == "sensor_z");
}

#endif  // nlohmann-json
