// shapesac/io/result_json.hpp — the library's results as JSON: one
// vocabulary for the `shapesac` tool (`--json`), the ROS node's JSON topic
// and the Python bindings' `.to_dict()`, so all three spell the same keys.
//
// Header-only; needs nlohmann-json (Debian nlohmann-json3-dev, itself
// header-only) and the core headers, no I/O library. Keys are sorted in the
// output (nlohmann::json stores an object as a std::map), so the same result
// gives the same bytes wherever it is written.
//
// Conventions
//   - numbers: JSON numbers; NaN and infinity become null (JSON has neither);
//   - vectors: [x, y, z]; 3x3 matrices: row-major [[r00, r01, r02], ...];
//   - planes: {"normal": [3], "offset": d} with normal·p + offset = 0;
//   - every position and direction in the sensor's (camera's) frame, metres.
//
// Functions (namespace shapesac::io)
//   number_json(v)              v, or null when not finite
//   vec_json(v)                 [x, y, z] of any Eigen 3-vector
//   matrix_json(m)              rows of any Eigen 3x3 matrix
//   plane_json(plane)           {"normal", "offset"}
//   table_json(TablePlaneResult)        {"normal", "offset", "centroid", "inliers"}, or null when no table
//   table_result_json(TablePlaneResult) `shapesac table`: {"table", "message"?, "regions", "time_ms"}
//   object_json(DetectedObject)         one object: {"label", "shape", "center", "radius", "axis", "length"
//                                       (cylinders) | "size", "rotation" (cuboids), "height", "support",
//                                       "points", "inlier_share"}
//   objects_json(objects)               the "objects" array
//   objects_result_json(TabletopObjectsResult)  `shapesac objects`: {"table", "objects", "message"?,
//                                       "regions", "time_ms"}
//   ground_reference_name(...)          "gravity", "previous_normal" or "sensor_z"
//   ground_result_json(GroundNormalResult, method, reference)  `shapesac ground`: {"normal", "offset",
//                                       "inclination_deg", "reference", "failed", "inliers", "message"?,
//                                       "method", "subcloud_points", "time_ms"}
//   model_json(model)                   a fitted plane / cylinder / cuboid / sphere / cone / line / circle
//                                       with its "type"
//   fit_result_json(Result<Model>)      `shapesac fit`: {"model", "inliers", "iterations", "stop_reason",
//                                       "message"?, "sigma"?}
// "message" is present only when something was not found (or, for objects,
// when the pipeline says why it found none). The documents carry no "input":
// the caller adds where the frame came from (a file name, a topic's stamp).
// Key by key meanings: docs/cli.md.
#pragma once

#include <shapesac/core/result.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/circle3.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/line3.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/models/sphere.hpp>
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace shapesac::io {

/// `v`, or null when it is NaN or infinite.
inline nlohmann::json number_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// [x, y, z] of a 3-vector of any scalar type (written as doubles).
template <class Derived>
nlohmann::json vec_json(const Eigen::MatrixBase<Derived>& v) {
    return nlohmann::json::array({number_json(double(v(0))), number_json(double(v(1))), number_json(double(v(2)))});
}

/// [[r00, r01, r02], [r10, ...], ...]: the rows of a 3x3 matrix.
template <class Derived>
nlohmann::json matrix_json(const Eigen::MatrixBase<Derived>& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(nlohmann::json::array({number_json(double(m(r, 0))), number_json(double(m(r, 1))), number_json(double(m(r, 2)))}));
    return rows;
}

/// {"normal": [3], "offset": d}, normal·p + offset = 0.
template <class T>
nlohmann::json plane_json(const Plane<T>& plane) {
    return {{"normal", vec_json(plane.normal())}, {"offset", number_json(double(plane.offset()))}};
}

// --- table plane (paper 000) -------------------------------------------------

/// {"normal", "offset", "centroid", "inliers"} (normal toward the camera), or
/// null when no table was found.
inline nlohmann::json table_json(const pipelines::TablePlaneResult& table) {
    if (!table.found()) return nullptr;
    nlohmann::json j = plane_json(*table.plane);
    j["centroid"] = vec_json(table.centroid);
    j["inliers"] = table.inliers.size();
    return j;
}

/// The document of `shapesac table`, less "input": {"table", "message" (when
/// no table), "regions" (clusters examined), "time_ms" (the pipeline)}.
inline nlohmann::json table_result_json(const pipelines::TablePlaneResult& result) {
    nlohmann::json doc;
    doc["table"] = table_json(result);
    if (!result.found()) doc["message"] = result.message;
    doc["regions"] = result.regions;
    doc["time_ms"] = result.elapsed_ms;
    return doc;
}

// --- tabletop objects (paper 003) --------------------------------------------

/// One object: "label" (cup, box, cylinder), "shape" (cylinder, cuboid),
/// "center"; a cylinder's "radius", "axis" (up from the table), "length"; a
/// cuboid's "size" (extents along the columns of "rotation") and "rotation"
/// (camera from object); then "height" above the table, "support" ("table"
/// or the index of the object it stands on), "cut_at_crop" (a load reaching
/// past the crop: "height" and "size" are its part below it), "points",
/// "inlier_share".
inline nlohmann::json object_json(const pipelines::DetectedObject& o) {
    nlohmann::json j{{"label", pipelines::to_string(o.label)}, {"shape", pipelines::to_string(o.shape)}, {"center", vec_json(o.center)}};
    if (o.shape == pipelines::SolidShape::Cylinder) {
        j["radius"] = number_json(o.radius);
        j["axis"] = vec_json(o.axis);
        j["length"] = number_json(o.size.z());
    } else {
        j["size"] = vec_json(o.size);
        j["rotation"] = matrix_json(o.rotation);
    }
    j["height"] = number_json(o.height);
    j["support"] = o.support < 0 ? nlohmann::json("table") : nlohmann::json(o.support);
    j["cut_at_crop"] = o.cut_at_crop;
    j["points"] = o.indices.size();
    j["inlier_share"] = number_json(o.inlier_share);
    return j;
}

/// The "objects" array, in the pipeline's order (the indices "support" refers to).
inline nlohmann::json objects_json(const std::vector<pipelines::DetectedObject>& objects) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& o : objects) a.push_back(object_json(o));
    return a;
}

