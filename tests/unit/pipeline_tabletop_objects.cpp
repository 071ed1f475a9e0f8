// Paper 003's tabletop-object pipeline on simulated Kinect frames with exact
// truth: recovered cups and boxes (position, radius, size), invariance to a
// rotation of the whole scene and to the point order, hostile input, and
// determinism.
#include <doctest/doctest.h>

#include <shapesac/eval/object_detection.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <algorithm>
#include <functional>
#include <vector>

using namespace shapesac;
using pipelines::ObjectLabel;

namespace {

struct Frame {
    sim::CameraFrame frame;
    sim::GroundTruth truth;
};

Frame render_tabletop(std::uint64_t seed, bool ideal = false, const sim::TabletopParams& prm = {}) {
    Random rng(seed);
    const auto scene = sim::make_tabletop_scene(rng, prm);
    const auto cam = ideal ? sim::DepthCameraModel::kinect_v1().ideal() : sim::DepthCameraModel::kinect_v1();
    Frame f;
    f.frame = sim::render(cam, scene.scene, scene.world_from_camera, rng);
    f.truth = scene.ground_truth(f.frame.point_labels);
    return f;
}

std::vector<eval::DetectedObject> as_eval(const pipelines::TabletopObjectsResult& r) {
    std::vector<eval::DetectedObject> out;
    for (const auto& o : r.objects)
        out.push_back({o.shape == pipelines::SolidShape::Cylinder ? sim::ObjectClass::Cup : sim::ObjectClass::Box, o.center.cast<double>()});
    return out;
}

eval::MatchRule rule_for(const sim::GroundTruth& truth) {
    eval::MatchRule rule;
    rule.min_visible_points = 150;  // fewer: hidden behind another object or the image border, "don't care"
    rule.table_normal = truth.table_plane->normal;
    return rule;
}

/// Sorted horizontal extents (the box's yaw axes may come in either order).
Eigen::Vector2d footprint(const Eigen::Vector3d& size) {
    return Eigen::Vector2d(std::min(size.x(), size.y()), std::max(size.x(), size.y()));
}

}  // namespace

TEST_CASE("paper 003 pipeline: cups and boxes of simulated scenes against the truth") {
    eval::DetectionEvaluation total;
    int frames = 0;
    for (std::uint64_t seed = 101; seed <= 112; ++seed) {
        const Frame f = render_tabletop(seed);
        const auto r = pipelines::detect_tabletop_objects(f.frame.cloud);
        CAPTURE(seed);
        CAPTURE(r.message);
        if (!r.table.found()) continue;  // the table pipeline's own test judges this
        ++frames;
        const auto dets = as_eval(r);
        const auto ev = eval::evaluate_detections(f.truth.objects, dets, rule_for(f.truth));
        total += ev;
        for (const auto& [t, k] : ev.matches) {
            const auto& truth = f.truth.objects[t];
            const auto& det = r.objects[k];
            CAPTURE(truth.centre.transpose());
            // Centres along the table too (the matching rule ignores height).
            CHECK((det.center.cast<double>() - truth.centre).norm() < 0.04);
            // 3 cm: with the camera as low as 0.4 m above the table (issue 9's
            // range), clang's build measured one box of seed 103 2.8 cm short
            // (g++'s: within 2 cm); the 200-scene evaluation matches by centre.
            CHECK(std::abs(double(det.height) - truth.height) < 0.03);
            if (det.shape == pipelines::SolidShape::Cylinder) {
                CHECK(std::abs(double(det.radius) - truth.radius) < 0.012);
            } else {
                CHECK((footprint(det.size.cast<double>()) - footprint(truth.size)).cwiseAbs().maxCoeff() < 0.03);
            }
            // The object's axis is the table normal.
            const Eigen::Vector3d up = det.rotation.col(2).cast<double>();
            CHECK(std::abs(up.dot(f.truth.table_plane->normal)) > 0.995);
        }
    }
    REQUIRE(frames >= 10);
    const auto cups = total.per_class[sim::ObjectClass::Cup], boxes = total.per_class[sim::ObjectClass::Box];
    MESSAGE("cups: TP " << cups.true_positives << " FP " << cups.false_positives << " FN " << cups.false_negatives);
    MESSAGE("boxes: TP " << boxes.true_positives << " FP " << boxes.false_positives << " FN " << boxes.false_negatives);
    REQUIRE(cups.true_positives + cups.false_negatives >= 15);
    REQUIRE(boxes.true_positives + boxes.false_negatives >= 8);
    // A dozen scenes: somewhat below the >= 200-scene targets (docs/tabletop_objects.md).
    CHECK(cups.precision() >= 0.9);
    CHECK(cups.recall() >= 0.85);
    CHECK(boxes.precision() >= 0.9);
    CHECK(boxes.recall() >= 0.85);
}

