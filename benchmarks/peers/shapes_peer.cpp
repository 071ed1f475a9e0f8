// Whole-scene shape detection, ours (pipelines/scene_shapes.hpp) beside
// CGAL's Efficient RANSAC (Schnabel, Wahl & Klein 2007; CGAL 5.5
// Shape_detection), on the same points with the same normals (our kNN PCA,
// k = 16, oriented towards the sensor, computed once per frame and given to
// both; ours keeps the frame organized, as `shapesac shapes` reads it, and
// connects by pixels), the same distance threshold, minimum support and
// normal angle.
//
// Frames: the PCL mug scene, mOSD learn0 (boxes) and learn33 (cylinders), the
// TUM office depth frame, and, for the tabletop docs, the 45 mOSD learn
// frames in turn with planes and cylinders only (the frames
// BM_TabletopObjects_Real_MOSD reads).
// Counters: shapes, planes, cylinders, spheres, cones; on the mug scene also
// mug_found (a cylinder whose axis is within 5 degrees of the reference axis
// in data/real/MANIFEST.md and passes within 1 cm of its point),
// mug_axis_to_table_deg (the angle between that cylinder's axis and the
// reference table normal) and spurious_cylinders (every other cylinder).
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/read_input.hpp>
#include <shapesac/pipelines/scene_shapes.hpp>
#include <shapesac/spatial/normal_estimation.hpp>

#include <benchmark/benchmark.h>

#if defined(SHAPESAC_PEER_CGAL)
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#endif

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace shapesac;

constexpr double kThreshold = 0.01;        // metres: the CLI's default (three times a Kinect's depth noise at 1-2 m)
constexpr std::size_t kMinPoints = 500;    // a shape of a VGA frame at 1 m: a 7 x 7 cm patch
constexpr double kNormalAngleDeg = 20.0;   // ours is fixed at 20 degrees; CGAL's normal_threshold = cos(20 deg)

std::string data_dir() {
    const char* env = std::getenv("SHAPESAC_DATA_DIR");
    return env ? env : SHAPESAC_DATA_DIR;
}

/// A frame as read (organized where the file is) with our normals attached
/// (NaN where a point has none), read once: what `shapesac shapes` sees. Ours
/// runs on it and connects by pixels where it is organized; the points
/// without a normal take part in nothing.
const PointCloud& organized_with_normals(const std::string& file) {
    static std::map<std::string, std::unique_ptr<PointCloud>> cache;
    auto& slot = cache[file];
    if (!slot) {
        const std::filesystem::path p = std::filesystem::path(data_dir()) / file;
        PointCloud cloud;
        if (p.extension() == ".png") {
            const auto in = io::read_input(p, io::PinholeIntrinsics{525, 525, 319.5, 239.5}, io::depth_scale_tum);
            cloud = io::depth_to_cloud(*in.depth, in.intrinsics, in.depth_scale);
        } else {
            cloud = io::read_input(p).data.cloud;
        }
        spatial::KnnNormalOptions kn;
        kn.k = 16;
        cloud.set_normals(spatial::estimate_normals(cloud, kn).normals);
        slot = std::make_unique<PointCloud>(std::move(cloud));
    }
    return *slot;
}

/// The points of organized_with_normals that have a normal, unorganized:
/// what CGAL is given.
const PointCloud& frame_with_normals(const std::string& file) {
    static std::map<std::string, std::unique_ptr<PointCloud>> cache;
    auto& slot = cache[file];
    if (!slot) {
        const PointCloud& cloud = organized_with_normals(file);
        const PointMatrix& n = cloud.normals();
        // Points without a normal are dropped.
        std::vector<Index> keep;
        for (Index i = 0; i < cloud.size(); ++i)
            if (n.row(i).allFinite()) keep.push_back(i);
        PointMatrix pts(Eigen::Index(keep.size()), 3), nrm(Eigen::Index(keep.size()), 3);
        for (std::size_t k = 0; k < keep.size(); ++k) {
            pts.row(Eigen::Index(k)) = cloud.points().row(keep[k]);
            nrm.row(Eigen::Index(k)) = n.row(keep[k]).normalized();
        }
        slot = std::make_unique<PointCloud>(pts, nrm);
    }
    return *slot;
}

