// Paper 001: plane extraction (§III-D), plane synthesis (Eqs. 10-12) and the
// PSO plane detector facade, on exactly rendered box frames.
#include "region_scene.hpp"

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

using namespace shapesac;
using namespace shapesac::region;

namespace {
/// The ground-truth label most of a plane's region carries.
int majority_label(const region_test::Frame& fr, const PixelGrid& grid, const std::vector<Index>& region) {
    std::map<int, std::size_t> count;
    for (const Index i : region) ++count[fr.label[grid.pixel_of(i)]];
    int best = -1;
    std::size_t n = 0;
    for (const auto& [l, c] : count)
        if (c > n) {
            n = c;
            best = l;
        }
    return best;
}
int box_of(int label) { return label <= 0 ? -1 : (label - 1) / 5; }

/// The exact plane of a label of region_test::render, in the camera frame:
/// unit normal m and n . p = rho. World plane m_w . P = k with the camera at
/// `origin` and axes xc, yc, zc (region_scene.hpp) becomes m = (m_w . xc,
/// m_w . yc, m_w . zc), rho = k - m_w . origin.
std::pair<Eigen::Vector3d, double> true_plane(const std::vector<region_test::Box>& boxes, int label,
                                              const region_test::Camera& cam = {}) {
    const double a = cam.tilt_deg * 3.14159265358979323846 / 180.0;
    const Eigen::Vector3d xc(1, 0, 0), zc(0, std::cos(a), -std::sin(a)), yc = zc.cross(xc);
    const Eigen::Vector3d origin(0, 0, cam.height_m);
    Eigen::Vector3d m_w(0, 0, 1);
    double k = 0.0;
    if (label > 0) {
        const region_test::Box& b = boxes[std::size_t(box_of(label))];
        const int face = (label - 1) % 5;
        const Eigen::Vector3d ex(std::cos(b.yaw), std::sin(b.yaw), 0), ey(-std::sin(b.yaw), std::cos(b.yaw), 0);
        const Eigen::Vector3d centre(b.cx, b.cy, 0);
        const double half[2] = {b.sx / 2, b.sy / 2};
        if (face == 4) {
            k = b.h;
        } else {
            m_w = (face < 2 ? ex : ey) * (face % 2 == 0 ? -1.0 : 1.0);
            k = m_w.dot(centre) + half[face / 2];
        }
    }
    return {Eigen::Vector3d(m_w.dot(xc), m_w.dot(yc), m_w.dot(zc)), k - m_w.dot(origin)};
}
}  // namespace

TEST_CASE("Eqs. 10-12: intersection line and residual by hand") {
    const Plane<float> top(Eigen::Vector3f(0, 0, 1), -1.f);   // z = 1
    const Plane<float> side(Eigen::Vector3f(1, 0, 0), -2.f);  // x = 2
    const auto line = intersection_line(top, side);
    REQUIRE(line);
    CHECK(std::abs(line->direction.y()) == doctest::Approx(1.0));
    CHECK(line->point.x() == doctest::Approx(2.0));
    CHECK(line->point.z() == doctest::Approx(1.0));
    CHECK(line->point.y() == doctest::Approx(0.0));
    CHECK_FALSE(intersection_line(top, Plane<float>(Eigen::Vector3f(0, 0, 1), -3.f)));  // parallel
    // Distances 1 and 2 to the line (x = 2, z = 1): sum 3, mean 1.5 (Eq. 12).
    PointMatrix pts(2, 3);
    pts << 2.f, 0.f, 0.f, 2.f, 5.f, 3.f;
    const auto r = line_residual(view_of(pts), {0, 1}, *line);
    CHECK(r.sum == doctest::Approx(3.0));
    CHECK(r.mean == doctest::Approx(1.5));
    CHECK(r.points == 2);
}

