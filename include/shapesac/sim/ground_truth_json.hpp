// shapesac/sim/ground_truth_json.hpp — GroundTruth <-> JSON (nlohmann-json).
//
// Header-only like the rest of sim/; it needs nlohmann-json (Debian
// nlohmann-json3-dev, itself header-only) but no I/O library. The format is
// documented in docs/simulator.md ("Dataset format"); "format" carries a
// version so later readers can refuse files they do not understand.
// Numbers are written with 17 significant digits (nlohmann's round-trip
// default), so write -> read -> write gives identical files.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/sim/ground_truth.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>
#include <string>

namespace shapesac::sim {

constexpr const char* kGroundTruthFormat = "shapesac-ground-truth-1";

namespace detail {

inline nlohmann::json vec_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

inline nlohmann::json mat_json(const Eigen::Matrix3d& m) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) a.push_back(nlohmann::json::array({m(r, 0), m(r, 1), m(r, 2)}));
    return a;
}

inline const char* shape_name(Shape s) {
    return s == Shape::Plane ? "plane" : s == Shape::Box ? "box" : s == Shape::Sphere ? "sphere" : s == Shape::Cone ? "cone" : "cylinder";
}

inline Shape shape_from_name(const std::string& s) {
    if (s == "plane") return Shape::Plane;
    if (s == "box") return Shape::Box;
    if (s == "cylinder") return Shape::Cylinder;
    if (s == "sphere") return Shape::Sphere;
    if (s == "cone") return Shape::Cone;
    throw ParseError("unknown shape '" + s + "' (expected plane, box, cylinder, sphere or cone)");
}

inline nlohmann::json plane_json(const PlaneTruth& p) {
    return {{"id", p.id},
            {"class", to_string(p.object_class)},
            {"normal", vec_json(p.normal)},
            {"offset", p.offset},
            {"bounded", p.bounded},
            {"visible_points", p.visible_points}};
}

// Readers: every access goes through these, so a malformed file throws
// ParseError naming the JSON path and what was expected.
inline const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& where) {
    if (!j.is_object()) throw ParseError(where + ": expected an object");
    auto it = j.find(key);
    if (it == j.end()) throw ParseError(where + ": missing field '" + key + "'");
    return *it;
}

inline double number(const nlohmann::json& j, const std::string& where) {
    if (!j.is_number()) throw ParseError(where + ": expected a number");
    return j.get<double>();
}

inline Eigen::Vector3d read_vec(const nlohmann::json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3) throw ParseError(where + ": expected an array of 3 numbers");
    return {number(j[0], where + "[0]"), number(j[1], where + "[1]"), number(j[2], where + "[2]")};
}

inline Eigen::Matrix3d read_mat(const nlohmann::json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3) throw ParseError(where + ": expected 3 rows of 3 numbers");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) m.row(r) = read_vec(j[std::size_t(r)], where + "[" + std::to_string(r) + "]").transpose();
    return m;
}

inline std::string read_string(const nlohmann::json& j, const std::string& where) {
    if (!j.is_string()) throw ParseError(where + ": expected a string");
    return j.get<std::string>();
}

inline std::int64_t read_int(const nlohmann::json& j, const std::string& where) {
    if (!j.is_number_integer()) throw ParseError(where + ": expected an integer");
    return j.get<std::int64_t>();
}

inline std::size_t read_count(const nlohmann::json& j, const std::string& where) {
    const std::int64_t v = read_int(j, where);
    if (v < 0) throw ParseError(where + ": expected a count >= 0");
    return std::size_t(v);
}

inline ObjectClass read_class(const nlohmann::json& j, const std::string& where) {
    const std::string s = read_string(j, where);
    try {
        return object_class_from_string(s);
    } catch (const InvalidArgument&) {
        throw ParseError(where + ": unknown class '" + s + "'");
    }
}

inline PlaneTruth read_plane(const nlohmann::json& j, const std::string& w) {
    PlaneTruth p;
    p.id = std::int32_t(read_int(field(j, "id", w), w + ".id"));
    p.object_class = read_class(field(j, "class", w), w + ".class");
    p.normal = read_vec(field(j, "normal", w), w + ".normal");
    p.offset = number(field(j, "offset", w), w + ".offset");
    const auto& b = field(j, "bounded", w);
    if (!b.is_boolean()) throw ParseError(w + ".bounded: expected true or false");
    p.bounded = b.get<bool>();
    p.visible_points = read_count(field(j, "visible_points", w), w + ".visible_points");
    return p;
}

}  // namespace detail

