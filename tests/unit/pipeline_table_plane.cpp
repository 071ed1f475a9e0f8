// Paper 000's table-plane pipeline on simulated Kinect frames with exact truth:
// the detection rate by paper 000's rule, the pipeline's own invariants, and
// hostile input.
#include <doctest/doctest.h>

#include <shapesac/eval/plane_metrics.hpp>
#include <shapesac/eval/scene_metrics.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/sim/dataset.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

using namespace shapesac;

namespace {
struct Frame {
    sim::CameraFrame frame;
    sim::GroundTruth truth;
    std::vector<std::int32_t> wall_ids;
    std::int32_t table_id = sim::kNoLabel;
};
Frame render_tabletop(std::uint64_t seed) {
    Random rng(seed);
    const auto scene = sim::make_tabletop_scene(rng);
    Frame f;
    f.frame = sim::render(sim::DepthCameraModel::kinect_v1(), scene.scene, scene.world_from_camera, rng);
    f.truth = scene.ground_truth(f.frame.point_labels);
    f.wall_ids = scene.wall_ids;
    f.table_id = scene.table_id;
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

TEST_CASE("paper 000 pipeline: a wall behind the table gives no inliers") {
    // A table against a wall: the Euclidean region joins them, and every wall
    // point within the threshold of the table's infinite plane (a strip across
    // the whole frame at table height) used to be an inlier: 2.9 % of the
    // inliers of these frames. The normal test on the final inliers keeps only
    // points whose surface faces like the table.
    std::size_t wall_inliers = 0, inliers = 0, table_inliers = 0, table_without_test = 0;
    int frames = 0;
    pipelines::TablePlaneOptions no_test;
    no_test.inlier_normal_max_deg = 90;
    for (std::uint64_t seed = 1; seed <= 40 && frames < 12; ++seed) {
        const Frame f = render_tabletop(seed);
        if (f.truth.environment != "near_wall") continue;
        const auto r = pipelines::detect_table_plane(f.frame.cloud);
        if (!r.found() || !eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), f.truth)) continue;
        ++frames;
        std::size_t on_wall = 0;
        for (const Index i : r.inliers) {
            const std::int32_t label = f.frame.point_labels[i];
            on_wall += std::find(f.wall_ids.begin(), f.wall_ids.end(), label) != f.wall_ids.end();
            table_inliers += label == f.table_id;
        }
        for (const Index i : pipelines::detect_table_plane(f.frame.cloud, no_test).inliers) table_without_test += f.frame.point_labels[i] == f.table_id;
        CAPTURE(seed);
        // Left: blocks along the junction (a kept pixel on the table stands for
        // its stride x stride block).
        CHECK(on_wall * 100 <= r.inliers.size());  // at most 1 % per frame
        wall_inliers += on_wall;
        inliers += r.inliers.size();
    }
    MESSAGE("wall points among the table's inliers: " << wall_inliers << " / " << inliers << "; table points kept: " << table_inliers
                                                        << " / " << table_without_test);
    REQUIRE(frames >= 8);
    // 0.25 % over all frames: g++'s build gives 0.09 %, clang's (other rounding,
    // so other hypotheses) 0.13 %; without the test it is 2.9 %.
    CHECK(wall_inliers * 400 <= inliers);
    CHECK(double(table_inliers) >= 0.99 * double(inliers));  // the rest: cup and box bottoms
    // What the test costs the table: noisy, depth-quantised normals far away.
    CHECK(double(table_inliers) >= 0.93 * double(table_without_test));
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

TEST_CASE("paper 000 Table 1: approach names") {
    for (const auto a : pipelines::all_table_approaches()) {
        CHECK(pipelines::table_approach_from_string(pipelines::to_string(a)) == a);
        CHECK(pipelines::paper000_reported(a).true_detection_percent > 0);
    }
    CHECK(pipelines::table_approach_from_string("Least-Squares") == pipelines::TableApproach::LeastSquares);
    CHECK_THROWS_AS(pipelines::table_approach_from_string("rht"), InvalidArgument);
    // LMedS is no row of Table 1 but stays reachable through the estimator field (the CLI's --engine).
    CHECK(pipelines::table_approach_from_string("lmeds") == pipelines::TableApproach::Lmeds);
    // The default (no approach) is the constraints inside the estimator field.
    pipelines::TablePlaneOptions o;
    CHECK(o.effective_approach() == pipelines::TableApproach::Msac);
    o.estimator = Estimator::Prosac;
    CHECK(o.effective_approach() == pipelines::TableApproach::Prosac);
    o.estimator = Estimator::Lmeds;
    CHECK(o.effective_approach() == pipelines::TableApproach::Lmeds);
    o.approach = pipelines::TableApproach::Hough;
    CHECK(o.effective_approach() == pipelines::TableApproach::Hough);
}

TEST_CASE("paper 000 Table 1: every approach on simulated frames") {
    using pipelines::TableApproach;
    std::vector<int> true_count(pipelines::all_table_approaches().size(), 0), found_count(true_count.size(), 0);
    int frames = 0;
    for (std::uint64_t seed = 40; frames < 6 && seed < 60; ++seed) {
        const Frame f = render_tabletop(seed);
        if (!f.truth.table_plane || double(f.truth.table_plane->visible_points) < 0.15 * double(f.frame.cloud.size())) continue;
        ++frames;
        for (std::size_t k = 0; k < pipelines::all_table_approaches().size(); ++k) {
            pipelines::TablePlaneOptions o;
            o.approach = pipelines::all_table_approaches()[k];
            const auto r = pipelines::detect_table_plane(f.frame.cloud, o);
            CAPTURE(seed);
            CAPTURE(pipelines::to_string(*o.approach));
            CHECK(r.approach == *o.approach);
            if (!r.found()) {
                CHECK_FALSE(r.message.empty());
                continue;
            }
            CHECK(r.fits >= 1);
            CHECK(r.support > 0);
            ++found_count[k];
            // Every approach but the baseline returns only planes that satisfy the constraints
            // (least squares included: its one plane per region is tested, not trusted).
            if (*o.approach != TableApproach::Baseline) CHECK(pipelines::TableGeometry(o).accept_hypothesis(*r.plane));
            true_count[k] += eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), f.truth);
        }
    }
    REQUIRE(frames == 6);
    const auto index_of = [](TableApproach a) {
        const auto& all = pipelines::all_table_approaches();
        return std::size_t(std::find(all.begin(), all.end(), a) - all.begin());
    };
    for (std::size_t k = 0; k < true_count.size(); ++k) {
        const auto a = pipelines::all_table_approaches()[k];
        MESSAGE(std::string(pipelines::to_string(a)) << ": " << true_count[k] << " / " << frames << " true, " << found_count[k]
                                                     << " found");
        if (a != TableApproach::Baseline && a != TableApproach::LeastSquares) CHECK(true_count[k] >= frames - 1);
    }
    // The baseline has no constraint to fail: it returns the largest plane of every frame.
    CHECK(found_count[index_of(TableApproach::Baseline)] == frames);
    // Paper 000's ranking: neither the unconstrained baseline nor one least-squares plane per
    // region (which a wall or an object in the region tilts) beats the constraints inside MSAC.
    CHECK(true_count[index_of(TableApproach::Baseline)] <= true_count[index_of(TableApproach::Msac)]);
    CHECK(true_count[index_of(TableApproach::LeastSquares)] <= true_count[index_of(TableApproach::Msac)]);
}

