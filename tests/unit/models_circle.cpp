// Circle2<T>: the 3-point solver and its degeneracy at every scale, the
// algebraic (Kasa) and geometric fits, the geometric fit's covariance against
// the spread over noise draws, and the circle as an engine model (all five
// estimators) with a radius constraint.
#include <doctest/doctest.h>
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/radius_range.hpp>
#include <shapesac/models/circle2.hpp>
#include <shapesac/testing/generators.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace shapesac;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Points on an arc [a0, a0 + arc] of the circle with radial noise.
Points2d arc_points(Random& rng, const Eigen::Vector2d& c, double r, double a0, double arc, double sigma, int n) {
    Points2d p(n, 2);
    for (int i = 0; i < n; ++i) {
        const double th = a0 + arc * rng.uniform01();
        const double rr = r + rng.normal(0.0, sigma);
        p.row(i) << c.x() + rr * std::cos(th), c.y() + rr * std::sin(th);
    }
    return p;
}

/// A circle in x, y (random heights in z) plus uniform outliers, as a 3-D cloud.
struct CircleScene {
    PointMatrix points;
    std::vector<bool> is_inlier;
};
CircleScene circle_scene(Random& rng, const Eigen::Vector2d& c, double r, double sigma, int n, double share, double arc = 2 * kPi) {
    CircleScene s;
    s.points.resize(n, 3);
    s.is_inlier.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
        const bool in = rng.uniform01() < share;
        s.is_inlier[std::size_t(i)] = in;
        if (in) {
            const double th = arc * rng.uniform01(), rr = r + rng.normal(0.0, sigma);
            s.points.row(i) << float(c.x() + rr * std::cos(th)), float(c.y() + rr * std::sin(th)), float(rng.uniform(0, 0.1));
        } else {
            s.points.row(i) << float(c.x() + rng.uniform(-2, 2) * r), float(c.y() + rng.uniform(-2, 2) * r), float(rng.uniform(0, 0.1));
        }
    }
    return s;
}

}  // namespace

TEST_CASE("circle through three points passes through them") {
    const Eigen::Vector2d a(1, 0), b(0, 1), c(-1, 0);
    const auto k = Circle2<double>::from_points(a, b, c);
    REQUIRE(k);
    CHECK(k->center().norm() < 1e-12);
    CHECK(k->radius() == doctest::Approx(1.0));
    Random rng(5);
    for (int t = 0; t < 100; ++t) {
        const Eigen::Vector2d ctr(rng.uniform(-10, 10), rng.uniform(-10, 10));
        const double r = rng.uniform(0.01, 5);
        std::array<Eigen::Vector2d, 3> p;
        for (auto& q : p) {
            const double th = rng.uniform(0, 2 * kPi);
            q = ctr + r * Eigen::Vector2d(std::cos(th), std::sin(th));
        }
        const auto fit = Circle2<double>::from_points(p[0], p[1], p[2]);
        if (!fit) continue;  // a near-collinear draw
        for (const auto& q : p) CHECK(fit->distance(q) < 1e-9 * (1 + r));
    }
}

TEST_CASE("circle: degenerate samples are rejected at every scale") {
    for (const double scale : {1e-3, 1.0, 1e3}) {
        CAPTURE(scale);
        const Eigen::Vector2d o = Eigen::Vector2d(0.3, -0.2) * scale, u = Eigen::Vector2d(1, 2).normalized() * scale,
                              v = Eigen::Vector2d(-2, 1).normalized() * scale;
        CHECK(Circle2<double>::from_points(o, o + u, o + v));
        CHECK_FALSE(Circle2<double>::from_points(o, o + u, o + 2.0 * u));               // collinear
        CHECK_FALSE(Circle2<double>::from_points(o, o + u, o + 2.0 * u + 1e-6 * v));    // collinear within 1e-6
        CHECK_FALSE(Circle2<double>::from_points(o, o, o + v));                         // coincident
    }
    const double nan = std::nan("");
    CHECK_FALSE(Circle2<double>::from_points(Eigen::Vector2d(nan, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)));
    CHECK_THROWS_AS(Circle2<double>(Eigen::Vector2d(0, 0), 0.0), InvalidArgument);
    CHECK_THROWS_AS(Circle2<double>(Eigen::Vector2d(0, 0), -1.0), InvalidArgument);
    CHECK_THROWS_AS(Circle2<double>(Eigen::Vector2d(nan, 0), 1.0), InvalidArgument);
    // Fits refuse too few, collinear or non-finite points.
    Points2d two(2, 2);
    two << 0, 0, 1, 1;
    CHECK_FALSE(Circle2<double>::fit_algebraic(two));
    Points2d line(5, 2);
    for (int i = 0; i < 5; ++i) line.row(i) << i, 2 * i;
    CHECK_FALSE(Circle2<double>::fit_algebraic(line));
    line(2, 0) = nan;
    CHECK_FALSE(Circle2<double>::fit(line));
}