TEST_CASE("plane extraction: RANSAC corrects the posture, the boundary hull equals the full hull") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    std::vector<Index> top;
    for (Index i = 0; i < cloud.size(); ++i)
        if (fr.label[grid.pixel_of(i)] == 5) top.push_back(i);
    REQUIRE(top.size() > 500);
    // Exact points: the plane z_world = 0.16 m, i.e. n . p = 0.8 - 0.16 in the camera frame.
    const double a = 40.0 * 3.14159265358979323846 / 180.0;
    const Eigen::Vector3f n(0.f, float(std::cos(a)), float(std::sin(a)));
    ExtractionOptions o;
    const ExtractedPlane e = extract_plane(cloud, top, o, 7, &grid);
    REQUIRE(e.result.found());
    CHECK(e.result.model->normal().dot(n) > 1.f - 1e-5f);
    CHECK(-e.result.model->offset() == doctest::Approx(0.64).epsilon(1e-4));
    CHECK(e.result.inliers == top);
    REQUIRE(e.hull);
    o.hull_from_boundary = false;
    const ExtractedPlane full = extract_plane(cloud, top, o, 7, &grid);
    REQUIRE(full.hull);
    CHECK(e.hull->area == doctest::Approx(full.hull->area).epsilon(1e-9));
    CHECK(std::set<Index>(e.hull->vertices.begin(), e.hull->vertices.end()) ==
          std::set<Index>(full.hull->vertices.begin(), full.hull->vertices.end()));
    // The top face is 0.30 x 0.22 m; its visible hull is a little smaller (pixel sampling).
    CHECK(e.hull->area < 0.30 * 0.22);
    CHECK(e.hull->area > 0.85 * 0.30 * 0.22);
    // Outliers and noise: the corrected plane is still the face.
    PointMatrix noisy = fr.pixels;
    shapesac::Random rng(5);
    for (Eigen::Index i = 0; i < noisy.rows(); ++i)
        if (fr.label[std::size_t(i)] == 5) noisy.row(i) *= float(1.0 + rng.normal(0.0, 0.001));
    for (int k = 0; k < 60; ++k) {  // 60 wild points on the face's pixels
        const auto pick = Eigen::Index(grid.pixel_of(top[rng.uniform_index(Index(top.size()))]));
        noisy.row(pick) *= 0.8f;
    }
    const auto noisy_cloud = PointCloud::organized(fr.width, fr.height, noisy);
    const ExtractedPlane ne = extract_plane(noisy_cloud, top, ExtractionOptions{}, 7);
    REQUIRE(ne.result.found());
    CHECK(ne.result.model->normal().dot(n) > std::cos(0.02f));
    CHECK(ne.result.inliers.size() < top.size());
    CHECK(ne.result.inliers.size() > top.size() - 120);
    ExtractionOptions bad;
    bad.ransac_threshold = -0.01;
    CHECK_THROWS_WITH_AS(extract_plane(cloud, top, bad, 1), doctest::Contains("ransac_threshold"), InvalidArgument);
    CHECK_THROWS_AS(extract_plane(cloud, {}, ExtractionOptions{}, 1), InvalidArgument);
}

TEST_CASE("detector: one box, its faces are one object, the floor another") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    PsoPlaneDetector detector({}, 11);
    FrameResult r;
    for (int frame = 0; frame < 3; ++frame) r = detector.detect(cloud);  // the swarm settles on the planes
    CHECK(r.found());
    CHECK(r.stop_reason == StopReason::Converged);
    CHECK(r.message.empty());
    REQUIRE(r.planes.size() == 4);
    std::set<int> labels;
    for (const auto& p : r.planes) {
        const int label = majority_label(fr, grid, p.region);
        CAPTURE(label);
        labels.insert(label);
        std::size_t on_label = 0;
        for (const Index i : p.region) on_label += fr.label[grid.pixel_of(i)] == label;
        CHECK(double(on_label) >= 0.95 * double(p.region.size()));  // regions do not leak across edges
        REQUIRE(p.result.found());
        CHECK(p.result.model->offset() <= 0.f);  // n . p = rho >= 0
        // Exact points: each plane is its face's to a small fraction of a degree and a millimetre.
        const auto [m, rho] = true_plane(region_test::one_box(), label);
        const Eigen::Vector3d n = p.result.model->normal().cast<double>();
        const double sign = n.dot(m) < 0 ? -1.0 : 1.0;
        CHECK(std::abs(n.dot(m)) > std::cos(0.2 * 3.14159265358979323846 / 180.0));
        CHECK(std::abs(-double(p.result.model->offset()) - sign * rho) < 0.002);
        CHECK(p.hull);
        // The gravity position is inside the image and the plane is labelled there.
        CHECK(p.gravity.w >= 0.0);
        CHECK(p.gravity.w < 176.0);
        CHECK(p.track >= 0);
    }
    CHECK(labels == std::set<int>{0, 1, 3, 5});
    REQUIRE(r.objects.size() == 2);
    for (const auto& object : r.objects) {
        std::set<int> boxes;
        for (const std::size_t k : object) boxes.insert(box_of(majority_label(fr, grid, r.planes[k].region)));
        CHECK(boxes.size() == 1);
        CHECK(object.size() == (*boxes.begin() == -1 ? 1u : 3u));
    }
    CHECK(r.labels.size() == 176u * 144u);
    CHECK(r.steady.size() == 176u * 144u);
    CHECK(r.integration.same_plane > 20000);  // frame 3: the planes are steady
    CHECK(std::isfinite(r.detection_ms));
    CHECK(r.detection_ms > 0.0);
}