TEST_CASE("paper 000 Algorithm 3: PROSAC repeated until the plane satisfies the constraints") {
    // One region holding a wall and the table in front of it (paper 000's first
    // case, "no clustering between table plane and wall plane"): the wall is the
    // largest plane, so the first PROSAC plane fails the constraints and the loop
    // must try again without the wall's points. World: z up; the camera 0.6 m
    // above the table top, pitched 35 degrees down, looking along +x.
    Random rng(5);
    const double pitch = 35.0 * 3.14159265358979 / 180.0;
    const Eigen::Vector3d eye(0.0, 0.0, 1.35);
    Eigen::Matrix3d cam_to_world;  // columns: camera x (right), y (down), z (forward) in the world
    const Eigen::Vector3d fwd(std::cos(pitch), 0, -std::sin(pitch));
    const Eigen::Vector3d right(0, -1, 0);
    cam_to_world.col(0) = right;
    cam_to_world.col(1) = fwd.cross(right);
    cam_to_world.col(2) = fwd;
    std::vector<Eigen::Vector3f> pts;
    const auto add = [&](const Eigen::Vector3d& w) {
        const Eigen::Vector3d noise(rng.normal(0, 0.002), rng.normal(0, 0.002), rng.normal(0, 0.002));
        pts.push_back((cam_to_world.transpose() * (w + noise - eye)).cast<float>());
    };
    for (double x = 0.6; x < 1.3; x += 0.01)  // table top, 0.75 m high
        for (double y = -0.4; y < 0.4; y += 0.01) add({x, y, 0.75});
    for (double y = -1.2; y < 1.2; y += 0.01)  // the wall it stands against, from the table up
        for (double z = 0.75; z < 2.2; z += 0.01) add({1.3, y, z});
    PointMatrix m(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) m.row(Eigen::Index(i)) = pts[i].transpose();
    const PointCloud cloud(m);
    const Eigen::Vector3d up_in_camera = cam_to_world.transpose() * Eigen::Vector3d::UnitZ();

    pipelines::TablePlaneOptions o;
    o.approach = pipelines::TableApproach::Baseline;
    const auto baseline = pipelines::detect_table_plane(cloud, o);
    REQUIRE(baseline.found());
    REQUIRE(baseline.regions == 1);
    // The baseline's (largest) plane is the wall: its normal is horizontal.
    CHECK(std::abs(baseline.plane->normal().cast<double>().dot(up_in_camera)) < 0.1);

    o.approach = pipelines::TableApproach::ProsacAlgorithm3;
    o.max_repeats = 1;  // the first PROSAC run is the baseline's (same region, same seed): the wall, refused
    const auto once = pipelines::detect_table_plane(cloud, o);
    CHECK_FALSE(once.found());
    CHECK(once.message.find("constraints") != std::string::npos);
    o.max_repeats = 6;
    const auto r = pipelines::detect_table_plane(cloud, o);
    REQUIRE(r.found());
    CHECK(r.fits >= 2);
    CHECK(r.plane->normal().cast<double>().dot(up_in_camera) > std::cos(2.0 * 3.14159265358979 / 180.0));
    CHECK(std::abs(double(r.plane->offset()) - 0.6) < 0.01);
    // The constraints inside the estimator find it in one run. (Not PROSAC here:
    // the wall above the camera is nearer in depth than the table, so the
    // depth-ordered sampling spends its 2000 hypotheses on the wall.)
    o.approach = pipelines::TableApproach::Msac;
    const auto inside = pipelines::detect_table_plane(cloud, o);
    CAPTURE(inside.message);
    REQUIRE(inside.found());
    CHECK(inside.fits == 1);
    CHECK(std::abs(double(inside.plane->offset()) - 0.6) < 0.01);
}

