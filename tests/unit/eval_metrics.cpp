// Evaluation metrics against hand-computed values and simulated ground truth.
#include <shapesac/eval/ground_normal_metrics.hpp>
#include <shapesac/eval/object_detection.hpp>
#include <shapesac/eval/plane_metrics.hpp>
#include <shapesac/eval/scene_metrics.hpp>
#include <shapesac/eval/timing_summary.hpp>
#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <doctest/doctest.h>

#include <cmath>

using namespace shapesac;
using namespace shapesac::eval;
using Eigen::Vector3d;

TEST_CASE("eval: angle between normals is sign-agnostic and exact at small angles") {
    CHECK(angle_between_normals_deg({0, 0, 1}, {0, 0, -1}) == doctest::Approx(0.0));
    CHECK(angle_between_normals_deg({0, 0, 1}, {1, 0, 0}) == doctest::Approx(90.0));
    CHECK(angle_between_normals_deg({0, 0, 2}, {0, 1, 1}) == doctest::Approx(45.0));
    CHECK(angle_between_normals_deg({0, 0, 1}, {0, -1, -1}) == doctest::Approx(45.0));
    // 1e-7 rad: acos(dot) would return 0 here; atan2 keeps it.
    CHECK(angle_between_normals({0, 0, 1}, {1e-7, 0, 1}) == doctest::Approx(1e-7).epsilon(1e-6));
    CHECK_THROWS_AS(angle_between_normals({0, 0, 0}, {0, 0, 1}), InvalidArgument);
    CHECK_THROWS_AS(angle_between_normals({0, 0, std::nan("")}, {0, 0, 1}), InvalidArgument);
}

TEST_CASE("eval: offset error orients and normalises the estimate") {
    // Truth z = 1 (n = (0,0,1), d = -1); the estimate written as -2z + 2.2 = 0 is z = 1.1.
    CHECK(offset_error({0, 0, -2}, 2.2, {0, 0, 1}, -1.0) == doctest::Approx(0.1));
    CHECK(offset_error({0, 0, 1}, -1.0, {0, 0, 1}, -1.0) == doctest::Approx(0.0));
}

TEST_CASE("eval: paper 000 Eq. 4 error function") {
    // n' = (0, sin 10deg, cos 10deg) against (0, 0, 1): sqrt(sin^2 + (cos - 1)^2) = 2 sin 5deg = 0.174311...
    const double a = rad(10.0);
    CHECK(paper000_error({0, std::sin(a), std::cos(a)}, {0, 0, 1}) == doctest::Approx(0.17431148549531633));
    CHECK(paper000_error({0, -std::sin(a), -std::cos(a)}, {0, 0, 1}) == doctest::Approx(0.17431148549531633));  // flipped sign
    CHECK(paper000_error({0, 0, 5}, {0, 0, 1}) == doctest::Approx(0.0));
    CHECK(paper000_error({1, 0, 0}, {0, 0, 1}) == doctest::Approx(std::sqrt(2.0)));
}

TEST_CASE("eval: paper 000 true table detection (angle < 5 deg and the centre on the plane)") {
    const Vector3d n_true(0, -1, 0);  // camera y down: a table below the camera, 0.6 m
    const Vector3d centre(0.1, 0.6, 1.5);
    CHECK(is_true_table_detection({0, -1, 0}, 0.6, n_true, centre));
    CHECK(is_true_table_detection({0, 2, 0}, -1.2, n_true, centre));  // same plane, scaled and flipped
    const double four = rad(4.0), six = rad(6.0);
    // Tilted by 4 deg about x through the centre: still true.
    const Vector3d n4(0, -std::cos(four), std::sin(four));
    CHECK(is_true_table_detection(n4, -n4.dot(centre), n_true, centre));
    const Vector3d n6(0, -std::cos(six), std::sin(six));
    CHECK_FALSE(is_true_table_detection(n6, -n6.dot(centre), n_true, centre));  // 6 deg
    CHECK_FALSE(is_true_table_detection({0, -1, 0}, 0.5, n_true, centre));      // a box top 10 cm above
    CHECK(is_true_table_detection({0, -1, 0}, 0.615, n_true, centre));          // 1.5 cm off: inside 2 cm
    TableDetectionRule strict;
    strict.max_centre_distance = 0.01;
    CHECK_FALSE(is_true_table_detection({0, -1, 0}, 0.615, n_true, centre, strict));
    strict.max_angle_deg = -1;
    CHECK_THROWS_WITH_AS(is_true_table_detection({0, -1, 0}, 0.6, n_true, centre, strict), doctest::Contains("max_angle_deg"),
                         InvalidArgument);
}

