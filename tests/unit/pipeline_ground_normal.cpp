// Paper 002's ground-normal pipeline: simulated rolling-sphere frames with
// exact truth, every method and pre-processing, invariance, hostile input, and
// the real KITTI frame against MANIFEST.md's road plane.
#include <shapesac/eval/ground_normal_metrics.hpp>
#include <shapesac/io/kitti.hpp>  // header-only: needs no I/O library
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/sim/dataset.hpp>

#include "support/rapidcheck_doctest.hpp"
#include "support/real_data.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <iomanip>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

using namespace shapesac;
using namespace shapesac::pipelines;

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

/// Frame `k` of run `env` (A..H) of the simulator's LiDAR dataset with seed 7.
sim::DatasetSample lidar_frame(int env, std::size_t k, std::uint64_t frames = 20) {
    // Keyed by run and length: a sequence's trajectory depends on both, so a
    // call with another length must not get a cached sequence of the first.
    struct Cached {
        int env;
        std::uint64_t frames;
        sim::LidarSequence sequence;
    };
    static std::vector<Cached> cache;
    auto it = std::find_if(cache.begin(), cache.end(), [&](const Cached& e) { return e.env == env && e.frames == frames; });
    if (it == cache.end()) {
        cache.push_back({env, frames, sim::lidar_run_sequence(7, env, frames)});
        it = cache.end() - 1;
    }
    return sim::make_lidar_sample(it->sequence, k, 7, 1000 * std::uint64_t(env) + k);
}

/// Options for a frame: the prior is the truth tilted by `tilt_deg` (the last
/// frame's estimate of a rolling sphere), gravity from the truth pose.
GroundNormalOptions options_for(const sim::DatasetSample& s, double tilt_deg = 5.0) {
    GroundNormalOptions o;
    const Eigen::Vector3d n = *s.truth.ground_normal;
    const Eigen::Vector3d axis = n.unitOrthogonal();
    o.prev_normal = Eigen::AngleAxisd(tilt_deg * 3.14159265358979323846 / 180.0, axis) * n;
    o.gravity = s.truth.gravity;
    return o;
}

PointCloud rotated(const PointCloud& c, const Eigen::Matrix3f& r) {
    PointMatrix p = c.points() * r.transpose();
    return PointCloud(std::move(p));
}

/// A level floor z = -h (sensor h above it) seen on a disc, plus optional clutter.
PointMatrix floor_points(Random& rng, std::size_t n, double h, double radius, double noise) {
    PointMatrix p(Eigen::Index(n), 3);
    for (std::size_t i = 0; i < n; ++i) {
        const double r = radius * std::sqrt(rng.uniform01()), a = rng.uniform(0, 6.283185307179586);
        p.row(Eigen::Index(i)) << float(r * std::cos(a)), float(r * std::sin(a)), float(-h + noise * rng.normal());
    }
    return p;
}

}  // namespace

TEST_CASE("ground normal: names of the three choices round-trip and unknown names throw") {
    for (auto f : {GroundFilter::None, GroundFilter::Geometric, GroundFilter::KdTree}) CHECK(from_string<GroundFilter>(to_string(f)) == f);
    for (auto s : {GroundSubCloud::Geometric, GroundSubCloud::Knn}) CHECK(from_string<GroundSubCloud>(to_string(s)) == s);
    for (auto m : {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht})
        CHECK(from_string<GroundMethod>(to_string(m)) == m);
    CHECK(std::string(to_string(GroundFilter::KdTree)) == "kdtree");
    CHECK(ground_filter_from_string("KDT") == GroundFilter::KdTree);
    CHECK_THROWS_AS(ground_filter_from_string("voxel"), InvalidArgument);
    CHECK_THROWS_AS(ground_subcloud_from_string(""), InvalidArgument);
    CHECK_THROWS_AS(ground_method_from_string("msac"), InvalidArgument);
}