TEST_CASE("paper 000 pipeline: the pixel stride and an unorganized copy find the same table") {
    const Frame f = render_tabletop(3);
    REQUIRE(f.frame.cloud.is_organized());
    std::vector<Eigen::Vector3f> normals;
    for (const int stride : {1, 2, 3}) {
        pipelines::TablePlaneOptions o;
        o.pixel_stride = stride;
        const auto r = pipelines::detect_table_plane(f.frame.cloud, o);
        CAPTURE(stride);
        REQUIRE(r.found());
        CHECK(eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), f.truth));
        normals.push_back(r.plane->normal());
    }
    CHECK(normals[0].dot(normals[2]) > std::cos(0.5f * 3.14159265f / 180.0f));
    // The same points without the pixel grid: voxel grid first, kd-tree clusters (paper 000's order).
    const PointCloud flat(f.frame.cloud.points());
    REQUIRE_FALSE(flat.is_organized());
    const auto r = pipelines::detect_table_plane(flat);
    REQUIRE(r.found());
    CHECK(eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), f.truth));
}

TEST_CASE("paper 000 pipeline: option defects are named") {
    pipelines::TablePlaneOptions bad;
    bad.pixel_stride = 0;
    CHECK_THROWS_AS(pipelines::detect_table_plane(PointCloud(), bad), InvalidArgument);
    bad = {};
    bad.gravity = Eigen::Vector3d(std::nan(""), 0, 1);
    CHECK_THROWS_AS(pipelines::detect_table_plane(PointCloud(), bad), InvalidArgument);
    bad = {};
    bad.max_repeats = 0;
    CHECK_THROWS_AS(pipelines::detect_table_plane(PointCloud(), bad), InvalidArgument);
}