TEST_CASE("detector: two separate boxes are never merged") {
    const auto fr = region_test::render(region_test::two_boxes());
    const auto cloud = fr.cloud();
    const PixelGrid grid(cloud);
    PsoPlaneDetector detector({}, 3);
    for (int frame = 0; frame < 4; ++frame) {
        const FrameResult r = detector.detect(cloud);
        REQUIRE(r.found());
        std::size_t merged_faces = 0;
        for (const auto& object : r.objects) {
            std::set<int> boxes;
            for (const std::size_t k : object) boxes.insert(box_of(majority_label(fr, grid, r.planes[k].region)));
            CHECK(boxes.size() == 1);  // no object spans two boxes or a box and the floor
            if (object.size() > 1) merged_faces += object.size();
        }
        if (frame == 3) CHECK(merged_faces >= 4);  // each box's top and front face are merged
    }
}

TEST_CASE("detector: deterministic, constraint filter, nothing-found result, hostile input") {
    const auto fr = region_test::render(region_test::one_box());
    const auto cloud = fr.cloud();
    PsoPlaneDetector a({}, 5), b({}, 5);
    for (int k = 0; k < 2; ++k) {
        const FrameResult ra = a.detect(cloud), rb = b.detect(cloud);
        CHECK(ra.labels == rb.labels);
        CHECK(ra.objects == rb.objects);
    }
    // Only planes parallel to the floor (the floor and the box top).
    const double tilt = 40.0 * 3.14159265358979323846 / 180.0;
    const DirectionNearAxis horizontal(Eigen::Vector3d(0, std::cos(tilt), std::sin(tilt)), deg_to_rad(5.0));
    PsoPlaneDetector filtered({}, 5);
    FrameResult rf;
    for (int k = 0; k < 2; ++k) rf = filtered.detect(cloud, horizontal);
    CHECK(rf.planes.size() == 2);
    CHECK(rf.rejected_by_constraint == 2);
    for (const auto& p : rf.planes) CHECK(horizontal.accept_hypothesis(*p.result.model));

    // No planar structure: a result that says why, not an exception.
    shapesac::Random rng(9);
    PointMatrix rough = fr.pixels;
    for (Eigen::Index i = 0; i < rough.rows(); ++i) rough.row(i) *= float(rng.uniform(0.5, 1.5));
    PsoPlaneDetector none;
    const FrameResult rn = none.detect(PointCloud::organized(fr.width, fr.height, rough));
    CHECK_FALSE(rn.found());
    CHECK(rn.stop_reason != StopReason::Converged);
    CHECK_FALSE(rn.message.empty());

    PsoPlaneDetector d;
    CHECK_THROWS_WITH_AS(d.detect(PointCloud()), doctest::Contains("empty"), InvalidArgument);
    CHECK_THROWS_WITH_AS(d.detect(PointCloud(cloud.points())), doctest::Contains("organized"), InvalidArgument);
    PointMatrix all_nan = PointMatrix::Constant(176 * 144, 3, std::nanf(""));
    CHECK_THROWS_AS(d.detect(PointCloud::organized(176, 144, all_nan)), InvalidArgument);
    PsoPlaneDetectorOptions o;
    o.pso.particles = 0;
    CHECK_THROWS_WITH_AS(PsoPlaneDetector{o}, doctest::Contains("particles"), InvalidArgument);
    o = PsoPlaneDetectorOptions{};
    o.growing.max_rho_difference = -1.0;
    CHECK_THROWS_WITH_AS(PsoPlaneDetector{o}, doctest::Contains("max_rho_difference"), InvalidArgument);
    o = PsoPlaneDetectorOptions{};
    o.synthesis.max_mean_residual = 0.0;
    CHECK_THROWS_WITH_AS(PsoPlaneDetector{o}, doctest::Contains("max_mean_residual"), InvalidArgument);
    o = PsoPlaneDetectorOptions{};
    o.extraction.ransac_threshold = 0.0;
    CHECK_THROWS_WITH_AS(PsoPlaneDetector{o}, doctest::Contains("ransac_threshold"), InvalidArgument);
    // A frame of another size restarts the swarm instead of failing.
    region_test::Camera small;
    small.width = 88;
    small.height = 72;
    small.f = 125;
    const auto half = region_test::render(region_test::one_box(), small);
    const FrameResult rh = d.detect(half.cloud());
    CHECK(rh.width == 88);
    CHECK(rh.found());
}