TEST_CASE("ground normal: every method recovers the simulated ground of the hall (geo-geo)") {
    const auto s = lidar_frame(1, 3);  // B_hall: the ground dominates
    const Eigen::Vector3d truth = *s.truth.ground_normal;
    for (auto m : {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht}) {
        CAPTURE(to_string(m));
        GroundNormalOptions o = options_for(s);
        o.method = m;
        const auto r = estimate_ground_normal(s.cloud, o);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(r.message.empty());
        CHECK(angle_deg(r.normal, truth) < 1.0);  // signed: the normal points away from the ground
        CHECK(r.offset == doctest::Approx(o.sphere_radius).epsilon(0.2));
        CHECK(r.inliers >= 100);
        CHECK(r.subcloud_points >= r.inliers);
        CHECK(r.attempts == 1);
        CHECK(std::abs(r.inclination_deg - angle_deg(r.normal, -s.truth.gravity)) < 1e-9);
    }
}

TEST_CASE("ground normal: all six pre-processing combinations on a hallway frame") {
    const auto s = lidar_frame(0, 5);  // A_hallway: walls as dominant as the floor
    const Eigen::Vector3d truth = *s.truth.ground_normal;
    for (auto f : {GroundFilter::None, GroundFilter::Geometric, GroundFilter::KdTree})
        for (auto sc : {GroundSubCloud::Geometric, GroundSubCloud::Knn}) {
            const std::string filter_name = to_string(f), subcloud_name = to_string(sc);
            CAPTURE(filter_name);
            CAPTURE(subcloud_name);
            GroundNormalOptions o = options_for(s);
            o.filter = f;
            o.subcloud = sc;
            const auto r = estimate_ground_normal(s.cloud, o);
            CHECK(r.preprocess_ms <= r.elapsed_ms);
            if (f == GroundFilter::None && sc == GroundSubCloud::Knn) {
                // Paper 002's worst case: the k nearest points of p_q are the
                // shell's reflections around the sensor, not the ground.
                CHECK(r.subcloud_points == o.knn);
                continue;
            }
            REQUIRE_MESSAGE(!r.failed, r.message);
            // The filtered combinations: within 0.14 deg over RANSAC seeds 1-200.
            // none-geo: see the next test case.
            CHECK(angle_deg(r.normal, truth) < (f == GroundFilter::None ? 2.5 : 0.5));
            if (sc == GroundSubCloud::Knn) CHECK(r.subcloud_points == o.knn);
        }
    // The kd-tree filter removes exactly what the geometric one removes.
    GroundNormalOptions geo = options_for(s), kdt = geo;
    kdt.filter = GroundFilter::KdTree;
    CHECK(estimate_ground_normal(s.cloud, geo).subcloud_points == estimate_ground_normal(s.cloud, kdt).subcloud_points);
    // The paper's order (down-sample everything, then crop) agrees with the fused crop.
    GroundNormalOptions paper = geo;
    paper.crop_before_downsampling = false;
    CHECK(angle_deg(estimate_ground_normal(s.cloud, paper).normal, truth) < 1.0);
}

// Two causes made the hallway frame above look flaky, and both are pinned here.
// 1. The simulator drew the sphere's start orientation as the four arguments
//    of one constructor call, whose evaluation order is unspecified: g++ and
//    clang++ (the sanitizer build) simulated different frames from the same
//    seed, so the same test met another frame (none-geo gave 0.53 deg with
//    g++, 1.10 with clang++). The draws are now sequenced; the frame's truth
//    is checked below, so a compiler-dependent simulator fails here.
// 2. none-geo's answer on that frame depends on the RANSAC seed. Without the
//    r_fil filter and the voxel grid its sub-cloud holds ~15k points; at a 90 %
//    inlier share the adaptive rule stops after a handful of hypotheses, and
//    the single PCA refit on the 1 cm band of a tilted hypothesis keeps part of
//    the tilt, so seeds 1-200 give 0.004-1.6 deg. That is a property of the
//    paper's none-geo + RANSAC + PCA, not a defect: the bound is 2.5 deg over
//    seeds, and the filtered combinations, whose voxel grid spreads the ground
//    over the whole 2 m disc, stay within 0.2 deg for every seed.
TEST_CASE("ground normal: the hallway frame is the same for every compiler, and none-geo's spread over seeds is bounded") {
    const auto s = lidar_frame(0, 5);
    const Eigen::Vector3d truth = *s.truth.ground_normal;
    INFO("truth normal: " << std::setprecision(17) << truth.transpose());
    CHECK(truth.x() == doctest::Approx(0.60730112898225463).epsilon(1e-9));
    CHECK(truth.y() == doctest::Approx(0.5398470904108702).epsilon(1e-9));
    CHECK(truth.z() == doctest::Approx(0.5828811694606344).epsilon(1e-9));
    CHECK(s.cloud.size() == 32000);
    for (auto f : {GroundFilter::None, GroundFilter::Geometric}) {
        const std::string filter_name = to_string(f);
        CAPTURE(filter_name);
        double worst = 0;
        std::vector<double> errors;
        for (std::uint64_t seed = 1; seed <= 40; ++seed) {
            GroundNormalOptions o = options_for(s);
            o.filter = f;
            o.seed = seed;
            const auto r = estimate_ground_normal(s.cloud, o);
            REQUIRE_MESSAGE(!r.failed, r.message);
            errors.push_back(angle_deg(r.normal, truth));
            worst = std::max(worst, errors.back());
        }
        std::nth_element(errors.begin(), errors.begin() + 20, errors.end());
        CAPTURE(worst);
        if (f == GroundFilter::None) {
            CHECK(worst < 2.5);
            CHECK(errors[20] < 1.0);
        } else {
            CHECK(worst < 0.2);
        }
    }
}

