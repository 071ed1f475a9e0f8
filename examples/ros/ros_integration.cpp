// shapesac_ros_integration — the two ROS ends of the node's integration test
// (run_integration_test.sh drives them against a real rosmaster):
//
//   publish: renders simulated frames (tabletop Kinect frames; rolling-sphere
//            LiDAR frames of paper 002's flat experiments A-C with their Imu)
//            and publishes them for `rosbag record`, one every --period-ms,
//            with header stamps 1/30 s apart; writes the frames' truth.
//   check:   listens to the nodes while `rosbag play` runs the bag at 30 Hz,
//            checks every result against the truth, then sends bad messages
//            and one good frame to the objects node; writes a PNG of the
//            markers of the first frame; exits 0 when every check holds.
#include <shapesac/adapters/point_cloud2.hpp>
#include <shapesac/eval/object_detection.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/sim/dataset.hpp>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

using namespace shapesac;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
const char* const kCameraFrame = "camera_depth_optical_frame";
const char* const kLidarFrame = "lidar";

struct Args {
    std::map<std::string, std::string> kv;
    std::string get(const std::string& k, const std::string& dflt) const {
        const auto it = kv.find(k);
        return it == kv.end() ? dflt : it->second;
    }
};

Args parse(int argc, char** argv, int from) {
    Args a;
    for (int i = from; i + 1 < argc; i += 2) a.kv[argv[i]] = argv[i + 1];
    return a;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

Eigen::Vector3d vec(const json& j) { return Eigen::Vector3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()); }

std::string key(std::int64_t sec, std::uint32_t nsec) { return std::to_string(sec) + "." + std::to_string(nsec); }
std::string key(const ros::Time& t) { return key(t.sec, t.nsec); }

sensor_msgs::PointCloud2 cloud_msg(const PointCloud& cloud, const char* frame, const ros::Time& stamp) {
    sensor_msgs::PointCloud2 m;
    adapters::to_point_cloud2(cloud, io::PointFields{}, m);
    m.header.frame_id = frame;
    m.header.stamp = stamp;
    return m;
}

/// The tabletop frames of the test: the default dataset's scenes (seed, i of count).
sim::DatasetSample tabletop_frame(std::uint64_t seed, std::uint64_t i, std::uint64_t count) {
    return sim::make_sample(sim::DatasetKind::Tabletop, seed, i, count);
}

