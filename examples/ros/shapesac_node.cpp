// shapesac_node — the ROS 1 glue around adapters::NodeCore
// (shapesac/adapters/ros_node_core.hpp): parameters from the private
// namespace, one PointCloud2 subscription (`cloud`), an optional Imu
// (`imu`), and the publishers. Everything else is in the library. See docs/ros.md.
#include <shapesac/adapters/ros_node_core.hpp>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <shape_msgs/Plane.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace {

using namespace shapesac;
using namespace shapesac::adapters;

/// A private parameter as text, whatever its XML-RPC type (a list as "a,b,c").
std::optional<std::string> param_text(const ros::NodeHandle& pnh, const std::string& name) {
    XmlRpc::XmlRpcValue v;
    if (!pnh.getParam(name, v)) return std::nullopt;
    const auto scalar = [](XmlRpc::XmlRpcValue& x) -> std::string {
        char buf[40];
        switch (x.getType()) {
            case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(x);
            case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(static_cast<int>(x));
            case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(x) ? "true" : "false";
            case XmlRpc::XmlRpcValue::TypeDouble:
                std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(x));
                return buf;
            default: return x.toXml();
        }
    };
    if (v.getType() != XmlRpc::XmlRpcValue::TypeArray) return scalar(v);
    std::string s;
    for (int k = 0; k < v.size(); ++k) s += (k ? "," : "") + scalar(v[k]);
    return s;
}

std_msgs::Header header_of(const NodeOutput& out) {
    std_msgs::Header h;
    h.frame_id = out.frame_id;
    h.stamp = ros::Time(std::uint32_t(std::max<std::int64_t>(out.stamp.sec, 0)), out.stamp.nsec);
    return h;
}

visualization_msgs::MarkerArray marker_array(const NodeOutput& out) {
    visualization_msgs::MarkerArray a;
    visualization_msgs::Marker clear;  // the previous frame's objects go
    clear.header = header_of(out);
    clear.action = visualization_msgs::Marker::DELETEALL;
    a.markers.push_back(clear);
    for (const NodeMarker& m : out.markers) {
        visualization_msgs::Marker r;
        r.header = header_of(out);
        r.ns = m.ns;
        r.id = m.id;
        r.type = m.type == NodeMarker::Type::LineStrip ? visualization_msgs::Marker::LINE_STRIP
                 : m.type == NodeMarker::Type::Cylinder ? visualization_msgs::Marker::CYLINDER
                                                        : visualization_msgs::Marker::CUBE;
        r.action = visualization_msgs::Marker::ADD;
        r.pose.position.x = m.position.x();
        r.pose.position.y = m.position.y();
        r.pose.position.z = m.position.z();
        r.pose.orientation.w = m.orientation.w();
        r.pose.orientation.x = m.orientation.x();
        r.pose.orientation.y = m.orientation.y();
        r.pose.orientation.z = m.orientation.z();
        r.scale.x = m.scale.x();
        r.scale.y = m.scale.y();
        r.scale.z = m.scale.z();
        r.color.r = m.rgba[0];
        r.color.g = m.rgba[1];
        r.color.b = m.rgba[2];
        r.color.a = m.rgba[3];
        for (const auto& p : m.points) {
            geometry_msgs::Point q;
            q.x = p.x();
            q.y = p.y();
            q.z = p.z();
            r.points.push_back(q);
        }
        a.markers.push_back(r);
    }
    return a;
}