TEST_CASE("paper 003 pipeline: a sphere competes with a solid's model on the same points") {
    pipelines::TabletopObjectsOptions o;
    Random rng(5);
    const double thr = 0.005;
    // The half of a 5 cm ball a camera above sees, and a 4 cm can's wall and lid; 2 mm noise.
    Points3d ball(600, 3), can(600, 3);
    for (Eigen::Index i = 0; i < 600; ++i) {
        const double a = rng.uniform(0.0, 6.283185307179586), z = rng.uniform(0.0, 1.0);
        const Eigen::Vector3d d(std::sqrt(1 - z * z) * std::cos(a), std::sqrt(1 - z * z) * std::sin(a), z);
        ball.row(i) = (Eigen::Vector3d(0.1, 0.2, 0.05) + (0.05 + rng.normal(0.0, 0.002)) * d).transpose();
        const double rho = i % 3 == 0 ? 0.04 * std::sqrt(rng.uniform(0.0, 1.0)) : 0.04 + rng.normal(0.0, 0.002);
        can.row(i) << rho * std::cos(a), rho * std::sin(a), i % 3 == 0 ? 0.1 + rng.normal(0.0, 0.002) : rng.uniform(0.0, 0.1);
    }
    std::string why;
    // A cylinder's cost on a ball is high (its band bends away from the wall); on a can, the noise's.
    CHECK(pipelines::tabletop::sphere_explains_better(ball, thr, 0.3, o, 1, why));
    CHECK(why.find("a ball or a bowl") != std::string::npos);
    const auto s = pipelines::tabletop::sphere_rival(ball, thr, 0.3, o, 1);
    CHECK(s.radius == doctest::Approx(0.05).epsilon(0.05));
    CHECK(s.cost < 0.2);
    why.clear();
    CHECK_FALSE(pipelines::tabletop::sphere_explains_better(can, thr, 0.15, o, 1, why));
    CHECK(why.empty());
    CHECK(pipelines::tabletop::sphere_rival(can, thr, 0.15, o, 1).cost > 0.3);
    // The samples: a sphere beating a model of cost c holds 1 - c of the points.
    CHECK(pipelines::tabletop::samples_to_beat(0.2, 0.99, 400) == 9);
    CHECK(pipelines::tabletop::samples_to_beat(1.0, 0.99, 400) == 400);
    CHECK(pipelines::tabletop::samples_to_beat(0.0, 0.99, 400) == 1);
}

