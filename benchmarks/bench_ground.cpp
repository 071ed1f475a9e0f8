// Paper 002's ground-normal pipeline end to end: a simulated Hesai
// XT32 frame inside the rolling sphere (hallway A: floor, two walls, ceiling,
// the shell's reflections and the operator's hands), ~30k points.
//
//  * BM_GroundGeoGeoRansac: geo filter + voxel grid + Eq. 2 sub-cloud +
//    RANSAC + PCA refit + inclination check, buffers reused as a tracker does.
//    Target: <= 0.3 ms on one core (paper 002: 7.96 ms for geo-geo on a
//    Pentium Gold 5405U, ~70 % of it in the voxel down-sampling).
//  * BM_GroundGeoGeoRansacPaperOrder: the same with the paper's order (voxel
//    grid over the whole filtered frame, then the sub-cloud).
//  * BM_GroundCombination/c/m: all six combinations (Table II's rows) x four
//    methods (LSF, PCA, RANSAC, RHT), and BM_GroundPreprocess/c the
//    pre-processing alone (Table II's "Pre-Proc.").
// Counters: points of the frame and of the sub-cloud, the angle error to the
// truth [deg] and whether the frame failed.
#include <shapesac/pipelines/ground_normal.hpp>
#include <shapesac/sim/dataset.hpp>

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace shapesac;
using namespace shapesac::pipelines;

struct GroundFrame {
    sim::DatasetSample sample;
    GroundNormalOptions options;
    GroundFrame() {
        const sim::LidarSequence seq = sim::lidar_run_sequence(2024, 0, 40);  // A_hallway
        sample = sim::make_lidar_sample(seq, 10, 2024, 10);
        // The previous frame's normal: the truth 3 degrees off (one frame of rolling).
        const Eigen::Vector3d n = *sample.truth.ground_normal;
        options.prev_normal = Eigen::AngleAxisd(3.0 * 3.14159265358979323846 / 180.0, n.unitOrthogonal()) * n;
        options.gravity = sample.truth.gravity;
    }
};

const GroundFrame& frame() {
    static const GroundFrame f;
    return f;
}

const GroundFilter kFilters[3] = {GroundFilter::None, GroundFilter::Geometric, GroundFilter::KdTree};
const GroundSubCloud kSubClouds[2] = {GroundSubCloud::Geometric, GroundSubCloud::Knn};
const GroundMethod kMethods[4] = {GroundMethod::Lsf, GroundMethod::Pca, GroundMethod::Ransac, GroundMethod::Rht};

void run(benchmark::State& state, const GroundNormalOptions& o) {
    const GroundFrame& f = frame();
    GroundSubCloudBuilder builder;
    GroundNormalResult r;
    for (auto _ : state) {
        r = estimate_ground_normal(f.sample.cloud, o, builder);
        benchmark::DoNotOptimize(r.normal);
    }
    const Eigen::Vector3d t = *f.sample.truth.ground_normal;
    state.counters["points"] = double(f.sample.cloud.size());
    state.counters["subcloud"] = double(r.subcloud_points);
    state.counters["err_deg"] = std::atan2(r.normal.cross(t).norm(), r.normal.dot(t)) * 180.0 / 3.14159265358979323846;
    state.counters["failed"] = r.failed ? 1.0 : 0.0;
}

void BM_GroundGeoGeoRansac(benchmark::State& state) { run(state, frame().options); }
BENCHMARK(BM_GroundGeoGeoRansac)->Unit(benchmark::kMicrosecond);

void BM_GroundGeoGeoRansacPaperOrder(benchmark::State& state) {
    GroundNormalOptions o = frame().options;
    o.crop_before_downsampling = false;
    run(state, o);
}
BENCHMARK(BM_GroundGeoGeoRansacPaperOrder)->Unit(benchmark::kMicrosecond);

// Args: combination index (filter * 2 + sub-cloud), method index.
void BM_GroundCombination(benchmark::State& state) {
    GroundNormalOptions o = frame().options;
    o.filter = kFilters[state.range(0) / 2];
    o.subcloud = kSubClouds[state.range(0) % 2];
    o.method = kMethods[state.range(1)];
    state.SetLabel(std::string(to_string(o.filter)) + "-" + to_string(o.subcloud) + " " + to_string(o.method));
    run(state, o);
}
BENCHMARK(BM_GroundCombination)->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1, 2, 3}})->Unit(benchmark::kMicrosecond);

void BM_GroundPreprocess(benchmark::State& state) {
    GroundNormalOptions o = frame().options;
    o.filter = kFilters[state.range(0) / 2];
    o.subcloud = kSubClouds[state.range(0) % 2];
    state.SetLabel(std::string(to_string(o.filter)) + "-" + to_string(o.subcloud));
    const GroundFrame& f = frame();
    GroundSubCloudBuilder builder;
    std::size_t points = 0;
    for (auto _ : state) {
        const PointCloud sub = builder.build(f.sample.cloud, o, o.prev_normal);
        points = sub.size();
        benchmark::DoNotOptimize(sub.points().data());
    }
    state.counters["subcloud"] = double(points);
}
BENCHMARK(BM_GroundPreprocess)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

}  // namespace