inline nlohmann::json to_json(const GroundTruth& gt) {
    using namespace detail;
    nlohmann::json j;
    j["format"] = kGroundTruthFormat;
    j["kind"] = gt.kind;
    j["sensor"] = gt.sensor;
    j["environment"] = gt.environment;
    j["seed"] = gt.seed;
    j["index"] = gt.index;
    j["frame"] = gt.frame;
    j["width"] = gt.width;
    j["height"] = gt.height;
    if (gt.intrinsics)
        j["intrinsics"] = {{"fx", (*gt.intrinsics)[0]}, {"fy", (*gt.intrinsics)[1]}, {"cx", (*gt.intrinsics)[2]},
                           {"cy", (*gt.intrinsics)[3]}, {"depth_unit", 0.001}};
    j["frame_convention"] = gt.kind == "lidar" ? "x forward, y left, z up" : "x right, y down, z forward";
    j["world_from_sensor"] = {{"rotation", mat_json(gt.world_from_sensor.linear())},
                              {"translation", vec_json(gt.world_from_sensor.translation())}};
    j["gravity"] = vec_json(gt.gravity);
    nlohmann::json labels = nlohmann::json::array();
    for (const auto& l : gt.labels) labels.push_back({{"id", l.id}, {"class", to_string(l.object_class)}, {"shape", shape_name(l.shape)}});
    j["labels"] = labels;
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& p : gt.planes) planes.push_back(plane_json(p));
    j["planes"] = planes;
    if (gt.table_plane) {
        j["table"] = {{"plane", plane_json(*gt.table_plane)},
                      {"centre", vec_json(gt.table_centre)},
                      {"size", nlohmann::json::array({gt.table_size.x(), gt.table_size.y()})}};
    }
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : gt.objects)
        objects.push_back({{"id", o.id},
                           {"class", to_string(o.object_class)},
                           {"shape", shape_name(o.shape)},
                           {"centre", vec_json(o.centre)},
                           {"rotation", mat_json(o.rotation)},
                           {"size", vec_json(o.size)},
                           {"radius", o.radius},
                           {"height", o.height},
                           {"visible_points", o.visible_points}});
    j["objects"] = objects;
    if (gt.ground_normal) {
        j["ground"] = {{"normal", vec_json(*gt.ground_normal)}, {"angular_speed", gt.angular_speed}};
        if (gt.ground_plane) j["ground"]["plane"] = plane_json(*gt.ground_plane);
    }
    return j;
}

