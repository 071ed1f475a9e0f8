// Paper 000's table-plane pipeline on real frames recorded by others: the
// table of PCL's mug scene against the plane PCL's cylinder-segmentation
// tutorial publishes, and the mOSD learn scenes against their labels
// (../shared/data/real/MANIFEST.md). Skipped when absent.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/eval/plane_metrics.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/table_plane/labelled_truth.hpp>

#include <cmath>
#include <string>

using namespace shapesac;

TEST_CASE("mug scene: the table plane within 1 degree of PCL's, with the defaults and with Algorithm 3") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/table_scene_mug_stereo_textured.pcd");
    const auto data = io::read_pcd(path);
    REQUIRE(data.cloud.is_organized());
    // PCL: (-0.0161854, 0.837724, 0.545855, -0.528787), 117,410 inliers at 3 cm (after a 1.5 m pass-through).
    const Eigen::Vector3d pcl_normal(-0.0161854, 0.837724, 0.545855);
    const double pcl_offset = -0.528787;
    for (const auto approach : {pipelines::TableApproach::Msac, pipelines::TableApproach::Prosac,
                                pipelines::TableApproach::ProsacAlgorithm3}) {
        pipelines::TablePlaneOptions o;  // the simulator-tuned defaults: a stereo frame needs no other
        o.approach = approach;
        const auto r = pipelines::detect_table_plane(data.cloud, o);
        CAPTURE(pipelines::to_string(approach));
        CAPTURE(r.message);
        REQUIRE(r.found());
        const Eigen::Vector3d n = r.plane->normal().cast<double>();
        const double angle = std::atan2(n.cross(pcl_normal).norm(), std::abs(n.dot(pcl_normal))) * 180.0 / 3.14159265358979;
        CHECK(angle < 1.0);
        // Same plane, not a parallel one: the sign-aligned offsets agree within 1 cm.
        const double offset = n.dot(pcl_normal) < 0 ? -double(r.plane->offset()) : double(r.plane->offset());
        CHECK(std::abs(offset - pcl_offset) < 0.01);
        // The normal points to the camera (up) and about as many inliers as PCL's at 2 cm instead of 3.
        CHECK(r.plane->offset() > 0);
        CHECK(r.inliers.size() > 100000);
        CHECK(r.inliers.size() < 160000);
    }
}

// The mOSD learn set (45 Kinect table-top scenes; label 1-9 = table): the defaults,
// tuned on nothing of it, find the table in every scene by paper 000's rule against
// the plane of the labelled points, with at least 95 % of the inliers labelled table.
// Every scene, since each is a few milliseconds; skipped when the set is absent.
TEST_CASE("mOSD learn scenes: the table in all 45, its inliers >= 95 % table-labelled") {
    SHAPESAC_REQUIRE_REAL_FILE(first, "mosd-learn/learn0.pcd");
    std::size_t scenes = 0, true_detections = 0;
    for (int n = 0; n < 45; ++n) {
        const std::string name = "mosd-learn/learn" + std::to_string(n) + ".pcd";
        const auto path = test::real_file(name);
        REQUIRE_MESSAGE(path, name << " missing from a partial mOSD set");
        const auto data = io::read_pcd(*path);
        REQUIRE(data.fields.label.size() == std::size_t(data.cloud.size()));
        const auto truth = pipelines::labelled_table_truth(data.cloud, data.fields.label);
        REQUIRE(truth);
        const auto r = pipelines::detect_table_plane(data.cloud);
        CAPTURE(name);
        CAPTURE(r.message);
        ++scenes;
        REQUIRE(r.found());
        const bool ok = eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), truth->normal,
                                                      truth->centre);
        CHECK(ok);
        true_detections += ok;
        std::size_t on_table = 0;
        for (const Index i : r.inliers) on_table += data.fields.label[std::size_t(i)] >= 1 && data.fields.label[std::size_t(i)] <= 9;
        CHECK(double(on_table) >= 0.95 * double(r.inliers.size()));
        // Not a sliver of the table: most of the labelled top is found.
        CHECK(double(r.inliers.size()) >= 0.5 * double(truth->points));
    }
    CHECK(scenes == 45);
    CHECK(true_detections == 45);
}
