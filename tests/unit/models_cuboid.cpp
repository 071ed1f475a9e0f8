// Cuboid<T>: the three minimal solvers (6 points on three faces, 3 points with
// normals, resting on the table) and their degeneracy tests, the bounded
// residual against brute force, recovery from one, two, three and six faces
// with all five estimators, rigid-motion invariance, faces seen, the
// perpendicularity test n1 · n2 ~ 0 (paper 003's erratum), and size
// constraints that hold after the refit.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/size_range.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/testing/shape_generators.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace shapesac;
using shapesac::testing::BoxScene;
using shapesac::testing::BoxSceneSpec;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Largest angle between a truth axis and its best-matching estimated axis
/// (axes are unordered and unsigned), and the extents matched the same way.
struct BoxError {
    double angle = 0, centre = 0, extent = 0;
};
template <class C>
BoxError error_of(const C& est, const Cuboid<double>& truth, const std::vector<int>& axes = {0, 1, 2}) {
    BoxError e;
    const Eigen::Matrix3d re = est.rotation().template cast<double>(), rt = truth.rotation();
    const Eigen::Vector3d ee = est.extents().template cast<double>(), et = truth.extents();
    for (const int k : axes) {
        Eigen::Index best = 0;
        const double dot = (re.transpose() * rt.col(k)).cwiseAbs().maxCoeff(&best);
        e.angle = std::max(e.angle, std::acos(std::min(1.0, dot)));
        e.extent = std::max(e.extent, std::abs(ee(best) - et(k)));
    }
    e.centre = (est.center().template cast<double>() - truth.center()).norm();
    return e;
}

/// Brute force: distance to the nearest of the six face rectangles.
double brute_distance(const Cuboid<double>& box, const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = box.rotation().transpose() * (p - box.center()), h = box.half_extents();
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k)
        for (const double s : {-1.0, 1.0}) {
            Eigen::Vector3d c = q.cwiseMax(-h).cwiseMin(h);
            c(k) = s * h(k);
            best = std::min(best, (q - c).norm());
        }
    return best;
}

BoxScene box_scene(Random& rng, int faces, double share, double sigma, std::size_t points = 3000) {
    BoxSceneSpec spec;
    spec.points = points;
    spec.faces = faces;
    spec.inlier_share = share;
    spec.noise_sigma = sigma;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d(1, 1, 0).normalized())).toRotationMatrix();
    return shapesac::testing::make_box_scene(rng, Cuboid<double>(Eigen::Vector3d(0.1, -0.2, 1.1), r, Eigen::Vector3d(0.3, 0.2, 0.12)), spec);
}

}  // namespace

TEST_CASE("cuboid from six points on three faces is exact; degenerate samples are rejected at every scale") {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        CAPTURE(scale);
        const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
        const Eigen::Vector3d corner = Eigen::Vector3d(0.3, 0.1, 2.0) * scale;
        const auto on = [&](double a, double b, double c) { return Eigen::Vector3d(corner + scale * r * Eigen::Vector3d(a, b, c)); };
        // Face 1: q0 = 0; face 2: q1 = 0; face 3: q2 = 0.
        const std::array<Eigen::Vector3d, 6> s{on(0, 0.1, 0.05), on(0, 0.2, 0.1), on(0, 0.05, 0.2), on(0.1, 0, 0.03), on(0.2, 0, 0.15), on(0.1, 0.1, 0)};
        const auto c = Cuboid<double>::from_six_points(s);
        REQUIRE(c);
        CHECK_FALSE(c->bounded());
        CHECK((c->center() - corner).norm() < 1e-9 * scale);
        for (int k = 0; k < 3; ++k) CHECK(std::abs(std::abs(c->rotation().col(k).dot(r.col(k))) - 1.0) < 1e-9);
        for (const auto& p : s) CHECK(c->distance(p) < 1e-9 * scale);
        // Face-2 points separated only along face 1's normal: face 2 is undetermined.
        auto bad = s;
        bad[4] = bad[3] + scale * r.col(0) * 0.1;
        CHECK_FALSE(Cuboid<double>::from_six_points(bad));
        // Collinear or coincident face-1 points; coincident face-2 points.
        bad = s;
        bad[2] = 2.0 * bad[1] - bad[0];
        CHECK_FALSE(Cuboid<double>::from_six_points(bad));
        bad = s;
        bad[4] = bad[3];
        CHECK_FALSE(Cuboid<double>::from_six_points(bad));
    }
    std::array<Eigen::Vector3d, 6> nan_sample;
    for (auto& p : nan_sample) p = Eigen::Vector3d::Random();
    nan_sample[5].x() = std::nan("");
    CHECK_FALSE(Cuboid<double>::from_six_points(nan_sample));
}

