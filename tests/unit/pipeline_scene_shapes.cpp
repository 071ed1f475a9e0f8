// detect_scene_shapes: a scene of a floor, a pipe, a ball and a cone with
// clutter (every shape found with its type and parameters, each point in at
// most one shape, the strip a shape shares with the floor given to the shape
// it fits best), determinism by seed, estimated normals, and bad input (empty,
// too small, all on one line, no type enabled) answered with a message.
#include <doctest/doctest.h>

#include <shapesac/eval/scene_shapes_eval.hpp>
#include <shapesac/pipelines/scene_shapes.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/shape_scene.hpp>
#include <shapesac/testing/primitive_scenes.hpp>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

using namespace shapesac;
using shapesac::testing::PrimitiveSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Truth {
    Plane<double> floor = Plane<double>(Eigen::Vector3d::UnitZ(), 0.0);
    Cylinder<double> pipe = Cylinder<double>(Eigen::Vector3d(-0.3, 0.2, 0.0), Eigen::Vector3d::UnitZ(), 0.05).with_extents(0.0, 0.3);
    Sphere<double> ball = Sphere<double>(Eigen::Vector3d(0.3, 0.3, 0.1), 0.1);
    Cone<double> cone = Cone<double>(Eigen::Vector3d(0.0, -0.3, 0.35), -Eigen::Vector3d::UnitZ(), 0.35).with_extents(0.05, 0.35);
};

/// Rows of several samples in one cloud (with normals); `owner` per row: 0 floor, 1 pipe, 2 ball, 3 cone, -1 clutter.
PointCloud scene_cloud(std::uint64_t seed, std::vector<int>& owner, bool with_normals = true) {
    Random rng(seed);
    const Truth t;
    std::vector<Eigen::Vector3f> p, n;
    owner.clear();
    // The floor: a 1.2 m square, 1 mm noise, skipping what the objects cover.
    for (int i = 0; i < 6000; ++i) {
        const Eigen::Vector3d q(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.normal(0.0, 0.001));
        if ((q.head<2>() - t.pipe.point().head<2>()).norm() < 0.05 || (q.head<2>() - t.ball.center().head<2>()).norm() < 0.02) continue;
        p.push_back(q.cast<float>());
        n.push_back(Eigen::Vector3f::UnitZ());
        owner.push_back(0);
    }
    PrimitiveSceneSpec spec;
    spec.points = 1200;
    spec.inlier_share = 1.0;
    spec.noise_sigma = 0.001;
    spec.visible = 2 * kPi;
    const auto add = [&](const shapesac::testing::SurfaceSample& s, int who) {
        for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
            if (s.points(i, 2) < 0.003f) continue;  // below the floor
            p.push_back(s.points.row(i).transpose());
            n.push_back(s.normals.row(i).transpose());
            owner.push_back(who);
        }
    };
    add(shapesac::testing::make_cylinder_scene(rng, t.pipe, Eigen::Vector3d(0, 0, 1), [&] {
            shapesac::testing::CylinderSceneSpec c;
            c.points = 1200;
            c.inlier_share = 1.0;
            return c;
        }()),
        1);
    spec.visible = 2.2;  // the ball's upper cap
    add(shapesac::testing::make_sphere_scene(rng, t.ball, Eigen::Vector3d(0.3, 0.3, 1.0), spec), 2);
    spec.visible = 2 * kPi;
    add(shapesac::testing::make_cone_scene(rng, t.cone, Eigen::Vector3d(0, 0, 1), spec), 3);
    for (int i = 0; i < 300; ++i) {  // clutter
        p.push_back(Eigen::Vector3f(float(rng.uniform(-0.6, 0.6)), float(rng.uniform(-0.6, 0.6)), float(rng.uniform(0.02, 0.5))));
        n.push_back(shapesac::testing::random_unit_vector(rng).cast<float>());
        owner.push_back(-1);
    }
    PointMatrix pts(Eigen::Index(p.size()), 3), nrm(Eigen::Index(p.size()), 3);
    for (std::size_t i = 0; i < p.size(); ++i) {
        pts.row(Eigen::Index(i)) = p[i].transpose();
        nrm.row(Eigen::Index(i)) = n[i].transpose();
    }
    return with_normals ? PointCloud(pts, nrm) : PointCloud(pts);
}

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

}  // namespace

