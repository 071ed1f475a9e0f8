// libFuzzer target for the sample-consensus engine: RANSAC, MSAC, MLESAC,
// LMedS and PROSAC (each with least squares or LO-RANSAC refinement) over
// plane, cylinder and cuboid models, on arbitrary point arrays (fuzz_input.hpp:
// NaN, +-Inf, 1e30, denormals, duplicates, all points equal, collinear, and
// real shapes), with options the bytes choose, valid or not.
//
// Contract checked: the call either returns a Result or throws
// shapesac::InvalidArgument (bad options, NaN in an unchecked view, PROSAC
// quality of the wrong length or non-finite). A found model has ascending
// in-range inliers and finite parameters; an empty result says why. Anything
// else (a crash, a sanitizer report, another exception, a hang) is a bug.
// Per input: at most 512 points and 256 hypotheses.
//
//   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DSHAPESAC_BUILD_FUZZERS=ON
//   cmake --build build/fuzz --target fuzz_consensus
//   mkdir -p /tmp/fuzz_consensus && build/fuzz/tests/fuzz_consensus -max_total_time=60 /tmp/fuzz_consensus tests/fuzz/corpus/consensus
#include "fuzz_input.hpp"

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/inlier_support.hpp>
#include <shapesac/consensus/estimators.hpp>
#include <shapesac/models/cuboid.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

using namespace shapesac;