TEST_CASE("paper 003 pipeline: a ball or a blob is neither a cup nor a box but an unidentified object, a can lying on its side is a cylinder") {
    sim::TabletopParams prm;
    prm.distractors_min = 1;
    prm.distractors_max = 2;
    prm.lying_cylinders_min = prm.lying_cylinders_max = 1;
    std::size_t balls = 0, on_balls = 0, lying = 0, lying_found = 0, unidentified = 0, unidentified_on_distractors = 0;
    for (std::uint64_t seed = 301; seed <= 324; ++seed) {
        const Frame f = render_tabletop(seed, false, prm);
        const auto r = pipelines::detect_tabletop_objects(f.frame.cloud);
        CAPTURE(seed);
        if (!r.table.found()) continue;
        const auto ev = eval::evaluate_detections(f.truth.objects, as_eval(r), rule_for(f.truth));
        std::vector<char> matched(r.objects.size(), 0);
        for (const auto& [t, k] : ev.matches) {
            matched[k] = 1;
            const auto& truth = f.truth.objects[t];
            // A lying cylinder: its axis across the table normal.
            if (truth.object_class != sim::ObjectClass::Cup || std::abs(truth.rotation.col(2).dot(f.truth.table_plane->normal)) > 0.5) continue;
            // (Matched as a cup: reported as a cylinder, not as the box Algorithm 2 alone makes of it.)
            CHECK(std::abs(double(r.objects[k].radius) - truth.radius) < 0.012);
        }
        for (const auto& truth : f.truth.objects) {
            if (truth.visible_points < 150) continue;
            if (truth.object_class == sim::ObjectClass::Cup && std::abs(truth.rotation.col(2).dot(f.truth.table_plane->normal)) < 0.5) {
                ++lying;
                for (const auto& [t, k] : ev.matches) lying_found += &f.truth.objects[t] == &truth;
            }
            balls += truth.object_class == sim::ObjectClass::Other;  // a blob is three overlapping spheres
        }
        // An unmatched detection over a ball or a blob (within a sphere's radius and the
        // matching rule's 5 cm of its centre) was taken for a cup or a box.
        for (std::size_t k = 0; k < r.objects.size(); ++k) {
            const auto over = [&](const sim::ObjectTruth& t) {
                return t.object_class == sim::ObjectClass::Other && t.visible_points >= 150 &&
                       (r.objects[k].center.cast<double>() - t.centre).norm() <= 0.5 * t.size.maxCoeff() + 0.05;
            };
            on_balls += !matched[k] && std::any_of(f.truth.objects.begin(), f.truth.objects.end(), over);
        }
        // The unidentified objects (neither cuboid nor cylinder) lie on a ball, a blob
        // or a cup or box the solids missed, by their points' centroid: never on nothing.
        for (const auto& u : r.unidentified) {
            Eigen::Vector3d c = Eigen::Vector3d::Zero();
            for (const Index i : u.indices) c += f.frame.cloud.point(i).cast<double>();
            c /= double(u.indices.size());
            const auto near = [&](const sim::ObjectTruth& t) {
                return t.visible_points > 0 && (c - t.centre).norm() <= 0.5 * t.size.maxCoeff() + 0.05;
            };
            const auto on = std::find_if(f.truth.objects.begin(), f.truth.objects.end(), near);
            CHECK(on != f.truth.objects.end());
            if (on != f.truth.objects.end()) unidentified_on_distractors += on->object_class == sim::ObjectClass::Other;
            ++unidentified;
        }
    }
    MESSAGE("spheres of balls and blobs in view: " << balls << ", detections on them: " << on_balls << "; lying cans: " << lying << ", found: " << lying_found
                                                    << "; unidentified objects: " << unidentified << ", on balls and blobs: " << unidentified_on_distractors);
    // Here: 26 unidentified objects, 25 on balls and blobs; over 100 cluttered frames 119, 110 on balls and blobs, 9 on missed cups and boxes.
    CHECK(double(unidentified_on_distractors) >= 0.8 * double(unidentified));
    CHECK(double(unidentified_on_distractors) >= 0.35 * double(balls));  // measured 25 of 51 spheres (a blob is three)
    REQUIRE(balls >= 30);
    REQUIRE(lying >= 15);
    // A sphere explains a ball better than a cylinder or a box does (sphere_rival.hpp):
    // over 100 cluttered frames 5 % of the balls and blobs in view still draw a detection.
    CHECK(double(on_balls) <= 0.15 * double(balls));
    CHECK(double(lying_found) >= 0.6 * double(lying));
}

