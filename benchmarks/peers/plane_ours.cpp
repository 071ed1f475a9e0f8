// Our plane fit on every input with each of the five estimators, and the
// reference answer (our RANSAC, best of seeds 1-5) the peer rows are compared with.
#include "plane_common.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <map>
#include <numeric>

namespace shapesac::peers {

namespace {

ConsensusOptions plane_options() { return ConsensusOptions(kPlaneThreshold, kPlaneConfidence, kPlaneMaxIterations); }

const std::vector<float>& cached_quality(const std::string& key) {
    static std::map<std::string, std::vector<float>> cache;
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, nearness_quality(frame(key, data_dir()))).first;
    return it->second;
}

Outcome fit_ours(Estimator e, const std::string& key, std::uint64_t seed) {
    const PointCloud& cloud = frame(key, data_dir());
    const std::vector<float>* quality = e == Estimator::Prosac ? &cached_quality(key) : nullptr;
    return run_here([&](auto& v) {
        const auto r = fit_with<Plane<float>>(e, cloud, plane_options(), seed, NoConstraint{}, EstimatorInputs{quality});
        v[0] = double(r.inlier_count());
        if (r.model) {
            const Eigen::Vector4d c = r.model->coefficients().cast<double>();
            for (int k = 0; k < 4; ++k) v[std::size_t(k + 1)] = c(k);
        }
        v[5] = double(r.iterations);
    });
}

void register_ours() {
    for (const Estimator e : all_estimators())
        for (const std::string& key : plane_inputs(data_dir()))
            benchmark::RegisterBenchmark(("Plane/ours_" + std::string(to_string(e)) + "/" + key).c_str(),
                                         [e, key](benchmark::State& state) {
                                             frame(key, data_dir());
                                             if (e == Estimator::Prosac) cached_quality(key);
                                             reference_plane(key);
                                             std::uint64_t seed = 0;
                                             measure(state, [&] { return fit_ours(e, key, ++seed); },
                                                     [&](benchmark::State& s, const Outcome& o) { plane_counters(s, o, key); });
                                         })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond)
                ->Iterations(2 * iterations_for(nominal_points(key)));
}

const int registered = (register_ours(), 0);

}  // namespace

const PlaneReference& reference_plane(const std::string& key) {
    static std::map<std::string, PlaneReference> cache;
    auto it = cache.find(key);
    if (it == cache.end()) {
        // The best of five seeds: one RANSAC run can stop on a plane a few
        // per cent short of the best, which would blur the peers' agreement.
        PlaneReference ref;
        for (std::uint64_t seed = 1; seed <= 5; ++seed) {
            const auto r = Ransac<Plane<float>>(plane_options()).fit(frame(key, data_dir()), seed);
            if (r.model && double(r.inlier_count()) > ref.inliers) {
                ref.coefficients = r.model->coefficients().cast<double>();
                ref.inliers = double(r.inlier_count());
            }
        }
        it = cache.emplace(key, ref).first;
    }
    return it->second;
}

std::vector<float> nearness_quality(const PointCloud& cloud) {
    std::vector<float> q(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) q[i] = -cloud.point(i).norm();
    return q;
}

std::vector<int> indices_by_quality(const PointCloud& cloud) {
    const std::vector<float> q = nearness_quality(cloud);
    std::vector<int> idx(cloud.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return q[std::size_t(a)] > q[std::size_t(b)]; });
    return idx;
}

}  // namespace shapesac::peers
