// Paper 001: PSO seeds (Eqs. 5-8) and the temporal integration of W (Eq. 9).
#include "support/rapidcheck_doctest.hpp"

#include <shapesac/region/pso_seeds.hpp>
#include <shapesac/region/temporal_integration.hpp>

#include <doctest/doctest.h>

#include <cmath>

using namespace shapesac;
using namespace shapesac::region;

TEST_CASE("PSO fitness is Eq. 6") {
    const double sigma = 5.0, peak = 1.0 / (2.0 * 3.14159265358979323846 * sigma * sigma);
    const PsoFitness f({{40.0, 30.0}, {100.0, 80.0}}, sigma);
    CHECK(f(40.0, 30.0) == doctest::Approx(peak));
    CHECK(f(45.0, 30.0) == doctest::Approx(peak * std::exp(-0.5)));        // one sigma in w
    CHECK(f(100.0, 87.0) == doctest::Approx(peak * std::exp(-49.0 / 50.0)));  // nearer plane 1 than 0
    // With a label image the particle scores the plane it stands on ("f_k in Pi_k").
    std::vector<std::int32_t> labels(200 * 100, -1);
    for (int h = 0; h < 100; ++h)
        for (int w = 0; w < 60; ++w) labels[std::size_t(h) * 200 + std::size_t(w)] = 1;  // plane 1 on the left
    const PsoFitness on_labels({{40.0, 30.0}, {100.0, 80.0}}, sigma, &labels, 200, 100);
    CHECK(on_labels(40.0, 30.0) == doctest::Approx(f.plane_fitness(1, 40.0, 30.0)));
    CHECK(on_labels(100.0, 80.0) == 0.0);  // no plane there
    CHECK(on_labels(-5.0, 10.0) == 0.0);   // outside the image
    CHECK(PsoFitness()(3.0, 4.0) == 0.0);  // no planes yet
}

TEST_CASE("PSO is deterministic and seeded") {
    PsoOptions o;
    const PsoFitness f({{30.0, 20.0}, {120.0, 90.0}, {60.0, 100.0}}, 10.0);
    PsoSeeds a(176, 144, o, 42), b(176, 144, o, 42), c(176, 144, o, 43);
    for (int k = 0; k < 5; ++k) {
        a.update(f);
        b.update(f);
        c.update(f);
    }
    REQUIRE(a.particles().size() == 200);
    bool differs = false;
    for (std::size_t m = 0; m < a.particles().size(); ++m) {
        CHECK(a.particles()[m].w == b.particles()[m].w);
        CHECK(a.particles()[m].h == b.particles()[m].h);
        differs = differs || a.particles()[m].w != c.particles()[m].w;
    }
    CHECK(differs);
    CHECK(a.seed_pixels() == b.seed_pixels());
    // Every particle stays inside the image.
    for (const auto& p : a.particles()) {
        CHECK(p.w >= 0.0);
        CHECK(p.w <= 175.0);
        CHECK(p.h >= 0.0);
        CHECK(p.h <= 143.0);
    }
    // Groups: 20 local bests of 10 consecutive particles.
    CHECK(a.group_of(0) == 0);
    CHECK(a.group_of(9) == 0);
    CHECK(a.group_of(10) == 1);
    CHECK(a.group_of(199) == 19);
    // More than epsilon = 2 planes: the worst 10 % are mutated each cycle.
    CHECK(a.mutations() == 5 * 20);
    PsoSeeds d(176, 144, o, 42);
    d.update(PsoFitness({{30.0, 20.0}}, 10.0));
    CHECK(d.mutations() == 0);
}

TEST_CASE("PSO converges toward the previous gravity positions") {
    SHAPESAC_PROPERTY("mean fitness rises and the swarm gathers at the gravity position", [](std::uint64_t seed) {
        const double w = double(*rc::gen::inRange(10, 166)), h = double(*rc::gen::inRange(10, 134));
        const PsoFitness f({{w, h}}, 15.0);
        PsoSeeds swarm(176, 144, PsoOptions{}, seed);
        const double before = swarm.mean_fitness(f);
        double previous_best = 0.0;
        for (int k = 0; k < 40; ++k) {
            swarm.update(f);
            // The best personal best never gets worse on a fixed landscape.
            double best = 0.0;
            for (const auto& p : swarm.particles()) best = std::max(best, p.best_fitness);
            RC_ASSERT(best >= previous_best);
            previous_best = best;
        }
        const double after = swarm.mean_fitness(f);
        RC_ASSERT(after > 2.0 * before);
        std::size_t near = 0;
        for (const auto& p : swarm.particles()) near += std::hypot(p.w - w, p.h - h) < 15.0;
        RC_ASSERT(near >= swarm.particles().size() / 2);
        // The seed order starts at the fittest particle.
        const auto first = swarm.seed_pixels().front();
        RC_ASSERT(std::hypot(first.second - w, first.first - h) < 15.0);
    });
}