/// Parses a ground-truth document; `where` names the source in error messages.
inline GroundTruth ground_truth_from_json(const nlohmann::json& j, const std::string& where = "ground truth") {
    using namespace detail;
    GroundTruth gt;
    const std::string format = read_string(field(j, "format", where), where + ".format");
    if (format != kGroundTruthFormat)
        throw ParseError(where + ".format: expected '" + std::string(kGroundTruthFormat) + "' (got '" + format + "')");
    gt.kind = read_string(field(j, "kind", where), where + ".kind");
    gt.sensor = read_string(field(j, "sensor", where), where + ".sensor");
    gt.environment = read_string(field(j, "environment", where), where + ".environment");
    const auto& seed = field(j, "seed", where);
    if (!seed.is_number_unsigned()) throw ParseError(where + ".seed: expected an unsigned integer");
    gt.seed = seed.get<std::uint64_t>();
    gt.index = read_count(field(j, "index", where), where + ".index");
    gt.frame = read_count(field(j, "frame", where), where + ".frame");
    gt.width = int(read_int(field(j, "width", where), where + ".width"));
    gt.height = int(read_int(field(j, "height", where), where + ".height"));
    if (j.contains("intrinsics")) {
        const auto& k = j["intrinsics"];
        const std::string w = where + ".intrinsics";
        gt.intrinsics = Eigen::Vector4d(number(field(k, "fx", w), w + ".fx"), number(field(k, "fy", w), w + ".fy"),
                                        number(field(k, "cx", w), w + ".cx"), number(field(k, "cy", w), w + ".cy"));
    }
    const auto& pose = field(j, "world_from_sensor", where);
    gt.world_from_sensor.linear() = read_mat(field(pose, "rotation", where + ".world_from_sensor"), where + ".world_from_sensor.rotation");
    gt.world_from_sensor.translation() =
        read_vec(field(pose, "translation", where + ".world_from_sensor"), where + ".world_from_sensor.translation");
    gt.gravity = read_vec(field(j, "gravity", where), where + ".gravity");
    const auto& labels = field(j, "labels", where);
    if (!labels.is_array()) throw ParseError(where + ".labels: expected an array");
    for (std::size_t k = 0; k < labels.size(); ++k) {
        const std::string w = where + ".labels[" + std::to_string(k) + "]";
        LabelTruth l;
        l.id = std::int32_t(read_int(field(labels[k], "id", w), w + ".id"));
        l.object_class = read_class(field(labels[k], "class", w), w + ".class");
        l.shape = shape_from_name(read_string(field(labels[k], "shape", w), w + ".shape"));
        gt.labels.push_back(l);
    }
    const auto& planes = field(j, "planes", where);
    if (!planes.is_array()) throw ParseError(where + ".planes: expected an array");
    for (std::size_t k = 0; k < planes.size(); ++k) gt.planes.push_back(read_plane(planes[k], where + ".planes[" + std::to_string(k) + "]"));
    if (j.contains("table")) {
        const auto& t = j["table"];
        gt.table_plane = read_plane(field(t, "plane", where + ".table"), where + ".table.plane");
        gt.table_centre = read_vec(field(t, "centre", where + ".table"), where + ".table.centre");
        const auto& s = field(t, "size", where + ".table");
        if (!s.is_array() || s.size() != 2) throw ParseError(where + ".table.size: expected 2 numbers");
        gt.table_size = {number(s[0], where + ".table.size[0]"), number(s[1], where + ".table.size[1]")};
    }
    const auto& objects = field(j, "objects", where);
    if (!objects.is_array()) throw ParseError(where + ".objects: expected an array");
    for (std::size_t k = 0; k < objects.size(); ++k) {
        const std::string w = where + ".objects[" + std::to_string(k) + "]";
        const auto& o = objects[k];
        ObjectTruth t;
        t.id = std::int32_t(read_int(field(o, "id", w), w + ".id"));
        t.object_class = read_class(field(o, "class", w), w + ".class");
        t.shape = shape_from_name(read_string(field(o, "shape", w), w + ".shape"));
        t.centre = read_vec(field(o, "centre", w), w + ".centre");
        t.rotation = read_mat(field(o, "rotation", w), w + ".rotation");
        t.size = read_vec(field(o, "size", w), w + ".size");
        t.radius = number(field(o, "radius", w), w + ".radius");
        t.height = number(field(o, "height", w), w + ".height");
        t.visible_points = read_count(field(o, "visible_points", w), w + ".visible_points");
        gt.objects.push_back(t);
    }
    if (j.contains("ground")) {
        const auto& g = j["ground"];
        gt.ground_normal = read_vec(field(g, "normal", where + ".ground"), where + ".ground.normal");
        gt.angular_speed = number(field(g, "angular_speed", where + ".ground"), where + ".ground.angular_speed");
        if (g.contains("plane")) gt.ground_plane = read_plane(g["plane"], where + ".ground.plane");
    }
    return gt;
}

/// The JSON text written for a scene (2-space indent, trailing newline).
inline std::string ground_truth_json_string(const GroundTruth& gt) { return to_json(gt).dump(2) + "\n"; }

/// Reads a ground-truth file; throws ParseError naming the file and the defect.
inline GroundTruth read_ground_truth(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ParseError(path + ": cannot open ground-truth file");
    std::stringstream ss;
    ss << in.rdbuf();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(ss.str());
    } catch (const nlohmann::json::parse_error& e) {
        throw ParseError(path + ": byte " + std::to_string(e.byte) + ": invalid JSON (" + e.what() + ")");
    }
    try {
        return ground_truth_from_json(j, path);
    } catch (const nlohmann::json::exception& e) {
        throw ParseError(path + ": " + e.what());
    }
}

}  // namespace shapesac::sim
