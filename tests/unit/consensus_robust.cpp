// MAGSAC++ scoring and sigma-consensus++, SPRT verification, NAPSAC and
// P-NAPSAC as policies of the one engine: the loss and its exponential
// integral against reference values, each new policy recovering planes,
// cylinders and cuboids from the generators with known truth, the noise
// estimate, determinism across thread counts, SPRT's false-rejection rate
// against Wald's bound (and its power, so the check can fail), the runtime
// facade's names and its equality with fit_with under default policies.
#include <support/rapidcheck_doctest.hpp>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/testing/generators.hpp>
#include <shapesac/testing/shape_generators.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <utility>
#include <type_traits>
#include <vector>

using namespace shapesac;

namespace {

using CylinderM = Cylinder<float, NormalAngleWithinDeg<20>>;

double line_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))); }

bool plane_ok(const Plane<float>& est, const testing::PlaneScene& s, double angle, double offset) {
    const Plane<double> e = Plane<double>::through(est.project(s.center.cast<float>()).cast<double>(), est.normal().cast<double>());
    return line_angle(e.normal(), s.truth.normal()) < angle && std::abs(s.truth.signed_distance(e.project(s.center))) < offset;
}

bool cylinder_ok(const CylinderM& est, const testing::CylinderScene& s) {
    const Cylinder<double> e = est.template cast<double, IgnoreNormals>();
    const Eigen::Vector3d centre = s.truth.point() + 0.5 * (s.truth.extent_min() + s.truth.extent_max()) * s.truth.axis();
    return line_angle(e.axis(), s.truth.axis()) < 0.03 && e.distance_to_axis(centre) < 3e-3 && std::abs(e.radius() - s.truth.radius()) < 3e-3;
}

bool box_ok(const Cuboid<float>& est, const testing::BoxScene& s) {
    double angle = 0;
    const Eigen::Matrix3d re = est.rotation().cast<double>(), rt = s.truth.rotation();
    for (int k = 0; k < 3; ++k) angle = std::max(angle, std::acos(std::min(1.0, (re.transpose() * rt.col(k)).cwiseAbs().maxCoeff())));
    return angle < 0.03 && (est.center().cast<double>() - s.truth.center()).norm() < 0.01;
}

testing::PlaneScene plane_scene(std::uint64_t seed, std::size_t points, double share, double sigma) {
    Random rng(seed);
    testing::PlaneSceneSpec spec;
    spec.points = points;
    spec.inlier_share = share;
    spec.noise_sigma = sigma;
    return testing::make_random_plane_scene(rng, spec);
}

testing::CylinderScene cylinder_scene(std::uint64_t seed) {
    Random rng(seed);
    testing::CylinderSceneSpec spec;
    spec.points = 2000;
    spec.inlier_share = rng.uniform(0.5, 0.8);
    spec.noise_sigma = rng.uniform(0.0, 0.002);
    spec.visible_arc = rng.uniform(3.14159265358979323846, 2 * 3.14159265358979323846);
    return testing::make_random_cylinder_scene(rng, spec);
}

testing::BoxScene box_scene(std::uint64_t seed) {
    Random rng(seed);
    testing::BoxSceneSpec spec;
    spec.points = 2000;
    spec.faces = 3;
    spec.inlier_share = rng.uniform(0.6, 0.9);
    spec.noise_sigma = rng.uniform(0.0, 0.002);
    return testing::make_random_box_scene(rng, spec);
}

/// Share of `runs` seeds for which f(seed) holds.
template <class F>
double success_rate(std::uint64_t first, int runs, F&& f) {
    int ok = 0;
    for (int i = 0; i < runs; ++i) ok += f(first + std::uint64_t(i)) ? 1 : 0;
    return double(ok) / double(runs);
}

/// Every new policy in its slot, with the other slots at their usual choice.
template <class M>
using MagsacE = Magsac<M>;
template <class M>
using SprtE = SampleConsensus<M, UniformSampler, TruncatedQuadratic, AdaptiveStopping, LeastSquares, SprtVerification>;
template <class M>
using NapsacE = Napsac<M>;
template <class M>
using PnapsacE = ProgressiveNapsac<M>;