/// One object that is neither cuboid nor cylinder: "label" ("unidentified"),
/// "center", "size" (its footprint's extents along the first two columns of
/// "rotation", then its height), "rotation" (camera from object, column 2
/// the table normal), "height", "support" ("table"), "points", "why" (why its
/// largest piece is neither a cuboid nor a cylinder).
inline nlohmann::json unidentified_json(const pipelines::UnidentifiedObject& o) {
    return nlohmann::json{{"label", "unidentified"},        {"center", vec_json(o.center)}, {"size", vec_json(o.size)},
                          {"rotation", matrix_json(o.rotation)}, {"height", number_json(o.height)}, {"support", "table"},
                          {"points", o.indices.size()},       {"why", o.why}};
}

/// The document of `shapesac objects`, less "input": {"table", "objects",
/// "unidentified" (objects that are neither cuboid nor cylinder), "message"
/// (when the pipeline gave one), "regions" (solids examined), "time_ms"}.
inline nlohmann::json objects_result_json(const pipelines::TabletopObjectsResult& result) {
    nlohmann::json doc;
    doc["table"] = table_json(result.table);
    doc["objects"] = objects_json(result.objects);
    doc["unidentified"] = nlohmann::json::array();
    for (const auto& o : result.unidentified) doc["unidentified"].push_back(unidentified_json(o));
    if (!result.message.empty()) doc["message"] = result.message;
    doc["regions"] = result.clusters;
    doc["time_ms"] = result.elapsed_ms;
    return doc;
}

// --- ground normal (paper 002) -----------------------------------------------

/// What the inclination was judged against, as the tool names it: "gravity"
/// (a measured gravity was given), "previous_normal" (the previous frame's
/// normal and no gravity), or "sensor_z" (neither: the sensor taken as level).
inline const char* ground_reference_name(bool gravity_given, bool previous_normal_given) noexcept {
    if (gravity_given) return "gravity";
    return previous_normal_given ? "previous_normal" : "sensor_z";
}

/// The document of `shapesac ground`, less "input" and "total_ms": {"normal",
/// "offset", "inclination_deg", "reference", "failed", "inliers", "message"
/// (when it failed), "method", "subcloud_points", "time_ms"}.
inline nlohmann::json ground_result_json(const pipelines::GroundNormalResult& r, pipelines::GroundMethod method, const std::string& reference) {
    nlohmann::json doc;
    doc["normal"] = vec_json(r.normal);
    doc["offset"] = number_json(r.offset);
    doc["inclination_deg"] = number_json(r.inclination_deg);
    doc["reference"] = reference;
    doc["failed"] = r.failed;
    doc["inliers"] = r.inliers;
    if (!r.message.empty()) doc["message"] = r.message;
    doc["method"] = pipelines::to_string(method);
    doc["subcloud_points"] = r.subcloud_points;
    doc["time_ms"] = r.elapsed_ms;
    return doc;
}