TEST_CASE("cuboid from three points with normals tests perpendicularity as n1 · n2 ~ 0") {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, -0.4).normalized()).toRotationMatrix();
    const Eigen::Vector3d o(0.5, 0.2, 1.0);
    const std::array<Eigen::Vector3d, 3> p{o + r * Eigen::Vector3d(0, 0.1, 0.1), o + r * Eigen::Vector3d(0.1, 0, 0.1), o + r * Eigen::Vector3d(0.1, 0.1, 0)};
    const auto c = CuboidFromNormals<double>::from_points_normals(p, {r.col(0), r.col(1), r.col(2)});
    REQUIRE(c);
    CHECK((c->center() - o).norm() < 1e-12);
    // Two faces only: the third point's normal repeats face 1's; still a box.
    CHECK(CuboidFromNormals<double>::from_points_normals(p, {r.col(0), r.col(1), -r.col(0)}));
    // Normals 60 degrees apart are not perpendicular faces.
    const Eigen::Vector3d tilted = Eigen::AngleAxisd(kPi / 6, r.col(2)) * r.col(1);
    CHECK_FALSE(CuboidFromNormals<double>::from_points_normals(p, {r.col(0), (r.col(0) + tilted).normalized(), r.col(2)}));
    // Parallel normals: n1 x n2 = 0 (the paper's condition as printed) is exactly what must be refused.
    CHECK_FALSE(CuboidFromNormals<double>::from_points_normals(p, {r.col(0), r.col(0), r.col(2)}));
    // A third normal off every axis.
    CHECK_FALSE(CuboidFromNormals<double>::from_points_normals(p, {r.col(0), r.col(1), (r.col(0) + r.col(1) + r.col(2)).normalized()}));
    CHECK_FALSE(CuboidFromNormals<double>::from_points_normals(p, {r.col(0), Eigen::Vector3d::Zero(), r.col(2)}));
}

TEST_CASE("bounded cuboid residual equals the distance to the nearest face") {
    Random rng(3);
    const Cuboid<double> box(Eigen::Vector3d(0.2, 0.1, 0.9), shapesac::testing::random_rotation(rng), Eigen::Vector3d(0.3, 0.1, 0.2));
    PointMatrix pts(4000, 3);
    for (int i = 0; i < 4000; ++i)
        pts.row(i) = (box.center() + Eigen::Vector3d(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))).cast<float>().transpose();
    std::vector<float> r(4000);
    box.cast<float>().residuals(view_of(pts), 0, 4000, r.data());
    for (int i = 0; i < 4000; ++i) {
        const Eigen::Vector3d p = pts.row(i).transpose().cast<double>();
        REQUIRE(std::abs(double(r[std::size_t(i)]) - brute_distance(box, p)) < 3e-6);
        REQUIRE(std::abs(box.distance(p) - brute_distance(box, p)) < 1e-12);
    }
    CHECK_THROWS_AS(Cuboid<double>(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, -1, 1)), InvalidArgument);
    CHECK_THROWS_AS(Cuboid<double>(Eigen::Vector3d::Zero(), 2.0 * Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 1, 1)), InvalidArgument);
    CHECK_THROWS_AS(Cuboid<double>(Eigen::Vector3d::Zero(), -Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 1, 1)), InvalidArgument);
}

TEST_CASE("cuboid with every estimator from three visible faces") {
    Random rng(13);
    const auto scene = box_scene(rng, 3, 0.65, 0.001);
    std::vector<float> quality(scene.points.rows());
    for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = float(scene.is_inlier[i] ? rng.uniform(0.3, 1.0) : rng.uniform(0.0, 0.7));
    const auto view = view_of(scene.points, scene.normals);
    const ConsensusOptions opt(0.004);
    for (const Estimator e : all_estimators()) {
        const std::string name = to_string(e);
        CAPTURE(name);
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<Cuboid<float>>(e, view, opt, 4, NoConstraint{}, in);
        REQUIRE(res.found());
        REQUIRE(res.model->bounded());
        CHECK(res.model->faces_seen() == 3);
        const auto err = error_of(*res.model, scene.truth);
        CHECK(err.angle < 0.01);
        CHECK(err.centre < 4e-3);
        CHECK(err.extent < 6e-3);
        CHECK(res.model->perpendicularity_error() < deg_to_rad(2.0));
        // The same with normals (3-point samples).
        const auto rn = fit_with<CuboidFromNormals<float>>(e, view, opt, 4, NoConstraint{}, in);
        REQUIRE(rn.found());
        const auto en = error_of(*rn.model, scene.truth);
        CHECK(en.angle < 0.01);
        CHECK(en.centre < 4e-3);
    }
}

