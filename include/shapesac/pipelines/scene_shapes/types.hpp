// shapesac/pipelines/scene_shapes/types.hpp — the scene detector's options,
// result and per-type model plumbing (see ../scene_shapes.hpp).
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/models/cone.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/models/sphere.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace shapesac {

enum class SceneShapeType { Plane, Cylinder, Sphere, Cone };

inline const char* to_string(SceneShapeType t) noexcept {
    switch (t) {
        case SceneShapeType::Plane: return "plane";
        case SceneShapeType::Cylinder: return "cylinder";
        case SceneShapeType::Sphere: return "sphere";
        case SceneShapeType::Cone: return "cone";
    }
    return "unknown";
}

struct SceneShapesOptions {
    /// Which types to look for (plane, cylinder, sphere, cone).
    bool planes = true, cylinders = true, spheres = true, cones = true;
    /// Inlier distance, metres: about three times the depth noise of a
    /// structured-light camera at 1-2 m (Khoshelham & Elberink 2012).
    double threshold = 0.01;
    /// A shape needs this many points: a 5 x 5 cm patch at the 2-3 mm spacing
    /// of a VGA depth camera at 1 m, below which a curved fit is not
    /// distinguishable from noise.
    std::size_t min_points = 200;
    /// Connectivity cell, metres; 0: three times the median nearest-neighbour
    /// spacing of the cloud (a gap of more than a few sample spacings
    /// separates two surfaces, Schnabel et al. Sec. 4.4).
    double connectivity = 0.0;
    /// On an organized cloud (a depth image) with connectivity 0: two points
    /// are neighbours when they are within this many pixels of each other
    /// in the image (2: a gap of one missing or outlying pixel does not cut
    /// a surface, as the voxel cell's three spacings); 0 uses the voxel grid
    /// on organized clouds too.
    int connectivity_pixels = 2;
    /// Probability of having sampled a shape of min_points points before the
    /// search stops (Schnabel et al. Eq. 2).
    double confidence = 0.99;
    /// Hard cap on minimal samples drawn (each gives one hypothesis per type).
    std::size_t max_samples = 200000;
    /// Points a candidate is scored on before verification.
    std::size_t score_subset = 2048;
    /// Samples per batch; the best candidate of a batch is verified.
    std::size_t batch = 64;
    /// k of the kNN PCA normals when the cloud has none.
    Index normal_neighbours = 16;
    std::uint64_t seed = 1;
};

/// One shape found.
struct SceneShape {
    SceneShapeType type = SceneShapeType::Plane;
    std::variant<Plane<float>, Cylinder<float>, Sphere<float>, Cone<float>> model;
    std::vector<Index> inliers;  ///< indices into the input cloud, ascending
    double rms = 0.0;            ///< root-mean-square residual of the inliers
    Eigen::Vector3f bounds_min = Eigen::Vector3f::Zero(), bounds_max = Eigen::Vector3f::Zero();  ///< of the inliers
};

struct SceneShapesResult {
    std::vector<SceneShape> shapes;  ///< largest support first
    std::vector<int> label;          ///< per input point: index into shapes, -1 for none
    std::string message;             ///< why nothing or little was found; empty on a normal run
    bool normals_estimated = false;
    double connectivity = 0.0;       ///< the connectivity cell used, metres (0 with pixel neighbours)
    int connectivity_pixels = 0;     ///< the pixel radius of the neighbours used (0: the voxel cell)
    std::size_t samples = 0;         ///< minimal samples drawn
    double elapsed_ms = 0.0;
};

namespace scene_shapes_detail {

constexpr double kNormalAngleRad = 20.0 * 3.14159265358979323846 / 180.0;  // NormalAngleWithinDeg<20>, as the CLI's cylinders
using PlaneM = Plane<float>;
using CylinderM = Cylinder<float, NormalAngleWithinDeg<20>>;
using SphereM = Sphere<float, SphereFromPointsNormals, NormalAngleWithinDeg<20>>;
using ConeM = Cone<float, NormalAngleWithinDeg<20>>;
using AnyModel = std::variant<PlaneM, CylinderM, SphereM, ConeM>;

/// Residuals with the normal test for every type (Plane has no normal term of
/// its own: added here).
inline void residuals(const AnyModel& m, const CloudView& v, Index begin, Index count, float* out) {
    std::visit([&](const auto& model) { model.residuals(v, begin, count, out); }, m);
    if (const auto* p = std::get_if<PlaneM>(&m)) {
        // The normal test over the normals' columns, as a select: it
        // vectorises (the products summed in the order of Vector3f::dot).
        const Eigen::Vector3f n = p->normal();
        const float cos_max = float(std::cos(kNormalAngleRad)), inf = std::numeric_limits<float>::infinity();
        const auto& normals = v.normals();
        const float* x = normals.data() + begin;  // the columns lie outerStride() apart
        const float* y = x + normals.outerStride();
        const float* z = y + normals.outerStride();
        for (Index k = 0; k < count; ++k) {
            const float c = std::abs(x[k] * n.x() + y[k] * n.y() + z[k] * n.z());
            out[k] = c >= cos_max ? out[k] : inf;
        }
    }
}

/// Indices (into v) of the points within `threshold`.
inline std::vector<Index> inliers_of(const AnyModel& m, const CloudView& v, float threshold) {
    std::vector<Index> out;
    std::vector<float> r(4096);
    for (Index b = 0; b < v.size(); b += 4096) {
        const Index c = std::min<Index>(4096, v.size() - b);
        residuals(m, v, b, c, r.data());
        for (Index k = 0; k < c; ++k)
            if (r[std::size_t(k)] < threshold) out.push_back(b + k);
    }
    return out;
}

inline std::optional<AnyModel> refit(const AnyModel& m, const CloudView& v, const std::vector<Index>& inliers) {
    return std::visit(
        [&](const auto& model) -> std::optional<AnyModel> {
            using M = std::decay_t<decltype(model)>;
            auto r = M::refit(v, inliers, model);
            if (!r) return std::nullopt;
            return AnyModel(*r);
        },
        m);
}

inline SceneShapeType type_of(const AnyModel& m) { return SceneShapeType(m.index()); }

}  // namespace scene_shapes_detail

}  // namespace shapesac
