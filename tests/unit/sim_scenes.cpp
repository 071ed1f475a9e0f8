// Scene builders: the ground truth agrees with the geometry and the rendered
// labels; the sphere rolls without slipping; RapidCheck generators.
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>
#include <shapesac/testing/scene_generators.hpp>

#include <support/rapidcheck_doctest.hpp>

#include <doctest/doctest.h>

#include <cmath>

using namespace shapesac;
using namespace shapesac::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

double min_surface_distance(const Scene& s, const Eigen::Vector3d& p, ObjectClass skip = ObjectClass::Hand) {
    double best = std::numeric_limits<double>::infinity();
    for (const Primitive& q : s.primitives())
        if (q.object_class != skip) best = std::min(best, q.surface_distance(p));
    return best;
}

}  // namespace

TEST_CASE("sim: tabletop scenes follow papers 000 / 003 and their truth matches the geometry") {
    for (std::uint64_t seed = 1; seed <= 25; ++seed) {
        CAPTURE(seed);
        Random rng(seed);
        const TabletopScene ts = make_tabletop_scene(rng);
        const Eigen::Vector3d eye = ts.world_from_camera.translation();
        const Eigen::Vector3d axis = ts.world_from_camera.linear().col(2);
        const double above = eye.z() - ts.table_height;
        CHECK(ts.table_height >= 0.7);
        CHECK(ts.table_height <= 0.8);
        CHECK(above >= 0.4);  // issue 9's range
        CHECK(above <= 0.9);
        const double pitch = std::asin(-axis.z()) * 180 / kPi;
        CHECK(pitch >= 20.0 - 1e-9);
        CHECK(pitch <= 50.0 + 1e-9);
        CHECK(eye.x() > 0.0);  // inside the room

        const CameraFrame f = render(DepthCameraModel::kinect_v1().ideal(), ts.scene, ts.world_from_camera, rng);
        const GroundTruth gt = ts.ground_truth(f.point_labels);
        REQUIRE(gt.table_plane);
        const PlaneTruth& table = *gt.table_plane;
        CHECK(table.signed_distance(gt.table_centre) == doctest::Approx(0.0).scale(1.0).epsilon(1e-9));
        CHECK(table.offset == doctest::Approx(above).epsilon(1e-9));
        CHECK(std::abs(table.normal.dot(gt.gravity)) == doctest::Approx(1.0).epsilon(1e-12));
        CHECK(table.visible_points > 2000);  // the camera looks at the table

        // Every labelled point of a truth plane lies on it (floor, walls, the table top face).
        for (const PlaneTruth& p : gt.planes) {
            std::size_t count = 0, on_plane = 0, outside_slab = 0;
            for (Index k = 0; k < f.cloud.size(); ++k) {
                if (f.point_labels[k] != p.id) continue;
                ++count;
                const double dist = p.signed_distance(f.cloud.point(k).cast<double>());
                on_plane += std::abs(dist) < 1e-5;
                // The table top is a 3 cm slab: its side faces lie between the plane and 3 cm below it.
                outside_slab += dist > 1e-5 || dist < -0.03 - 1e-5;
            }
            CHECK(count == p.visible_points);
            CHECK(outside_slab == 0);
            if (p.object_class == ObjectClass::Table) CHECK(on_plane > 0.6 * count);
            else CHECK(on_plane == count);
        }
        // Objects stand on the table, inside its top, apart from each other.
        for (std::size_t i = 0; i < gt.objects.size(); ++i) {
            const ObjectTruth& o = gt.objects[i];
            CHECK((o.object_class == ObjectClass::Cup || o.object_class == ObjectClass::Box));
            CHECK(table.signed_distance(o.centre) == doctest::Approx(o.height / 2).epsilon(1e-9));
            if (o.object_class == ObjectClass::Cup) {
                CHECK(o.radius >= 0.03);
                CHECK(o.radius <= 0.05);
                CHECK(o.height >= 0.05);
                CHECK(o.height <= 0.10);
                CHECK(std::abs(o.rotation.col(2).dot(table.normal)) == doctest::Approx(1.0));
            }
            const Eigen::Vector3d in_table = ts.world_from_camera * o.centre - ts.table_centre_world;
            const double foot = o.object_class == ObjectClass::Cup ? o.radius : 0.5 * std::hypot(o.size.x(), o.size.y());
            CHECK(std::hypot(in_table.x(), in_table.y()) <= 0.5 * ts.table_size.norm());
            for (std::size_t j = 0; j < i; ++j) {
                const ObjectTruth& p = gt.objects[j];
                const double foot_p = p.object_class == ObjectClass::Cup ? p.radius : 0.5 * std::hypot(p.size.x(), p.size.y());
                CHECK((o.centre - p.centre).norm() >= foot + foot_p + 0.05 - 1e-9 - std::abs(o.height - p.height) / 2);
            }
        }
    }
}