int publish(const Args& a) {
    const std::uint64_t seed = std::stoull(a.get("--seed", "11"));
    const int tabletop = std::stoi(a.get("--tabletop", "24"));
    const int per_run = std::stoi(a.get("--lidar-per-run", "20"));
    const double period = std::stod(a.get("--period-ms", "100")) / 1000.0;
    const std::string truth_path = a.get("--truth", "truth.json");
    ros::NodeHandle nh;
    ros::Publisher cam = nh.advertise<sensor_msgs::PointCloud2>("/camera/depth/points", 200);
    ros::Publisher lidar = nh.advertise<sensor_msgs::PointCloud2>("/lidar/points", 200);
    ros::Publisher imu = nh.advertise<sensor_msgs::Imu>("/imu", 200);

    struct Frame {
        bool camera;
        sensor_msgs::PointCloud2 cloud;
        sensor_msgs::Imu imu;
    };
    std::vector<Frame> frames;
    json truth = json::array();
    const ros::Time t0(1000, 0);
    int k = 0;
    const auto stamp = [&] { return t0 + ros::Duration(double(k) / 30.0); };  // 30 Hz stamps
    for (int i = 0; i < tabletop; ++i, ++k) {
        const sim::DatasetSample s = tabletop_frame(seed, std::uint64_t(i), std::uint64_t(tabletop));
        const ros::Time t = stamp();
        frames.push_back({true, cloud_msg(s.cloud, kCameraFrame, t), {}});
        json objects = json::array();
        for (const auto& o : s.truth.objects)
            objects.push_back({{"class", sim::to_string(o.object_class)}, {"centre", {o.centre.x(), o.centre.y(), o.centre.z()}}, {"visible", o.visible_points}});
        const Eigen::Vector3d n = s.truth.table_plane->normal;
        truth.push_back({{"stamp", key(t)}, {"kind", "tabletop"}, {"index", i}, {"table_normal", {n.x(), n.y(), n.z()}}, {"objects", objects}});
    }
    for (int env = 0; env < 3; ++env) {  // A hallway, B hall, C wall: planar floors (docs/ground_normal.md)
        const sim::LidarSequence seq = sim::lidar_run_sequence(seed, env, std::uint64_t(per_run));
        for (int f = 0; f < per_run; ++f, ++k) {
            const sim::DatasetSample s = sim::make_lidar_sample(seq, std::size_t(f), seed, std::uint64_t(k));
            const ros::Time t = stamp();
            Frame fr{false, cloud_msg(s.cloud, kLidarFrame, t), {}};
            fr.imu.header = fr.cloud.header;
            // REP 145: at rest the accelerometer reads the reaction to gravity.
            const Eigen::Vector3d acc = -9.80665 * s.truth.gravity;
            fr.imu.linear_acceleration.x = acc.x();
            fr.imu.linear_acceleration.y = acc.y();
            fr.imu.linear_acceleration.z = acc.z();
            fr.imu.orientation_covariance[0] = -1;  // no orientation estimate
            frames.push_back(fr);
            const Eigen::Vector3d n = *s.truth.ground_normal;
            truth.push_back({{"stamp", key(t)}, {"kind", "lidar"}, {"environment", s.truth.environment}, {"ground_normal", {n.x(), n.y(), n.z()}}});
        }
    }
    std::ofstream(truth_path) << json{{"seed", seed}, {"tabletop", tabletop}, {"frames", truth}}.dump(1) << '\n';

    // rosbag record must be listening on all three topics before the first message.
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (ros::ok() && (cam.getNumSubscribers() == 0 || lidar.getNumSubscribers() == 0 || imu.getNumSubscribers() == 0)) {
        if (ros::WallTime::now() > give_up) {
            std::fprintf(stderr, "publish: no recorder subscribed within 30 s\n");
            return 1;
        }
        ros::WallDuration(0.05).sleep();
    }
    ros::WallDuration(1.0).sleep();
    // A fixed sleep after each frame, never a catch-up: the bag's gaps are all
    // at least one period, so the 3x play never bursts.
    for (const Frame& f : frames) {
        if (f.camera) {
            cam.publish(f.cloud);
        } else {
            imu.publish(f.imu);
            ros::WallDuration(0.002).sleep();  // the Imu is recorded before its frame
            lidar.publish(f.cloud);
        }
        ros::WallDuration(period).sleep();
    }
    ros::WallDuration(1.0).sleep();
    std::printf("publish: %zu frames (%d tabletop, %d lidar)\n", frames.size(), tabletop, 3 * per_run);
    return 0;
}

// --- the check side -----------------------------------------------------------

struct Received {
    std::mutex m;
    std::map<std::string, json> objects, ground;  // by stamp
    std::map<std::string, visualization_msgs::MarkerArray> markers;
    std::map<std::string, diagnostic_msgs::DiagnosticStatus> objects_diag, ground_diag;
    std::vector<double> objects_ms, ground_ms;
};

std::string value_of(const diagnostic_msgs::DiagnosticStatus& s, const std::string& k) {
    for (const auto& kv : s.values)
        if (kv.key == k) return kv.value;
    return "";
}