struct Found {
    int planes = 0, cylinders = 0, spheres = 0, cones = 0;
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> cylinder_axes;  // point, direction
};

double line_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}

void report(benchmark::State& state, const std::string& file, const Found& f) {
    state.counters["shapes"] = f.planes + f.cylinders + f.spheres + f.cones;
    state.counters["planes"] = f.planes;
    state.counters["cylinders"] = f.cylinders;
    state.counters["spheres"] = f.spheres;
    state.counters["cones"] = f.cones;
    state.counters["points"] = double(frame_with_normals(file).size());
    if (file.find("mug") == std::string::npos) return;
    // data/real/MANIFEST.md: the mug's axis and the table plane.
    const Eigen::Vector3d axis = Eigen::Vector3d(0.20495, -0.721649, -0.661225).normalized(), point(0.0452105, 0.0924601, 0.790215);
    const Eigen::Vector3d table(-0.555, -0.363, -0.748);
    int mug = 0;
    double mug_angle = NAN;
    for (const auto& [p, a] : f.cylinder_axes) {
        const double off = (point - p).cross(a.normalized()).norm();
        if (line_angle_deg(a, axis) < 5.0 && off < 0.01 && mug == 0) {
            mug = 1;
            mug_angle = line_angle_deg(a, table);
        }
    }
    state.counters["mug_found"] = mug;
    state.counters["mug_axis_to_table_deg"] = mug_angle;
    state.counters["spurious_cylinders"] = f.cylinders - mug;
}

SceneShapesOptions our_options(bool planes_and_cylinders_only) {
    SceneShapesOptions o;
    o.threshold = kThreshold;
    o.min_points = kMinPoints;
    if (planes_and_cylinders_only) o.spheres = o.cones = false;
    return o;
}

Found run_ours(const PointCloud& cloud, bool planes_and_cylinders_only) {
    const SceneShapesResult r = detect_scene_shapes(cloud, our_options(planes_and_cylinders_only));
    Found f;
    for (const auto& s : r.shapes) {
        if (s.type == SceneShapeType::Plane) ++f.planes;
        if (s.type == SceneShapeType::Sphere) ++f.spheres;
        if (s.type == SceneShapeType::Cone) ++f.cones;
        if (const auto* c = std::get_if<Cylinder<float>>(&s.model)) {
            ++f.cylinders;
            f.cylinder_axes.emplace_back(c->point().cast<double>(), c->axis().cast<double>());
        }
    }
    return f;
}

#if defined(SHAPESAC_PEER_CGAL)
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Pwn = std::pair<Kernel::Point_3, Kernel::Vector_3>;
using PwnVector = std::vector<Pwn>;
using Traits = CGAL::Shape_detection::Efficient_RANSAC_traits<Kernel, PwnVector, CGAL::First_of_pair_property_map<Pwn>,
                                                              CGAL::Second_of_pair_property_map<Pwn>>;
using EfficientRansac = CGAL::Shape_detection::Efficient_RANSAC<Traits>;

PwnVector to_cgal(const PointCloud& cloud) {
    PwnVector v;
    v.reserve(std::size_t(cloud.size()));
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f p = cloud.point(i), n = cloud.normal(i);
        v.emplace_back(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Vector_3(n.x(), n.y(), n.z()));
    }
    return v;
}

Found run_cgal(PwnVector& points, bool planes_and_cylinders_only) {
    EfficientRansac ransac;
    ransac.set_input(points);
    ransac.add_shape_factory<CGAL::Shape_detection::Plane<Traits>>();
    ransac.add_shape_factory<CGAL::Shape_detection::Cylinder<Traits>>();
    if (!planes_and_cylinders_only) {
        ransac.add_shape_factory<CGAL::Shape_detection::Sphere<Traits>>();
        ransac.add_shape_factory<CGAL::Shape_detection::Cone<Traits>>();
    }
    EfficientRansac::Parameters prm;
    prm.probability = 0.01;  // 1 - our confidence 0.99
    prm.min_points = kMinPoints;
    prm.epsilon = kThreshold;
    prm.cluster_epsilon = 3.0 * 0.003;  // our connectivity: 3 x the spacing of a VGA frame at 1 m
    prm.normal_threshold = std::cos(kNormalAngleDeg * 3.14159265358979323846 / 180.0);
    ransac.detect(prm);
    Found f;
    for (const auto& s : ransac.shapes()) {
        if (dynamic_cast<CGAL::Shape_detection::Plane<Traits>*>(s.get())) ++f.planes;
        else if (auto* c = dynamic_cast<CGAL::Shape_detection::Cylinder<Traits>*>(s.get())) {
            ++f.cylinders;
            const auto l = c->axis();
            const auto p = l.point(0);
            const auto d = l.to_vector();
            f.cylinder_axes.emplace_back(Eigen::Vector3d(p.x(), p.y(), p.z()), Eigen::Vector3d(d.x(), d.y(), d.z()));
        } else if (dynamic_cast<CGAL::Shape_detection::Sphere<Traits>*>(s.get())) ++f.spheres;
        else if (dynamic_cast<CGAL::Shape_detection::Cone<Traits>*>(s.get())) ++f.cones;
    }
    return f;
}
#endif