TEST_CASE("paper 003 pipeline: a noise-free cup and box are measured to millimetres") {
    sim::TabletopParams prm;
    prm.cups_min = prm.cups_max = 1;
    prm.boxes_min = prm.boxes_max = 1;
    prm.chairs_max = 0;
    prm.camera_above_table_min = 0.55;
    prm.camera_above_table_max = 0.6;
    prm.table_length_max = 1.0;  // objects close to the camera
    prm.table_width_max = 0.7;
    int measured = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const Frame f = render_tabletop(seed, true, prm);
        const auto r = pipelines::detect_tabletop_objects(f.frame.cloud);
        CAPTURE(seed);
        CAPTURE(r.message);
        REQUIRE(r.table.found());
        const auto ev = eval::evaluate_detections(f.truth.objects, as_eval(r), rule_for(f.truth));
        CHECK(ev.total().false_positives == 0);
        for (const auto& [t, k] : ev.matches) {
            const auto& truth = f.truth.objects[t];
            const auto& det = r.objects[k];
            ++measured;
            if (det.shape == pipelines::SolidShape::Cylinder) {
                CHECK(std::abs(double(det.radius) - truth.radius) < 0.003);
                // The circle centre on the table (paper 003's point B).
                Eigen::Vector3d d = det.center.cast<double>() - truth.centre;
                d -= truth.rotation.col(2) * truth.rotation.col(2).dot(d);
                CHECK(d.norm() < 0.004);
            } else {
                CHECK((det.center.cast<double>() - truth.centre).norm() < 0.01);
                CHECK((footprint(det.size.cast<double>()) - footprint(truth.size)).cwiseAbs().maxCoeff() < 0.01);
            }
            CHECK(std::abs(double(det.height) - truth.height) < 0.006);
            CHECK(det.inlier_share >= 0.8);
        }
    }
    CHECK(measured >= 6);
}