TEST_CASE("ground normal: the tracker follows rolling sequences (hall, ramp, hill) with the IMU orientation") {
    for (int env : {1, 3, 5}) {  // B_hall, D_ramp_slow, F_hill_up
        CAPTURE(env);
        GroundNormalTracker tracker;
        eval::AngleErrorAccumulator acc;
        for (std::size_t k = 0; k < 12; ++k) {
            const auto s = lidar_frame(env, k);
            const Eigen::Matrix3d rot = s.truth.world_from_sensor.linear();
            const auto r = tracker.update(s.cloud, rot);
            if (r.failed) {
                acc.add_failure();
                continue;
            }
            acc.add(eval::inclination_error(rot * r.normal, rot * *s.truth.ground_normal));
            CHECK(angle_deg(rot * tracker.previous_normal(), rot * r.normal) < 1e-9);
        }
        const auto sum = acc.summary();
        CHECK(sum.failures == 0);
        CHECK(sum.medae_deg() < (env == 5 ? 5.0 : 1.0));  // the hill curves within the 2 m sub-cloud
    }
}

TEST_CASE("ground normal: without an orientation the tracker carries the sensor-frame normal") {
    const auto s0 = lidar_frame(1, 0);
    GroundNormalOptions o;
    o.prev_normal = *s0.truth.ground_normal;  // the robot starts knowing its ground
    o.gravity = s0.truth.gravity;
    GroundNormalTracker tracker(o);
    for (std::size_t k = 0; k < 8; ++k) {
        const auto s = lidar_frame(1, k);
        const auto r = tracker.update(s.cloud);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(angle_deg(r.normal, *s.truth.ground_normal) < 1.0);  // 5.7 deg of roll per frame
    }
    tracker.reset();
    CHECK(angle_deg(tracker.previous_normal(), o.prev_normal.normalized()) < 1e-12);
}

TEST_CASE("ground normal: rotating the sensor rotates the normal; point order does not matter") {
    const auto s = lidar_frame(1, 4);
    GroundNormalOptions o = options_for(s);
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    for (auto m : {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht}) {
        CAPTURE(to_string(m));
        o.method = m;
        const auto base = estimate_ground_normal(s.cloud, o);
        REQUIRE(!base.failed);
        GroundNormalOptions ro = o;
        ro.prev_normal = rot * o.prev_normal;
        ro.gravity = rot * o.gravity;
        const auto moved = estimate_ground_normal(rotated(s.cloud, rot.cast<float>()), ro);
        REQUIRE(!moved.failed);
        // The voxel grid is axis-aligned, so the down-sampled points differ a little.
        CHECK(angle_deg(moved.normal, rot * base.normal) < 0.5);
        CHECK(moved.inclination_deg == doctest::Approx(base.inclination_deg).epsilon(0.05).scale(1.0));

        // Reversed point order: the same voxels, the same crops.
        PointMatrix rev = s.cloud.points().colwise().reverse();
        const auto reversed = estimate_ground_normal(PointCloud(std::move(rev)), o);
        REQUIRE(!reversed.failed);
        CHECK(angle_deg(reversed.normal, base.normal) < (m == GroundMethod::Lsf || m == GroundMethod::Pca ? 1e-3 : 0.5));
    }
    // Without the voxel grid, PCA is exactly equivariant (up to float rounding).
    o.method = GroundMethod::Pca;
    o.filter = GroundFilter::None;
    const auto base = estimate_ground_normal(s.cloud, o);
    GroundNormalOptions ro = o;
    ro.prev_normal = rot * o.prev_normal;
    ro.gravity = rot * o.gravity;
    CHECK(angle_deg(estimate_ground_normal(rotated(s.cloud, rot.cast<float>()), ro).normal, rot * base.normal) < 0.01);
}

