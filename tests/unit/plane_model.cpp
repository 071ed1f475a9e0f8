// Plane<T>: minimal solver, degeneracy at every scale, residuals, refit,
// transforms, and the refit's covariance against the spread over noise draws.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/models/plane.hpp>
#include <shapesac/testing/generators.hpp>

#include <cmath>
#include <vector>

using namespace shapesac;
using shapesac::testing::make_plane_scene;
using shapesac::testing::PlaneSceneSpec;

TEST_CASE("plane through three points contains them") {
    const Eigen::Vector3d a(1, 0, 0), b(0, 1, 0), c(0, 0, 1);
    const auto p = Plane<double>::from_points(a, b, c);
    REQUIRE(p);
    CHECK(p->distance(a) < 1e-12);
    CHECK(p->distance(b) < 1e-12);
    CHECK(p->distance(c) < 1e-12);
    CHECK(std::abs(std::abs(p->normal().dot(Eigen::Vector3d(1, 1, 1).normalized())) - 1.0) < 1e-12);
    CHECK(std::abs(p->normal().norm() - 1.0) < 1e-12);
}

TEST_CASE("degenerate samples are rejected at every scale, good ones accepted") {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        CAPTURE(scale);
        const Eigen::Vector3d o = Eigen::Vector3d(0.3, -0.2, 0.7) * scale;
        const Eigen::Vector3d u = Eigen::Vector3d(1, 2, 3).normalized() * scale, v = Eigen::Vector3d(-2, 1, 0).normalized() * scale;
        CHECK(Plane<double>::from_points(o, o + u, o + v));                // a right triangle
        CHECK(Plane<double>::from_points(o, o + u, o + 0.5 * v));          // a thin but real one
        CHECK_FALSE(Plane<double>::from_points(o, o + u, o + 2.0 * u));    // collinear
        CHECK_FALSE(Plane<double>::from_points(o, o + u, o + 2.0 * u + 1e-7 * v));  // collinear within 1e-7 of its size
        CHECK_FALSE(Plane<double>::from_points(o, o, o + v));              // coincident
        CHECK_FALSE(Plane<double>::from_points(o, o, o));
    }
    // Kilometre coordinates with a millimetre-sized triangle: float resolution there is ~0.06 mm.
    const Eigen::Vector3d far(1000, 2000, -500);
    CHECK(Plane<double>::from_points(far, far + Eigen::Vector3d(0.01, 0, 0), far + Eigen::Vector3d(0, 0.01, 0)));
    CHECK_FALSE(Plane<double>::from_points(far, far + Eigen::Vector3d(1e-9, 0, 0), far + Eigen::Vector3d(0, 0.01, 0)));
    // Non-finite input never yields a plane.
    const double nan = std::nan("");
    CHECK_FALSE(Plane<double>::from_points(Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)));
}

TEST_CASE("fuzz regression (fuzz_consensus): a plane whose offset is beyond float's range is no plane") {
    // Points near -FLT_MAX on the plane x + y + z = 3 big: the offset -n.p = -sqrt(3) big is
    // about 5.7e38 > FLT_MAX, finite in double but infinite once stored in float (the
    // fuzzer's input had points at -3.27e38).
    const float big = -3.2696e38f, step = 1e37f;
    const Eigen::Vector3f a(big, big, big), b(big + step, big - step, big), c(big + step, big, big - step);
    CHECK_FALSE(Plane<float>::from_points(a, b, c));
    // The same triangle in double is a plane (its offset fits).
    CHECK(Plane<double>::from_points(a.cast<double>(), b.cast<double>(), c.cast<double>()));
    // The least-squares refit refuses it too.
    PointMatrix pts(4, 3);
    pts.row(0) = a.transpose();
    pts.row(1) = b.transpose();
    pts.row(2) = c.transpose();
    pts.row(3) = (b * 0.5f + c * 0.5f).transpose();
    CHECK_FALSE(Plane<float>::fit(view_of(pts), std::vector<Index>{0, 1, 2, 3}));
    // Near FLT_MAX but with an offset that fits (a plane through the origin's axis): still a plane.
    const Eigen::Vector3f d(big, 0.f, 0.f), e(big, 1e37f, 0.f), f(big, 0.f, 1e37f);
    const auto ok = Plane<float>::from_points(d, e, f);
    REQUIRE(ok);
    CHECK(std::isfinite(ok->offset()));
}