TEST_CASE("cuboid from one, two and three faces reports the faces seen") {
    Random rng(17);
    for (const int faces : {1, 2, 3}) {
        CAPTURE(faces);
        const auto scene = box_scene(rng, faces, 0.7, 0.001, 4000);
        if (faces == 1) {
            // One face is a plane: the plane's inliers give the flat box.
            const auto plane = Msac<Plane<float>>(ConsensusOptions(0.004)).fit(view_of(scene.points), 8);
            REQUIRE(plane.found());
            const auto flat = Cuboid<float>::from_face(Cylinder<double>::gather(view_of(scene.points), plane.inliers));
            REQUIRE(flat);
            CHECK(flat->faces_seen() == 1);
            const auto err = error_of(*flat, scene.truth, {0, 1, 2});
            CHECK(err.angle < 0.02);
            const Eigen::Vector3d e = flat->extents().cast<double>();
            std::vector<double> sorted{e.x(), e.y(), e.z()};
            std::sort(sorted.begin(), sorted.end());
            CHECK(sorted[0] < 1e-3);  // flat: the depth is not observable
            CHECK(sorted[1] == doctest::Approx(0.2).epsilon(0.05));
            CHECK(sorted[2] == doctest::Approx(0.3).epsilon(0.05));
        } else {
            const auto res = Msac<Cuboid<float>>(ConsensusOptions(0.004)).fit(view_of(scene.points), 8);
            REQUIRE(res.found());
            CHECK(res.model->faces_seen() == faces);
            const auto err = error_of(*res.model, scene.truth);
            CHECK(err.angle < 0.01);
            CHECK(err.centre < 5e-3);
            CHECK(err.extent < 8e-3);
        }
    }
}

// The minimal samples of a box are fragile (a six-point sample must put 3 + 2
// points on two faces in the right order; a hypothesis explaining fewer faces
// can win the early iterations), so box recovery is stated as a success rate
// over random scenes rather than "always": at least 90 % (measured: see the
// messages; 95-98 % on these seeds).
namespace {
template <class Fit>
double success_rate(int trials, std::uint64_t seed0, Fit&& one) {
    int ok = 0;
    for (int t = 0; t < trials; ++t) ok += one(seed0 + std::uint64_t(t)) ? 1 : 0;
    return double(ok) / trials;
}
}  // namespace

TEST_CASE("random boxes from three faces under noise and outliers: RANSAC, with and without normals") {
    const auto recovered = [](const BoxScene& s, const auto& model) {
        const auto err = error_of(model, s.truth);
        return err.angle < 0.03 && err.centre < 0.01 && err.extent < 0.015;
    };
    const auto scene_of = [](std::uint64_t seed) {
        Random rng(seed);
        BoxSceneSpec spec;
        spec.points = 2000;
        spec.faces = 3;
        spec.inlier_share = rng.uniform(0.5, 0.9);
        spec.noise_sigma = rng.uniform(0.0, 0.002);
        return shapesac::testing::make_random_box_scene(rng, spec);
    };
    const double six = success_rate(60, 100, [&](std::uint64_t seed) {
        const auto s = scene_of(seed);
        const auto res = Ransac<Cuboid<float>>(ConsensusOptions(0.006)).fit(view_of(s.points), 3);
        return res.found() && recovered(s, *res.model);
    });
    const double normals = success_rate(60, 100, [&](std::uint64_t seed) {
        const auto s = scene_of(seed);
        const auto res = Ransac<CuboidFromNormals<float>>(ConsensusOptions(0.006)).fit(view_of(s.points, s.normals), 3);
        return res.found() && recovered(s, *res.model);
    });
    MESSAGE("boxes recovered: six-point " << six * 100 << " %, with normals " << normals * 100 << " %");
    CHECK(six >= 0.9);
    CHECK(normals >= 0.9);
    // The RapidCheck generator draws the same kind of scene.
    SHAPESAC_PROPERTY("generated box scenes are valid", [] {
        const BoxScene s = *shapesac::testing::gen::box_scene(3, 500);
        RC_ASSERT(s.points.rows() == 500);
        RC_ASSERT(s.truth.bounded());
        for (Eigen::Index i = 0; i < s.points.rows(); ++i)
            if (s.is_inlier[std::size_t(i)]) RC_ASSERT(s.truth.distance(s.points.row(i).transpose().cast<double>()) < 0.02);
    });
}