/// NAPSAC's neighbourhood must hold a whole minimal sample's structure: a
/// cuboid's six points span three faces, so its cells are a quarter of this
/// scene (the box's size) instead of the default sixteenth.
template <class E>
E configured(const ConsensusOptions& o) {
    E e(o);
    if constexpr (std::is_same_v<E, Napsac<Cuboid<float>>>) e.sampler().divisions = 4;
    return e;
}

template <template <class> class E>
void recovers_every_model(const std::string& name) {
    CAPTURE(name);
    const double planes = success_rate(100, 12, [](std::uint64_t seed) {
        const auto s = plane_scene(seed, 3000, 0.4, 0.004);
        const auto r = E<Plane<float>>(ConsensusOptions(0.015)).fit(view_of(s.points), seed);
        return r.found() && plane_ok(*r.model, s, 0.02, 0.005);
    });
    const double cylinders = success_rate(200, 8, [](std::uint64_t seed) {
        const auto s = cylinder_scene(seed);
        const auto r = E<CylinderM>(ConsensusOptions(0.006)).fit(view_of(s.points, s.normals), seed);
        return r.found() && cylinder_ok(*r.model, s);
    });
    const double boxes = success_rate(300, 8, [](std::uint64_t seed) {
        const auto s = box_scene(seed);
        const auto r = configured<E<Cuboid<float>>>(ConsensusOptions(0.006)).fit(view_of(s.points), seed);
        return r.found() && box_ok(*r.model, s);
    });
    MESSAGE(name << ": planes " << planes * 100 << " %, cylinders " << cylinders * 100 << " %, boxes " << boxes * 100 << " %");
    CHECK(planes >= 0.9);
    CHECK(cylinders >= 0.85);
    CHECK(boxes >= 0.85);
}

}  // namespace

TEST_CASE("MAGSAC++ loss: the exponential integral, rho(0) = 0, monotone, 1 at the band, weights vanish there") {
    CHECK(detail::exponential_integral_e1(0.1) == doctest::Approx(1.8229239584).epsilon(1e-9));
    CHECK(detail::exponential_integral_e1(1.0) == doctest::Approx(0.2193839344).epsilon(1e-9));
    CHECK(detail::exponential_integral_e1(3.0) == doctest::Approx(0.0130483810).epsilon(1e-8));
    CHECK(detail::exponential_integral_e1(10.0) == doctest::Approx(4.156968929e-6).epsilon(1e-8));
    using C = detail::MagsacConstants;
    CHECK(C::normalised_loss(0.0) == 0.0);
    CHECK(C::normalised_loss(C::x_k()) == doctest::Approx(1.0));
    CHECK(C::normalised_loss(2 * C::x_k()) == 1.0);
    double last = -1.0;
    for (int i = 0; i <= 200; ++i) {
        const double x = C::x_k() * i / 200.0, l = C::normalised_loss(x);
        CHECK(l >= last);
        last = l;
    }
    CHECK(C::weight(C::x_k()) == 0.0);
    CHECK(C::weight(0.01) > C::weight(1.0));
    // The scorer's table against the closed form.
    MagsacScore s;
    s.prepare(ScoringContext{10, 3, 0.01, 0.0});
    CHECK(s.band() == doctest::Approx(0.025758).epsilon(1e-4));
    std::vector<float> r{0.f, 0.003f, 0.01f, 0.02f, 0.0257f, 0.5f};
    MagsacScore::Accumulator acc;
    s.accumulate(acc, r.data(), r.size(), 0, Score{});
    double expect = 0;
    for (const float x : r) expect += C::normalised_loss(double(x) * double(x) / (2 * 0.01 * 0.01));
    CHECK(acc.cost == doctest::Approx(expect).epsilon(1e-5));
    CHECK(acc.inliers == 5);
}

TEST_CASE("MAGSAC++, SPRT, NAPSAC and P-NAPSAC each recover planes, cylinders and cuboids") {
    recovers_every_model<MagsacE>("magsac");
    recovers_every_model<SprtE>("sprt");
    recovers_every_model<NapsacE>("napsac");
    recovers_every_model<PnapsacE>("pnapsac");
}