TEST_CASE("sim: cluttered tabletop scenes: lying cylinders, a box on a box, balls and blobs, with their truth") {
    TabletopParams prm;
    prm.cups_min = prm.cups_max = 1;
    prm.boxes_min = prm.boxes_max = 1;
    prm.chairs_max = 0;
    prm.lying_cylinders_min = prm.lying_cylinders_max = 1;
    prm.stacked_boxes_max = 1;
    prm.distractors_min = prm.distractors_max = 2;
    int lying = 0, stacked = 0, spheres = 0, on_surface = 0, labelled = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Random rng(seed);
        const auto s = make_tabletop_scene(rng, prm);
        const auto frame = render(DepthCameraModel::kinect_v1().ideal(), s.scene, s.world_from_camera, rng);
        std::vector<const Primitive*> boxes;
        for (const std::int32_t id : s.object_ids) {
            const Primitive& p = s.scene.at(id);
            if (p.shape == Shape::Cylinder && std::abs(p.axis().z()) < 1e-9) ++lying;  // the axis lies in the table plane
            if (p.shape == Shape::Sphere) {
                ++spheres;
                CHECK(p.object_class == ObjectClass::Other);
            }
            if (p.shape == Shape::Box) boxes.push_back(&p);
        }
        // The second box stands on the first: its bottom at the first's top.
        REQUIRE(boxes.size() == 2);
        CHECK(std::abs((boxes[1]->centre().z() - boxes[1]->half_extents.z()) - (boxes[0]->centre().z() + boxes[0]->half_extents.z())) < 1e-9);
        ++stacked;
        // Every rendered point labelled with a sphere lies on it (ideal camera).
        const Eigen::Isometry3d world_from_camera = s.world_from_camera;
        for (Index i = 0; i < frame.cloud.size(); ++i) {
            const std::int32_t l = frame.point_labels[std::size_t(i)];
            if (l < 0 || s.scene.at(l).shape != Shape::Sphere) continue;
            ++labelled;
            on_surface += s.scene.at(l).surface_distance(world_from_camera * frame.cloud.point(i).cast<double>()) < 2e-3;
        }
    }
    CHECK(lying == 3);
    CHECK(stacked == 3);
    CHECK(spheres >= 6);
    REQUIRE(labelled > 100);
    CHECK(on_surface >= labelled * 99 / 100);
}

TEST_CASE("sim: bad tabletop parameters are named") {
    Random rng(1);
    TabletopParams p;
    p.table_height_min = 0.9;
    p.table_height_max = 0.8;
    CHECK_THROWS_WITH_AS(make_tabletop_scene(rng, p), doctest::Contains("table_height"), InvalidArgument);
    p = TabletopParams{};
    p.camera_pitch_max_deg = 95;
    CHECK_THROWS_WITH_AS(make_tabletop_scene(rng, p), doctest::Contains("camera_pitch"), InvalidArgument);
    p = TabletopParams{};
    p.cups_max = -1;
    CHECK_THROWS_AS(make_tabletop_scene(rng, p), InvalidArgument);
}

TEST_CASE("sim: the sphere rolls without slipping on the ground of every paper 002 environment") {
    for (int e = 0; e < kLidarEnvironmentCount; ++e) {
        const LidarEnvironment env = LidarEnvironment(e);
        CAPTURE(to_string(env));
        Random rng(40 + std::uint64_t(e));
        LidarSequenceParams prm;
        prm.frames = 60;
        const LidarSequence seq = make_lidar_sequence(env, rng, prm);
        REQUIRE(seq.frames.size() == 60u);
        const double r = seq.sphere_radius;
        const double expected_step = seq.angular_speed * r / prm.rate_hz;
        CHECK(seq.angular_speed == doctest::Approx(env == LidarEnvironment::RampFast ? 5.0 : 2.0));
        for (std::size_t k = 0; k < seq.frames.size(); ++k) {
            const LidarFrameState& f = seq.frames[k];
            const Eigen::Vector3d c = f.world_from_sensor.translation();
            CHECK(f.ground_normal_world.norm() == doctest::Approx(1.0));
            CHECK((c - f.contact_world - r * f.ground_normal_world).norm() < 1e-12);
            CHECK(min_surface_distance(seq.environment_scene, f.contact_world) < 1e-9);    // touches the ground
            CHECK(min_surface_distance(seq.environment_scene, c) >= r - 1e-9);              // never inside it
            const GroundTruth gt = seq.ground_truth(k);
            REQUIRE(gt.ground_normal);
            CHECK((*gt.ground_normal - f.world_from_sensor.linear().transpose() * f.ground_normal_world).norm() < 1e-12);
            CHECK(gt.ground_plane->offset == doctest::Approx(r).epsilon(1e-12));  // Eq. 1: p_q = r_s n
            CHECK((gt.gravity - f.world_from_sensor.linear().transpose() * -Eigen::Vector3d::UnitZ()).norm() < 1e-12);
            if (k + 1 < seq.frames.size()) {
                const LidarFrameState& g = seq.frames[k + 1];
                const double travel = (g.world_from_sensor.translation() - c).norm();
                const Eigen::AngleAxisd turn(g.world_from_sensor.linear() * f.world_from_sensor.linear().transpose());
                CHECK(turn.angle() == doctest::Approx(travel / r).epsilon(1e-9));   // no slip
                CHECK(std::abs(turn.axis().dot(f.ground_normal_world)) < 1e-9);     // rolls, never spins
                if (env != LidarEnvironment::RampSlow && env != LidarEnvironment::RampFast)
                    CHECK(travel == doctest::Approx(expected_step).epsilon(1e-3));
            }
        }
    }
}

