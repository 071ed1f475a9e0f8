// Simulator geometry: exact intersections, noise-free renders on their labelled
// primitives, the culled camera raster against brute-force ray casting.
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <doctest/doctest.h>

#include <cmath>

using namespace shapesac;
using namespace shapesac::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d translation(double x, double y, double z) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(x, y, z);
    return t;
}

// Camera at the world origin looking along world +z (camera frame = world frame).
const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

}  // namespace

TEST_CASE("sim: primitive intersections hit the surface at the closed-form distance") {
    const Eigen::Vector3d o(0, 0, 0);
    SUBCASE("unbounded plane z = 2 along a slanted ray") {
        const Primitive p = Primitive::plane(Eigen::Vector3d(0, 0, -1), 2.0, ObjectClass::Wall);
        Scene s;
        s.add(p);
        double t;
        const Eigen::Vector3d d = Eigen::Vector3d(0.3, -0.2, 1.0);
        CHECK(s.cast(o, d, t) == 0);
        CHECK(t == doctest::Approx(2.0).epsilon(1e-14));  // dir.z = 1: t is the depth
        CHECK(s.cast(o, -d, t) == kNoLabel);                // behind the origin
    }
    SUBCASE("box seen along its axis, from inside, and missed") {
        Scene s;
        s.add(Primitive::box(translation(0, 0, 3), {1.0, 2.0, 0.5}, ObjectClass::Box));
        double t;
        CHECK(s.cast(o, {0, 0, 1}, t) == 0);
        CHECK(t == doctest::Approx(2.75));
        CHECK(s.cast({0, 0, 3}, {1, 0, 0}, t) == 0);  // inside: the exit face
        CHECK(t == doctest::Approx(0.5));
        CHECK(s.cast(o, {0, 1, 0}, t) == kNoLabel);
    }
    SUBCASE("capped cylinder: side, cap, and an uncapped tube seen from inside") {
        Scene s;
        s.add(Primitive::cylinder(translation(2, 0, 0), 0.5, 1.0, ObjectClass::Cup));
        double t;
        CHECK(s.cast(o, {1, 0, 0}, t) == 0);
        CHECK(t == doctest::Approx(1.5));
        CHECK(s.cast({2, 0, 3}, {0, 0, -1}, t) == 0);  // from above onto the cap
        CHECK(t == doctest::Approx(2.5));
        Scene tube;
        tube.add(Primitive::cylinder(kIdentity, 1.0, 10.0, ObjectClass::Wall, false));
        CHECK(tube.cast(o, {0, 1, 0}, t) == 0);
        CHECK(t == doctest::Approx(1.0));
        CHECK(tube.cast(o, {0, 0, 1}, t) == kNoLabel);  // along the open axis
    }
    SUBCASE("cone: the lateral surface between its cut and its base, the base disc when capped") {
        // Apex at (0, 0, 2) opening down, half-angle 30 degrees, from 0.2 to 1 m below the apex.
        const double alpha = kPi / 6;
        Scene s;
        s.add(Primitive::cone({0, 0, 2}, {0, 0, -1}, alpha, 0.2, 1.0, ObjectClass::Other, true));
        double t;
        // A horizontal ray at height 1.5 (0.5 below the apex) meets the surface at x = -0.5 tan(alpha).
        CHECK(s.cast({-3, 0, 1.5}, {1, 0, 0}, t) == 0);
        CHECK(t == doctest::Approx(3.0 - 0.5 * std::tan(alpha)));
        CHECK(s.at(0).surface_distance({-3 + t, 0, 1.5}) < 1e-12);
        // Above the cut (0.1 below the apex) the ray passes through the missing tip.
        CHECK(s.cast({-3, 0, 1.9}, {1, 0, 0}, t) == kNoLabel);
        // From below onto the base disc at z = 1; uncapped, the ray goes in and meets the inside.
        CHECK(s.cast({0.3, 0, 0}, {0, 0, 1}, t) == 0);
        CHECK(t == doctest::Approx(1.0));
        Scene open;
        open.add(Primitive::cone({0, 0, 2}, {0, 0, -1}, alpha, 0.2, 1.0, ObjectClass::Other, false));
        CHECK(open.cast({0.3, 0, 0}, {0, 0, 1}, t) == 0);
        CHECK(t == doctest::Approx(2.0 - 0.3 / std::tan(alpha)));
        // A vertical ray through the cut tip meets nothing.
        CHECK(open.cast({0.1, 0, 0}, {0, 0, 1}, t) == kNoLabel);
        // The mirror nappe above the apex is not part of the cone.
        CHECK(open.cast({-3, 0, 2.5}, {1, 0, 0}, t) == kNoLabel);
        // The outward normal of the lateral surface, and the half-angle back.
        CHECK(open.at(0).half_angle() == doctest::Approx(alpha));
        const Eigen::Vector3d n = open.at(0).local_normal({0.5 * std::tan(alpha), 0, 0.5});
        CHECK(n.x() == doctest::Approx(std::cos(alpha)));
        CHECK(n.z() == doctest::Approx(-std::sin(alpha)));
    }
    SUBCASE("bounded rectangle only inside its extents") {
        Scene s;
        s.add(Primitive::rectangle(translation(0, 0, 1), 1.0, 0.5, ObjectClass::Table));
        double t;
        CHECK(s.cast(o, {0.49, 0.24, 1}, t) == 0);
        CHECK(s.cast(o, {0.51, 0.0, 1}, t) == kNoLabel);
        CHECK(s.cast(o, {0.0, 0.26, 1}, t) == kNoLabel);
    }
}

