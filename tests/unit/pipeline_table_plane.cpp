// Paper 000's table-plane pipeline on simulated Kinect frames with exact truth:
// the detection rate by paper 000's rule, the pipeline's own invariants, and
// hostile input.
#include <doctest/doctest.h>

#include <shapesac/eval/plane_metrics.hpp>
#include <shapesac/eval/scene_metrics.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <vector>

using namespace shapesac;

namespace {
struct Frame {
    sim::CameraFrame frame;
    sim::GroundTruth truth;
};
Frame render_tabletop(std::uint64_t seed) {
    Random rng(seed);
    const auto scene = sim::make_tabletop_scene(rng);
    Frame f;
    f.frame = sim::render(sim::DepthCameraModel::kinect_v1(), scene.scene, scene.world_from_camera, rng);
    f.truth = scene.ground_truth(f.frame.point_labels);
    return f;
}
}  // namespace

TEST_CASE("paper 000 pipeline: the table of simulated tabletop scenes, without per-scene tuning") {
    int true_detections = 0, frames = 0;
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
        const Frame f = render_tabletop(seed);
        // Paper 000's rule: the table holds at least 10 % of the scene's points.
        if (!f.truth.table_plane || double(f.truth.table_plane->visible_points) < 0.1 * double(f.frame.cloud.size())) continue;
        ++frames;
        const auto r = pipelines::detect_table_plane(f.frame.cloud);
        CAPTURE(seed);
        CAPTURE(r.message);
        if (!r.found()) continue;
        const Eigen::Vector3d n = r.plane->normal().cast<double>();
        const bool ok = eval::is_true_table_detection(n, double(r.plane->offset()), f.truth);
        true_detections += ok;
        // The normal points toward the camera and the inliers lie on the plane.
        CHECK(r.plane->offset() > 0);
        std::size_t far = 0;
        for (const Index i : r.inliers) far += r.plane->distance(f.frame.cloud.point(i)) > 0.03f;
        CHECK(far * 100 < r.inliers.size());  // selected at 2 cm from the hypothesis, then refit
    }
    MESSAGE("true table detections (paper 000's rule): " << true_detections << " / " << frames);
    // The PROSAC variant with the Kinect noise model as quality, for the record.
    REQUIRE(frames >= 20);
    CHECK(double(true_detections) >= 0.95 * double(frames));
}

TEST_CASE("paper 000 pipeline: a known gravity replaces the pitch range") {
    const Frame f = render_tabletop(3);  // a table well above paper 000's 10 % rule, whatever the compiler's rounding
    REQUIRE(f.truth.table_plane);
    REQUIRE(double(f.truth.table_plane->visible_points) > 0.3 * double(f.frame.cloud.size()));
    pipelines::TablePlaneOptions o;
    o.gravity = f.truth.gravity;
    o.pitch_min_deg = 0;   // the pitch range no longer matters
    o.pitch_max_deg = 5;
    const auto r = pipelines::detect_table_plane(f.frame.cloud, o);
    REQUIRE(r.found());
    CHECK(eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), f.truth));
    // A gravity that contradicts the scene finds nothing, and says why.
    o.gravity = Eigen::Vector3d::UnitX();
    const auto none = pipelines::detect_table_plane(f.frame.cloud, o);
    CHECK_FALSE(none.found());
    CHECK(none.message.find("constraints") != std::string::npos);
}

TEST_CASE("paper 000 pipeline: same input and seed give the same table") {
    const Frame f = render_tabletop(9);
    const auto a = pipelines::detect_table_plane(f.frame.cloud);
    const auto b = pipelines::detect_table_plane(f.frame.cloud);
    REQUIRE(a.found());
    REQUIRE(b.found());
    CHECK(a.inliers == b.inliers);
    CHECK(a.plane->normal() == b.plane->normal());
}

TEST_CASE("paper 000 pipeline: hostile input") {
    CHECK_FALSE(pipelines::detect_table_plane(PointCloud()).found());
    pipelines::TablePlaneOptions bad;
    bad.voxel_leaf = 0;
    CHECK_THROWS_AS(pipelines::detect_table_plane(PointCloud(), bad), InvalidArgument);
    bad = {};
    bad.height_min = 2;
    bad.height_max = 1;
    CHECK_THROWS_AS(pipelines::detect_table_plane(PointCloud(), bad), InvalidArgument);
    // A cloud with no table (a single wall facing the camera).
    PointMatrix wall(4000, 3);
    Random rng(1);
    for (int i = 0; i < 4000; ++i) wall.row(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 2.0f;
    const auto r = pipelines::detect_table_plane(PointCloud(wall));
    CHECK_FALSE(r.found());
    CHECK_FALSE(r.message.empty());
}