TEST_CASE("sim: ideal LiDAR ground points satisfy the ground plane of the frame") {
    for (LidarEnvironment env : {LidarEnvironment::Hallway, LidarEnvironment::Hall, LidarEnvironment::Wall}) {
        Random rng(3);
        const LidarSequence seq = make_lidar_sequence(env, rng);
        for (std::size_t k : {0u, 33u, 77u}) {
            const Scene scene = seq.scene_at(k);
            const LidarFrame f = render(LidarModel::hesai_xt32().ideal(), scene, seq.frames[k].world_from_sensor, rng);
            const GroundTruth gt = seq.ground_truth(k, f.point_labels);
            REQUIRE(gt.ground_plane->id >= 0);
            std::size_t n = 0;
            for (Index i = 0; i < f.cloud.size(); ++i) {
                if (f.point_labels[i] != gt.ground_plane->id) continue;
                ++n;
                REQUIRE(std::abs(gt.ground_plane->signed_distance(f.cloud.point(i).cast<double>())) < 1e-4);
            }
            CHECK(n > 1000);
        }
    }
    CHECK(lidar_environment_from_string("C") == LidarEnvironment::Wall);
    CHECK(lidar_environment_from_string("tunnel") == LidarEnvironment::Tunnel);
    CHECK(lidar_environment_from_string("F_hill_up") == LidarEnvironment::HillUp);
    CHECK_THROWS_AS(lidar_environment_from_string("Z"), InvalidArgument);
}

TEST_CASE("sim: hill sequences change the inclination continuously, up and down") {
    Random rng(8);
    const LidarSequence up = make_lidar_sequence(LidarEnvironment::HillUp, rng);
    const LidarSequence down = make_lidar_sequence(LidarEnvironment::HillDown, rng);
    auto incl = [](const LidarFrameState& f) { return std::acos(f.ground_normal_world.z()); };
    CHECK(incl(up.frames.front()) > incl(up.frames.back()));      // climbing a convex hill flattens
    CHECK(incl(down.frames.front()) < incl(down.frames.back()));  // descending steepens
    CHECK(incl(up.frames.front()) > 7.9 * kPi / 180);
}

TEST_CASE("sim: property — for any tabletop scene the table is visible and its truth plane holds") {
    SHAPESAC_PROPERTY("table visible, plane consistent", [](const TabletopScene& ts) {
        Random rng(1);
        const CameraFrame f = render(DepthCameraModel::sr3000().ideal(), ts.scene, ts.world_from_camera, rng);
        const GroundTruth gt = ts.ground_truth(f.point_labels);
        RC_ASSERT(gt.table_plane.has_value());
        RC_ASSERT(gt.table_plane->visible_points > 100u);
        std::size_t on_plane = 0;
        for (Index k = 0; k < f.cloud.size(); ++k)
            if (f.point_labels[k] == ts.table_id && std::abs(gt.table_plane->signed_distance(f.cloud.point(k).cast<double>())) < 1e-5)
                ++on_plane;
        RC_ASSERT(on_plane > 100u);
        RC_ASSERT(std::abs(gt.table_plane->signed_distance(gt.table_centre)) < 1e-9);
    });
}

TEST_CASE("sim: property — every generated LiDAR sequence keeps the sphere on its ground") {
    SHAPESAC_PROPERTY("contact on the ground", [](const LidarSequence& seq) {
        for (const LidarFrameState& f : seq.frames) {
            RC_ASSERT(min_surface_distance(seq.environment_scene, f.contact_world) < 1e-9);
            RC_ASSERT(min_surface_distance(seq.environment_scene, f.world_from_sensor.translation()) >= seq.sphere_radius - 1e-9);
        }
    });
}