TEST_CASE("paper 003 pipeline: invariant to a rotation of the whole scene and to the point order") {
    const Frame f = render_tabletop(105);
    pipelines::TabletopObjectsOptions opt;
    opt.table.gravity = f.truth.gravity;  // the pitch range is a camera-frame prior; gravity moves with the scene
    const auto base = pipelines::detect_tabletop_objects(f.frame.cloud, opt);
    REQUIRE(base.table.found());
    REQUIRE(base.objects.size() >= 2);

    const auto same_objects = [&](const pipelines::TabletopObjectsResult& other, const Eigen::Matrix3f& rot) {
        REQUIRE(other.objects.size() == base.objects.size());
        for (const auto& o : base.objects) {
            const Eigen::Vector3f expected = rot * o.center;
            const auto it = std::min_element(other.objects.begin(), other.objects.end(), [&](const auto& a, const auto& b) {
                return (a.center - expected).norm() < (b.center - expected).norm();
            });
            CHECK(it->label == o.label);
            CHECK((it->center - expected).norm() < 0.006f);
            CHECK(std::abs(it->height - o.height) < 0.006f);
            CHECK(std::abs(it->radius - o.radius) < 0.004f);
            // Points on the band's or the outline's edge may flip with float rounding.
            CHECK(std::abs(double(it->indices.size()) - double(o.indices.size())) <= 0.01 * double(o.indices.size()) + 1);
        }
    };

    SUBCASE("rotation about the camera centre (the camera's distance to the table is kept)") {
        const Eigen::Matrix3f rot = (Eigen::AngleAxisf(0.05f, Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(0.08f, Eigen::Vector3f::UnitX()))
                                        .toRotationMatrix();
        PointMatrix moved = f.frame.cloud.points() * rot.transpose();
        const PointCloud cloud(std::move(moved));
        auto o2 = opt;
        o2.table.gravity = rot.cast<double>() * f.truth.gravity;
        same_objects(pipelines::detect_tabletop_objects(cloud, o2), rot);
    }
    SUBCASE("reversed point order (an unorganized cloud)") {
        PointMatrix reversed = f.frame.cloud.points().colwise().reverse();
        const PointCloud cloud(std::move(reversed));
        same_objects(pipelines::detect_tabletop_objects(cloud, opt), Eigen::Matrix3f::Identity());
    }
}

TEST_CASE("paper 003 pipeline: hostile input gives a result that says why, or a clear error") {
    SUBCASE("empty cloud") {
        const auto r = pipelines::detect_tabletop_objects(PointCloud{});
        CHECK_FALSE(r.table.found());
        CHECK(r.objects.empty());
        CHECK(r.message.find("no table") != std::string::npos);
    }
    SUBCASE("no table: a wall facing the camera") {
        PointMatrix p(4000, 3);
        Random rng(3);
        for (Eigen::Index i = 0; i < p.rows(); ++i) p.row(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 2.0f;
        const auto r = pipelines::detect_tabletop_objects(PointCloud(std::move(p)));
        CHECK_FALSE(r.table.found());
        CHECK(r.objects.empty());
        CHECK_FALSE(r.message.empty());
    }
    SUBCASE("NaN rows are dropped, the rest gives the same objects") {
        const Frame f = render_tabletop(103);
        PointMatrix p = f.frame.cloud.points();
        PointMatrix with_nan(p.rows() + 50, 3);
        with_nan.topRows(p.rows()) = p;
        with_nan.bottomRows(50).setConstant(std::numeric_limits<float>::quiet_NaN());
        const auto clean = pipelines::detect_tabletop_objects(PointCloud(std::move(p)));
        const auto dirty = pipelines::detect_tabletop_objects(PointCloud(std::move(with_nan)));
        REQUIRE(clean.objects.size() == dirty.objects.size());
        for (std::size_t k = 0; k < clean.objects.size(); ++k) CHECK(clean.objects[k].center == dirty.objects[k].center);
    }
    SUBCASE("a table without objects") {
        sim::TabletopParams prm;
        prm.cups_min = prm.cups_max = prm.boxes_max = 0;
        const Frame f = render_tabletop(7, false, prm);
        const auto r = pipelines::detect_tabletop_objects(f.frame.cloud);
        CHECK(r.objects.empty());
        CHECK_FALSE(r.message.empty());
    }
    SUBCASE("a table covered by one huge box: no object beyond the size limits, and a reason") {
        sim::TabletopParams prm;
        prm.cups_min = prm.cups_max = 0;
        prm.boxes_min = prm.boxes_max = 1;
        prm.chairs_max = 0;
        prm.table_length_min = prm.table_length_max = 1.0;
        prm.table_width_min = prm.table_width_max = 0.9;
        prm.box_side_min = prm.box_side_max = 0.7;
        prm.box_height_min = prm.box_height_max = 0.12;
        const Frame f = render_tabletop(11, false, prm);
        std::size_t boxes = 0;
        for (const auto& t : f.truth.objects) boxes += t.object_class == sim::ObjectClass::Box && t.visible_points > 1000;
        REQUIRE(boxes == 1);
        const auto r = pipelines::detect_tabletop_objects(f.frame.cloud);
        for (const auto& o : r.objects) CHECK(o.size.maxCoeff() <= 0.5f);
        if (r.objects.empty()) CHECK_FALSE(r.message.empty());
    }
    SUBCASE("an unorganized cloud: the same objects as the depth frame") {
        const Frame f = render_tabletop(104);
        const auto organized = pipelines::detect_tabletop_objects(f.frame.cloud);
        PointMatrix p = f.frame.cloud.points();
        const auto loose = pipelines::detect_tabletop_objects(PointCloud(std::move(p)));
        REQUIRE(organized.objects.size() >= 2);
        CHECK(loose.objects.size() == organized.objects.size());
        for (const auto& o : organized.objects) {
            float best = 1e9f;
            for (const auto& l : loose.objects)
                if (l.shape == o.shape) best = std::min(best, (l.center - o.center).norm());
            CHECK(best < 0.02f);
        }
    }
    SUBCASE("absurd options name the parameter") {
        pipelines::TabletopObjectsOptions o;
        o.object_height_max = -0.3;
        CHECK_THROWS_WITH_AS(pipelines::detect_tabletop_objects(PointCloud{}, o), doctest::Contains("object_height_max"),
                             InvalidArgument);
        o = {};
        o.table_band = 0.5;
        CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("table_band"), InvalidArgument);
        o = {};
        o.cup_radius_min = 0.08;
        CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("cup radius"), InvalidArgument);
        o = {};
        o.min_inlier_share = 1.5;
        CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("min_inlier_share"), InvalidArgument);
    }
}

