// estimator_comparison — a noisy room (floor, two walls, a table top) with
// uniform outliers; every estimator extracts its planes in turn and the
// results are printed side by side against the ground truth.
//
//   estimator_comparison [--points N] [--outliers SHARE] [--noise M] [--seed S] [--threads T]
#include <shapesac/shapesac.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace shapesac;

namespace {

struct TruePlane {
    std::string name;
    Plane<double> plane;
    Eigen::Vector3d center;
    double extent;
    double share;
};

/// PROSAC's quality: a simulated per-point sensor confidence (a ToF
/// amplitude, a stereo matching score). Spurious returns tend to score low,
/// but the two ranges overlap, as they do on real sensors.
float simulated_confidence(Random& rng, bool spurious) { return float(spurious ? rng.uniform(0.0, 0.7) : rng.uniform(0.3, 1.0)); }

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Fit the planes of a generated noisy scene with every estimator"};
    std::size_t points = 200000;
    double outliers = 0.3, noise = 0.005, threshold = 0.02;
    std::uint64_t seed = 1;
    unsigned threads = 1;
    app.add_option("--points", points, "points in the scene")->check(CLI::Range(std::size_t(1000), std::size_t(50000000)));
    app.add_option("--outliers", outliers, "share of uniform outliers")->check(CLI::Range(0.0, 0.9));
    app.add_option("--noise", noise, "Gaussian noise sigma on the planes, metres")->check(CLI::Range(0.0, 0.1));
    app.add_option("--threshold", threshold, "inlier threshold, metres")->check(CLI::PositiveNumber);
    app.add_option("--seed", seed, "random seed for the scene and the estimators");
    app.add_option("--threads", threads, "threads scoring hypotheses")->check(CLI::Range(1u, 64u));
    CLI11_PARSE(app, argc, argv);

    const std::vector<TruePlane> truth{
        {"floor", Plane<double>(Eigen::Vector3d::UnitZ(), 0.0), {0, 0, 0}, 2.5, 0.40},
        {"wall x", Plane<double>(Eigen::Vector3d::UnitX(), -2.5), {2.5, 0, 1.2}, 1.2, 0.25},
        {"table", Plane<double>(Eigen::Vector3d::UnitZ(), -0.75), {0.5, 0.3, 0.75}, 0.5, 0.15},
        {"wall y", Plane<double>(Eigen::Vector3d::UnitY(), -2.5), {0, 2.5, 1.2}, 1.2, 0.20},
    };
    Random rng(seed);
    const std::size_t inlier_points = std::size_t(double(points) * (1.0 - outliers));
    PointMatrix all(Eigen::Index(points), 3);
    std::vector<float> quality(points);
    Eigen::Index row = 0;
    for (const auto& t : truth) {
        const std::size_t n = std::size_t(double(inlier_points) * t.share);
        const auto s = testing::make_plane_scene(rng, t.plane, t.center, testing::PlaneSceneSpec{n, 1.0, noise, t.extent, t.extent});
        all.middleRows(row, Eigen::Index(n)) = s.points;
        for (std::size_t k = 0; k < n; ++k) quality[std::size_t(row) + k] = simulated_confidence(rng, false);
        row += Eigen::Index(n);
    }
    for (; row < all.rows(); ++row) {
        all.row(row) << float(rng.uniform(-2.5, 2.5)), float(rng.uniform(-2.5, 2.5)), float(rng.uniform(0, 2.4));
        quality[std::size_t(row)] = simulated_confidence(rng, true);
    }
    const PointCloud cloud(all);  // every point is finite, so rows and quality stay aligned

    std::printf("scene: %zu points (%.0f %% outliers), noise %.1f mm, threshold %.1f cm, seed %llu, %u thread(s)\n", points,
                outliers * 100, noise * 1000, threshold * 100, static_cast<unsigned long long>(seed), threads);
    std::printf("truth: floor z=0 | wall x=2.5 | table z=0.75 | wall y=2.5\n\n");
    std::printf("%-7s %-5s %-30s %9s %7s %-15s %9s %8s\n", "engine", "plane", "normal, offset", "inliers", "iters", "stop", "time ms",
                "err deg");
    ConsensusOptions options{threshold};
    options.threads = threads;
    for (const Estimator e : all_estimators()) {
        // Sequential extraction: fit, remove inliers, fit again.
        std::vector<Index> remaining(cloud.size());
        for (Index i = 0; i < cloud.size(); ++i) remaining[i] = i;
        PointCloud rest = cloud;
        std::vector<float> rest_quality = quality;
        double total_ms = 0;
        for (int k = 0; k < 4; ++k) {
            const auto r = fit_with<Plane<float>, LocalOptimization>(e, rest, options, seed + std::uint64_t(k), NoConstraint{}, EstimatorInputs{&rest_quality});
            total_ms += r.elapsed_ms;
            if (!r.found()) {
                std::printf("%-7s %-5d %-30s %9s %7zu %-15s %9.2f  %s\n", to_string(e), k, "-", "-", r.iterations, to_string(r.stop_reason),
                            r.elapsed_ms, r.message.c_str());
                break;
            }
            double err = 180;
            for (const auto& t : truth) err = std::min(err, r.model->cast<double>().angle_to(t.plane) * 180.0 / 3.14159265358979);
            char model[64];
            std::snprintf(model, sizeof model, "(%+.3f %+.3f %+.3f) %+.3f", r.model->normal().x(), r.model->normal().y(),
                          r.model->normal().z(), r.model->offset());
            std::printf("%-7s %-5d %-30s %9zu %7zu %-15s %9.2f %8.3f\n", to_string(e), k, model, r.inlier_count(), r.iterations,
                        to_string(r.stop_reason), r.elapsed_ms, err);
            // Remove the inliers for the next plane.
            std::vector<bool> taken(rest.size(), false);
            for (const Index i : r.inliers) taken[i] = true;
            std::vector<Index> keep;
            std::vector<float> keep_quality;
            for (Index i = 0; i < rest.size(); ++i)
                if (!taken[i]) {
                    keep.push_back(i);
                    keep_quality.push_back(rest_quality[i]);
                }
            rest = rest.select(keep);
            rest_quality.swap(keep_quality);
        }
        std::printf("%-7s total %.2f ms\n", to_string(e), total_ms);
        const double largest_share = truth.front().share * (1.0 - outliers);
        if (e == Estimator::Lmeds && largest_share < 0.5)
            std::printf("note: LMedS breaks down when the largest plane holds under half of the points (the floor holds %.0f %% "
                        "here); try --outliers 0.1 with fewer planes, or use MSAC\n",
                        largest_share * 100);
        std::printf("\n");
    }
    return 0;
}