TEST_CASE("eval: paper 002 Eq. 6 inclination, MAE, MedAE, fail rate") {
    CHECK(deg(inclination({0, 0, 1})) == doctest::Approx(0.0));
    CHECK(deg(inclination({0, 0, -1})) == doctest::Approx(0.0));  // sign-agnostic
    CHECK(deg(inclination({0, std::sin(rad(30)), std::cos(rad(30))})) == doctest::Approx(30.0));
    // Inclination error sees the tilt only: 10 deg towards x and 10 deg towards y agree.
    const Vector3d tx(std::sin(rad(10)), 0, std::cos(rad(10))), ty(0, std::sin(rad(10)), std::cos(rad(10)));
    CHECK(inclination_error(tx, ty) == doctest::Approx(0.0).scale(1.0).epsilon(1e-12));
    CHECK(deg(inclination_error(tx, {0, 0, 1})) == doctest::Approx(10.0));
    // Sensor -> world: a sensor rolled 90 deg about x sees the up vector as -y... and back.
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(rad(90), Vector3d::UnitX()).toRotationMatrix();
    CHECK((to_world(pose.linear().transpose() * Vector3d::UnitZ(), pose) - Vector3d::UnitZ()).norm() < 1e-12);

    AngleErrorAccumulator acc;
    for (double e : {1.0, 2.0, 3.0, 10.0}) acc.add(rad(e));
    acc.add_failure();
    const AngleErrorSummary s = acc.summary();
    CHECK(s.frames == 5u);
    CHECK(s.failures == 1u);
    CHECK(s.fail_rate() == doctest::Approx(0.2));
    CHECK(s.mae_deg() == doctest::Approx(4.0));
    CHECK(s.medae_deg() == doctest::Approx(2.5));
    CHECK(deg(s.max) == doctest::Approx(10.0));
    CHECK_THROWS_AS(acc.add(-1.0), InvalidArgument);
    CHECK(std::isnan(AngleErrorAccumulator{}.summary().mae));
    CHECK(std::isnan(AngleErrorAccumulator{}.summary().fail_rate()));
}

TEST_CASE("eval: per-class detections, paper 003 Eq. 8 precision and recall") {
    using sim::ObjectClass;
    std::vector<sim::ObjectTruth> truth(4);
    truth[0].object_class = ObjectClass::Cup, truth[0].centre = {0, 0, 1}, truth[0].visible_points = 500;
    truth[1].object_class = ObjectClass::Cup, truth[1].centre = {0.2, 0, 1}, truth[1].visible_points = 500;
    truth[2].object_class = ObjectClass::Box, truth[2].centre = {0.5, 0, 1}, truth[2].visible_points = 500;
    truth[3].object_class = ObjectClass::Cup, truth[3].centre = {0.8, 0, 1}, truth[3].visible_points = 3;  // hidden
    std::vector<DetectedObject> det = {
        {ObjectClass::Cup, {0.01, 0, 1}},   // TP for truth 0
        {ObjectClass::Cup, {0.02, 0, 1}},   // second detection of truth 0: FP (one-to-one)
        {ObjectClass::Box, {0.2, 0, 1}},    // wrong class at truth 1: FP (and truth 1 is FN)
        {ObjectClass::Box, {0.53, 0, 1}},   // TP for truth 2
        {ObjectClass::Cup, {0.8, 0.01, 1}}, // matches the hidden cup: ignored with min_visible_points
    };
    MatchRule rule;
    rule.min_visible_points = 10;
    const DetectionEvaluation ev = evaluate_detections(truth, det, rule);
    const ClassCounts cup = ev.per_class.at(ObjectClass::Cup), box = ev.per_class.at(ObjectClass::Box);
    CHECK(cup.true_positives == 1u);
    CHECK(cup.false_positives == 1u);
    CHECK(cup.false_negatives == 1u);
    CHECK(box.true_positives == 1u);
    CHECK(box.false_positives == 1u);
    CHECK(box.false_negatives == 0u);
    CHECK(cup.precision() == doctest::Approx(0.5));
    CHECK(cup.recall() == doctest::Approx(0.5));
    CHECK(box.precision() == doctest::Approx(0.5));
    CHECK(box.recall() == doctest::Approx(1.0));
    REQUIRE(ev.matches.size() == 2u);
    CHECK(ev.matches[0] == std::make_pair(std::size_t(0), std::size_t(0)));  // the closer cup detection won
    CHECK(ev.ignored_detections == std::vector<std::size_t>{4});
    const ClassCounts all = ev.total();
    CHECK(all.precision() == doctest::Approx(0.5));
    CHECK(all.recall() == doctest::Approx(2.0 / 3.0));
    // Without the visibility rule the hidden cup counts: its detection is a TP.
    const DetectionEvaluation ev2 = evaluate_detections(truth, det);
    CHECK(ev2.per_class.at(ObjectClass::Cup).true_positives == 2u);
    // Measured in the table plane (normal z) a height offset does not matter.
    MatchRule planar;
    planar.table_normal = Vector3d(0, 0, 1);
    const DetectionEvaluation ev3 = evaluate_detections({truth[0]}, {{ObjectClass::Cup, {0.0, 0.0, 1.2}}}, planar);
    CHECK(ev3.per_class.at(ObjectClass::Cup).true_positives == 1u);
    CHECK(evaluate_detections({truth[0]}, {{ObjectClass::Cup, {0.0, 0.0, 1.2}}}).per_class.at(ObjectClass::Cup).false_negatives == 1u);
    // Accumulating frames, empty inputs, bad rules.
    DetectionEvaluation sum = ev;
    sum += ev;
    CHECK(sum.per_class.at(ObjectClass::Cup).false_positives == 2u);
    CHECK(evaluate_detections({}, {}).per_class.empty());
    CHECK(std::isnan(ClassCounts{}.precision()));
    MatchRule bad;
    bad.max_centre_distance = -0.1;
    CHECK_THROWS_AS(evaluate_detections(truth, det, bad), InvalidArgument);
}