TEST_CASE("algebraic and geometric fits recover a noisy circle; the geometric fit is unbiased on a short arc") {
    Random rng(11);
    const Eigen::Vector2d c(0.4, -0.3);
    const double r = 0.05, sigma = 0.002;
    // Full circle: both fits are accurate.
    const Points2d full = arc_points(rng, c, r, 0, 2 * kPi, sigma, 500);
    const auto alg = Circle2<double>::fit_algebraic(full);
    const auto geo = Circle2<double>::fit(full);
    REQUIRE(alg);
    REQUIRE(geo);
    CHECK(std::abs(alg->circle.radius() - r) < 0.5e-3);
    CHECK(std::abs(geo->circle.radius() - r) < 0.5e-3);
    CHECK((geo->circle.center() - c).norm() < 0.5e-3);
    CHECK(geo->sigma == doctest::Approx(sigma).epsilon(0.15));
    // A 90-degree arc over many draws: Kasa's radius is biased low, the geometric one is not.
    double sum_alg = 0, sum_geo = 0;
    const int trials = 200;
    for (int t = 0; t < trials; ++t) {
        const Points2d arc = arc_points(rng, c, r, rng.uniform(0, 2 * kPi), kPi / 2, sigma, 200);
        const auto a = Circle2<double>::fit_algebraic(arc);
        const auto g = Circle2<double>::fit(arc);
        REQUIRE(a);
        REQUIRE(g);
        sum_alg += a->circle.radius() - r;
        sum_geo += g->circle.radius() - r;
    }
    const double bias_alg = sum_alg / trials, bias_geo = sum_geo / trials;
    MESSAGE("mean radius error on a 90 degree arc: algebraic " << bias_alg * 1e3 << " mm, geometric " << bias_geo * 1e3 << " mm");
    CHECK(std::abs(bias_geo) < 0.1 * sigma);
    CHECK(bias_alg < -0.1 * sigma);
}

TEST_CASE("geometric circle fit: covariance matches the spread over noise draws") {
    Random rng(12);
    const Eigen::Vector2d c(1.0, 2.0);
    const double r = 0.08, sigma = 0.003;
    const int trials = 300;
    std::vector<double> rs, cxs;
    Eigen::Matrix3d mean_cov = Eigen::Matrix3d::Zero();
    for (int t = 0; t < trials; ++t) {
        const Points2d p = arc_points(rng, c, r, 0.3, kPi, sigma, 150);
        const auto f = Circle2<double>::fit(p);
        REQUIRE(f);
        rs.push_back(f->circle.radius());
        cxs.push_back(f->circle.center().x());
        mean_cov += f->covariance / trials;
    }
    const auto stddev = [](const std::vector<double>& x) {
        double m = 0, s = 0;
        for (double v : x) m += v;
        m /= double(x.size());
        for (double v : x) s += (v - m) * (v - m);
        return std::sqrt(s / double(x.size() - 1));
    };
    const double ratio_r = stddev(rs) / std::sqrt(mean_cov(2, 2)), ratio_x = stddev(cxs) / std::sqrt(mean_cov(0, 0));
    MESSAGE("empirical / predicted stddev: radius " << ratio_r << ", centre x " << ratio_x);
    CHECK(ratio_r > 0.8);
    CHECK(ratio_r < 1.25);
    CHECK(ratio_x > 0.8);
    CHECK(ratio_x < 1.25);
}

TEST_CASE("circle with every estimator: recovery under noise and outliers, radius constraint after refit") {
    Random rng(21);
    const Eigen::Vector2d c(0.2, 0.1);
    const double r = 0.045, sigma = 0.001;
    const auto scene = circle_scene(rng, c, r, sigma, 3000, 0.6);
    std::vector<float> quality(scene.points.rows());
    for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = float(scene.is_inlier[i] ? rng.uniform(0.3, 1.0) : rng.uniform(0.0, 0.7));
    const auto view = view_of(scene.points);
    ConsensusOptions opt(0.004);
    for (const Estimator e : all_estimators()) {
        const std::string name = to_string(e);
        CAPTURE(name);
        EstimatorInputs in;
        in.quality = &quality;
        const auto res = fit_with<Circle2<float>>(e, view, opt, 7, RadiusRange(0.02, 0.1), in);
        REQUIRE(res.found());
        CHECK(std::abs(res.model->radius() - r) < 1e-3);
        CHECK((res.model->center().cast<double>() - c).norm() < 1e-3);
        // Recall: almost every true inlier is found (the band also holds the
        // outliers that happen to lie within it, so precision is not 100 %).
        std::size_t true_pos = 0, inliers = 0;
        for (const Index i : res.inliers) true_pos += scene.is_inlier[i];
        for (const bool b : scene.is_inlier) inliers += b;
        CHECK(double(true_pos) > 0.9 * double(inliers));
    }
    // The true radius lies outside [0.02, 0.044]: the refit would leave the range,
    // so the engine keeps a hypothesis inside it.
    const auto res = Ransac<Circle2<float>>(opt).fit(view, 3, RadiusRange(0.02, 0.044));
    REQUIRE(res.found());
    CHECK(res.model->radius() <= 0.044f);
    CHECK(res.model->radius() >= 0.02f);
    CHECK_THROWS_AS(RadiusRange(0.05, 0.01), InvalidArgument);
    CHECK_THROWS_AS(RadiusRange(-0.01, 0.01), InvalidArgument);
}

TEST_CASE("property: RANSAC recovers random circles from partial arcs with outliers") {
    SHAPESAC_PROPERTY("circle recovered", [] {
        const auto s = *shapesac::testing::gen::seed();
        Random rng(s);
        const Eigen::Vector2d c(rng.uniform(-2, 2), rng.uniform(-2, 2));
        const double r = rng.uniform(0.02, 0.5), sigma = rng.uniform(0.0, 0.01) * r;
        const double arc = rng.uniform(kPi, 2 * kPi);
        const auto scene = circle_scene(rng, c, r, sigma, 1500, rng.uniform(0.4, 0.9), arc);
        const auto res = Msac<Circle2<float>>(ConsensusOptions(3 * sigma + 0.002 * r)).fit(view_of(scene.points), s);
        RC_ASSERT(res.found());
        RC_ASSERT(std::abs(double(res.model->radius()) - r) < 0.03 * r);
        RC_ASSERT((res.model->center().cast<double>() - c).norm() < 0.03 * r);
    });
}