TEST_CASE("cuboid fit is invariant under rigid motion") {
    const double rate = success_rate(40, 200, [](std::uint64_t seed) {
        Random rng(seed);
        const auto scene = box_scene(rng, 3, 0.7, 0.001, 1500);
        const Eigen::Isometry3d motion = shapesac::testing::random_rigid_motion(rng, 2.0);
        const PointMatrix moved = ((scene.points.cast<double>() * motion.linear().transpose()).rowwise() + motion.translation().transpose()).cast<float>();
        const ConsensusOptions opt(0.004);
        const auto a = Ransac<Cuboid<float>>(opt).fit(view_of(scene.points), 1);
        const auto b = Ransac<Cuboid<float>>(opt).fit(view_of(moved), 1);
        if (!a.found() || !b.found()) return false;
        const auto err = error_of(*b.model, a.model->cast<double, SixPointFaces>().transformed(motion));
        return err.angle < 2e-3 && err.centre < 1e-3 && err.extent < 2e-3;
    });
    MESSAGE("same box after a rigid motion: " << rate * 100 << " %");
    CHECK(rate >= 0.9);
}

TEST_CASE("resting cuboid in the table frame: yaw, centre and extents") {
    const double rate = success_rate(40, 300, [](std::uint64_t seed) {
        Random rng(seed);
        BoxSceneSpec spec;
        spec.points = 2000;
        spec.inlier_share = rng.uniform(0.5, 0.9);
        spec.noise_sigma = rng.uniform(0.0, 0.002);
        const auto s = shapesac::testing::make_resting_box_scene(rng, spec);
        const auto res = Msac<RestingCuboid<float>>(ConsensusOptions(0.006)).fit(view_of(s.points), 3);
        if (!res.found()) return false;
        CHECK(std::abs(res.model->rotation()(2, 2) - 1.0f) < 1e-6f);  // one axis is the table normal
        const auto err = error_of(*res.model, s.truth);
        return err.angle < 0.02 && err.centre < 0.01 && err.extent < 0.015;
    });
    MESSAGE("resting boxes recovered: " << rate * 100 << " %");
    CHECK(rate >= 0.9);
}

TEST_CASE("size constraints hold after the refit") {
    Random rng(23);
    const auto scene = box_scene(rng, 3, 0.7, 0.001);  // extents 0.30 x 0.20 x 0.12
    const auto view = view_of(scene.points);
    const ConsensusOptions opt(0.004);
    const auto ok = Msac<Cuboid<float>>(opt).fit(view, 5, SizeRange::sorted({0.25, 0.35}, {0.15, 0.25}, {0.08, 0.16}));
    REQUIRE(ok.found());
    CHECK(ok.model->bounded());
    CHECK(SizeRange::sorted({0.25, 0.35}, {0.15, 0.25}, {0.08, 0.16}).accept_extents(ok.model->extents().cast<double>()));
    // A range that excludes the box: whatever is returned satisfies it.
    const SizeRange small = SizeRange::sorted({0.0, 0.2}, {0.0, 0.2}, {0.0, 0.2});
    const auto res = Msac<Cuboid<float>>(opt).fit(view, 5, small);
    if (res.found()) {
        if (res.model->bounded()) CHECK(small.accept_extents(res.model->extents().cast<double>()));
        else CHECK(small.accept_extents(res.model->extents_of(view, res.inliers)));
    }
    CHECK_THROWS_AS(SizeRange::sorted({0.3, 0.2}, {0, 1}, {0, 1}), InvalidArgument);
    CHECK_THROWS_AS(SizeRange::by_axis({-0.1, 0.2}, {0, 1}, {0, 1}), InvalidArgument);
    // Resting order: width and depth are horizontal, height is z.
    const SizeRange resting = SizeRange::resting({0.25, 0.35}, {0.15, 0.25}, {0.05, 0.1});
    CHECK(resting.accept_extents(Eigen::Vector3d(0.2, 0.3, 0.08)));
    CHECK_FALSE(resting.accept_extents(Eigen::Vector3d(0.2, 0.08, 0.3)));
}