TEST_CASE("scene shapes: a floor, a pipe, a ball and a cone, each found once with its parameters") {
    std::vector<int> owner;
    const PointCloud cloud = scene_cloud(3, owner);
    SceneShapesOptions o;
    o.threshold = 0.005;
    const SceneShapesResult r = detect_scene_shapes(cloud, o);
    CAPTURE(r.message);
    const Truth t;
    int planes = 0, pipes = 0, balls = 0, cones = 0;
    for (const SceneShape& s : r.shapes) {
        if (const auto* p = std::get_if<Plane<float>>(&s.model)) {
            if (line_angle(p->normal().cast<double>(), t.floor.normal()) < 0.02 && std::abs(double(p->offset())) < 0.005) ++planes;
        } else if (const auto* c = std::get_if<Cylinder<float>>(&s.model)) {
            if (line_angle(c->axis().cast<double>(), t.pipe.axis()) < 0.05 && std::abs(double(c->radius()) - 0.05) < 0.004) ++pipes;
        } else if (const auto* b = std::get_if<Sphere<float>>(&s.model)) {
            if ((b->center().cast<double>() - t.ball.center()).norm() < 0.005 && std::abs(double(b->radius()) - 0.1) < 0.005) ++balls;
        } else if (const auto* k = std::get_if<Cone<float>>(&s.model)) {
            if (line_angle(k->axis().cast<double>(), t.cone.axis()) < 0.05 && std::abs(double(k->half_angle()) - 0.35) < 0.03 &&
                (k->apex().cast<double>() - t.cone.apex()).norm() < 0.02)
                ++cones;
        }
    }
    CHECK(planes == 1);
    CHECK(pipes == 1);
    CHECK(balls == 1);
    CHECK(cones == 1);
    CHECK(r.shapes.size() == 4);  // nothing spurious from the clutter
    // Each point in at most one shape, and the labels agree with the inlier lists.
    std::vector<int> seen(std::size_t(cloud.size()), -1);
    for (std::size_t k = 0; k < r.shapes.size(); ++k)
        for (const Index i : r.shapes[k].inliers) {
            CHECK(seen[std::size_t(i)] == -1);
            seen[std::size_t(i)] = int(k);
        }
    CHECK(seen == r.label);
    // Most of each object's points go to its own shape, not the floor.
    std::vector<std::size_t> own(4, 0), total(4, 0);
    for (Index i = 0; i < cloud.size(); ++i) {
        const int w = owner[std::size_t(i)];
        if (w < 0 || r.label[std::size_t(i)] < 0) continue;
        ++total[std::size_t(w)];
        const SceneShapeType ty = r.shapes[std::size_t(r.label[std::size_t(i)])].type;
        own[std::size_t(w)] += int(ty) == w ? 1 : 0;
    }
    for (int w = 0; w < 4; ++w) CHECK(double(own[std::size_t(w)]) >= 0.9 * double(total[std::size_t(w)]));
    // Same seed, same shapes.
    const SceneShapesResult again = detect_scene_shapes(cloud, o);
    CHECK(again.label == r.label);
}

TEST_CASE("scene shapes: estimated normals when the cloud has none; types can be switched off") {
    std::vector<int> owner;
    const PointCloud cloud = scene_cloud(5, owner, false);
    SceneShapesOptions o;
    o.threshold = 0.005;
    o.cylinders = o.spheres = o.cones = false;
    const SceneShapesResult r = detect_scene_shapes(cloud, o);
    CHECK(r.normals_estimated);
    REQUIRE(!r.shapes.empty());
    for (const auto& s : r.shapes) CHECK(s.type == SceneShapeType::Plane);
    const auto* floor = std::get_if<Plane<float>>(&r.shapes.front().model);
    REQUIRE(floor);
    CHECK(line_angle(floor->normal().cast<double>(), Eigen::Vector3d::UnitZ()) < 0.02);
}