TEST_CASE("paper 003 pipeline: deterministic for the same input and seed") {
    const Frame f = render_tabletop(108);
    const auto a = pipelines::detect_tabletop_objects(f.frame.cloud);
    const auto b = pipelines::detect_tabletop_objects(f.frame.cloud);
    REQUIRE(a.objects.size() == b.objects.size());
    for (std::size_t k = 0; k < a.objects.size(); ++k) {
        CHECK(a.objects[k].label == b.objects[k].label);
        CHECK(a.objects[k].center == b.objects[k].center);
        CHECK(a.objects[k].size == b.objects[k].size);
        CHECK(a.objects[k].indices == b.objects[k].indices);
    }
    CHECK(a.clusters == b.clusters);
    CHECK(pipelines::to_string(ObjectLabel::Cup) == std::string("cup"));
    CHECK(pipelines::to_string(ObjectLabel::Box) == std::string("box"));
    CHECK(pipelines::to_string(ObjectLabel::Cylinder) == std::string("cylinder"));
    CHECK(pipelines::to_string(pipelines::SolidShape::Cuboid) == std::string("cuboid"));
}

TEST_CASE("paper 003 pipeline: the sampled quantiles equal the selection's, duplicates, sorted input and all") {
    Random rng(17);
    for (int trial = 0; trial < 300; ++trial) {
        const std::size_t n = 1 + rng.uniform_index(Index(trial < 100 ? 12 : 3000));
        std::vector<double> v(n);
        // Few distinct values in a third of the trials: ties at the quantile.
        const bool coarse = trial % 3 == 0;
        for (double& x : v) x = coarse ? double(rng.uniform_index(7)) : rng.uniform(-1.0, 1.0);
        // Sorted either way in some trials: the candidate buffers' worst case.
        if (trial % 5 == 1) std::sort(v.begin(), v.end());
        if (trial % 5 == 2) std::sort(v.begin(), v.end(), std::greater<double>());
        // The values kth_value samples (every n/128-th) far below the rest:
        // its bar then passes fewer than k values and it must select over all.
        if (trial % 5 == 3)
            for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 128)) v[i] = -5.0 - rng.uniform(0.0, 1.0);
        const std::vector<double> before = v;
        for (const auto& [lo, hi] : {std::pair<double, double>{0.01, 0.99}, {0.0, 0.99}, {0.05, 0.95}, {0.3, 0.7}, {0.0, 1.0}}) {
            std::vector<double> w = v;
            const double want_lo = pipelines::tabletop::quantile(w, lo);
            const double want_hi = pipelines::tabletop::quantile(w, hi);
            const auto got = pipelines::tabletop::quantile_pair(v, lo, hi);
            REQUIRE(got.first == want_lo);
            REQUIRE(got.second == want_hi);
            REQUIRE(pipelines::tabletop::upper_quantile(v, hi) == want_hi);
        }
        REQUIRE(v == before);  // the input is left as it is
    }
}

TEST_CASE("paper 003 pipeline: a solid is cut at a lower top, the top of the object it stands on") {
    using pipelines::tabletop::SolidPoints;
    SolidPoints s;
    const int per_face = 200;
    s.q.resize(3 * per_face, 3);
    s.nq.resize(3 * per_face, 3);
    // Face 0: the upper box's top at 0.20 m; face 1: the lower box's top at
    // 0.06 m; face 2: a side from 0.06 to 0.20 m.
    s.faces = {{Eigen::Vector3d::UnitZ(), 0}, {Eigen::Vector3d::UnitZ(), 0}, {Eigen::Vector3d::UnitX(), 0}};
    for (int i = 0; i < 3 * per_face; ++i) {
        const int f = i / per_face;
        const double u = double(i % per_face) / per_face;
        const double z = f == 0 ? 0.20 : f == 1 ? 0.06 : 0.06 + 0.14 * u;
        s.q.row(i) << (f == 2 ? 0.1 : 0.2 * u), 0.05, z;
        s.nq.row(i) = s.faces[std::size_t(f)].normal.transpose();
        s.face.push_back(f);
        ++s.faces[std::size_t(f)].points;
    }
    const pipelines::TabletopObjectsOptions o;
    const std::vector<double> tops = pipelines::tabletop::lower_tops(s, 0.20, o);
    REQUIRE(tops.size() == 1);
    CHECK(tops[0] == doctest::Approx(0.06));
    // Nothing lies below the least box height under the top: no cut.
    CHECK(pipelines::tabletop::lower_tops(s, 0.06 + 0.5 * o.box_height_min, o).empty());

    std::vector<char> keep(std::size_t(3 * per_face), 0);
    for (int i = per_face; i < 3 * per_face; ++i) keep[std::size_t(i)] = char(i < 2 * per_face || i % 2 == 0);
    const SolidPoints part = pipelines::tabletop::subset_of(s, keep);
    REQUIRE(part.q.rows() == per_face + per_face / 2);
    REQUIRE(part.faces.size() == 2);
    CHECK(part.faces[0].points == std::size_t(per_face));
    CHECK(part.faces[1].points == std::size_t(per_face / 2));
    CHECK(part.face.front() == 0);
    CHECK(part.face.back() == 1);
    CHECK(part.q(0, 2) == doctest::Approx(0.06));
}

