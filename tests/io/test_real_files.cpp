// The real frames of ../shared/data/real load with the counts MANIFEST.md
// lists (skipped when the folder is absent), and KITTI .bin round trips.
#include "io_test_support.hpp"
#include "support/real_data.hpp"

#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/io/png.hpp>

using namespace shapesac;
using namespace shapesac::io;

TEST_CASE("real: sac_plane_test.pcd (ascii) — 3283 points with normals and curvature") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "pcl/sac_plane_test.pcd");
    const CloudData d = read_pcd(file);
    CHECK(d.cloud.size() == 3283);
    CHECK(d.cloud.has_normals());
    CHECK(d.fields.curvature.size() == 3283);
    // First row of the file: 1.068 0.094720997 -0.016231 -0.33680952 -0.5904243 -0.73345655 0.021525998
    CHECK(d.cloud.point(0).x() == 1.068f);
    CHECK(d.cloud.normal(0).z() == -0.73345655f);
    CHECK(d.fields.curvature[0] == 0.021525998f);
    // Re-encoding in every encoding gives the same cloud back.
    for (PcdEncoding e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
        const CloudData back = read_pcd_buffer(encode_pcd(d.cloud, d.fields, e));
        iotest::check_same(d.cloud, d.fields, back.cloud, back.fields);
    }
}

TEST_CASE("real: milk.pcd (binary_compressed) — 13,704 points") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "pcl/milk.pcd");
    const CloudData d = read_pcd(file);
    CHECK(d.cloud.size() == 13704);
    CHECK(d.cloud.dropped_non_finite() == 0);
    CHECK_FALSE(d.cloud.is_organized());
}

TEST_CASE("real: mug scene — organized 640 x 480, rgba, 139,897 points with z in [0, 1.5] (PCL tutorial)") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "pcl/table_scene_mug_stereo_textured.pcd");
    const CloudData d = read_pcd(file);
    CHECK(d.cloud.is_organized());
    CHECK(d.cloud.width() == 640);
    CHECK(d.cloud.height() == 480);
    CHECK(d.cloud.size() + d.cloud.dropped_non_finite() == 307200);
    CHECK(d.fields.rgba.size() == d.cloud.size());
    const auto z = d.cloud.z().array();
    CHECK(((z >= 0.0f) && (z <= 1.5f)).count() == 139897);
    // VIEWPOINT 0 0 0 0 1 0 0: a half turn about x.
    CHECK(d.viewpoint_orientation.w() == 0.0f);
    CHECK(d.viewpoint_orientation.x() == 1.0f);
    // Organized write -> read keeps the grid.
    const CloudData back = read_pcd_buffer(encode_pcd(d.cloud, d.fields));
    iotest::check_same(d.cloud, d.fields, back.cloud, back.fields);
}

TEST_CASE("real: mOSD learn0.pcd — label x y z rgba, labels follow the README") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "mosd-learn/learn0.pcd");
    const CloudData d = read_pcd(file);
    CHECK(d.cloud.is_organized());
    CHECK(d.cloud.size() + d.cloud.dropped_non_finite() == 307200);
    REQUIRE(d.fields.label.size() == d.cloud.size());
    std::size_t table = 0, object = 0;
    for (std::uint32_t l : d.fields.label) {
        table += l >= 1 && l <= 9;
        object += l >= 10;
    }
    CHECK(table > 10000);
    CHECK(object > 100);
}

TEST_CASE("real: caixa.ply (binary, double xyz + uchar rgb) — 46,370 points") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "pyransac3d/caixa.ply");
    const CloudData d = read_ply(file);
    CHECK(d.cloud.size() == 46370);
    CHECK(d.fields.rgba.size() == 46370);
    CHECK(alpha_of(d.fields.rgba[0]) == 255);
}

TEST_CASE("real: KITTI 000000.bin — 115,384 points, sensor 1.75 m above the road") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "kitti/velodyne/000000.bin");
    const CloudData d = read_kitti_bin(file);
    CHECK(d.cloud.size() == 115384);
    REQUIRE(d.fields.intensity.size() == 115384);
    CHECK(d.fields.intensity.front() >= 0.0f);
    CHECK(*std::max_element(d.fields.intensity.begin(), d.fields.intensity.end()) <= 1.0f);
    // The 5th percentile of z lies near the road, about -1.75 m.
    std::vector<float> z(d.cloud.z().data(), d.cloud.z().data() + d.cloud.size());
    std::nth_element(z.begin(), z.begin() + z.size() / 20, z.end());
    CHECK(z[z.size() / 20] == doctest::Approx(-1.75).epsilon(0.1));
    const CloudData back = read_kitti_bin_buffer(encode_kitti_bin(d.cloud, d.fields));
    iotest::check_same(d.cloud, d.fields, back.cloud, back.fields);
}

TEST_CASE("real: TUM_depth.png — 640 x 480 16-bit, depth at 1/5000 m") {
    SHAPESAC_REQUIRE_REAL_FILE(file, "tum/TUM_depth.png");
    const DepthImage img = read_png16(file);
    CHECK(img.width == 640);
    CHECK(img.height == 480);
    const PointCloud c = depth_to_cloud(img, PinholeIntrinsics{}, depth_scale_tum);
    CHECK(c.size() > 200000);
    CHECK(c.z().maxCoeff() < 10.0f);  // an office: nothing beyond 10 m
    CHECK(c.z().minCoeff() > 0.2f);
    CHECK(cloud_to_depth(c, 640, 480, PinholeIntrinsics{}, depth_scale_tum).pixels == img.pixels);
}

TEST_CASE("kitti: round trip, NaN rows dropped with their reflectance, truncated file refused") {
    const auto s = iotest::make_sample(31, 100, false, true);
    const CloudData back = read_kitti_bin_buffer(encode_kitti_bin(s.cloud, s.fields));
    CHECK(back.fields.intensity == s.fields.intensity);
    std::string bytes = encode_kitti_bin(s.cloud, s.fields);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bytes.data() + 16, &nan, 4);  // second point's x
    const CloudData holed = read_kitti_bin_buffer(bytes);
    CHECK(holed.cloud.size() == s.cloud.size() - 1);
    CHECK(holed.fields.intensity[1] == s.fields.intensity[2]);
    const std::string msg = iotest::parse_error_of([&] { read_kitti_bin_buffer(bytes.substr(0, 37), "scan.bin"); });
    CHECK(msg.find("scan.bin") != std::string::npos);
    CHECK(msg.find("byte 32") != std::string::npos);
    CHECK(msg.find("not a multiple of 16") != std::string::npos);
    CHECK(read_kitti_bin_buffer("").cloud.empty());
    CHECK_THROWS_WITH_AS(read_kitti_bin(iotest::scratch_dir() / "does_not_exist.bin"), doctest::Contains("no such file"), ParseError);
    CHECK_THROWS_WITH_AS(read_pcd(iotest::scratch_dir()), doctest::Contains("not a regular file"), ParseError);  // a folder
}