TEST_CASE("sim: bad primitives and sensors are rejected with a named parameter") {
    CHECK_THROWS_AS(Primitive::cone({0, 0, 0}, {0, 0, 1}, 0.3, 0.5, 0.2, ObjectClass::Other), InvalidArgument);  // near > far
    CHECK_THROWS_AS(Primitive::cone({0, 0, 0}, {0, 0, 1}, 1.6, 0.0, 1.0, ObjectClass::Other), InvalidArgument);  // a plane, not a cone
    CHECK_THROWS_AS(Primitive::plane(Eigen::Vector3d::Zero(), 1.0, ObjectClass::Floor), InvalidArgument);
    CHECK_THROWS_AS(Primitive::plane(Eigen::Vector3d(0, 0, std::nan("")), 1.0, ObjectClass::Floor), InvalidArgument);
    CHECK_THROWS_AS(Primitive::box(kIdentity, {0.1, 0.0, 0.1}, ObjectClass::Box), InvalidArgument);
    CHECK_THROWS_AS(Primitive::cylinder(kIdentity, -1.0, 0.1, ObjectClass::Cup), InvalidArgument);
    CHECK_THROWS_WITH_AS(Primitive::rectangle(kIdentity, 1.0, std::nan(""), ObjectClass::Wall), doctest::Contains("rectangle depth"),
                         InvalidArgument);
    DepthCameraModel cam;
    cam.width = 0;
    Scene s;
    Random rng(1);
    CHECK_THROWS_WITH_AS(render(cam, s, kIdentity, rng), doctest::Contains("camera width"), InvalidArgument);
    cam = DepthCameraModel{};
    cam.max_depth = 0.1;
    CHECK_THROWS_WITH_AS(render(cam, s, kIdentity, rng), doctest::Contains("max_depth"), InvalidArgument);
    cam = DepthCameraModel{};
    cam.dropout_probability = 1.5;
    CHECK_THROWS_AS(render(cam, s, kIdentity, rng), InvalidArgument);
    LidarModel lidar = LidarModel::hesai_xt32();
    lidar.elevations_deg.clear();
    CHECK_THROWS_WITH_AS(render(lidar, s, kIdentity, rng), doctest::Contains("channel count"), InvalidArgument);
    CHECK_THROWS_AS(object_class_from_string("teapot"), InvalidArgument);
    CHECK(object_class_from_string("cup") == ObjectClass::Cup);
}