namespace {

/// Points of a solid (table frame): a grid of horizontal-face points at
/// height z over [x0, x1] x [y0, y1] (face 0), then `load` points on a curved
/// piece at height z_load over [lx0, lx1] x [y0, y1] (a load on that face).
pipelines::tabletop::SolidPoints level_face_and_load(double z, double x0, double x1, double y0, double y1, int load, double z_load, double lx0,
                                                     double lx1) {
    pipelines::tabletop::SolidPoints s;
    std::vector<Eigen::Vector3d> pts;
    for (double x = x0; x <= x1 + 1e-9; x += 0.01)
        for (double y = y0; y <= y1 + 1e-9; y += 0.01) pts.push_back({x, y, z});
    const std::size_t on_face = pts.size();
    for (int k = 0; k < load; ++k) pts.push_back({lx0 + (lx1 - lx0) * (k + 0.5) / load, 0.5 * (y0 + y1), z_load});
    s.q.resize(Eigen::Index(pts.size()), 3);
    s.nq.resize(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        s.q.row(Eigen::Index(i)) = pts[i].transpose();
        s.nq.row(Eigen::Index(i)) = Eigen::RowVector3d::UnitZ();
        s.face.push_back(i < on_face ? 0 : -1);
    }
    s.faces = {{Eigen::Vector3d::UnitZ(), on_face}};
    s.curved = pts.size() - on_face;
    return s;
}

}  // namespace

TEST_CASE("paper 003 pipeline: a box that holds a lower top inside it, or a load on it, is a stack; a load rests on the object found below") {
    using namespace pipelines::tabletop;
    const pipelines::TabletopObjectsOptions o;
    const double band = 0.005, cos_tol = std::cos(deg_to_rad(o.face_angle_tolerance_deg));
    // A box 20 cm on each side standing on the table, as one fit.
    SolidFit box;
    box.shape = pipelines::SolidShape::Cuboid;
    box.center = Eigen::Vector3d(0.0, 0.0, 0.10);
    box.size = Eigen::Vector3d(0.20, 0.20, 0.20);
    SUBCASE("a horizontal face inside the box refutes it as one box; beside it, it does not") {
        CHECK(face_inside_box(level_face_and_load(0.06, -0.05, 0.05, -0.05, 0.05, 0, 0, 0, 0), box, 0.06, band, cos_tol));
        CHECK_FALSE(face_inside_box(level_face_and_load(0.06, 0.15, 0.25, -0.05, 0.05, 0, 0, 0, 0), box, 0.06, band, cos_tol));
        // Points at another height are not that face.
        CHECK_FALSE(face_inside_box(level_face_and_load(0.06, -0.05, 0.05, -0.05, 0.05, 0, 0, 0, 0), box, 0.12, band, cos_tol));
    }
    SUBCASE("an object's worth of points over a face is a load on it; fewer, or beside it, are not") {
        const double need = double(o.min_cluster_points);
        CHECK(load_over_face(level_face_and_load(0.06, -0.1, 0.1, -0.1, 0.1, int(need), 0.12, -0.05, 0.05), 0.06, band, cos_tol, o));
        CHECK_FALSE(load_over_face(level_face_and_load(0.06, -0.1, 0.1, -0.1, 0.1, int(need) - 1, 0.12, -0.05, 0.05), 0.06, band, cos_tol, o));
        CHECK_FALSE(load_over_face(level_face_and_load(0.06, -0.1, 0.1, -0.1, 0.1, int(2 * need), 0.12, 0.2, 0.3), 0.06, band, cos_tol, o));
    }
    SUBCASE("a load rests on a found object when its lowest points are at that object's top, most of it over its footprint") {
        std::vector<SolidObject> found(1);
        found[0].top = 0.20;
        found[0].lo = Eigen::Vector2d(-0.10, -0.10);
        found[0].hi = Eigen::Vector2d(0.10, 0.10);
        const SolidPoints on_top = level_face_and_load(0.20, -0.05, 0.05, -0.05, 0.05, 0, 0, 0, 0);
        CHECK(rests_on_found(on_top, 0.20, found, 1, o));
        CHECK(rests_on_found(on_top, 0.20 + 0.9 * o.support_tolerance, found, 1, o));
        // From the table's height (a wall or a person behind the objects), or beside the object: no.
        CHECK_FALSE(rests_on_found(on_top, 0.0, found, 1, o));
        CHECK_FALSE(rests_on_found(level_face_and_load(0.20, 0.15, 0.35, -0.05, 0.05, 0, 0, 0, 0), 0.20, found, 1, o));
        // Only the first `found` objects count.
        CHECK_FALSE(rests_on_found(on_top, 0.20, found, 0, o));
    }
}