const std::vector<std::string>& scene_frames() {
    static const std::vector<std::string> files = {"pcl/table_scene_mug_stereo_textured.pcd", "mosd-learn/learn0.pcd",
                                                   "mosd-learn/learn33.pcd", "tum/TUM_depth.png"};
    return files;
}

bool present(const std::string& file, benchmark::State& state) {
    if (std::filesystem::exists(std::filesystem::path(data_dir()) / file)) return true;
    state.SkipWithError((file + " not found under " + data_dir()).c_str());
    return false;
}

void BM_SceneShapes_Ours(benchmark::State& state) {
    const std::string file = scene_frames()[std::size_t(state.range(0))];
    state.SetLabel(file);
    if (!present(file, state)) return;
    const PointCloud& cloud = organized_with_normals(file);
    Found f;
    for (auto _ : state) f = run_ours(cloud, false);
    report(state, file, f);
}
BENCHMARK(BM_SceneShapes_Ours)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

/// The 45 mOSD learn frames in turn, planes and cylinders (the frames of BM_TabletopObjects_Real_MOSD).
template <class Run>
void tabletop_rows(benchmark::State& state, Run&& run) {
    std::vector<std::string> files;
    for (int k = 0; k < 45; ++k) files.push_back("mosd-learn/learn" + std::to_string(k) + ".pcd");
    if (!present(files.front(), state)) return;
    for (const auto& f : files) (void)organized_with_normals(f);
    std::size_t next = 0;
    double shapes = 0, planes = 0, cylinders = 0;
    for (auto _ : state) {
        const Found f = run(files[next]);
        shapes += f.planes + f.cylinders;
        planes += f.planes;
        cylinders += f.cylinders;
        next = (next + 1) % files.size();
    }
    const double n = double(state.iterations());
    state.counters["shapes_per_frame"] = shapes / n;
    state.counters["planes_per_frame"] = planes / n;
    state.counters["cylinders_per_frame"] = cylinders / n;
}

void BM_SceneShapes_Ours_TabletopMOSD(benchmark::State& state) {
    tabletop_rows(state, [](const std::string& f) { return run_ours(organized_with_normals(f), true); });
}
BENCHMARK(BM_SceneShapes_Ours_TabletopMOSD)->Unit(benchmark::kMillisecond)->Iterations(45);

#if defined(SHAPESAC_PEER_CGAL)
void BM_SceneShapes_CGAL(benchmark::State& state) {
    const std::string file = scene_frames()[std::size_t(state.range(0))];
    state.SetLabel(file);
    if (!present(file, state)) return;
    PwnVector points = to_cgal(frame_with_normals(file));
    Found f;
    for (auto _ : state) f = run_cgal(points, false);
    report(state, file, f);
}
BENCHMARK(BM_SceneShapes_CGAL)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_SceneShapes_CGAL_TabletopMOSD(benchmark::State& state) {
    std::map<std::string, PwnVector> converted;
    tabletop_rows(state, [&](const std::string& f) {
        auto it = converted.find(f);
        if (it == converted.end()) it = converted.emplace(f, to_cgal(frame_with_normals(f))).first;
        return run_cgal(it->second, true);
    });
}
BENCHMARK(BM_SceneShapes_CGAL_TabletopMOSD)->Unit(benchmark::kMillisecond)->Iterations(45);
#endif

}  // namespace
