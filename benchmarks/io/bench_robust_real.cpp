// The robust estimators on real frames recorded by others (../shared/data/real,
// MANIFEST.md there), beside the synthetic rows of bench_robust.cpp: the
// dominant plane of each frame by every estimator at the command line's
// default threshold (2 cm; MAGSAC++ at its default bound, 5 cm), against MSAC
// at a threshold chosen by hand for the sensor (the reference). A row whose file is absent skips naming it.
//
//   frame             sensor                         reference threshold
//   mosd0, mosd20,    Kinect, table at about 1 m     1 cm (sigma about 1.5 mm at 1 m,
//   mosd35                                           Khoshelham & Elberink 2012, plus the board's warp)
//   tum               Kinect, office floor 1-4 m     3 cm (sigma grows to about 2 cm at 4 m)
//   kitti             Velodyne HDL-64E, road         5 cm (about 2 cm range noise, the road's camber)
//
// Counters: inliers (the estimator's), ref_inliers (MSAC's at the reference
// threshold), angle_to_ref_deg (between the two normals), cpu_ms (one fit);
// for KITTI also angle_to_road_deg against AVOD's road plane, and for mOSD
// table_share, the share of inliers labelled table.
#include "io/real_frame.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/models/plane.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace shapesac;

using shapesac::bench::real_frame;
using shapesac::bench::RealFrame;

double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double line_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / 3.14159265358979323846;
}

enum class Row { Ransac, Msac, Magsac, RansacSprt, MsacPnapsac, MagsacPnapsacSprt };

Result<Plane<float>> fit_row(Row row, const PointCloud& cloud) {
    using P = Plane<float>;
    // MAGSAC++ at its own default bound on the noise (the command line's for --engine magsac).
    const ConsensusOptions o(0.02), bound(MagsacScore::kDefaultMaxSigma);
    switch (row) {
        case Row::Ransac: return Ransac<P>(o).fit(cloud, 1);
        case Row::Msac: return Msac<P>(o).fit(cloud, 1);
        case Row::Magsac: return Magsac<P>(bound).fit(cloud, 1);
        case Row::RansacSprt: return SprtRansac<P>(o).fit(cloud, 1);
        case Row::MsacPnapsac: return ProgressiveNapsac<P, LocalOptimization>(o).fit(cloud, 1);
        case Row::MagsacPnapsacSprt: return MagsacPlusPlus<P>(bound).fit(cloud, 1);
    }
    return {};
}

struct FrameCase {
    const char* file;
    double reference_threshold;
};
const FrameCase kFrames[] = {{"mosd-learn/learn0.pcd", 0.01},  {"mosd-learn/learn20.pcd", 0.01}, {"mosd-learn/learn35.pcd", 0.01},
                             {"tum/TUM_depth.png", 0.03},      {"kitti/velodyne/000000.bin", 0.05}};

/// Args: frame (index into kFrames). Template: the estimator.
template <Row R>
void BM_RobustReal(benchmark::State& state) {
    const FrameCase& fc = kFrames[state.range(0)];
    const RealFrame& f = real_frame(fc.file);
    if (!f.missing.empty()) return state.SkipWithError(f.missing.c_str());
    state.SetLabel(fc.file);
    const auto ref = Msac<Plane<float>, LocalOptimization>(ConsensusOptions(fc.reference_threshold)).fit(f.cloud, 1);
    Result<Plane<float>> r;
    double cpu = 0.0;
    for (auto _ : state) {
        const double start = thread_cpu_ms();
        r = fit_row(R, f.cloud);
        cpu += thread_cpu_ms() - start;
        benchmark::DoNotOptimize(r.model);
    }
    state.counters["cpu_ms"] = cpu / double(std::max<benchmark::IterationCount>(state.iterations(), 1));
    state.counters["inliers"] = double(r.inlier_count());
    state.counters["ref_inliers"] = double(ref.inlier_count());
    if (r.found() && ref.found())
        state.counters["angle_to_ref_deg"] = line_angle_deg(r.model->normal().cast<double>(), ref.model->normal().cast<double>());
    if (r.sigma) state.counters["sigma_mm"] = *r.sigma * 1e3;
    if (r.found() && std::string(fc.file).rfind("kitti", 0) == 0)
        state.counters["angle_to_road_deg"] = line_angle_deg(r.model->normal().cast<double>(), Eigen::Vector3d(-0.0145, -0.0058, 0.9999).normalized());
    if (!f.labels.empty() && !r.inliers.empty()) {
        std::size_t table = 0;
        for (const Index i : r.inliers) table += (f.labels[i] >= 1 && f.labels[i] <= 9) ? 1 : 0;
        state.counters["table_share"] = double(table) / double(r.inliers.size());
    }
}

void frame_args(benchmark::internal::Benchmark* b) {
    for (int k = 0; k < int(sizeof kFrames / sizeof kFrames[0]); ++k) b->Arg(k);
    b->ArgName("frame")->Iterations(3)->Unit(benchmark::kMillisecond);
}

BENCHMARK_TEMPLATE(BM_RobustReal, Row::Ransac)->Name("BM_RobustReal/ransac")->Apply(frame_args);
BENCHMARK_TEMPLATE(BM_RobustReal, Row::Msac)->Name("BM_RobustReal/msac")->Apply(frame_args);
BENCHMARK_TEMPLATE(BM_RobustReal, Row::Magsac)->Name("BM_RobustReal/magsac")->Apply(frame_args);
BENCHMARK_TEMPLATE(BM_RobustReal, Row::RansacSprt)->Name("BM_RobustReal/ransac_sprt")->Apply(frame_args);
BENCHMARK_TEMPLATE(BM_RobustReal, Row::MsacPnapsac)->Name("BM_RobustReal/msac_pnapsac")->Apply(frame_args);
BENCHMARK_TEMPLATE(BM_RobustReal, Row::MagsacPnapsacSprt)->Name("BM_RobustReal/magsac_pnapsac_sprt")->Apply(frame_args);

}  // namespace