namespace {

/// One planar face of points (a grid, table frame) with the given normal:
/// a rectangle of w x h, or the disc inscribed in it.
pipelines::tabletop::SolidPoints face_patch(const Eigen::Vector3d& normal, double w, double h, bool disc) {
    pipelines::tabletop::SolidPoints s;
    s.camera = Eigen::Vector3d(0.0, -0.6, 0.6);
    const auto [u, v] = shapesac::detail::complete_basis(normal);
    std::vector<Eigen::Vector3d> pts;
    for (double a = -0.5 * w; a <= 0.5 * w; a += 0.002)
        for (double b = -0.5 * h; b <= 0.5 * h; b += 0.002) {
            if (disc && std::hypot(a / (0.5 * w), b / (0.5 * h)) > 1.0) continue;
            pts.push_back(Eigen::Vector3d(0.0, 0.0, 0.08) + a * u + b * v);
        }
    s.q.resize(Eigen::Index(pts.size()), 3);
    s.nq.resize(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        s.q.row(Eigen::Index(i)) = pts[i].transpose();
        s.nq.row(Eigen::Index(i)) = normal.transpose();
    }
    s.face.assign(pts.size(), 0);
    s.faces = {{normal, pts.size()}};
    return s;
}

}  // namespace

TEST_CASE("paper 003 pipeline: a lone face is a box's top, a leaning box's top or a piece, as its size and shape say") {
    const pipelines::TabletopObjectsOptions o;
    const double threshold = 0.005;
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d tilted = Eigen::Vector3d(0.0, -0.45, 0.9).normalized();  // 26 degrees off the table
    std::string why;
    // A top of 12 x 8 cm is a box; one of 3 x 3 cm is smaller than any box's face: a piece.
    CHECK(pipelines::tabletop::fit_solid_cuboid(face_patch(up, 0.12, 0.08, false), threshold, o, why));
    CHECK_FALSE(pipelines::tabletop::fit_solid_cuboid(face_patch(up, 0.03, 0.03, false), threshold, o, why));
    CHECK(why.find("piece") != std::string::npos);
    // A tilted rectangle is the top of a leaning box; a tilted disc (a flat piece of a bowl) is not.
    const auto leaning = pipelines::tabletop::fit_solid_cuboid(face_patch(tilted, 0.15, 0.10, false), threshold, o, why);
    REQUIRE(leaning);
    CHECK(std::abs(leaning->rotation.col(2).dot(tilted)) > 0.999);
    CHECK_FALSE(pipelines::tabletop::fit_solid_cuboid(face_patch(tilted, 0.15, 0.10, true), threshold, o, why));
    CHECK(why.find("rectangle") != std::string::npos);
}