TEST_CASE("ground normal: same input and seed, same output") {
    const auto s = lidar_frame(0, 2);
    for (auto m : {GroundMethod::Ransac, GroundMethod::Rht}) {
        GroundNormalOptions o = options_for(s);
        o.method = m;
        const auto a = estimate_ground_normal(s.cloud, o), b = estimate_ground_normal(s.cloud, o);
        CHECK(a.normal == b.normal);
        CHECK(a.inliers == b.inliers);
    }
}

namespace {

/// A wall (x = 0.6) with more points than the floor inside a tall sub-cloud.
PointMatrix wall_and_floor() {
    Random rng(3);
    PointMatrix floor = floor_points(rng, 600, 0.145, 1.8, 0.002);
    PointMatrix pts(floor.rows() + 1500, 3);
    pts.topRows(floor.rows()) = floor;
    for (Eigen::Index i = 0; i < 1500; ++i)
        pts.row(floor.rows() + i) << 0.6f, float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-0.1, 1.2));
    return pts;
}

}  // namespace

TEST_CASE("ground normal: a rejected steep plane is deleted and the next attempt finds the ground") {
    const PointMatrix pts = wall_and_floor();
    GroundNormalOptions o;
    o.subcloud_height = 3.0;
    o.filter = GroundFilter::None;
    for (auto m : {GroundMethod::Ransac, GroundMethod::Rht}) {
        CAPTURE(to_string(m));
        o.method = m;
        const auto r = estimate_ground_normal(PointCloud(pts), o);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(r.attempts == 2);
        CHECK(angle_deg(r.normal, Eigen::Vector3d::UnitZ()) < 1.0);
        o.max_attempts = 1;  // one attempt: the wall is found and rejected
        const auto once = estimate_ground_normal(PointCloud(pts), o);
        CHECK(once.failed);
        CHECK(once.message.find("alpha_max") != std::string::npos);
        o.max_attempts = 3;
    }
    // Plane fitting makes a single attempt: PCA of wall + floor is not the floor.
    o.method = GroundMethod::Pca;
    const auto pca = estimate_ground_normal(PointCloud(pts), o);
    CHECK(pca.attempts == 1);
    CHECK((pca.failed || angle_deg(pca.normal, Eigen::Vector3d::UnitZ()) > 5.0));
}