TEST_CASE("PSO: hostile options") {
    PsoOptions o;
    o.particles = 0;
    CHECK_THROWS_WITH_AS(PsoSeeds(176, 144, o), doctest::Contains("particles"), InvalidArgument);
    o = PsoOptions{};
    o.local_bests = 300;
    CHECK_THROWS_WITH_AS(PsoSeeds(176, 144, o), doctest::Contains("local_bests"), InvalidArgument);
    o = PsoOptions{};
    o.sigma_px = 0.0;
    CHECK_THROWS_WITH_AS(PsoSeeds(176, 144, o), doctest::Contains("sigma_px"), InvalidArgument);
    o = PsoOptions{};
    o.mutation_share = 1.5;
    CHECK_THROWS_WITH_AS(PsoSeeds(176, 144, o), doctest::Contains("mutation_share"), InvalidArgument);
    CHECK_THROWS_AS(PsoSeeds(0, 144), InvalidArgument);
    CHECK_THROWS_AS(PsoFitness({}, -1.0), InvalidArgument);
    std::vector<std::int32_t> small(10, 0);
    CHECK_THROWS_AS(PsoFitness({}, 1.0, &small, 176, 144), InvalidArgument);
}

TEST_CASE("Eq. 9: the four cases by hand") {
    TemporalOptions o;  // gamma 0.9, k 0.1, r 0.2, threshold 0.3
    CHECK(accuracy_update(AccuracyCase::NewPlane, 0.9, o) == doctest::Approx(0.5));
    CHECK(accuracy_update(AccuracyCase::SamePlane, 0.5, o) == doctest::Approx(0.55));
    CHECK(accuracy_update(AccuracyCase::DifferentPlane, 0.55, o) == doctest::Approx(0.295));
    CHECK(accuracy_update(AccuracyCase::NoPlane, 0.5, o) == doctest::Approx(0.45));

    // Three pixels through a sequence of frames (track ids per pixel).
    TemporalIntegration t(3, 1, o);
    const auto step = [&](std::int32_t a, std::int32_t b, std::int32_t c) { return t.update({a, b, c}); };
    auto s = step(0, 0, -1);  // pixels 0, 1: new plane 0
    CHECK(s.new_plane == 2);
    CHECK(t.accuracy()[0] == doctest::Approx(0.5));
    CHECK(t.accuracy()[2] == 0.0);
    CHECK(t.steady()[2] == -1);
    s = step(0, 0, -1);  // same plane
    CHECK(s.same_plane == 2);
    CHECK(t.accuracy()[0] == doctest::Approx(0.55));
    s = step(1, 0, -1);  // pixel 0: a different plane, W = 0.295 < 0.3: switched, W = 0.5
    CHECK(s.different_plane == 1);
    CHECK(s.switched == 1);
    CHECK(t.steady()[0] == 1);
    CHECK(t.accuracy()[0] == doctest::Approx(0.5));
    CHECK(t.accuracy()[1] == doctest::Approx(0.595));
    s = step(-1, 1, -1);  // pixel 0: no plane (0.45); pixel 1: different (0.9 * 0.595 - 0.2 = 0.3355, kept)
    CHECK(s.no_plane == 1);
    CHECK(s.different_plane == 1);
    CHECK(s.switched == 0);
    CHECK(t.accuracy()[0] == doctest::Approx(0.45));
    CHECK(t.accuracy()[1] == doctest::Approx(0.3355));
    CHECK(t.steady()[1] == 0);
    // Pixel 0 decays 0.405, 0.3645, 0.32805, 0.295245 -> eliminated on the fourth frame.
    for (int k = 0; k < 3; ++k) {
        s = step(-1, 0, -1);
        CHECK(s.eliminated == 0);
    }
    CHECK(t.accuracy()[0] == doctest::Approx(0.32805));
    s = step(-1, 0, -1);
    CHECK(s.eliminated == 1);
    CHECK(t.steady()[0] == -1);
    CHECK(t.accuracy()[0] == 0.0);
    CHECK_THROWS_AS(t.update({0, 0}), InvalidArgument);
}

TEST_CASE("Eq. 9: plane identity across frames") {
    TemporalIntegration t(2, 2);
    const Eigen::Vector3f floor(0.f, 0.766f, 0.643f), wall(1.f, 0.f, 0.f);
    const auto first = t.match({floor, wall}, {0.8f, 1.5f});
    CHECK(first == std::vector<std::int32_t>{0, 1});
    // The same planes, slightly moved, the wall with its normal flipped: same ids.
    const auto second = t.match({-wall, floor + Eigen::Vector3f(0.f, 0.01f, 0.f)}, {-1.51f, 0.81f});
    CHECK(second == std::vector<std::int32_t>{1, 0});
    // A plane 20 cm away is another one.
    const auto third = t.match({floor}, {1.0f});
    CHECK(third == std::vector<std::int32_t>{2});
    TemporalOptions bad;
    bad.gamma = 0.0;
    CHECK_THROWS_WITH_AS(TemporalIntegration(2, 2, bad), doctest::Contains("gamma"), InvalidArgument);
    bad = TemporalOptions{};
    bad.threshold = 0.6;  // above the initial 0.5: every new plane would be dropped at once
    CHECK_THROWS_WITH_AS(TemporalIntegration(2, 2, bad), doctest::Contains("initial"), InvalidArgument);
    CHECK_THROWS_AS(TemporalIntegration(0, 2), InvalidArgument);
}