TEST_CASE("sim: an empty scene renders an all-invalid frame") {
    Random rng(3);
    const CameraFrame f = render(DepthCameraModel::kinect_v1(), Scene{}, kIdentity, rng);
    CHECK(f.cloud.size() == 0);
    CHECK(f.cloud.is_organized());
    CHECK(f.depth_mm.size() == 640u * 480u);
    for (auto d : f.depth_mm) REQUIRE(d == 0);
}

TEST_CASE("sim: the depth of a known plane at a pixel is exact (ideal Kinect)") {
    // Plane z = 1.5 tilted: n = (0, -sin a, cos a) through (0, 0, 1.5).
    const double a = 0.4;
    const Eigen::Vector3d n(0, -std::sin(a), std::cos(a));
    Scene s;
    s.add(Primitive::plane(n, -n.dot(Eigen::Vector3d(0, 0, 1.5)), ObjectClass::Wall));
    const DepthCameraModel cam = DepthCameraModel::kinect_v1().ideal();
    Random rng(1);
    const CameraFrame f = render(cam, s, kIdentity, rng);
    REQUIRE(f.cloud.size() > 0);
    for (int v : {0, 100, 239, 240, 479})
        for (int u : {0, 13, 319, 320, 639}) {
            const Eigen::Vector3d ray = cam.ray(u, v);
            const double z = 1.5 * n.z() / n.dot(ray);  // n . (z ray) = n . (0, 0, 1.5)
            const std::int64_t k = f.cloud.index_at_pixel(v, u);
            if (z < cam.min_depth || z > cam.max_depth) {
                CHECK(k == -1);
                continue;
            }
            REQUIRE(k >= 0);
            CHECK(f.true_depth[std::size_t(v) * 640 + std::size_t(u)] == doctest::Approx(z).epsilon(1e-12));
            CHECK(f.cloud.point(Index(k)).z() == doctest::Approx(z).epsilon(1e-6));
            CHECK(f.cloud.point(Index(k)).x() == doctest::Approx((u - cam.cx) / cam.fx * z).epsilon(1e-6));
            CHECK(f.pixel_labels[std::size_t(v) * 640 + std::size_t(u)] == 0);
        }
    // With the millimetre image the PNG and the cloud agree: z = depth_mm / 1000.
    DepthCameraModel mm = cam;
    mm.millimetre_depth = true;
    const CameraFrame g = render(mm, s, kIdentity, rng);
    for (Index k = 0; k < g.cloud.size(); k += 997) {
        const auto pix = std::size_t(g.cloud.source_index(k));
        CHECK(g.cloud.point(k).z() == doctest::Approx(g.depth_mm[pix] * 1e-3).epsilon(1e-7));
        CHECK(std::abs(g.depth_mm[pix] * 1e-3 - g.true_depth[pix]) <= 0.0005 + 1e-12);
    }
}

TEST_CASE("sim: every noise-free point of a tabletop scene lies on its labelled primitive") {
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
        Random rng(seed);
        const TabletopScene ts = make_tabletop_scene(rng);
        const CameraFrame f = render(DepthCameraModel::kinect_v1().ideal(), ts.scene, ts.world_from_camera, rng);
        REQUIRE(f.cloud.size() > 1000);
        REQUIRE(f.point_labels.size() == f.cloud.size());
        double worst = 0;
        for (Index k = 0; k < f.cloud.size(); ++k) {
            const Eigen::Vector3d pw = ts.world_from_camera * f.cloud.point(k).cast<double>();
            worst = std::max(worst, ts.scene.at(f.point_labels[k]).surface_distance(pw));
        }
        CHECK(worst < 2e-6 * 5.0);  // float storage of points up to ~5 m
    }
}