TEST_CASE("detector: the raw time-of-flight preset finds the table in a noisy simulated SR-3000 frame") {
    shapesac::Random rng(7);
    sim::TabletopParams params;
    params.boxes_min = 2;
    params.boxes_max = 3;
    const auto scene = sim::make_tabletop_scene(rng, params);
    const auto frame = sim::render(sim::DepthCameraModel::sr3000(), scene.scene, scene.world_from_camera, rng);
    std::size_t table_points = 0;
    for (const auto l : frame.point_labels) table_points += l == scene.table_id;
    REQUIRE(table_points > 1000);
    PsoPlaneDetector paper({}, 2), tuned(PsoPlaneDetectorOptions::for_raw_tof(), 2);
    FrameResult rp, rt;
    for (int k = 0; k < 3; ++k) {
        rp = paper.detect(frame.cloud);
        rt = tuned.detect(frame.cloud);
    }
    // Raw SPD on 1 cm noise finds little (the paper's sensor smoothed on chip) ...
    std::size_t paper_cover = 0;
    for (const auto& p : rp.planes) paper_cover += p.region.size();
    CHECK(paper_cover < frame.cloud.size() / 4);
    // ... the preset recovers the table top as one plane.
    double best_recall = 0.0, purity = 0.0;
    for (const auto& p : rt.planes) {
        std::size_t on_table = 0;
        for (const Index i : p.region) on_table += frame.point_labels[i] == scene.table_id;
        const double recall = double(on_table) / double(table_points);
        if (recall > best_recall) {
            best_recall = recall;
            purity = double(on_table) / double(p.region.size());
        }
    }
    CHECK(best_recall > 0.8);
    CHECK(purity > 0.95);
    SpdOptions bad;
    bad.smoothing_px = -1;
    CHECK_THROWS_WITH_AS(bad.validate(), doctest::Contains("smoothing_px"), InvalidArgument);
}

TEST_CASE("synthesis: a box's faces meet at a convex edge, box and floor at a concave one") {
    // Floor z = 0 in front of a box (y < 0), the box's front face y = 0 and top z = 0.2; viewer at (0, -2, 1).
    std::vector<Eigen::Vector3f> pts;
    std::vector<Index> floor, front, top;
    for (int a = 0; a <= 20; ++a)
        for (int b = 0; b <= 20; ++b) {
            const float s = float(a) / 20.f, t = float(b) / 20.f;
            floor.push_back(Index(pts.size()));
            pts.emplace_back(-0.5f + s, -0.5f + 0.5f * t, 0.f);
            front.push_back(Index(pts.size()));
            pts.emplace_back(-0.1f + 0.2f * s, 0.f, 0.2f * t);
            top.push_back(Index(pts.size()));
            pts.emplace_back(-0.1f + 0.2f * s, 0.2f * t, 0.2f);
        }
    PointMatrix m(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) m.row(Eigen::Index(i)) = pts[i].transpose();
    const auto view = view_of(m);
    const auto make = [&](const Plane<float>& plane, const std::vector<Index>& idx) {
        SynthesisPlane p;
        p.plane = plane;
        p.points = &idx;
        for (const Index i : idx) p.centroid += pts[i].cast<double>();
        p.centroid /= double(idx.size());
        return p;
    };
    const SynthesisPlane f = make(Plane<float>(Eigen::Vector3f(0, 0, 1), 0.f), floor);
    const SynthesisPlane fr = make(Plane<float>(Eigen::Vector3f(0, 1, 0), 0.f), front);
    const SynthesisPlane tp = make(Plane<float>(Eigen::Vector3f(0, 0, 1), -0.2f), top);
    SynthesisOptions o;
    o.viewpoint = Eigen::Vector3d(0, -2, 1);
    o.max_mean_residual = 10.0;  // only the geometry decides here
    const MergeDecision box = merge_decision(view, fr, tp, o);
    CHECK(box.merge);
    CHECK(box.convex);
    CHECK(box.residual_a.mean == doctest::Approx(0.1).epsilon(0.01));  // front points average 0.1 m from the top edge
    const MergeDecision stand = merge_decision(view, f, fr, o);
    CHECK_FALSE(stand.merge);
    CHECK_FALSE(stand.convex);
    CHECK(std::string(stand.reason) == "concave");
    CHECK_FALSE(merge_decision(view, f, tp, o).merge);  // parallel
    const auto objects = synthesize_objects(view, {f, fr, tp}, o);
    CHECK(objects == std::vector<std::vector<std::size_t>>{{0}, {1, 2}});
    // Without the convexity rule, Eq. 12's mean residual (threshold 15 cm) still keeps the big floor out.
    o.require_convex = false;
    o.max_mean_residual = 0.15;
    CHECK(synthesize_objects(view, {f, fr, tp}, o) == std::vector<std::vector<std::size_t>>{{0}, {1, 2}});
    o.max_mean_residual = 10.0;
    CHECK(synthesize_objects(view, {f, fr, tp}, o) == std::vector<std::vector<std::size_t>>{{0, 1, 2}});
}