TEST_CASE("MAGSAC++ with a loose threshold: the plane, and sigma within 25 % of the true noise") {
    for (const double sigma : {0.002, 0.005, 0.01}) {
        CAPTURE(sigma);
        const auto s = plane_scene(7, 5000, 0.3, sigma);
        // The threshold is only an upper bound on sigma: 4 cm for noise of 2 to 10 mm.
        const auto r = Magsac<Plane<float>>(ConsensusOptions(0.04)).fit(view_of(s.points), 3);
        REQUIRE(r.found());
        CHECK(plane_ok(*r.model, s, 0.01, 0.004));
        REQUIRE(r.sigma);
        CHECK(*r.sigma == doctest::Approx(sigma).epsilon(0.25));
        // The final inliers lie within k sigma_hat: most true inliers, few outliers.
        std::size_t true_in = 0;
        for (const Index i : r.inliers) true_in += s.is_inlier[i] ? 1 : 0;
        CHECK(double(true_in) > 0.9 * double(s.inlier_count));
        CHECK(double(r.inliers.size() - true_in) < 0.5 * double(true_in));
    }
    // Other estimators report no sigma.
    const auto s = plane_scene(8, 2000, 0.5, 0.003);
    CHECK_FALSE(Msac<Plane<float>>(ConsensusOptions(0.01)).fit(view_of(s.points), 1).sigma);
}

/// The robust-estimation benchmark's noise scene (bench_robust.cpp): a 1 m
/// patch, 10,000 points, uniform outliers in the 2 m cube around it.
testing::PlaneScene noise_scene(std::uint64_t seed, double share, double sigma) {
    Random rng(seed);
    testing::PlaneSceneSpec spec;
    spec.points = 10000;
    spec.inlier_share = share;
    spec.noise_sigma = sigma;
    spec.extent = 0.5;
    spec.outlier_extent = 1.0;
    return testing::make_random_plane_scene(rng, spec);
}

TEST_CASE("MAGSAC++ under its default 5 cm bound: accurate at 1 mm of noise, the plane at 20 and 50 mm") {
    const auto angle_deg = [](const Plane<float>& p, const testing::PlaneScene& s) {
        return line_angle(p.normal().cast<double>(), s.truth.normal()) * 180.0 / 3.14159265358979323846;
    };
    // 1 mm, 90 % outliers: the EM refit works at the estimated noise, so the
    // loose bound costs no accuracy; without it (em_steps = 0) the same fits
    // are several times worse (measured: median 0.008 against 0.08 degrees).
    double with_em = 0.0, without_em = 0.0;
    for (std::uint64_t seed = 500; seed < 506; ++seed) {
        CAPTURE(seed);
        const auto s = noise_scene(seed, 0.1, 0.001);
        Magsac<Plane<float>> m{ConsensusOptions(MagsacScore::kDefaultMaxSigma)};
        const auto r = m.fit(view_of(s.points), seed);
        REQUIRE(r.found());
        REQUIRE(r.sigma);
        CHECK(*r.sigma == doctest::Approx(0.001).epsilon(0.15));
        CHECK(angle_deg(*r.model, s) < 0.05);
        with_em += angle_deg(*r.model, s);
        m.refiner().em_steps = 0;
        const auto q = m.fit(view_of(s.points), seed);
        REQUIRE(q.found());
        without_em += angle_deg(*q.model, s);
    }
    CHECK(without_em > 3.0 * with_em);
    // 20 mm with 90 % outliers and 50 mm with 50 %: within 1 degree and 1 cm.
    for (const std::pair<double, double>& c : {std::pair{0.1, 0.02}, std::pair{0.5, 0.05}}) {
        const double share = c.first, sigma = c.second;
        for (std::uint64_t seed = 510; seed < 514; ++seed) {
            CAPTURE(sigma);
            CAPTURE(seed);
            const auto s = noise_scene(seed, share, sigma);
            const auto r = Magsac<Plane<float>>(ConsensusOptions(MagsacScore::kDefaultMaxSigma)).fit(view_of(s.points), seed);
            REQUIRE(r.found());
            CHECK(plane_ok(*r.model, s, 1.0 * 3.14159265358979323846 / 180.0, 0.01));
            CHECK(*r.sigma == doctest::Approx(sigma).epsilon(0.25));
        }
    }
}