TEST_CASE("ground normal: without gravity the inclination is judged against the previous normal") {
    // The wall-and-floor frame above, seen by a sensor rolled 70 deg: the
    // floor's normal is 70 deg from the sensor's +z, as on a rolling sphere.
    const PointMatrix pts = wall_and_floor();
    const Eigen::Matrix3d roll = Eigen::AngleAxisd(70.0 * 3.14159265358979323846 / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const PointCloud cloud = rotated(PointCloud(pts), roll.cast<float>());
    const Eigen::Vector3d up = roll * Eigen::Vector3d::UnitZ();  // the floor's normal in the sensor frame
    GroundNormalOptions o;
    o.subcloud_height = 3.0;
    o.filter = GroundFilter::None;
    o.prev_normal = Eigen::AngleAxisd(10.0 * 3.14159265358979323846 / 180.0, roll * Eigen::Vector3d::UnitX()) * up;  // 10 deg off
    for (auto m : {GroundMethod::Ransac, GroundMethod::Rht}) {
        const std::string method_name = to_string(m);
        CAPTURE(method_name);
        o.method = m;
        // The sensor's -z as gravity (a level sensor): the floor looks 70 deg
        // steep, and the wall, 20 deg from the sensor's +z, passes for the ground.
        o.reference = InclinationReference::Gravity;
        const auto level = estimate_ground_normal(cloud, o);
        CHECK(level.reference == InclinationReference::Gravity);
        CHECK((level.failed || angle_deg(level.normal, up) > 45.0));
        // Against the previous normal: the wall (80-90 deg from it) is rejected, the floor found.
        o.reference = InclinationReference::PreviousNormal;
        const auto r = estimate_ground_normal(cloud, o);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(r.reference == InclinationReference::PreviousNormal);
        CHECK(r.attempts == 2);
        CHECK(angle_deg(r.normal, up) < 1.0);
        CHECK(std::abs(r.inclination_deg - angle_deg(r.normal, o.prev_normal)) < 1e-9);
        CHECK(r.inclination_deg == doctest::Approx(10.0).epsilon(0.1));
        // With the true gravity the answer is the same plane, measured against gravity.
        GroundNormalOptions g = o;
        g.reference = InclinationReference::Gravity;
        g.gravity = roll * -Eigen::Vector3d::UnitZ();
        const auto with_gravity = estimate_ground_normal(cloud, g);
        REQUIRE_MESSAGE(!with_gravity.failed, with_gravity.message);
        CHECK(angle_deg(with_gravity.normal, r.normal) < 1e-6);
        CHECK(with_gravity.inclination_deg < 1.0);
    }
    CHECK(std::string(to_string(InclinationReference::Gravity)) == "gravity");
    CHECK(std::string(to_string(InclinationReference::PreviousNormal)) == "previous_normal");
}

TEST_CASE("ground normal: without an IMU the tracker follows a rolling sphere from a prior 10 deg off") {
    // B_hall from a uniformly random start orientation: the sensor's +z is no
    // guide to the ground, the previous normal is (paper 002's tracker).
    const auto s0 = lidar_frame(1, 0);
    GroundNormalOptions o;
    o.prev_normal = Eigen::AngleAxisd(10.0 * 3.14159265358979323846 / 180.0, s0.truth.ground_normal->unitOrthogonal()) * *s0.truth.ground_normal;
    o.reference = InclinationReference::PreviousNormal;
    GroundNormalTracker tracker(o);
    for (std::size_t k = 0; k < 8; ++k) {
        CAPTURE(k);
        const auto s = lidar_frame(1, k);
        const auto r = tracker.update(s.cloud);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(r.reference == InclinationReference::PreviousNormal);
        CHECK(angle_deg(r.normal, *s.truth.ground_normal) < 1.0);
        CHECK(r.inclination_deg < 20.0);  // the roll of one frame (5.7 deg) plus the first prior's 10 deg
    }
    // With the orientation, the reference is gravity whatever the options say.
    GroundNormalTracker with_imu(o);
    const auto r = with_imu.update(s0.cloud, s0.truth.world_from_sensor.linear());
    CHECK(r.reference == InclinationReference::Gravity);
}

TEST_CASE("ground normal: the simulated IMU's tilt error is the model's bias plus a seeded random walk") {
    eval::ImuErrorModel model;  // 1.5 deg bias, 0.3 deg/sqrt(s) at 20 Hz
    eval::SimulatedImu a(model, 5), b(model, 5), c(model, 6);
    const Eigen::Matrix3d truth = Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.2, -0.7, 0.4).normalized()).toRotationMatrix();
    double largest = 0;
    for (int k = 0; k < 100; ++k) {  // one 5-s run
        const Eigen::Matrix3d ra = a.next(truth), rb = b.next(truth), rc = c.next(truth);
        CHECK((ra - rb).norm() == 0.0);  // same seed, same errors
        if (k == 99) CHECK((ra - rc).norm() > 0.0);
        CHECK((ra.transpose() * ra - Eigen::Matrix3d::Identity()).norm() < 1e-12);
        // The tilt is the angle between the true and the reported gravity in the sensor frame...
        const Eigen::Vector3d g_true = truth.transpose() * -Eigen::Vector3d::UnitZ(), g_imu = ra.transpose() * -Eigen::Vector3d::UnitZ();
        CHECK(angle_deg(g_true, g_imu) == doctest::Approx(a.tilt() * 180.0 / 3.14159265358979323846).epsilon(1e-6));
        // ...and an error about the vertical would not change gravity: none is modelled.
        largest = std::max(largest, a.tilt() * 180.0 / 3.14159265358979323846);
    }
    // 5 s of a 0.3 deg/sqrt(s) walk per axis: 0.67 deg standard deviation; 3 deg is 3.5 sigma past the bias.
    CHECK(largest > 0.2);
    CHECK(largest < 1.5 + 3.0);
    a.reset(5);
    CHECK(a.tilt() * 180.0 / 3.14159265358979323846 == doctest::Approx(1.5));
    eval::ImuErrorModel bad;
    bad.rate_hz = 0;
    CHECK_THROWS_AS(eval::SimulatedImu(bad, 1), InvalidArgument);
}