TEST_CASE("scene shapes: bad input gets a clear result") {
    SUBCASE("empty cloud") {
        const auto r = detect_scene_shapes(PointCloud(PointMatrix(0, 3)));
        CHECK(r.shapes.empty());
        CHECK(r.message == "the cloud is empty");
    }
    SUBCASE("all points on one line") {
        PointMatrix p(500, 3);
        for (int i = 0; i < 500; ++i) p.row(i) << float(i) * 0.01f, float(i) * 0.02f, 1.0f;
        const auto r = detect_scene_shapes(PointCloud(p));
        CHECK(r.shapes.empty());
        CHECK(r.message.find("one line") != std::string::npos);
    }
    SUBCASE("too few points") {
        PointMatrix p(50, 3);
        p.setRandom();
        const auto r = detect_scene_shapes(PointCloud(p));
        CHECK(r.shapes.empty());
        CHECK(r.message.find("fewer than min_points") != std::string::npos);
    }
    SUBCASE("invalid options throw, naming the option") {
        std::vector<int> owner;
        const PointCloud cloud = scene_cloud(1, owner);
        SceneShapesOptions o;
        o.planes = o.cylinders = o.spheres = o.cones = false;
        CHECK_THROWS_WITH(detect_scene_shapes(cloud, o), doctest::Contains("at least one shape type"));
        o = SceneShapesOptions{};
        o.threshold = -1;
        CHECK_THROWS_WITH(detect_scene_shapes(cloud, o), doctest::Contains("threshold"));
    }
}

namespace {

/// The largest 26-connected component by breadth-first search over a map of
/// cells: the reference for CellGrid (ties: the component reached first).
std::vector<Index> reference_component(const PointMatrix& P, const std::vector<Index>& support, double cell) {
    using C = std::array<std::int64_t, 3>;
    std::map<C, std::vector<std::size_t>> cells;  // cell -> positions in support
    std::vector<C> of(support.size());
    for (std::size_t k = 0; k < support.size(); ++k) {
        for (int a = 0; a < 3; ++a) of[k][std::size_t(a)] = std::int64_t(std::floor(double(P(support[k], a)) / cell));
        cells[of[k]].push_back(k);
    }
    std::map<C, int> label;
    std::vector<std::size_t> size;
    std::vector<std::size_t> first;  // first support position of each component
    for (std::size_t k = 0; k < support.size(); ++k) {
        if (label.count(of[k])) continue;
        const int id = int(size.size());
        size.push_back(0);
        first.push_back(k);
        std::vector<C> queue{of[k]};
        label[of[k]] = id;
        while (!queue.empty()) {
            const C c = queue.back();
            queue.pop_back();
            size.back() += cells[c].size();
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const C d{c[0] + dx, c[1] + dy, c[2] + dz};
                        if (cells.count(d) && !label.count(d)) {
                            label[d] = id;
                            queue.push_back(d);
                        }
                    }
        }
    }
    int best = 0;
    for (int id = 1; id < int(size.size()); ++id)
        if (size[std::size_t(id)] > size[std::size_t(best)]) best = id;
    std::vector<Index> out;
    for (std::size_t k = 0; k < support.size(); ++k)
        if (label[of[k]] == best) out.push_back(support[k]);
    return out;
}

}  // namespace