TEST_CASE("the mixture EM: from a tilted start to the plane, its noise and its share") {
    const auto s = noise_scene(41, 0.3, 0.01);
    // 2 degrees off the truth about the patch centre.
    const Eigen::Vector3d axis = s.truth.normal().unitOrthogonal();
    const Eigen::Vector3d tilted = Eigen::AngleAxisd(2.0 * 3.14159265358979323846 / 180.0, axis) * s.truth.normal();
    const Plane<float> start = Plane<float>::through(s.center.cast<float>(), tilted.cast<float>());
    std::vector<float> buffer(4096);
    const auto em = mixture_em_plane(view_of(s.points), start, 0.1, 0.03, 200, 4096, buffer.data());
    CHECK(em.steps > 1);
    CHECK(plane_ok(em.plane, s, 0.15 * 3.14159265358979323846 / 180.0, 0.003));
    CHECK(em.sigma == doctest::Approx(0.01).epsilon(0.1));
    // The band's share of inliers: 3,000 of the points within 10 cm.
    std::size_t in_band = 0;
    for (Eigen::Index i = 0; i < s.points.rows(); ++i)
        in_band += std::abs(s.truth.signed_distance(s.points.row(i).transpose().cast<double>())) < 0.1 ? 1 : 0;
    CHECK(em.gamma == doctest::Approx(double(s.inlier_count) / double(in_band)).epsilon(0.1));
    // No steps: the start back.
    const auto none = mixture_em_plane(view_of(s.points), start, 0.1, 0.03, 0, 4096, buffer.data());
    CHECK(none.steps == 0);
    CHECK(none.plane.normal().isApprox(start.normal()));
}

/// A refiner whose local refinement returns a fixed plane: the engine must
/// keep it when it scores better and meets the constraints.
struct FixedLocalRefiner {
    static constexpr const char* kName = "fixed_local";
    static constexpr bool kFinalRefit = false;
    static constexpr std::size_t kLocalIterations = 0;
    Plane<float> target;
    std::size_t* calls = nullptr;
    template <class View>
    RefinedFit<Plane<float>> refine_locally(const View&, const Plane<float>&, double, Index, float*) const {
        ++*calls;
        RefinedFit<Plane<float>> out;
        out.model = target;
        return out;
    }
};

TEST_CASE("the engine's local-refinement hook: called on each new best, kept when it scores better and meets the constraints") {
    const auto s = plane_scene(51, 3000, 0.5, 0.002);
    const Plane<float> truth = Plane<float>::through(s.center.cast<float>(), s.truth.normal().cast<float>());
    std::size_t calls = 0;
    SampleConsensus<Plane<float>, UniformSampler, TruncatedQuadratic, AdaptiveStopping, FixedLocalRefiner> e(ConsensusOptions(0.01));
    e.refiner().target = truth;
    e.refiner().calls = &calls;
    const auto r = e.fit(view_of(s.points), 3);
    REQUIRE(r.found());
    CHECK(calls >= 1);
    CHECK(r.model->normal().isApprox(truth.normal(), 1e-6f));
    // A target the constraint refuses is never taken.
    calls = 0;
    const Eigen::Vector3f away = s.truth.normal().cast<float>().unitOrthogonal();
    const auto c = e.fit(view_of(s.points), 3, DirectionNearAxis(away.cast<double>(), 80.0 * 3.14159265358979323846 / 180.0));
    CHECK(calls >= 1);
    if (c.found()) CHECK_FALSE(c.model->normal().isApprox(truth.normal(), 1e-3f));
}

