// The pipelines on real frames recorded by others (../shared/data/real,
// MANIFEST.md there), beside the simulated rows of bench_table_plane.cpp and
// bench_region.cpp. A row whose file is absent skips with an error naming it.
//
//  * mOSD learn (45 Kinect table-top scenes, 640 x 480, label 1-9 = table);
//  * TUM RGB-D depth (an office with floor and desks, 640 x 480, metres = value / 5000);
//  * PCL's mug scene (textured stereo, 640 x 480);
//  * KITTI 000000 (Velodyne HDL-64E, 115k points, unorganized): region growing's
//    kd-tree path only; the depth-image pipelines need an organized frame.
#include "io/real_frame.hpp"

#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/spatial/kd_tree.hpp>

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace {

using namespace shapesac;

using shapesac::bench::real_frame;
using shapesac::bench::RealFrame;

/// All 45 mOSD learn scenes, or the first missing file.
const std::vector<const RealFrame*>& mosd_learn() {
    static const std::vector<const RealFrame*> all = [] {
        std::vector<const RealFrame*> v;
        for (int k = 0; k < 45; ++k) v.push_back(&real_frame("mosd-learn/learn" + std::to_string(k) + ".pcd"));
        return v;
    }();
    return all;
}

// ---- paper 000: the table plane ------------------------------------------

/// The defaults over the 45 mOSD learn scenes in turn; `found` and `pure` (inliers
/// >= 95 % table-labelled) are per frame.
void BM_TablePlane_Real_MOSD(benchmark::State& state) {
    for (const RealFrame* f : mosd_learn())
        if (!f->missing.empty()) return state.SkipWithError(f->missing.c_str());
    pipelines::TablePlaneOptions o;
    if (state.range(0) >= 0) o.approach = pipelines::all_table_approaches()[std::size_t(state.range(0))];
    state.SetLabel(pipelines::to_string(o.effective_approach()));
    std::size_t k = 0, found = 0, pure = 0;
    for (auto _ : state) {
        const RealFrame& f = *mosd_learn()[k++ % mosd_learn().size()];
        const auto r = pipelines::detect_table_plane(f.cloud, o);
        benchmark::DoNotOptimize(r.plane);
        found += r.found();
        state.PauseTiming();
        std::size_t on_table = 0;
        for (const Index i : r.inliers) on_table += f.labels[std::size_t(i)] >= 1 && f.labels[std::size_t(i)] <= 9;
        pure += r.found() && double(on_table) >= 0.95 * double(r.inliers.size());
        state.ResumeTiming();
    }
    state.counters["found"] = benchmark::Counter(double(found), benchmark::Counter::kAvgIterations);
    state.counters["pure"] = benchmark::Counter(double(pure), benchmark::Counter::kAvgIterations);
}
// -1: the defaults; 5: MSAC, 7: Algorithm 3, 2: 3-D Hough (Table 1's slowest row).
BENCHMARK(BM_TablePlane_Real_MOSD)->Arg(-1)->Arg(2)->Arg(7)->Unit(benchmark::kMillisecond);

/// The defaults on one real frame (PCL's mug scene; TUM's office, whose desks sit
/// below the camera at a low pitch).
void table_plane_on(benchmark::State& state, const char* relative) {
    const RealFrame& f = real_frame(relative);
    if (!f.missing.empty()) return state.SkipWithError(f.missing.c_str());
    std::size_t found = 0;
    for (auto _ : state) {
        const auto r = pipelines::detect_table_plane(f.cloud);
        benchmark::DoNotOptimize(r.plane);
        found += r.found();
    }
    state.counters["found"] = benchmark::Counter(double(found), benchmark::Counter::kAvgIterations);
    state.counters["points"] = double(f.cloud.size());
}
void BM_TablePlane_Real_Mug(benchmark::State& state) { table_plane_on(state, "pcl/table_scene_mug_stereo_textured.pcd"); }
BENCHMARK(BM_TablePlane_Real_Mug)->Unit(benchmark::kMillisecond);
void BM_TablePlane_Real_TUM(benchmark::State& state) { table_plane_on(state, "tum/TUM_depth.png"); }
BENCHMARK(BM_TablePlane_Real_TUM)->Unit(benchmark::kMillisecond);

// ---- paper 001: PSO-seeded region growing --------------------------------

/// Detection only (PSO + SPD + growing), one frame repeated (the swarm and W carry
/// over, as in a video), as BM_Region_Detection_VGA does on its simulated frame.
/// Arg 0: the paper's defaults; 1: for_raw_tof() (what shapesac_pso_region_growing
/// --input runs).
void region_detection_on(benchmark::State& state, const RealFrame& f) {
    if (!f.missing.empty()) return state.SkipWithError(f.missing.c_str());
    region::PsoPlaneDetectorOptions o =
        state.range(0) == 1 ? region::PsoPlaneDetectorOptions::for_raw_tof() : region::PsoPlaneDetectorOptions{};
    o.extract = false;
    o.synthesize = false;
    o.temporal_integration = false;
    state.SetLabel(state.range(0) == 1 ? "for_raw_tof" : "paper defaults");
    region::PsoPlaneDetector detector(o, 1);
    for (int k = 0; k < 3; ++k) detector.detect(f.cloud);  // warm: the swarm has seen the planes
    double detection = 0, planes = 0;
    for (auto _ : state) {
        const region::FrameResult r = detector.detect(f.cloud);
        benchmark::DoNotOptimize(r.planes.data());
        detection += r.detection_ms;
        planes += double(r.planes.size());
    }
    const double n = double(state.iterations());
    state.counters["detection_ms"] = detection / n;
    state.counters["planes"] = planes / n;
    state.counters["points"] = double(f.cloud.size());
}

void BM_Region_Detection_Real_MOSD(benchmark::State& state) {
    region_detection_on(state, real_frame("mosd-learn/learn" + std::to_string(state.range(1)) + ".pcd"));
}
// learn0: boxes; learn20: stacked boxes; learn30: occluded objects; learn40: cylinders.
BENCHMARK(BM_Region_Detection_Real_MOSD)
    ->ArgsProduct({{0, 1}, {0, 20, 30, 40}})
    ->ArgNames({"raw_tof", "learn"})
    ->Unit(benchmark::kMillisecond);

void BM_Region_Detection_Real_TUM(benchmark::State& state) { region_detection_on(state, real_frame("tum/TUM_depth.png")); }
BENCHMARK(BM_Region_Detection_Real_TUM)->Arg(0)->Arg(1)->ArgName("raw_tof")->Unit(benchmark::kMillisecond);

void BM_Region_Detection_Real_Mug(benchmark::State& state) {
    region_detection_on(state, real_frame("pcl/table_scene_mug_stereo_textured.pcd"));
}
BENCHMARK(BM_Region_Detection_Real_Mug)->Arg(0)->Arg(1)->ArgName("raw_tof")->Unit(benchmark::kMillisecond);

/// The unorganized path on a LiDAR frame: kd-tree, SPD from the 10 nearest
/// neighbours, growing over a 30 cm radius, from every point. The radius must
/// reach across the HDL-64E's rings (10-30 cm apart on the road near the car):
/// the nearest neighbours of a point lie on its own ring, along which nothing
/// grows.
void BM_Region_GrowKdTree_Real_KITTI(benchmark::State& state) {
    const RealFrame& f = real_frame("kitti/velodyne/000000.bin");
    if (!f.missing.empty()) return state.SkipWithError(f.missing.c_str());
    double regions = 0;
    for (auto _ : state) {
        const spatial::KdTree tree(f.cloud);
        const region::SpdField field = region::spd_field(f.cloud, tree);
        const region::KdTreeNeighbours query(tree, 0.3f);
        region::IndexOrder order(f.cloud.size());
        const region::PlaneRegions planes = region::grow_planes(query, f.cloud, field, order);
        regions += double(planes.regions.size());
    }
    state.counters["regions"] = regions / double(state.iterations());
    state.counters["points"] = double(f.cloud.size());
}
BENCHMARK(BM_Region_GrowKdTree_Real_KITTI)->Unit(benchmark::kMillisecond);

}  // namespace