namespace {

constexpr Index kMaxPoints = 512;
constexpr std::size_t kMaxIterations = 256;

ConsensusOptions read_options(fuzz::Input& in) {
    static const double kThresholds[] = {1e-30, 1e-6, 1e-3, 0.01, 0.05, 0.2, 1.0, 1e30,
                                         0.0, -0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
    static const double kConfidence[] = {0.99, 0.5, 0.999999, 0.01, 1.0, 0.0};
    ConsensusOptions o;
    // The valid choices come first and most often (the low bits pick).
    const std::uint8_t t = in.u8(), c = in.u8();
    o.threshold = kThresholds[t < 240 ? t % 8 : 8 + t % 4];
    o.confidence = kConfidence[c < 250 ? c % 4 : 4 + c % 2];
    const std::uint8_t it = in.u8();
    o.max_iterations = it == 255 ? 0 : 1 + it % kMaxIterations;
    o.threads = 1 + in.u8() % 3;
    const std::uint8_t b = in.u8();
    if (b % 4 == 1) o.time_budget_ms = 0.0;
    if (b % 4 == 2) o.time_budget_ms = 0.5;
    if (b == 255) o.time_budget_ms = -1.0;
    return o;
}

template <class Model>
void expect_finite_model(const Model& m);

template <class T>
void expect_finite_model(const Plane<T>& p) {
    fuzz::expect(p.normal().allFinite() && std::isfinite(double(p.offset())), "plane parameters not finite");
    fuzz::expect(std::abs(double(p.normal().norm()) - 1.0) < 1e-3, "plane normal not unit");
}
template <class T, class N>
void expect_finite_model(const Cylinder<T, N>& c) {
    fuzz::expect(c.point().allFinite() && c.axis().allFinite() && std::isfinite(double(c.radius())), "cylinder parameters not finite");
    fuzz::expect(c.radius() > T(0), "cylinder radius not > 0");
}
template <class T, class S>
void expect_finite_model(const Cuboid<T, S>& b) {
    fuzz::expect(b.center().allFinite() && b.rotation().allFinite(), "cuboid pose not finite");
}

template <class Model>
void check(const Result<Model>& r, Index n) {
    if (r.found()) {
        expect_finite_model(*r.model);
        fuzz::expect_ascending_below(r.inliers, n);
        fuzz::expect(r.stop_reason == StopReason::Converged || r.stop_reason == StopReason::MaxIterations ||
                         r.stop_reason == StopReason::Deadline,
                     "found with a failure reason");
    } else {
        fuzz::expect(!r.message.empty(), "nothing found and no message");
        fuzz::expect(r.inliers.empty(), "inliers without a model");
    }
}

template <class Model, class Refiner, class View, class C>
void fit_one(Estimator e, const View& view, const ConsensusOptions& o, std::uint64_t seed, const C& constraint,
             const std::vector<float>* quality) {
    const auto r = fit_with<Model, Refiner>(e, view, o, seed, constraint, EstimatorInputs{quality});
    check(r, view.size());
    // Determinism: the same input and seed give the same inliers (threads never matter).
    ConsensusOptions serial = o;
    serial.threads = 1;
    if (!o.time_budget_ms && o.threads > 1) {
        const auto again = fit_with<Model, Refiner>(e, view, serial, seed, constraint, EstimatorInputs{quality});
        fuzz::expect(again.inliers == r.inliers && again.iterations == r.iterations, "threaded result differs from serial");
    }
}

/// What the header bytes choose besides the options (read before the points,
/// so a seed fixes them whatever its point bytes are).
struct Choices {
    std::uint8_t model = 0, constraint = 0, min_inliers = 0;
    Estimator estimator = Estimator::Ransac;
    std::uint64_t seed = 0;
    bool local_optimization = false;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    double angle_deg = 0.0;

    explicit Choices(fuzz::Input& in) {
        model = std::uint8_t(in.u8() % 5);
        estimator = all_estimators()[in.pick(all_estimators().size())];
        seed = in.u8();
        local_optimization = in.flag();
        constraint = std::uint8_t(in.u8() % 3);
        min_inliers = in.u8();
        axis = Eigen::Vector3d(in.unit(), in.unit(), in.unit());  // zero is refused by the constraint
        angle_deg = double(std::int8_t(in.u8()));                  // outside [0, 90] is refused
    }
};

template <class Model>
constexpr bool kHasDirection = !std::is_same_v<Model, Cuboid<float>> && !std::is_same_v<Model, Cuboid<float, ThreeNormalFaces>>;

template <class Model, class View>
void fit_model(const Choices& ch, const View& view, const ConsensusOptions& o, const std::vector<float>* quality) {
    const auto run = [&](const auto& constraint) {
        if (ch.local_optimization)
            fit_one<Model, LocalOptimization>(ch.estimator, view, o, ch.seed, constraint, quality);
        else
            fit_one<Model, LeastSquares>(ch.estimator, view, o, ch.seed, constraint, quality);
    };
    // Two constraint types only (each one instantiates all five estimators):
    // none, or a minimum support with, for models that have a direction, an
    // angle to an axis the bytes give.
    if (ch.constraint == 0) {
        run(NoConstraint{});
    } else if constexpr (kHasDirection<Model>) {
        run(normal_within_deg(ch.axis, ch.constraint == 1 ? 90.0 : ch.angle_deg) && MinInliers(ch.min_inliers));
    } else {
        run(MinInliers(ch.min_inliers));
    }
}

template <class View>
void fit_any(const Choices& ch, const View& view, const ConsensusOptions& o, const std::vector<float>* quality) {
    switch (ch.model) {
        case 0: fit_model<Plane<float>>(ch, view, o, quality); break;
        case 1: fit_model<Cylinder<float>>(ch, view, o, quality); break;
        case 2: fit_model<Cylinder<float, NormalAngleWithinDeg<30>>>(ch, view, o, quality); break;
        case 3: fit_model<Cuboid<float>>(ch, view, o, quality); break;
        default: fit_model<Cuboid<float, ThreeNormalFaces>>(ch, view, o, quality); break;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Input in(data, size);
    const ConsensusOptions o = read_options(in);
    const bool unchecked = in.flag();  // a raw view (engines check finiteness) or a PointCloud (drops non-finite rows)
    const std::uint8_t quality_kind = in.u8();
    const Choices choices(in);
    const fuzz::Points p = fuzz::read_points(in, kMaxPoints);
    try {
        const PointCloud cloud(p.xyz, p.normals);
        const Index n = unchecked ? Index(p.xyz.rows()) : cloud.size();
        // PROSAC's quality: one per point (mostly), or of a wrong length / with a NaN (must throw).
        std::vector<float> quality(n);
        for (Index i = 0; i < n; ++i) quality[i] = float((i * 2654435761u) % 1000u);
        if (quality_kind == 254) quality.push_back(1.f);
        if (quality_kind == 255 && n > 0) quality[0] = std::numeric_limits<float>::quiet_NaN();
        if (unchecked)
            fit_any(choices, view_of(p.xyz, p.normals), o, &quality);
        else
            fit_any(choices, cloud.view(), o, &quality);
    } catch (const InvalidArgument&) {
    }
    return 0;
}