TEST_CASE("scene shapes: the connectivity grid's components and touch test equal a breadth-first search over cells") {
    // Blobs of points at random places and spreads, so components merge,
    // split and tie; negative coordinates included (floor, not truncation).
    Random rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        const int n = 200 + int(rng.uniform_index(2000));
        PointMatrix P(n, 3);
        for (int i = 0; i < n; ++i) {
            const double spread = trial % 2 ? 0.02 : 0.2;
            const Eigen::Vector3d c(double(rng.uniform_index(4)) * 0.1 - 0.15, rng.uniform(-0.1, 0.1), 0.0);
            for (int a = 0; a < 3; ++a) P(i, a) = float(c(a) + rng.uniform(-spread, spread));
        }
        std::vector<Index> all(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) all[std::size_t(i)] = Index(i);
        const double cell = 0.005 + 0.01 * rng.uniform(0.0, 1.0);
        const scene_shapes_detail::CellGrid grid(P, all, cell);
        // A random support, in a shuffled order (rows of P are the points themselves here).
        std::vector<Index> support;
        for (Index i = 0; i < Index(n); ++i)
            if (rng.uniform(0.0, 1.0) < 0.6) support.push_back(i);
        for (std::size_t k = support.size(); k > 1; --k) std::swap(support[k - 1], support[rng.uniform_index(std::uint32_t(k))]);
        CHECK(grid.largest_component(support, all) == reference_component(P, support, cell));
        // The touch test: cell of i within one cell of some support point.
        const std::vector<std::uint8_t> near = grid.dilated(support);
        for (Index i = 0; i < Index(n); i += 7) {
            bool touches = false;
            for (const Index s : support) {
                bool adjacent = true;
                for (int a = 0; a < 3; ++a)
                    adjacent = adjacent && std::abs(std::floor(double(P(i, a)) / cell) - std::floor(double(P(s, a)) / cell)) <= 1.0;
                touches = touches || adjacent;
            }
            CHECK(bool(near[std::size_t(grid.cell_of(i))]) == touches);
        }
    }
}

namespace {

/// The QVGA Kinect out to where its disparity step reaches `tau`.
sim::DepthCameraModel kinect_to_threshold(double tau, bool ideal) {
    return eval::camera_to_threshold(sim::DepthCameraModel::kinect_v1_qvga(), tau, ideal);
}

/// Points of `truths` further than 0.1 mm from their truth's model (ideal camera).
std::size_t points_off_their_truth(const std::vector<eval::ShapeTruth>& truths, const PointCloud& cloud, const std::vector<int>& point_truth) {
    std::size_t off = 0;
    for (std::size_t i = 0; i < point_truth.size(); ++i) {
        if (point_truth[i] < 0) continue;
        const Eigen::Vector3d x = cloud.point(Index(i)).cast<double>();
        const double d = std::visit(
            [&](const auto& m) {
                using M = std::decay_t<decltype(m)>;
                if constexpr (std::is_same_v<M, Plane<double>>) return std::abs(m.signed_distance(x));
                else if constexpr (std::is_same_v<M, Sphere<double>>) return std::abs((x - m.center()).norm() - m.radius());
                else if constexpr (std::is_same_v<M, Cylinder<double>>) {
                    const Eigen::Vector3d q = x - m.point();
                    return std::abs((q - q.dot(m.axis()) * m.axis()).norm() - m.radius());
                } else {
                    const Eigen::Vector3d q = x - m.apex();
                    const double along = q.dot(m.axis()), rho = (q - along * m.axis()).norm();
                    return std::abs(rho * std::cos(m.half_angle()) - along * std::sin(m.half_angle()));
                }
            },
            truths[std::size_t(point_truth[i])].model);
        off += d > 1e-4 ? 1 : 0;
    }
    return off;
}

std::string counts_text(const eval::ShapeTypeCounts& c) {
    return std::to_string(c.found) + " of " + std::to_string(c.truths) + " truths found, " + std::to_string(c.true_detections) + " of " +
           std::to_string(c.detections) + " detections true";
}

double recall(const eval::ShapeTypeCounts& c) { return c.truths ? double(c.found) / double(c.truths) : 0.0; }
double precision(const eval::ShapeTypeCounts& c) { return c.detections ? double(c.true_detections) / double(c.detections) : 0.0; }

}  // namespace