TEST_CASE("ground normal: the optional contact constraint keeps planes r_s from the sensor") {
    Random rng(4);
    // Floor at 0.145 below the sensor, and a denser parallel slab 0.3 m lower
    // (the hand-cropped frame of a step): only the contact plane is the ground.
    PointMatrix a = floor_points(rng, 300, 0.145, 1.5, 0.002), b = floor_points(rng, 900, 0.445, 1.9, 0.002);
    PointMatrix pts(a.rows() + b.rows(), 3);
    pts << a, b;
    GroundNormalOptions o;
    o.filter = GroundFilter::None;
    o.subcloud_height = 1.0;
    o.contact_tolerance = 0.03;
    const auto r = estimate_ground_normal(PointCloud(pts), o);
    REQUIRE_MESSAGE(!r.failed, r.message);
    CHECK(r.offset == doctest::Approx(0.145).epsilon(0.1));
    o.contact_tolerance.reset();
    CHECK(estimate_ground_normal(PointCloud(pts), o).offset == doctest::Approx(0.445).epsilon(0.1));
    o.contact_tolerance = -1.0;
    CHECK_THROWS_AS(o.validate(), InvalidArgument);
}

TEST_CASE("ground normal: hostile input fails with a reason or throws naming the defect") {
    for (auto m : {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht})
        for (auto f : {GroundFilter::None, GroundFilter::Geometric, GroundFilter::KdTree})
            for (auto sc : {GroundSubCloud::Geometric, GroundSubCloud::Knn}) {
                CAPTURE(to_string(m));
                CAPTURE(to_string(f));
                CAPTURE(to_string(sc));
                GroundNormalOptions o;
                o.method = m;
                o.filter = f;
                o.subcloud = sc;
                // Empty frame.
                const auto empty = estimate_ground_normal(PointCloud{}, o);
                CHECK(empty.failed);
                CHECK(!empty.message.empty());
                CHECK(empty.normal == Eigen::Vector3d::UnitZ());
                // All points equal (at the contact point), and all NaN (dropped by PointCloud).
                PointMatrix same(200, 3);
                same.rowwise() = Eigen::RowVector3f(0.f, 0.f, -0.5f);
                const auto eq = estimate_ground_normal(PointCloud(same), o);
                CHECK(eq.failed);
                CHECK(!eq.message.empty());
                PointMatrix nan = PointMatrix::Constant(50, 3, std::numeric_limits<float>::quiet_NaN());
                CHECK(estimate_ground_normal(PointCloud(nan), o).failed);
                // No ground: only the shell's reflections and a far wall.
                Random rng(5);
                PointMatrix shell(400, 3);
                for (Eigen::Index i = 0; i < 200; ++i) {
                    const Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
                    shell.row(i) = (0.145 * d.normalized()).cast<float>().transpose();
                    shell.row(200 + i) << 8.f, float(rng.uniform(-3, 3)), float(rng.uniform(0, 3));
                }
                const auto none = estimate_ground_normal(PointCloud(shell), o);
                if (f != GroundFilter::None && sc == GroundSubCloud::Geometric) {
                    CHECK(none.failed);
                    CHECK(none.message.find("sub-cloud") != std::string::npos);
                }
                if (!none.failed) CHECK(none.normal.allFinite());
            }
    // NaN rows among valid ones change nothing: the cloud drops them.
    Random rng(6);
    PointMatrix floor = floor_points(rng, 500, 0.145, 1.8, 0.003);
    PointMatrix with_nan(floor.rows() + 20, 3);
    with_nan << floor, PointMatrix::Constant(20, 3, std::numeric_limits<float>::quiet_NaN());
    GroundNormalOptions o;
    CHECK(estimate_ground_normal(PointCloud(with_nan), o).normal == estimate_ground_normal(PointCloud(floor), o).normal);

    // Bad parameters throw and name themselves.
    const auto throws_naming = [](GroundNormalOptions bad, const char* name) {
        CAPTURE(name);
        try {
            estimate_ground_normal(PointCloud{}, bad);
            FAIL("no exception");
        } catch (const InvalidArgument& e) {
            CHECK(std::string(e.what()).find(name) != std::string::npos);
        }
    };
    GroundNormalOptions bad;
    bad.filter_radius = -1;
    throws_naming(bad, "filter_radius");
    bad = {};
    bad.leaf_size = std::numeric_limits<double>::quiet_NaN();
    throws_naming(bad, "leaf_size");
    bad = {};
    bad.knn = 0;
    throws_naming(bad, "knn");
    bad = {};
    bad.prev_normal = Eigen::Vector3d::Zero();
    throws_naming(bad, "prev_normal");
    bad = {};
    bad.gravity = Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0);
    throws_naming(bad, "gravity");
    bad = {};
    bad.max_attempts = 0;
    throws_naming(bad, "max_attempts");
    bad = {};
    bad.ransac_confidence = 1.0;
    throws_naming(bad, "ransac_confidence");
    GroundNormalTracker tracker;
    CHECK_THROWS_AS(tracker.update(PointCloud(floor), Eigen::Matrix3d::Constant(2.0)), InvalidArgument);
}