TEST_CASE("eval: timing summaries (median, percentiles by linear interpolation)") {
    const std::vector<double> t = {5, 1, 4, 2, 3};  // sorted 1 2 3 4 5
    CHECK(percentile(t, 0.5) == doctest::Approx(3.0));
    CHECK(percentile(t, 0.0) == doctest::Approx(1.0));
    CHECK(percentile(t, 1.0) == doctest::Approx(5.0));
    CHECK(percentile(t, 0.9) == doctest::Approx(4.6));   // h = 3.6: 4 + 0.6 (5 - 4)
    CHECK(percentile({1, 2, 3, 4}, 0.5) == doctest::Approx(2.5));
    const TimingSummary s = summarize_timings(t);
    CHECK(s.count == 5u);
    CHECK(s.mean == doctest::Approx(3.0));
    CHECK(s.median == doctest::Approx(3.0));
    CHECK(s.p95 == doctest::Approx(4.8));
    CHECK(s.p99 == doctest::Approx(4.96));
    CHECK(s.min == 1.0);
    CHECK(s.max == 5.0);
    CHECK(s.stddev == doctest::Approx(std::sqrt(2.5)));
    CHECK(summarize_timings({}).count == 0u);
    CHECK(std::isnan(summarize_timings({}).median));
    CHECK_THROWS_AS(percentile(t, 1.5), InvalidArgument);
    CHECK_THROWS_AS(summarize_timings({1.0, std::nan("")}), InvalidArgument);
}


TEST_CASE("eval: metrics against a simulated scene's ground truth") {
    Random rng(12);
    const sim::TabletopScene ts = sim::make_tabletop_scene(rng);
    const sim::GroundTruth gt = ts.ground_truth();
    const sim::PlaneTruth& table = *gt.table_plane;
    CHECK(is_true_table_detection(table.normal, table.offset, gt));
    CHECK(is_true_table_detection(-table.normal, -table.offset, gt));
    CHECK_FALSE(is_true_table_detection(table.normal, table.offset + 0.1, gt));
    CHECK(paper000_table_error(table.normal, gt) == doctest::Approx(0.0));
    // The floor is found as the floor, the table as the table.
    const auto floor = nearest_truth_plane(gt.planes[0].normal, gt.planes[0].offset, gt);
    REQUIRE(floor);
    CHECK(gt.planes[*floor].object_class == sim::ObjectClass::Floor);
    const auto top = nearest_truth_plane(table.normal, table.offset + 0.01, gt);
    REQUIRE(top);
    CHECK(gt.planes[*top].object_class == sim::ObjectClass::Table);
    CHECK_FALSE(nearest_truth_plane(table.normal, table.offset + 0.3, gt).has_value());
    CHECK_THROWS_AS(ground_inclination_error(table.normal, gt), InvalidArgument);

    sim::LidarSequenceParams prm;
    prm.frames = 5;
    const sim::LidarSequence seq = sim::make_lidar_sequence(sim::LidarEnvironment::HillUp, rng, prm);
    const sim::GroundTruth lg = seq.ground_truth(2);
    CHECK(ground_inclination_error(*lg.ground_normal, lg) == doctest::Approx(0.0).scale(1.0).epsilon(1e-12));
    // An estimate that says "level ground" errs by the hill's inclination at the contact.
    const Eigen::Vector3d level_in_sensor = lg.world_from_sensor.linear().transpose() * Vector3d::UnitZ();
    CHECK(ground_inclination_error(level_in_sensor, lg) == doctest::Approx(inclination(seq.frames[2].ground_normal_world)));
    CHECK(deg(inclination(seq.frames[2].ground_normal_world)) > 7.0);
    CHECK_FALSE(is_true_table_detection(table.normal, table.offset, lg));
}