TEST_CASE("scene shapes on simulated rooms and tabletops: the truths are the surfaces the camera saw") {
    for (const auto kind : {sim::ShapeSceneKind::Room, sim::ShapeSceneKind::Tabletop}) {
        Random rng(3);
        sim::ShapeSceneParams p;
        p.kind = kind;
        const sim::ShapeScene sc = sim::make_shape_scene(rng, p);
        const sim::CameraFrame f = sim::render(kinect_to_threshold(eval::shape_scene_threshold(kind), true), sc.scene, sc.world_from_camera, rng);
        std::vector<int> point_truth;
        const auto truths = eval::shape_truths(sc.scene, sc.world_from_camera, f.cloud, f.point_labels, point_truth);
        CHECK(truths.size() >= 4);
        std::size_t labelled = 0;
        for (const int t : point_truth) labelled += t >= 0 ? 1 : 0;
        CHECK(labelled > 30000);
        CHECK(points_off_their_truth(truths, f.cloud, point_truth) == 0);
    }
}

TEST_CASE("scene shapes on simulated rooms and tabletops (depth camera): every type found, precision and recall") {
    // Rooms: balls, standing and lying pipes, traffic cones and boxes on a
    // floor; tabletops: the same, smaller, on a table (sim/shape_scene.hpp).
    for (const auto kind : {sim::ShapeSceneKind::Room, sim::ShapeSceneKind::Tabletop}) {
        CAPTURE(int(kind));
        sim::ShapeSceneParams p;
        p.kind = kind;
        SceneShapesOptions o;
        o.threshold = eval::shape_scene_threshold(kind);
        SUBCASE("ideal camera") {
            const auto run = eval::evaluate_shape_scenes(p, kinect_to_threshold(o.threshold, true), o, 6);
            const auto t = run.score.total();
            INFO(counts_text(t));
            // Floors below what g++ and clang builds measure on these 6 scenes
            // (recall 0.83-0.95, precision 0.85-0.95; the compilers round
            // differently and the scenes then differ): a regression guard,
            // not the target (docs/scene_shapes.md has the 20-scene table).
            CHECK(recall(t) >= 0.75);
            CHECK(precision(t) >= 0.75);
            for (const auto type : {SceneShapeType::Plane, SceneShapeType::Cylinder, SceneShapeType::Sphere, SceneShapeType::Cone}) {
                CAPTURE(to_string(type));
                CHECK(run.score.by_type[std::size_t(type)].truths > 0);
                CHECK(run.score.by_type[std::size_t(type)].found > 0);
            }
        }
        SUBCASE("Kinect noise and disparity steps") {
            const auto t = eval::evaluate_shape_scenes(p, kinect_to_threshold(o.threshold, false), o, 6).score.total();
            INFO(counts_text(t));
            CHECK(recall(t) >= 0.6);     // measured 0.68-0.89
            CHECK(precision(t) >= 0.7);  // measured 0.78-0.94
        }
    }
}

TEST_CASE("scene shapes on simulated streets (LiDAR): the truths are the surfaces the beams hit, and the detector's floors") {
    // A street around paper 002's XT32 (sim/shape_scene.hpp): the ground, a
    // facade, poles, cones, bollards, cabinets and drain pipes.
    sim::ShapeSceneParams p;
    p.kind = sim::ShapeSceneKind::Street;
    {
        Random rng(3);
        const sim::ShapeScene sc = sim::make_shape_scene(rng, p);
        const sim::LidarFrame f = sim::render(eval::street_lidar(true), sc.scene, sc.world_from_camera, rng);
        std::vector<int> point_truth;
        const auto truths = eval::shape_truths(sc.scene, sc.world_from_camera, f.cloud, f.point_labels, point_truth);
        CHECK(truths.size() >= 4);
        std::size_t labelled = 0;
        for (const int t : point_truth) labelled += t >= 0 ? 1 : 0;
        CHECK(labelled > 15000);  // the ground and the facade take most of the 32 x 1000 beams
        CHECK(points_off_their_truth(truths, f.cloud, point_truth) == 0);
        // The sensor sits at the shell's centre, facing every way: the ground is
        // seen all around it, nowhere nearer than the lowest beam's ring.
        for (Index i = 0; i < f.cloud.size(); i += 97) CHECK(f.cloud.point(i).norm() > 0.4f);
    }
    SceneShapesOptions o;
    o.threshold = eval::shape_scene_threshold(p.kind);
    o.min_points = eval::shape_scene_min_points(p.kind);
    for (const bool ideal : {true, false}) {
        CAPTURE(ideal);
        const auto run = eval::evaluate_shape_scenes(p, eval::street_lidar(ideal), o, 6);
        const auto t = run.score.total();
        INFO(counts_text(t));
        // Regression floors below what g++ and clang builds measure on these 6
        // scenes (recall 0.70-0.75, precision 0.79-0.84, with or without the
        // range noise); far below the target (docs/scene_shapes.md: a facade
        // split in two by a pole in front of it, thin poles seen by a few columns).
        CHECK(recall(t) >= 0.6);
        CHECK(precision(t) >= 0.65);
        CHECK(run.score.by_type[std::size_t(SceneShapeType::Plane)].found >= 10);  // ground and facade of (nearly) every scene: 13-15
        CHECK(run.score.by_type[std::size_t(SceneShapeType::Cylinder)].truths > 0);
    }
}