TEST_CASE("ground normal: property: a level floor seen from any sensor orientation is found") {
SHAPESAC_PROPERTY("a level floor seen from any sensor orientation is found", [] {
    const double ax = *rc::gen::inRange(-1000, 1000) / 1000.0, ay = *rc::gen::inRange(-1000, 1000) / 1000.0,
                 az = *rc::gen::inRange(-1000, 1000) / 1000.0, angle = *rc::gen::inRange(0, 3141) / 1000.0;
    const auto seed = *rc::gen::inRange<std::uint32_t>(0, 1u << 30);
    Eigen::Vector3d axis(ax, ay, az);
    if (axis.norm() < 1e-3) axis = Eigen::Vector3d::UnitX();
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    Random rng(seed);
    PointCloud floor = rotated(PointCloud(floor_points(rng, 800, 0.145, 2.5, 0.004)), rot.cast<float>());
    GroundNormalOptions o;
    o.prev_normal = rot * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
    o.gravity = rot * -Eigen::Vector3d::UnitZ();
    const auto r = estimate_ground_normal(floor, o);
    RC_ASSERT(!r.failed);
    RC_ASSERT(angle_deg(r.normal, rot * Eigen::Vector3d::UnitZ()) < 1.0);
    RC_ASSERT(r.inclination_deg < 1.0);
});
}

TEST_CASE("ground normal: KITTI 000000's road within 1 deg of MANIFEST.md's plane") {
    SHAPESAC_REQUIRE_REAL_FILE(bin, "kitti/velodyne/000000.bin");
    const PointCloud cloud = io::read_kitti_bin(bin).cloud;
    // MANIFEST.md: AVOD's road plane in the Velodyne frame.
    const Eigen::Vector3d reference = Eigen::Vector3d(-0.0145, -0.0058, 0.9999).normalized();
    // A car, not a sphere: the "contact point" is the road under the roof
    // sensor, 1.73 m down (KITTI's published mounting height), and the road is
    // seen from 4 m outward, so the sub-cloud sphere must reach farther.
    GroundNormalOptions o;
    o.sphere_radius = 1.73;
    o.subcloud_radius = 15.0;
    o.subcloud_height = 0.3;
    for (auto m : {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht}) {
        CAPTURE(to_string(m));
        o.method = m;
        const auto r = estimate_ground_normal(cloud, o);
        REQUIRE_MESSAGE(!r.failed, r.message);
        CHECK(angle_deg(r.normal, reference) < 1.0);
        CHECK(r.offset == doctest::Approx(1.747).epsilon(0.03));
    }
}
