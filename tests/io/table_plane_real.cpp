// Paper 000's table-plane pipeline on a real frame recorded by others: the
// table of PCL's mug scene against the plane PCL's cylinder-segmentation
// tutorial publishes (../shared/data/real/MANIFEST.md). Skipped when absent.
#include <doctest/doctest.h>
#include <support/real_data.hpp>

#include <shapesac/io/pcd.hpp>
#include <shapesac/pipelines/table_plane.hpp>

#include <cmath>

using namespace shapesac;

TEST_CASE("mug scene: the table plane within 1 degree of PCL's, with the defaults and with Algorithm 3") {
    SHAPESAC_REQUIRE_REAL_FILE(path, "pcl/table_scene_mug_stereo_textured.pcd");
    const auto data = io::read_pcd(path);
    REQUIRE(data.cloud.is_organized());
    // PCL: (-0.0161854, 0.837724, 0.545855, -0.528787), 117,410 inliers at 3 cm (after a 1.5 m pass-through).
    const Eigen::Vector3d pcl_normal(-0.0161854, 0.837724, 0.545855);
    const double pcl_offset = -0.528787;
    for (const auto approach : {pipelines::TableApproach::msac, pipelines::TableApproach::prosac,
                                pipelines::TableApproach::prosac_algorithm3}) {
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