diagnostic_msgs::DiagnosticArray diagnostics(const NodeOutput& out, const std::string& name) {
    const NodeDiagnostics& d = out.diagnostics;
    diagnostic_msgs::DiagnosticStatus s;
    s.level = d.level == NodeLevel::Ok ? diagnostic_msgs::DiagnosticStatus::OK
              : d.level == NodeLevel::Warn ? diagnostic_msgs::DiagnosticStatus::WARN
                                           : diagnostic_msgs::DiagnosticStatus::ERROR;
    s.name = name;
    s.hardware_id = out.frame_id;
    s.message = d.message.empty() ? std::string("ok") : d.message;
    const auto kv = [&](const std::string& k, const std::string& v) {
        diagnostic_msgs::KeyValue p;
        p.key = k;
        p.value = v;
        s.values.push_back(p);
    };
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", d.processing_ms);
    kv("processing_ms", buf);
    kv("time_budget_ms", d.time_budget_ms ? std::to_string(*d.time_budget_ms) : std::string("none"));
    kv("stop_reason", d.stop_reason);
    kv("frames_received", std::to_string(d.received));
    kv("frames_processed", std::to_string(d.processed));
    kv("frames_dropped", std::to_string(d.dropped));
    kv("frames_rejected", std::to_string(d.rejected));
    std::snprintf(buf, sizeof buf, "%lld.%09u", static_cast<long long>(out.stamp.sec), out.stamp.nsec);
    kv("stamp", buf);
    diagnostic_msgs::DiagnosticArray a;
    a.header = header_of(out);
    a.status.push_back(s);
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    ros::init(argc, argv, "shapesac_node");
    ros::NodeHandle nh, pnh("~");
    NodeConfig config;
    try {
        config = node_config_from([&](const std::string& name) { return param_text(pnh, name); });
    } catch (const std::exception& e) {
        ROS_FATAL("shapesac_node: %s", e.what());
        return 2;
    }
    // A misspelt parameter would silently keep its default: say so.
    std::vector<std::string> names;
    if (nh.getParamNames(names)) {
        const std::string prefix = pnh.getNamespace() + "/";
        const auto known = node_parameter_names(config.pipeline);
        for (const auto& n : names)
            if (n.compare(0, prefix.size(), prefix) == 0 && n.find('/', prefix.size()) == std::string::npos &&
                std::find(known.begin(), known.end(), n.substr(prefix.size())) == known.end())
                ROS_WARN("shapesac_node: parameter %s is not one of the %s pipeline's; it is ignored", n.c_str(), to_string(config.pipeline));
    }

    const std::string status_name = ros::this_node::getName() + ": " + to_string(config.pipeline);
    ros::Publisher json_pub = pnh.advertise<std_msgs::String>("json", 10);
    ros::Publisher plane_pub = pnh.advertise<shape_msgs::Plane>("plane", 10);
    ros::Publisher marker_pub = pnh.advertise<visualization_msgs::MarkerArray>("markers", 10);
    ros::Publisher inlier_pub = pnh.advertise<sensor_msgs::PointCloud2>("inliers", 10);
    ros::Publisher diag_pub = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 50);

    // Publishers are thread-safe in roscpp: the worker publishes directly.
    NodeCore core(config, [&](const NodeOutput& out) {
        if (out.processed) {
            std_msgs::String j;
            j.data = out.json;
            json_pub.publish(j);
            if (out.plane) {
                shape_msgs::Plane p;
                for (int k = 0; k < 4; ++k) p.coef[std::size_t(k)] = (*out.plane)(k);
                plane_pub.publish(p);
            }
            if (config.pipeline == NodePipeline::Table || config.pipeline == NodePipeline::Objects) marker_pub.publish(marker_array(out));
            if (inlier_pub.getNumSubscribers() > 0) {
                sensor_msgs::PointCloud2 c;
                to_point_cloud2(out.inliers, out.inlier_fields, c);
                c.header = header_of(out);
                inlier_pub.publish(c);
            }
        } else {
            ROS_WARN_THROTTLE(1.0, "shapesac_node: %s", out.diagnostics.message.c_str());
        }
        diag_pub.publish(diagnostics(out, status_name));
    });

    std::mutex frame_mutex;
    std::string cloud_frame;
    // Recent Imu readings by stamp: each frame takes the newest at or before
    // its own stamp, so a late or queued cloud is not judged with a later
    // orientation (a rolling sensor turns several degrees a frame).
    std::map<ros::Time, Eigen::Vector3d> imu_by_stamp;
    // The callback stores the message's pointer and returns: the worker decodes it.
    ros::Subscriber cloud_sub = nh.subscribe<sensor_msgs::PointCloud2>("cloud", 4, [&](const sensor_msgs::PointCloud2ConstPtr& msg) {
        NodeInput in = point_cloud2_input(msg, msg->header.frame_id, NodeStamp{msg->header.stamp.sec, msg->header.stamp.nsec});
        {
            std::lock_guard<std::mutex> lock(frame_mutex);
            cloud_frame = msg->header.frame_id;
            auto it = imu_by_stamp.upper_bound(msg->header.stamp);
            // At most 0.5 s older than the frame: beyond that the reading says nothing of this frame.
            if (it != imu_by_stamp.begin() && (msg->header.stamp - std::prev(it)->first).toSec() <= 0.5) in.gravity = -std::prev(it)->second.normalized();
        }
        core.submit(std::move(in));
    });
    ros::Subscriber imu_sub = nh.subscribe<sensor_msgs::Imu>("imu", 20, [&](const sensor_msgs::ImuConstPtr& msg) {
        {
            // No TF: the Imu must be in the cloud's frame.
            std::lock_guard<std::mutex> lock(frame_mutex);
            if (!cloud_frame.empty() && !msg->header.frame_id.empty() && msg->header.frame_id != cloud_frame) {
                ROS_WARN_THROTTLE(5.0, "shapesac_node: Imu in frame '%s', clouds in '%s': ignored (the node uses no TF)", msg->header.frame_id.c_str(),
                                  cloud_frame.c_str());
                return;
            }
        }
        const auto& a = msg->linear_acceleration;
        const Eigen::Vector3d acc(a.x, a.y, a.z);
        if (!core.set_imu_acceleration(acc)) {
            ROS_WARN_THROTTLE(5.0, "shapesac_node: Imu acceleration zero or not finite: ignored");
            return;
        }
        std::lock_guard<std::mutex> lock(frame_mutex);
        imu_by_stamp[msg->header.stamp] = acc;
        while (imu_by_stamp.size() > 200) imu_by_stamp.erase(imu_by_stamp.begin());  // 2 s of a 100 Hz Imu
    });
    ROS_INFO("shapesac_node: pipeline %s on %s", to_string(config.pipeline), cloud_sub.getTopic().c_str());
    ros::spin();
    return 0;
}