// --- one fitted model (`shapesac fit`) ---------------------------------------

/// {"type": "plane", "normal", "offset"}.
template <class T>
nlohmann::json model_json(const Plane<T>& p) {
    nlohmann::json j = plane_json(p);
    j["type"] = "plane";
    return j;
}

/// {"type": "cylinder", "axis_point", "axis", "radius", "extent": [t_min,
/// t_max] along the axis from axis_point (null while unbounded), "length"
/// (bounded only)}.
template <class T, class NormalTerm>
nlohmann::json model_json(const Cylinder<T, NormalTerm>& c) {
    nlohmann::json j{{"type", "cylinder"}, {"axis_point", vec_json(c.point())}, {"axis", vec_json(c.axis())}, {"radius", number_json(double(c.radius()))}};
    if (c.bounded()) {
        j["extent"] = {number_json(double(c.extent_min())), number_json(double(c.extent_max()))};
        j["length"] = number_json(double(c.length()));
    } else {
        j["extent"] = nullptr;
    }
    return j;
}

/// {"type": "cuboid", "center", "rotation", "size" (null while unbounded),
/// "bounded", "faces_seen"}.
template <class T, class Solver>
nlohmann::json model_json(const Cuboid<T, Solver>& b) {
    return {{"type", "cuboid"},
            {"center", vec_json(b.center())},
            {"rotation", matrix_json(b.rotation())},
            {"size", b.bounded() ? vec_json(b.extents()) : nlohmann::json(nullptr)},
            {"bounded", b.bounded()},
            {"faces_seen", b.faces_seen()}};
}

/// {"type": "sphere", "center", "radius"}.
template <class T, class Solver, class NormalTerm>
nlohmann::json model_json(const Sphere<T, Solver, NormalTerm>& s) {
    return {{"type", "sphere"}, {"center", vec_json(s.center())}, {"radius", number_json(double(s.radius()))}};
}

/// {"type": "cone", "apex", "axis" (from the apex into the opening),
/// "half_angle_deg", "extent": [t_min, t_max] along the axis from the apex
/// (null while unbounded), "length" (bounded only)}.
template <class T, class NormalTerm>
nlohmann::json model_json(const Cone<T, NormalTerm>& c) {
    nlohmann::json j{{"type", "cone"}, {"apex", vec_json(c.apex())}, {"axis", vec_json(c.axis())},
                     {"half_angle_deg", number_json(double(c.half_angle()) * 180.0 / 3.14159265358979323846)}};
    if (c.bounded()) {
        j["extent"] = {number_json(double(c.extent_min())), number_json(double(c.extent_max()))};
        j["length"] = number_json(double(c.length()));
    } else {
        j["extent"] = nullptr;
    }
    return j;
}

/// {"type": "line", "point", "direction", "extent": [t_min, t_max] from
/// point (null while unbounded), "length" (bounded only)}.
template <class T>
nlohmann::json model_json(const Line3<T>& l) {
    nlohmann::json j{{"type", "line"}, {"point", vec_json(l.point())}, {"direction", vec_json(l.direction())}};
    if (l.bounded()) {
        j["extent"] = {number_json(double(l.extent_min())), number_json(double(l.extent_max()))};
        j["length"] = number_json(double(l.length()));
    } else {
        j["extent"] = nullptr;
    }
    return j;
}

/// {"type": "circle", "center", "normal", "radius"}.
template <class T>
nlohmann::json model_json(const Circle3<T>& k) {
    return {{"type", "circle"}, {"center", vec_json(k.center())}, {"normal", vec_json(k.normal())}, {"radius", number_json(double(k.radius()))}};
}

/// {"model" (model_json, null when none was found), "inliers" (count),
/// "iterations", "stop_reason", "message" (when none was found), "sigma"
/// (metres, where the estimator estimates the noise: MAGSAC++)}.
template <class Model>
nlohmann::json fit_result_json(const Result<Model>& r) {
    nlohmann::json j;
    j["model"] = r.found() ? model_json(*r.model) : nlohmann::json(nullptr);
    j["inliers"] = r.inlier_count();
    j["iterations"] = r.iterations;
    j["stop_reason"] = to_string(r.stop_reason);
    if (!r.found()) j["message"] = r.message;
    if (r.sigma) j["sigma"] = number_json(*r.sigma);
    return j;
}

}  // namespace shapesac::io