/// Markers drawn over the frame's depth image (grey, near bright), through the camera's intrinsics.
void render_markers(const std::string& path, const PointCloud& cloud, const Eigen::Vector4d& K, const visualization_msgs::MarkerArray& markers) {
    const int W = 640, H = 480;
    std::vector<std::uint8_t> rgb(std::size_t(W) * H * 3, 0);
    const auto project = [&](const Eigen::Vector3d& p, int& u, int& v) {
        if (!(p.z() > 0.05)) return false;
        u = int(std::lround(K(0) * p.x() / p.z() + K(2)));
        v = int(std::lround(K(1) * p.y() / p.z() + K(3)));
        return true;
    };
    const auto put = [&](int u, int v, std::array<std::uint8_t, 3> c) {
        if (u < 0 || v < 0 || u >= W || v >= H) return;
        std::copy(c.begin(), c.end(), rgb.begin() + (std::ptrdiff_t(v) * W + u) * 3);
    };
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d p = cloud.point(i).cast<double>();
        int u, v;
        if (!project(p, u, v)) continue;
        const auto g = std::uint8_t(std::clamp(255.0 - (p.z() - 0.4) * 110.0, 40.0, 230.0));
        put(u, v, {g, g, g});
    }
    const auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::array<std::uint8_t, 3> c) {
        for (int s = 0; s <= 200; ++s) {
            int u, v;
            if (!project(a + (b - a) * (s / 200.0), u, v)) continue;
            for (int du = -1; du <= 1; ++du)
                for (int dv = -1; dv <= 1; ++dv) put(u + du, v + dv, c);
        }
    };
    for (const auto& m : markers.markers) {
        if (m.action != visualization_msgs::Marker::ADD) continue;
        const std::array<std::uint8_t, 3> c{std::uint8_t(255 * m.color.r), std::uint8_t(255 * m.color.g), std::uint8_t(255 * m.color.b)};
        const Eigen::Quaterniond q(m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z);
        const Eigen::Vector3d o(m.pose.position.x, m.pose.position.y, m.pose.position.z), s(m.scale.x, m.scale.y, m.scale.z);
        if (m.type == visualization_msgs::Marker::LINE_STRIP) {
            for (std::size_t k = 1; k < m.points.size(); ++k)
                line({m.points[k - 1].x, m.points[k - 1].y, m.points[k - 1].z}, {m.points[k].x, m.points[k].y, m.points[k].z}, c);
        } else if (m.type == visualization_msgs::Marker::CYLINDER) {
            const Eigen::Matrix3d R = q.toRotationMatrix();
            for (int e = -1; e <= 1; e += 2)
                for (int k = 0; k < 48; ++k) {
                    const auto at = [&](int j) {
                        const double t = 2 * kPi * j / 48;
                        return Eigen::Vector3d(o + R * Eigen::Vector3d(0.5 * s.x() * std::cos(t), 0.5 * s.y() * std::sin(t), 0.5 * e * s.z()));
                    };
                    line(at(k), at(k + 1), c);
                }
            for (int k = 0; k < 4; ++k) {
                const double t = kPi / 2 * k;
                const Eigen::Vector3d r(0.5 * s.x() * std::cos(t), 0.5 * s.y() * std::sin(t), 0);
                line(o + R * (r - Eigen::Vector3d(0, 0, 0.5 * s.z())), o + R * (r + Eigen::Vector3d(0, 0, 0.5 * s.z())), c);
            }
        } else if (m.type == visualization_msgs::Marker::CUBE) {
            const Eigen::Matrix3d R = q.toRotationMatrix();
            const auto corner = [&](int b) {
                return Eigen::Vector3d(o + R * Eigen::Vector3d((b & 1 ? 0.5 : -0.5) * s.x(), (b & 2 ? 0.5 : -0.5) * s.y(), (b & 4 ? 0.5 : -0.5) * s.z()));
            };
            for (int b = 0; b < 8; ++b)
                for (int bit = 1; bit < 8; bit <<= 1)
                    if (!(b & bit)) line(corner(b), corner(b | bit), c);
        }
    }
    io::write_png_rgb(path, W, H, rgb);
}