TEST_CASE("constructor normalises and rejects a zero normal") {
    const Plane<double> p(Eigen::Vector3d(0, 0, 2), -4);
    CHECK(p.normal().isApprox(Eigen::Vector3d::UnitZ()));
    CHECK(p.offset() == doctest::Approx(-2));
    CHECK(p.signed_distance(Eigen::Vector3d(5, 5, 3)) == doctest::Approx(1));
    CHECK(p.project(Eigen::Vector3d(5, 5, 3)).isApprox(Eigen::Vector3d(5, 5, 2)));
    CHECK_THROWS_AS(Plane<double>(Eigen::Vector3d::Zero(), 1), InvalidArgument);
    CHECK_THROWS_AS(Plane<double>(Eigen::Vector3d(std::nan(""), 0, 1), 1), InvalidArgument);
}

TEST_CASE("batch residuals equal per-point distances, for contiguous and strided views") {
    Random rng(3);
    const auto scene = shapesac::testing::make_random_plane_scene(rng, PlaneSceneSpec{5000, 0.5, 0.01, 1.0, 1.0});
    const Plane<float> plane = scene.truth.cast<float>();
    std::vector<float> r(5000);
    const auto view = view_of(scene.points);
    plane.residuals(view, 0, 5000, r.data());
    // The same points as an array of structs with padding.
    struct P {
        float x, y, z, pad;
    };
    std::vector<P> structs(5000);
    for (int i = 0; i < 5000; ++i) structs[std::size_t(i)] = {scene.points(i, 0), scene.points(i, 1), scene.points(i, 2), 0.f};
    const auto strided = view_of_structs(structs.data(), structs.size(), sizeof(P));
    std::vector<float> rs(100);
    plane.residuals(strided, 4900, 100, rs.data());
    for (int i = 0; i < 5000; ++i) {
        const double exact = scene.truth.distance(scene.points.row(i).transpose().cast<double>());
        REQUIRE(std::abs(double(r[std::size_t(i)]) - exact) < 1e-5);
        if (i >= 4900) REQUIRE(rs[std::size_t(i - 4900)] == r[std::size_t(i)]);
    }
}

TEST_CASE("PCA refit recovers a noisy plane far from the origin") {
    Random rng(11);
    const Plane<double> truth = Plane<double>::through(Eigen::Vector3d(1000, -2000, 300), Eigen::Vector3d(0.2, 0.3, 0.93));
    const auto scene = make_plane_scene(rng, truth, Eigen::Vector3d(1000, -2000, 300), PlaneSceneSpec{4000, 1.0, 0.002, 5.0, 5.0});
    std::vector<Index> all(4000);
    for (Index i = 0; i < 4000; ++i) all[i] = i;
    const auto fit = Plane<double>::fit(view_of(scene.points), all);
    REQUIRE(fit);
    CHECK(fit->plane.angle_to(truth) * 180.0 / M_PI < 0.05);
    // At 2 km from the origin the offset is dominated by the tiny angle error;
    // what matters is where the plane passes at the patch.
    CHECK(fit->plane.distance(Eigen::Vector3d(1000, -2000, 300)) < 0.001);
    CHECK(fit->sigma == doctest::Approx(0.002).epsilon(0.15));
    CHECK_FALSE(Plane<double>::fit(view_of(scene.points), {0, 1}));
}

TEST_CASE("PCA refit refuses a line") {
    PointMatrix line(50, 3);
    for (int i = 0; i < 50; ++i) line.row(i) << float(i) * 0.1f, float(i) * 0.2f, 1.f;
    CHECK_FALSE(Plane<double>::fit_all(view_of(line)));
}

