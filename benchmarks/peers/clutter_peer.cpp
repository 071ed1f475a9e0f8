// The small plane in a large cloud (bench_robust.cpp's clutter case, the same
// 10 scenes of robust_scenes.hpp) for PCL's and Open3D's plane RANSAC beside
// ours: the wanted plane holds 2, 5 or 10 % of 300,000 points, every
// implementation at the same threshold (2 cm), confidence (0.99) and
// iteration cap (10,000, our default). Counters as in BM_RobustClutter:
// success (normal within 1 degree, offset within 1 cm), median angle, CPU
// per fit (process CPU: Open3D's RANSAC loop is OpenMP-parallel, so its time
// is that of all its threads; run with OMP_NUM_THREADS=1 to compare at one
// core), mean hypotheses where the implementation reports them.
//   ./shapesac_clutter_peer_bench --benchmark_counters_tabular=true
#include "../robust_scenes.hpp"
#include "peer_runner.hpp"

#include <shapesac/consensus/estimators.hpp>

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#if SHAPESAC_PEER_PCL
#include "pcl_convert.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#endif
#if SHAPESAC_PEER_OPEN3D
#include <open3d/geometry/PointCloud.h>
#endif

namespace shapesac::peers {

namespace {

constexpr double kThreshold = 0.02;
constexpr double kConfidence = 0.99;
constexpr int kMaxIterations = 10000;
constexpr int kScenes = 10;

/// One fit's answer: the plane (unit normal, offset) and its hypotheses (-1: not reported).
struct Fitted {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double offset = 0.0;
    double iterations = -1.0;
};

const std::vector<bench::Scene>& scenes(int share_pct) {
    static std::map<int, std::unique_ptr<std::vector<bench::Scene>>> cache;
    auto& slot = cache[share_pct];
    if (!slot) {
        slot = std::make_unique<std::vector<bench::Scene>>();
        for (int s = 0; s < kScenes; ++s) slot->push_back(bench::clutter_scene(std::uint64_t(2000 + s), share_pct / 100.0));
    }
    return *slot;
}

/// Every scene once per benchmark iteration; `fit(k)` fits scene k (its input
/// was converted beforehand, outside the clock).
template <class Fit>
void run_scenes(benchmark::State& state, const std::vector<bench::Scene>& all, Fit&& fit) {
    std::vector<double> angle;
    double cpu_s = 0.0, iterations = 0.0;
    int ok = 0, fits = 0, reported = 0;
    for (auto _ : state) {
        angle.clear();
        cpu_s = iterations = 0.0;
        ok = fits = reported = 0;
        for (std::size_t k = 0; k < all.size(); ++k) {
            const double c0 = process_cpu_seconds();
            const Fitted f = fit(k);
            cpu_s += process_cpu_seconds() - c0;
            const bench::PlaneError e = bench::plane_error(all[k], f.normal, f.offset);
            angle.push_back(e.angle_deg);
            ok += e.success() ? 1 : 0;
            ++fits;
            if (f.iterations >= 0) {
                iterations += f.iterations;
                ++reported;
            }
        }
    }
    state.counters["success"] = double(ok) / double(std::max(fits, 1));
    state.counters["angle_deg"] = bench::median(angle);
    state.counters["cpu_ms_per_fit"] = 1e3 * cpu_s / double(std::max(fits, 1));
    if (reported > 0) state.counters["iterations"] = iterations / double(reported);
}

template <class Estimator>
void register_ours(const std::string& name) {
    for (const int share : {2, 5, 10})
        benchmark::RegisterBenchmark(("Clutter/ours_" + name + "/" + std::to_string(share)).c_str(),
                                     [share](benchmark::State& state) {
                                         const auto& all = scenes(share);
                                         ConsensusOptions o(kThreshold);
                                         o.confidence = kConfidence;
                                         o.max_iterations = kMaxIterations;
                                         run_scenes(state, all, [&](std::size_t k) {
                                             const auto r = Estimator(o).fit(all[k].cloud, std::uint64_t(k + 1));
                                             Fitted f;
                                             if (r.found()) {
                                                 f.normal = r.model->normal().template cast<double>();
                                                 f.offset = double(r.model->offset());
                                             }
                                             f.iterations = double(r.iterations);
                                             return f;
                                         });
                                     })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
}

#if SHAPESAC_PEER_PCL
void register_pcl() {
    for (const int share : {2, 5, 10})
        benchmark::RegisterBenchmark(("Clutter/pcl_ransac/" + std::to_string(share)).c_str(),
                                     [share](benchmark::State& state) {
                                         const auto& all = scenes(share);
                                         std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> clouds;
                                         for (const auto& s : all) clouds.push_back(to_pcl_xyz(s.cloud));
                                         run_scenes(state, all, [&](std::size_t k) {
                                             pcl::SACSegmentation<pcl::PointXYZ> seg;
                                             seg.setOptimizeCoefficients(true);
                                             seg.setModelType(pcl::SACMODEL_PLANE);
                                             seg.setMethodType(pcl::SAC_RANSAC);
                                             seg.setDistanceThreshold(kThreshold);
                                             seg.setProbability(kConfidence);
                                             seg.setMaxIterations(kMaxIterations);
                                             seg.setInputCloud(clouds[k]);
                                             pcl::PointIndices inliers;
                                             pcl::ModelCoefficients c;
                                             seg.segment(inliers, c);
                                             Fitted f;
                                             if (c.values.size() == 4) {
                                                 f.normal = Eigen::Vector3d(c.values[0], c.values[1], c.values[2]);
                                                 f.offset = c.values[3];
                                             }
                                             return f;
                                         });
                                     })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
}
#endif

#if SHAPESAC_PEER_OPEN3D
void register_open3d() {
    for (const int share : {2, 5, 10})
        benchmark::RegisterBenchmark(("Clutter/open3d_segment_plane/" + std::to_string(share)).c_str(),
                                     [share](benchmark::State& state) {
                                         const auto& all = scenes(share);
                                         std::vector<open3d::geometry::PointCloud> clouds(all.size());
                                         for (std::size_t k = 0; k < all.size(); ++k) {
                                             const PointCloud& c = all[k].cloud;
                                             clouds[k].points_.resize(std::size_t(c.size()));
                                             for (Index i = 0; i < c.size(); ++i) clouds[k].points_[i] = c.point(i).cast<double>();
                                         }
                                         run_scenes(state, all, [&](std::size_t k) {
                                             const auto [plane, inliers] = clouds[k].SegmentPlane(kThreshold, 3, kMaxIterations, kConfidence);
                                             Fitted f;
                                             f.normal = plane.head<3>();
                                             f.offset = plane(3);
                                             return f;
                                         });
                                     })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
}
#endif

int register_all() {
    using P = Plane<float>;
    register_ours<Ransac<P>>("ransac");
    register_ours<SampleConsensus<P, ProgressiveNapsacSampler, InlierCount, AdaptiveStopping, LocalOptimization, SprtVerification>>(
        "ransac_pnapsac_sprt");
    register_ours<MagsacPlusPlus<P>>("magsac_pnapsac_sprt");
#if SHAPESAC_PEER_PCL
    register_pcl();
#endif
#if SHAPESAC_PEER_OPEN3D
    register_open3d();
#endif
    return 0;
}

const int registered = register_all();

}  // namespace

}  // namespace shapesac::peers