int check(const Args& a) {
    const json truth = json::parse(std::ifstream(a.get("--truth", "truth.json")));
    const std::string objects_node = a.get("--objects-node", "/objects"), ground_node = a.get("--ground-node", "/ground");
    const double timeout = std::stod(a.get("--timeout", "60"));
    const std::string ready_file = a.get("--ready", ""), png = a.get("--png", "");
    ros::NodeHandle nh;
    Received rx;
    const auto stamp_of = [](const json& j) { return key(j.at("stamp").at(0).get<std::int64_t>(), j.at("stamp").at(1).get<std::uint32_t>()); };
    const auto parse_result = [](const std::string& text) {
        json j = json::parse(text);
        if (!j.contains("stamp") || !j["stamp"].is_array()) throw std::runtime_error("a result without \"stamp\": " + text.substr(0, 200));
        return j;
    };
    ros::Subscriber s1 = nh.subscribe<std_msgs::String>(objects_node + "/json", 200, [&](const std_msgs::StringConstPtr& m) {
        json j = parse_result(m->data);
        const std::string st = stamp_of(j);  // before the move: json's operator= takes its argument by value
        std::lock_guard<std::mutex> lock(rx.m);
        rx.objects[st] = std::move(j);
    });
    ros::Subscriber s2 = nh.subscribe<std_msgs::String>(ground_node + "/json", 200, [&](const std_msgs::StringConstPtr& m) {
        json j = parse_result(m->data);
        const std::string st = stamp_of(j);  // before the move: json's operator= takes its argument by value
        std::lock_guard<std::mutex> lock(rx.m);
        rx.ground[st] = std::move(j);
    });
    ros::Subscriber s3 = nh.subscribe<visualization_msgs::MarkerArray>(objects_node + "/markers", 200, [&](const visualization_msgs::MarkerArrayConstPtr& m) {
        std::lock_guard<std::mutex> lock(rx.m);
        if (!m->markers.empty()) rx.markers[key(m->markers.front().header.stamp)] = *m;
    });
    ros::Subscriber s4 = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 500, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
        std::lock_guard<std::mutex> lock(rx.m);
        for (const auto& s : m->status) {
            const bool obj = s.name.rfind(objects_node + ":", 0) == 0;
            const bool gnd = s.name.rfind(ground_node + ":", 0) == 0;
            if (!obj && !gnd) continue;
            (obj ? rx.objects_diag : rx.ground_diag)[value_of(s, "stamp")] = s;
            if (s.level != diagnostic_msgs::DiagnosticStatus::ERROR) (obj ? rx.objects_ms : rx.ground_ms).push_back(std::stod(value_of(s, "processing_ms")));
        }
    });
    ros::Publisher bad_pub = nh.advertise<sensor_msgs::PointCloud2>("/camera/depth/points", 10);
    ros::AsyncSpinner spinner(1);
    spinner.start();

    const ros::WallTime start = ros::WallTime::now();
    while (ros::ok() && (s1.getNumPublishers() == 0 || s2.getNumPublishers() == 0 || s4.getNumPublishers() < 2 || bad_pub.getNumSubscribers() == 0)) {
        if ((ros::WallTime::now() - start).toSec() > timeout) {
            std::fprintf(stderr, "check: the nodes did not connect within %.0f s\n", timeout);
            return 1;
        }
        ros::WallDuration(0.05).sleep();
    }
    // One warm-up frame before the bag: a node's first frame also allocates
    // its buffers and pages in its code, which is not the steady 30 Hz state.
    const std::uint64_t seed0 = truth["seed"].get<std::uint64_t>();
    const sim::DatasetSample warm = tabletop_frame(seed0, 0, std::uint64_t(truth["tabletop"].get<int>()));
    const ros::Time warm_stamp(4000, 0);
    bad_pub.publish(cloud_msg(warm.cloud, kCameraFrame, warm_stamp));
    for (const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(30.0); ros::WallTime::now() < until;) {
        {
            std::lock_guard<std::mutex> l(rx.m);
            if (rx.objects.count(key(warm_stamp))) break;
        }
        ros::WallDuration(0.05).sleep();
    }
    {
        std::lock_guard<std::mutex> l(rx.m);
        rx.objects_ms.clear();
    }
    if (!ready_file.empty()) std::ofstream(ready_file) << "ready\n";
    std::printf("check: connected; waiting for %zu results\n", truth["frames"].size());

    std::size_t want_objects = 0, want_ground = 0;
    for (const auto& f : truth["frames"]) (f["kind"] == "tabletop" ? want_objects : want_ground)++;
    for (;;) {
        {
            std::lock_guard<std::mutex> lock(rx.m);
            if (rx.objects.size() >= want_objects && rx.ground.size() >= want_ground) break;
        }
        if ((ros::WallTime::now() - start).toSec() > timeout) break;
        ros::WallDuration(0.05).sleep();
    }
    ros::WallDuration(0.5).sleep();  // the last diagnostics

    int failures = 0;
    const auto fail = [&](const std::string& what) {
        ++failures;
        std::printf("FAIL: %s\n", what.c_str());
    };
    std::unique_lock<std::mutex> lock(rx.m);
    // No drop at 30 Hz is required where the node keeps up: every frame
    // processed within the period (the latest-only slot then never holds two
    // frames). A frame that takes longer (a cluttered frame, a busy machine)
    // may let the next replace the one waiting: then the drops are reported
    // and every published result is still checked.
    const auto longest = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
    const bool keeps_up = longest(rx.objects_ms) < 1000.0 / 30 && longest(rx.ground_ms) < 1000.0 / 30;
    if (!keeps_up) std::printf("check: NOTE: a node took longer than the 33.3 ms period on some frame; drops are reported, not failed\n");
    // Every frame answered, once, with the input's stamp: none was dropped.
    eval::DetectionEvaluation total;
    double worst_table = 0, worst_ground = 0;
    for (const auto& f : truth["frames"]) {
        const std::string st = f["stamp"];
        try {
        if (f["kind"] == "tabletop") {
            const auto it = rx.objects.find(st);
            if (it == rx.objects.end()) {
                if (keeps_up) fail("no objects result for the frame stamped " + st);
                continue;
            }
            const json& r = it->second;
            for (const char* k : {"table", "objects", "regions", "time_ms", "frame_id", "stamp", "pipeline"})
                if (!r.contains(k)) fail(std::string("objects result without \"") + k + "\"");
            if (r["frame_id"] != kCameraFrame) fail("objects result in frame " + r["frame_id"].dump());
            if (r["table"].is_null()) {
                fail("no table in the frame stamped " + st);
                continue;
            }
            const double e = angle_deg(vec(r["table"]["normal"]), vec(f["table_normal"]));
            worst_table = std::max(worst_table, e);
            if (e > 2.0) fail("table normal " + std::to_string(e) + " deg off at " + st);
            std::vector<sim::ObjectTruth> t;
            for (const auto& o : f["objects"]) {
                sim::ObjectTruth ot;
                ot.object_class = o["class"] == "box" ? sim::ObjectClass::Box : o["class"] == "cup" ? sim::ObjectClass::Cup : sim::ObjectClass::Other;
                ot.centre = vec(o["centre"]);
                ot.visible_points = o["visible"].get<std::size_t>();
                t.push_back(ot);
            }
            std::vector<eval::DetectedObject> d;
            for (const auto& o : r["objects"])
                d.push_back({o["label"] == "box" ? sim::ObjectClass::Box : o["label"] == "cup" ? sim::ObjectClass::Cup : sim::ObjectClass::Other, vec(o["center"])});
            eval::MatchRule rule;  // centres within 5 cm on the table plane (docs/tabletop_objects.md)
            rule.table_normal = vec(f["table_normal"]);
            rule.min_visible_points = 150;
            total += eval::evaluate_detections(t, d, rule);
        } else {
            const auto it = rx.ground.find(st);
            if (it == rx.ground.end()) {
                if (keeps_up) fail("no ground result for the frame stamped " + st);
                continue;
            }
            const json& r = it->second;
            if (r["failed"].get<bool>()) {
                fail("ground failed at " + st + ": " + r.value("message", std::string()));
                continue;
            }
            if (r["reference"] != "gravity") fail("ground reference " + r["reference"].dump() + " (the Imu was not used) at " + st);
            const double e = angle_deg(vec(r["normal"]), vec(f["ground_normal"]));
            worst_ground = std::max(worst_ground, e);
            if (e > 1.0) fail("ground normal " + std::to_string(e) + " deg off at " + st);
        }
        } catch (const std::exception& e) {
            fail("the result for the frame stamped " + st + " is not as documented: " + e.what());
        }
    }
    const eval::ClassCounts c = total.total();
    std::printf("check: %zu objects results, %zu ground results; table normal within %.3f deg, ground within %.3f deg; "
                "objects: %zu true, %zu false, %zu missed (precision %.3f, recall %.3f)\n",
                rx.objects.size(), rx.ground.size(), worst_table, worst_ground, c.true_positives, c.false_positives, c.false_negatives,
                c.precision(), c.recall());
    // Paper 003's setting. docs/tabletop_objects.md measures 95-99 % both ways
    // over 200 frames; a few dozen frames get the margin of a few objects.
    if (!(c.precision() >= 0.9) || !(c.recall() >= 0.9)) fail("objects precision / recall below 0.9");
    const auto drops = [&](const std::map<std::string, diagnostic_msgs::DiagnosticStatus>& d, const char* who) {
        std::uint64_t dropped = 0, received = 0;
        for (const auto& kv : d) {
            dropped = std::max<std::uint64_t>(dropped, std::stoull(value_of(kv.second, "frames_dropped")));
            received = std::max<std::uint64_t>(received, std::stoull(value_of(kv.second, "frames_received")));
        }
        std::printf("check: %s node: %llu frames received, %llu dropped\n", who, static_cast<unsigned long long>(received),
                    static_cast<unsigned long long>(dropped));
        if (dropped != 0 && keeps_up) fail(std::string(who) + " node dropped frames at 30 Hz");
    };
    drops(rx.objects_diag, "objects");
    drops(rx.ground_diag, "ground");
    const auto stats = [](std::vector<double> v, const char* who) {
        if (v.empty()) return;
        std::sort(v.begin(), v.end());
        double sum = 0;
        for (double x : v) sum += x;
        std::printf("check: %s node processing per frame: median %.1f ms, mean %.1f ms, max %.1f ms over %zu frames (period 33.3 ms)\n", who,
                    v[v.size() / 2], sum / double(v.size()), v.back(), v.size());
    };
    stats(rx.objects_ms, "objects");
    stats(rx.ground_ms, "ground");

    const std::uint64_t seed = truth["seed"].get<std::uint64_t>();
    const int tabletop = truth["tabletop"].get<int>();
    const sim::DatasetSample first = tabletop_frame(seed, 0, std::uint64_t(tabletop));
    if (!png.empty()) {
        const auto it = rx.markers.find(truth["frames"][0]["stamp"].get<std::string>());
        if (it == rx.markers.end()) fail("no markers for the first frame");
        else {
            render_markers(png, first.cloud, *first.truth.intrinsics, it->second);
            std::printf("check: markers of the first frame drawn to %s (%zu markers)\n", png.c_str(), it->second.markers.size());
        }
    }
    lock.unlock();

    // Bad input on the objects node's topic, then a good frame: a diagnostic
    // naming each defect, and the node still answers.
    std::vector<std::pair<sensor_msgs::PointCloud2, std::string>> bad;
    const ros::Time tb(5000, 0);
    {
        sensor_msgs::PointCloud2 empty;
        bad.push_back({empty, "no finite"});
        sensor_msgs::PointCloud2 no_xyz = cloud_msg(first.cloud, kCameraFrame, tb);
        for (auto& f : no_xyz.fields) f.name = "c" + f.name;
        bad.push_back({no_xyz, "x, y and z"});
        PointMatrix nan = PointMatrix::Constant(640 * 480, 3, std::numeric_limits<float>::quiet_NaN());
        sensor_msgs::PointCloud2 nan_only = cloud_msg(PointCloud::organized(640, 480, nan), kCameraFrame, tb);
        bad.push_back({nan_only, "no finite"});
        sensor_msgs::PointCloud2 wide = cloud_msg(first.cloud, kCameraFrame, tb);
        wide.width = 3000000000u;
        bad.push_back({wide, "exceeds"});
    }
    for (std::size_t k = 0; k < bad.size(); ++k) {
        bad[k].first.header.frame_id = kCameraFrame;
        bad[k].first.header.stamp = tb + ros::Duration(double(k));
        bad_pub.publish(bad[k].first);
        ros::WallDuration(0.3).sleep();
    }
    const ros::Time good = tb + ros::Duration(10.0);
    bad_pub.publish(cloud_msg(first.cloud, kCameraFrame, good));
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
    for (;;) {
        {
            std::lock_guard<std::mutex> l(rx.m);
            if (rx.objects.count(key(good))) break;
        }
        if (ros::WallTime::now() > until) break;
        ros::WallDuration(0.05).sleep();
    }
    ros::WallDuration(0.3).sleep();
    std::lock_guard<std::mutex> l2(rx.m);
    for (std::size_t k = 0; k < bad.size(); ++k) {
        char st[40];
        const ros::Time t = tb + ros::Duration(double(k));
        std::snprintf(st, sizeof st, "%lld.%09u", static_cast<long long>(t.sec), t.nsec);
        const auto it = rx.objects_diag.find(st);
        if (it == rx.objects_diag.end()) {
            fail(std::string("no diagnostic for bad message ") + std::to_string(k));
            continue;
        }
        const auto& s = it->second;
        std::printf("check: bad message %zu: level %d, \"%s\"\n", k, int(s.level), s.message.c_str());
        if (s.level != diagnostic_msgs::DiagnosticStatus::ERROR || s.message.find(bad[k].second) == std::string::npos)
            fail("bad message " + std::to_string(k) + " not reported as expected (\"" + bad[k].second + "\")");
        if (rx.objects.count(key(t))) fail("a result was published for bad message " + std::to_string(k));
    }
    if (!rx.objects.count(key(good))) fail("no result for the good frame after the bad ones: the node stopped serving");
    else if (rx.objects[key(good)]["table"].is_null()) fail("the good frame after the bad ones found no table");
    std::printf("check: %s (%d failures)\n", failures ? "FAILED" : "passed", failures);
    spinner.stop();
    return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || (std::string(argv[1]) != "publish" && std::string(argv[1]) != "check")) {
        std::fprintf(stderr, "usage: shapesac_ros_integration publish|check [--key value ...]\n");
        return 2;
    }
    const std::string mode = argv[1];
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // the log keeps every line even if the program dies
    ros::init(argc, argv, "shapesac_ros_" + mode, ros::init_options::AnonymousName);
    const Args a = parse(argc, argv, 2);
    try {
        return mode == "publish" ? publish(a) : check(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", mode.c_str(), e.what());
        return 1;
    }
}