TEST_CASE("the new policies give the same result for every thread count") {
    // 40,000 points: the block-major and split-cloud paths, SPRT's subset.
    const auto s = plane_scene(11, 40000, 0.3, 0.004);
    const auto view = view_of(s.points);
    const auto same = [&](auto estimator) {
        estimator.options().threads = 1;
        const auto a = estimator.fit(view, 5);
        REQUIRE(a.found());
        for (const unsigned t : {2u, 3u}) {
            CAPTURE(t);
            auto e = estimator;
            e.options().threads = t;
            const auto b = e.fit(view, 5);
            REQUIRE(b.found());
            CHECK(b.model->normal() == a.model->normal());
            CHECK(b.model->offset() == a.model->offset());
            CHECK(b.inliers == a.inliers);
            CHECK(b.iterations == a.iterations);
            CHECK(b.score == a.score);
            CHECK(b.sigma == a.sigma);
        }
    };
    same(Magsac<Plane<float>>(ConsensusOptions(0.02)));
    same(SprtRansac<Plane<float>>(ConsensusOptions(0.02)));
    same(SprtE<Plane<float>>(ConsensusOptions(0.02)));
    same(Napsac<Plane<float>>(ConsensusOptions(0.02)));
    same(ProgressiveNapsac<Plane<float>>(ConsensusOptions(0.02)));
    same(MagsacPlusPlus<Plane<float>>(ConsensusOptions(0.02)));
}

TEST_CASE("SPRT: false rejections of a good model stay within Wald's bound 1/A; bad models are rejected") {
    // Points consistent with a good model with probability epsilon, with a
    // bad one with probability delta; the test designed for (epsilon, delta).
    for (const auto& design : {std::pair{0.3, 0.05}, std::pair{0.1, 0.02}, std::pair{0.6, 0.2}}) {
        // Plain variables, not a structured binding: C++17 lambdas (CAPTURE) cannot capture those.
        const double epsilon = design.first, delta = design.second;
        CAPTURE(epsilon);
        CAPTURE(delta);
        SprtVerification o;
        o.initial_delta = delta;
        detail::SprtState state;
        state.start(o);
        state.set_epsilon(epsilon);
        REQUIRE(state.active());
        const double alpha = 1.0 / state.threshold();
        Random rng(std::uint64_t(epsilon * 1000));
        std::vector<float> r(4096);
        const auto run = [&](double share) {
            for (auto& x : r) x = rng.uniform01() < share ? 0.f : 1.f;
            double log_lambda = 0.0;
            return detail::sprt_walk(state, r.data(), r.size(), 0.5f, log_lambda);
        };
        const int runs = 20000;
        int false_rejections = 0;
        for (int i = 0; i < runs; ++i) false_rejections += run(epsilon).rejected ? 1 : 0;
        const double rate = double(false_rejections) / runs;
        MESSAGE("epsilon " << epsilon << ", delta " << delta << ": A = " << state.threshold() << ", bound " << alpha << ", measured " << rate);
        // The bound plus three binomial standard deviations.
        CHECK(rate <= alpha + 3.0 * std::sqrt(alpha * (1 - alpha) / runs));
        int rejected_bad = 0;
        std::size_t checked = 0;
        for (int i = 0; i < 2000; ++i) {
            const auto out = run(delta);
            rejected_bad += out.rejected ? 1 : 0;
            checked += out.checked;
        }
        CHECK(rejected_bad >= 1990);
        // A bad model is rejected after few points (that is the test's point).
        CHECK(double(checked) / 2000.0 < 100.0);
    }
    // The corrected stopping rule asks for more samples than the uncorrected one.
    detail::SprtState state;
    state.start(SprtVerification{});
    state.set_epsilon(0.3);
    const std::size_t corrected = state.required(3, 0.99, 0);
    CHECK(corrected >= detail::required_samples(0.3, 3, 0.99));
    CHECK(corrected <= 2 * detail::required_samples(0.3, 3, 0.99));
}

TEST_CASE("SPRT in the engine rejects most hypotheses before scoring and keeps the answer") {
    const auto s = plane_scene(21, 40000, 0.2, 0.003);
    const auto view = view_of(s.points);
    const auto sprt = SprtRansac<Plane<float>>(ConsensusOptions(0.01)).fit(view, 2);
    const auto none = SampleConsensus<Plane<float>, UniformSampler, InlierCount, AdaptiveStopping, LeastSquares, NoVerification>(
                          ConsensusOptions(0.01))
                          .fit(view, 2);
    REQUIRE(sprt.found());
    REQUIRE(none.found());
    CHECK(plane_ok(*sprt.model, s, 0.01, 0.003));
    CHECK(plane_ok(*none.model, s, 0.01, 0.003));
    CHECK(sprt.statistics.sprt_rejections > sprt.statistics.scored_hypotheses / 2);
    CHECK(none.statistics.sprt_rejections == 0);
}