TEST_CASE("scene shapes: the pixel grid of an organized cloud connects points within the radius in the image") {
    Random rng(5);
    const int w = 40, h = 30, radius = 2;
    for (int trial = 0; trial < 10; ++trial) {
        PointMatrix pixels(w * h, 3);
        for (int i = 0; i < w * h; ++i) {
            const bool valid = rng.uniform(0.0, 1.0) < 0.8;
            pixels.row(i) = valid ? Eigen::RowVector3f(float(i % w) * 0.01f, float(i / w) * 0.01f, 1.0f)
                                  : Eigen::RowVector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        }
        const PointCloud cloud = PointCloud::organized(w, h, pixels);
        std::vector<Index> all;
        for (Index i = 0; i < cloud.size(); ++i)
            if (rng.uniform(0.0, 1.0) < 0.9) all.push_back(i);  // the working points
        const auto grid = scene_shapes_detail::CellGrid::image(cloud, all, radius);
        // A sparse support in the working set, so it splits into components.
        std::vector<Index> support;
        for (std::size_t k = 0; k < all.size(); ++k)
            if (rng.uniform(0.0, 1.0) < 0.25) support.push_back(Index(k));
        // Reference: breadth-first search over pixels within the radius.
        std::map<std::int64_t, std::size_t> at;  // pixel -> position in support
        for (std::size_t k = 0; k < support.size(); ++k) at[cloud.source_index(all[support[k]])] = k;
        std::vector<int> label(support.size(), -1);
        std::vector<std::size_t> size;
        for (std::size_t k = 0; k < support.size(); ++k) {
            if (label[k] >= 0) continue;
            const int id = int(size.size());
            size.push_back(0);
            std::vector<std::size_t> queue{k};
            label[k] = id;
            while (!queue.empty()) {
                const std::size_t q = queue.back();
                queue.pop_back();
                ++size.back();
                const std::int64_t p = cloud.source_index(all[support[q]]);
                for (int dv = -radius; dv <= radius; ++dv)
                    for (int du = -radius; du <= radius; ++du) {
                        const int v = int(p / w) + dv, u = int(p % w) + du;
                        if (v < 0 || v >= h || u < 0 || u >= w) continue;
                        const auto it = at.find(std::int64_t(v) * w + u);
                        if (it != at.end() && label[it->second] < 0) {
                            label[it->second] = id;
                            queue.push_back(it->second);
                        }
                    }
            }
        }
        REQUIRE(size.size() > 1);
        int best = 0;
        for (int id = 1; id < int(size.size()); ++id)
            if (size[std::size_t(id)] > size[std::size_t(best)]) best = id;
        std::vector<Index> expected;
        for (std::size_t k = 0; k < support.size(); ++k)
            if (label[k] == best) expected.push_back(support[k]);
        CHECK(grid.largest_component(support, all) == expected);
    }
    CHECK_THROWS_AS(scene_shapes_detail::CellGrid::image(PointCloud(PointMatrix::Zero(4, 3)), {0, 1}, 2), InvalidArgument);
}