TEST_CASE("the refit's covariance matches the spread of refits over noise draws") {
    // 400 independent noise draws of the same patch; compare the empirical
    // covariance of (n, d) with the mean reported covariance.
    const Plane<double> truth = Plane<double>::through(Eigen::Vector3d(0.5, 0.2, 1.5), Eigen::Vector3d(0.1, -0.7, 0.7));
    const int draws = 400;
    std::vector<Eigen::Vector4d> params;
    Eigen::Matrix4d reported = Eigen::Matrix4d::Zero();
    Random rng(2024);
    std::vector<Index> all(300);
    for (Index i = 0; i < 300; ++i) all[i] = i;
    for (int k = 0; k < draws; ++k) {
        const auto scene = make_plane_scene(rng, truth, Eigen::Vector3d(0.5, 0.2, 1.5), PlaneSceneSpec{300, 1.0, 0.01, 0.5, 0.5});
        auto fit = Plane<double>::fit(view_of(scene.points), all);
        REQUIRE(fit);
        const Plane<double> p = fit->plane.normal().dot(truth.normal()) < 0 ? fit->plane.flipped() : fit->plane;
        params.push_back((Eigen::Vector4d() << p.normal(), p.offset()).finished());
        reported += fit->covariance;
    }
    reported /= draws;
    Eigen::Vector4d mean = Eigen::Vector4d::Zero();
    for (const auto& q : params) mean += q;
    mean /= draws;
    Eigen::Matrix4d empirical = Eigen::Matrix4d::Zero();
    for (const auto& q : params) empirical += (q - mean) * (q - mean).transpose();
    empirical /= draws - 1;
    // Variances agree within 25 % (the sampling error of a variance from 400 draws is ~7 %).
    for (int i = 0; i < 4; ++i) {
        CAPTURE(i);
        CHECK(reported(i, i) == doctest::Approx(empirical(i, i)).epsilon(0.25));
    }
    // And the covariance is not trivially zero or huge.
    CHECK(reported(3, 3) > 1e-8);
    CHECK(reported(3, 3) < 1e-3);
}