TEST_CASE("NAPSAC samples lie in one cell; P-NAPSAC grows towards uniform sampling") {
    const auto s = plane_scene(31, 5000, 0.5, 0.002);
    const auto view = view_of(s.points);
    NapsacSampler napsac;
    napsac.cell_size = 0.1;
    auto st = napsac.start(view, 3);
    Random rng(1);
    std::array<Index, 3> out{};
    for (int i = 0; i < 200; ++i) {
        napsac.draw(st, rng, std::size_t(i), out.data());
        CHECK(out[0] != out[1]);
        CHECK(out[1] != out[2]);
        CHECK(out[0] != out[2]);
        // Same cell: no coordinate differs by a cell or more.
        CHECK((view.point(out[0]) - view.point(out[1])).cwiseAbs().maxCoeff() < 0.1f);
        CHECK((view.point(out[0]) - view.point(out[2])).cwiseAbs().maxCoeff() < 0.1f);
    }
    ProgressiveNapsacSampler pn;
    pn.global_after = 1000;
    auto ps = pn.start(view, 3);
    const auto spread = [&](std::size_t from) {
        double d = 0;
        for (std::size_t i = from; i < from + 200; ++i) {
            pn.draw(ps, rng, i, out.data());
            d += (view.point(out[0]) - view.point(out[1])).norm();
        }
        return d / 200;
    };
    const double early = spread(0), late = spread(1000);
    CHECK(early < 0.5 * late);
    CHECK_THROWS_AS(NapsacSampler{-1.0}.start(view, 3), InvalidArgument);
}

TEST_CASE("the facade: magsac by name, runtime samplers and verification, defaults equal fit_with") {
    CHECK(robust_estimator_from_string("MAGSAC") == RobustEstimator::Magsac);
    CHECK(robust_estimator_from_string("msac") == RobustEstimator::Msac);
    CHECK(std::string(to_string(RobustEstimator::Lmeds)) == "lmeds");
    CHECK_THROWS_AS(estimator_from_string("magsac"), InvalidArgument);  // Estimator keeps the five
    CHECK(sampler_from_string("pnapsac") == SamplerChoice::ProgressiveNapsac);
    CHECK(verification_from_string("SPRT") == VerificationKind::Sprt);
    CHECK_THROWS_AS(sampler_from_string("grid"), InvalidArgument);
    CHECK_THROWS_AS(verification_from_string("wald"), InvalidArgument);
    const auto s = plane_scene(41, 40000, 0.3, 0.004);
    const auto view = view_of(s.points);
    const ConsensusOptions o(0.02);
    for (const RobustEstimator e : {RobustEstimator::Ransac, RobustEstimator::Msac, RobustEstimator::Magsac}) {
        CAPTURE(std::string(to_string(e)));
        const auto a = e == RobustEstimator::Magsac ? Magsac<Plane<float>>(o).fit(view, 3) : fit_with<Plane<float>>(Estimator(int(e)), view, o, 3);
        const auto b = fit_with<Plane<float>>(e, PolicyChoice{}, view, o, 3);
        REQUIRE(a.found());
        REQUIRE(b.found());
        CHECK(a.inliers == b.inliers);
        CHECK(a.iterations == b.iterations);
        CHECK(a.model->normal() == b.model->normal());
        for (const SamplerChoice sc : {SamplerChoice::Napsac, SamplerChoice::ProgressiveNapsac})
            for (const VerificationKind v : {VerificationKind::None, VerificationKind::Sprt}) {
                const auto c = fit_with<Plane<float>>(e, PolicyChoice{sc, v}, view, o, 3);
                REQUIRE(c.found());
                CHECK(plane_ok(*c.model, s, 0.02, 0.005));
            }
    }
    CHECK_THROWS_AS(fit_with<Plane<float>>(RobustEstimator::Msac, PolicyChoice{SamplerChoice::Prosac, VerificationKind::BailOut}, view, o, 3),
                    InvalidArgument);
}