TEST_CASE("paper 000 pipeline: the 4-wide normal test equals the scalar one, gaps and depth edges included") {
#if defined(__SSE2__)
    // Padded coordinate images with NaN gaps, depth edges (one neighbour far
    // away) and noise: every lane of faces_at4 must match faces_at.
    Random rng(2026);
    constexpr std::size_t pw = 40, ph = 12;
    std::vector<float> coords(3 * pw * ph);
    std::size_t mismatches = 0, passed = 0, judged = 0;
    for (int trial = 0; trial < 60; ++trial) {
        for (std::size_t i = 0; i < pw * ph; ++i) {
            const double gap = rng.uniform(0.0, 1.0), edge = rng.uniform(0.0, 1.0);
            const float depth = float(1.0 + 0.002 * double(i % pw) + (edge < 0.1 ? 0.5 : 0.0));
            const bool none = gap < 0.15;
            coords[i] = none ? std::numeric_limits<float>::quiet_NaN() : float(0.01 * double(i % pw) + rng.normal(0.0, 0.002));
            coords[pw * ph + i] = none ? std::numeric_limits<float>::quiet_NaN() : float(0.01 * double(i / pw) + rng.normal(0.0, 0.002));
            coords[2 * pw * ph + i] = none ? std::numeric_limits<float>::quiet_NaN() : depth + float(rng.normal(0.0, 0.003));
        }
        const Eigen::Vector3f normal = Eigen::Vector3f(float(rng.normal(0, 1)), float(rng.normal(0, 1)), float(rng.normal(0, 1))).normalized();
        const float cos_max = float(std::cos(rng.uniform(0.1, 1.4)));
        const pipelines::detail::faces::Images im{coords.data(), coords.data() + pw * ph, coords.data() + 2 * pw * ph,
                                                  normal.x(), normal.y(), normal.z(), cos_max * cos_max};
        for (std::size_t r = 2; r + 2 < ph; ++r)
            for (std::size_t c = 2; c + 4 + 2 <= pw; ++c) {
                const std::size_t i = r * pw + c;
                for (const std::size_t k : {std::size_t(1), std::size_t(2)}) {
                    const int bits = pipelines::detail::faces::faces_at4(im, i, k, k * pw);
                    for (int lane = 0; lane < 4; ++lane) {
                        const bool scalar = pipelines::detail::faces::faces_at(im, i + std::size_t(lane), k, k * pw);
                        mismatches += std::size_t(bool((bits >> lane) & 1) != scalar);
                        passed += std::size_t(scalar);
                        ++judged;
                    }
                }
            }
    }
    CHECK(mismatches == 0);
    // Both outcomes occur, or the comparison proves nothing.
    CHECK(passed > judged / 10);
    CHECK(passed < judged - judged / 10);
#else
    MESSAGE("no SSE2: the scalar test is the only one");
#endif
}