TEST_CASE("sim: the culled camera raster equals brute-force ray casting, label by label") {
    Random rng(11);
    const TabletopScene ts = make_tabletop_scene(rng);
    const DepthCameraModel cam = DepthCameraModel::kinect_v1().ideal();
    const CameraFrame f = render(cam, ts.scene, ts.world_from_camera, rng);
    std::size_t compared = 0, mismatches = 0;
    for (int v = 0; v < cam.height; v += 7)
        for (int u = 0; u < cam.width; u += 5) {
            const std::size_t i = std::size_t(v) * std::size_t(cam.width) + std::size_t(u);
            double t;
            const Eigen::Vector3d dir = ts.world_from_camera.linear() * cam.ray(u, v);
            std::int32_t id = ts.scene.cast(ts.world_from_camera.translation(), dir, t);
            if (!(t >= cam.min_depth && t <= cam.max_depth)) id = kNoLabel;
            ++compared;
            if (id != f.pixel_labels[i]) ++mismatches;
            else if (id != kNoLabel) REQUIRE(f.true_depth[i] == doctest::Approx(t).epsilon(1e-9));
        }
    CHECK(compared > 8000);
    CHECK(mismatches == 0);
}

TEST_CASE("sim: ideal LiDAR returns lie on their primitives at the sensor's ranges") {
    for (int e = 0; e < kLidarEnvironmentCount; ++e) {
        Random rng(100 + std::uint64_t(e));
        LidarSequenceParams prm;
        prm.frames = 10;
        const LidarSequence seq = make_lidar_sequence(LidarEnvironment(e), rng, prm);
        const Scene scene = seq.scene_at(5);
        const Eigen::Isometry3d pose = seq.frames[5].world_from_sensor;
        const LidarModel lidar = LidarModel::hesai_xt32().ideal();
        const LidarFrame f = render(lidar, scene, pose, rng);
        CAPTURE(to_string(LidarEnvironment(e)));
        CHECK(f.width == 1000);
        CHECK(f.height == 32);
        REQUIRE(f.cloud.size() > 5000);
        double worst = 0;
        for (Index k = 0; k < f.cloud.size(); ++k) {
            const Eigen::Vector3d p = f.cloud.point(k).cast<double>();
            worst = std::max(worst, scene.at(f.point_labels[k]).surface_distance(pose * p) / std::max(1.0, p.norm()));
        }
        CHECK(worst < 1e-6);
        // Column c, row r looks along (cos el cos az, cos el sin az, sin el).
        const std::int64_t k = f.cloud.index_at_pixel(31, 250);  // lowest beam, azimuth 90 deg
        if (k >= 0) {
            const Eigen::Vector3d p = f.cloud.point(Index(k)).cast<double>().normalized();
            CHECK(p.x() == doctest::Approx(0.0).epsilon(1e-5));
            CHECK(std::asin(p.z()) == doctest::Approx(-16.0 * 3.14159265358979323846 / 180).epsilon(1e-5));
        }
    }
}

TEST_CASE("sim: LiDAR spurious returns (shell, hands) stay inside paper 002's r_fil = 0.35 m") {
    Random rng(7);
    const LidarSequence seq = make_lidar_sequence(LidarEnvironment::Hall, rng);
    LidarModel lidar = LidarModel::hesai_xt32();
    lidar.shell_return_probability = 0.05;
    std::size_t shell = 0, hands = 0;
    for (std::size_t frame : {0u, 30u, 60u, 90u}) {
        const Scene scene = seq.scene_at(frame);
        const LidarFrame f = render(lidar, scene, seq.frames[frame].world_from_sensor, rng);
        for (Index k = 0; k < f.cloud.size(); ++k) {
            const double r = f.cloud.point(k).cast<double>().norm();
            const std::int32_t l = f.point_labels[k];
            if (l == kShellLabel) {
                ++shell;
                CHECK(r == doctest::Approx(0.145).epsilon(0.15));
            } else if (scene.at(l).object_class == ObjectClass::Hand) {
                ++hands;
                CHECK(r < 0.35);
                CHECK(r > 0.145);
            }
        }
    }
    CHECK(double(shell) / (4 * 32000) == doctest::Approx(0.05).epsilon(0.1));
    CHECK(hands > 100);
}