TEST_CASE("property: the plane moves with a rigid motion") {
    SHAPESAC_PROPERTY("transformed plane contains transformed points", [](std::uint64_t seed) {
        Random rng(seed);
        const auto motion = shapesac::testing::random_rigid_motion(rng, 50.0);
        const Eigen::Vector3d a(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
        const Eigen::Vector3d b = a + shapesac::testing::random_unit_vector(rng);
        const Eigen::Vector3d c = a + shapesac::testing::random_unit_vector(rng);
        const auto p = Plane<double>::from_points(a, b, c);
        RC_PRE(p.has_value());
        const Plane<double> moved = p->transformed(motion);
        RC_ASSERT(moved.distance(motion * a) < 1e-9);
        RC_ASSERT(moved.distance(motion * b) < 1e-9);
        RC_ASSERT(moved.distance(motion * c) < 1e-9);
        RC_ASSERT(std::abs(moved.normal().norm() - 1.0) < 1e-12);
    });
}

TEST_CASE("angles and offsets ignore orientation") {
    const Plane<double> p(Eigen::Vector3d::UnitZ(), -1), q(-Eigen::Vector3d::UnitZ(), 1);
    CHECK(p.angle_to(q) < 1e-12);
    CHECK(p.offset_difference(q) < 1e-12);
    CHECK(p.angle_to_axis(Eigen::Vector3d::UnitX()) == doctest::Approx(M_PI / 2));
    CHECK(p.oriented_toward(Eigen::Vector3d(0, 0, -1)).normal().z() < 0);
    const Plane<double> tilted(Eigen::Vector3d(0, std::sin(0.1), std::cos(0.1)), 0);
    CHECK(p.angle_to(tilted) == doctest::Approx(0.1));
}

TEST_CASE("the streamed refit (block moments in the hypothesis frame) equals the PCA refit of the same inliers") {
    Random rng(23);
    // Far from the origin, tilted, with outliers: the case that punishes float sums.
    const Eigen::Vector3d centre(1000, -2000, 300);
    const Plane<double> truth = Plane<double>::through(centre, Eigen::Vector3d(0.2, 0.3, 0.93));
    const auto scene = make_plane_scene(rng, truth, centre, PlaneSceneSpec{20000, 0.6, 0.004, 2.0, 2.0});
    const auto view = view_of(scene.points);
    // A hypothesis tilted away from the truth: the frame is the hypothesis's, not the answer's.
    const Plane<float> hypothesis =
        Plane<double>::through(centre + Eigen::Vector3d(0, 0, 0.003), Eigen::Vector3d(0.2, 0.302, 0.93)).cast<float>();
    const float t = 0.012f;
    std::vector<float> r(std::size_t(view.size()));
    hypothesis.residuals(view, 0, view.size(), r.data());
    std::vector<Index> inliers;
    for (Index i = 0; i < view.size(); ++i)
        if (r[i] < t) inliers.push_back(i);
    REQUIRE(inliers.size() > 5000);
    const auto reference = Plane<float>::refit(view, inliers, hypothesis);
    REQUIRE(reference);

    // Uneven blocks merged in order, and the whole cloud as one block: the same plane.
    for (const Index block : {Index(2048), Index(777), view.size()}) {
        CAPTURE(block);
        Plane<float>::InlierMoments total;
        for (Index b = 0; b < view.size(); b += block) total.merge(hypothesis.inlier_moments(view, b, std::min(block, view.size() - b), t));
        CHECK(total.count == inliers.size());
        const auto streamed = Plane<float>::refit_from_moments(total, hypothesis);
        REQUIRE(streamed);
        CHECK(double(streamed->angle_to(*reference)) < 1e-5);  // radians
        // The offset (about 2.2 km here) is stored in float: within two of its ulps.
        CHECK(std::abs(double(streamed->offset()) - double(reference->offset())) <= 2.0 * 2.5e-4);
        CHECK(streamed->normal().dot(hypothesis.normal()) > 0.f);  // oriented like the hypothesis
        CHECK(double(streamed->angle_to(truth.cast<float>())) * 180.0 / M_PI < 0.1);
    }
    // The whole Fit from the moments: the covariance and rms of fit() over the list.
    const auto listed = Plane<float>::fit(view, inliers);
    const auto streamed = Plane<float>::fit_from_moments(hypothesis.inlier_moments(view, 0, view.size(), t), hypothesis);
    REQUIRE(listed);
    REQUIRE(streamed);
    CHECK(streamed->points == listed->points);
    CHECK(streamed->rms == doctest::Approx(listed->rms).epsilon(1e-4));
    // The plane's sign may differ (fit() does not orient): compare the normal block and Var(d).
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            CAPTURE(a);
            CAPTURE(b);
            CHECK(streamed->covariance(a, b) == doctest::Approx(listed->covariance(a, b)).epsilon(1e-3).scale(listed->covariance.norm()));
        }
    CHECK(streamed->covariance(3, 3) == doctest::Approx(listed->covariance(3, 3)).epsilon(1e-3));
    CHECK(listed->covariance(3, 3) > 0.0);
    // Nothing inside, or a line: no plane.
    CHECK_FALSE(Plane<float>::fit_from_moments(Plane<float>::InlierMoments{}, hypothesis));
    Plane<float>::InlierMoments none;
    CHECK_FALSE(Plane<float>::refit_from_moments(none, hypothesis));
    PointMatrix line(50, 3);
    for (int i = 0; i < 50; ++i) line.row(i) << float(i) * 0.1f, float(i) * 0.2f, 1.f;
    const Plane<float> through_line = Plane<float>::through(Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, 1));
    CHECK_FALSE(Plane<float>::refit_from_moments(through_line.inlier_moments(view_of(line), 0, 50, 0.01f), through_line));
}