TEST_CASE("paper 000 pipeline: the 4-wide inlier pass keeps exactly the points the scalar test keeps") {
    // Points near and off a plane; pixel maps with holes, with points in pixel
    // order (the 4-wide path) and shuffled (the scalar fallback), runs of every
    // length and start.
    Random rng(2027);
    constexpr int cols = 37;
    const Eigen::Index n = 4 * cols;
    PointMatrix p(n, 3);
    for (Eigen::Index i = 0; i < n; ++i)
        p.row(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(0.5 * rng.uniform(-1, 1) * (i % 3 == 0 ? 0.01 : 1.0));
    const Eigen::Vector3f normal = Eigen::Vector3f(0.05f, -0.02f, 1.0f).normalized();
    const pipelines::detail::PlaneBand band(p.col(0).data(), p.col(1).data(), p.col(2).data(), normal.x(), normal.y(), normal.z(), 0.001f,
                                            0.02f);
    std::size_t kept = 0, tested = 0, mismatches = 0;
    for (int trial = 0; trial < 40; ++trial) {
        std::vector<std::int32_t> map(cols);
        std::int32_t next = std::int32_t(rng.uniform(0, double(n - cols - 1)));
        for (int c = 0; c < cols; ++c) map[std::size_t(c)] = rng.uniform(0, 1) < 0.15 ? -1 : next++;
        if (trial % 4 == 3) std::reverse(map.begin(), map.end());  // not in pixel order
        const int c_begin = int(rng.uniform(0, 8)), c_end = c_begin + int(rng.uniform(0, double(cols - c_begin)));
        std::vector<Index> out(std::size_t(cols) + 4, 0), dense(std::size_t(cols) + 4, 0);
        std::size_t found = 0, found_dense = 0;
        band.append_mapped(map.data(), c_begin, c_end, out.data(), found);
        band.append_dense(Index(next % 7), c_begin, c_end, dense.data(), found_dense);
        std::vector<Index> want, want_dense;
        for (int c = c_begin; c < c_end; ++c) {
            const std::int32_t j = map[std::size_t(c)];
            if (j >= 0 && band.near(Index(j))) want.push_back(Index(j));
            if (band.near(Index(next % 7 + c))) want_dense.push_back(Index(next % 7 + c));
            tested += std::size_t(j >= 0);
        }
        out.resize(found);
        dense.resize(found_dense);
        mismatches += std::size_t(out != want) + std::size_t(dense != want_dense);
        kept += want.size();
    }
    CHECK(mismatches == 0);
    // Both outcomes occur, or the comparison proves nothing.
    CHECK(kept > tested / 10);
    CHECK(kept < tested - tested / 10);
}

TEST_CASE("paper 000 pipeline: a table outside the height window gives no plane rather than a wrong one") {
    // Held-out scenes with the camera 1.0-1.4 m above the table (seed 7, pitch 10-60 degrees,
    // panned up to 25 degrees): beyond height_max. A plane tilted through the table (or the
    // floor) can satisfy the constraints with the strip it crosses; the least-squares check
    // refuses it, so a returned plane is the table. These indices returned such planes before.
    sim::TabletopDatasetOptions wide;
    wide.scene.camera_pitch_min_deg = 10;
    wide.scene.camera_pitch_max_deg = 60;
    wide.scene.camera_above_table_min = 0.3;
    wide.scene.camera_above_table_max = 1.4;
    wide.camera_pan_max_deg = 25;
    std::size_t outside = 0;
    for (const std::uint64_t i : {4, 17, 35, 40, 56, 64}) {
        const auto s = sim::make_sample(sim::DatasetKind::Tabletop, 7, i, 200, wide);
        REQUIRE(s.truth.table_plane);
        const double above = std::abs(s.truth.table_plane->signed_distance(Eigen::Vector3d::Zero()));
        CAPTURE(i);
        CAPTURE(above);
        outside += above > 1.0;
        const auto r = pipelines::detect_table_plane(s.cloud);
        if (r.found()) CHECK(eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), s.truth));
        // With the window widened to the camera's height the same frames give the table.
        pipelines::TablePlaneOptions high;
        high.height_max = 1.5;
        const auto h = pipelines::detect_table_plane(s.cloud, high);
        REQUIRE(h.found());
        CHECK(eval::is_true_table_detection(h.plane->normal().cast<double>(), double(h.plane->offset()), s.truth));
    }
    CHECK(outside == 6);
    wide.camera_pan_max_deg = -1;
    CHECK_THROWS_AS(sim::make_sample(sim::DatasetKind::Tabletop, 7, 0, 1, wide), InvalidArgument);
}
