// Paper 001 (PSO-seeded region growing over the simplified plane detector):
// one simulated SR-3000 frame (176 x 144) through the detector facade, and
// SPD + region growing on a simulated Kinect frame (640 x 480).
// Targets: detection <= 1 ms and extraction <= 2 ms at 176 x 144,
// detection <= 10 ms at 640 x 480, one core (paper 001: 45 ms and 886 ms in MATLAB).
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <benchmark/benchmark.h>

namespace {

using namespace shapesac;
using namespace shapesac::region;

PointCloud tabletop_frame(const sim::DepthCameraModel& camera, std::uint64_t seed) {
    Random rng(seed);
    sim::TabletopParams params;
    params.boxes_min = 2;
    params.boxes_max = 3;
    const auto scene = sim::make_tabletop_scene(rng, params);
    return sim::render(camera, scene.scene, scene.world_from_camera, rng).cloud;
}

/// The facade on one frame per iteration (the swarm and W carry over, as in a video).
void run_detector(benchmark::State& state, const PointCloud& frame, const PsoPlaneDetectorOptions& options) {
    PsoPlaneDetector detector(options, 1);
    for (int k = 0; k < 3; ++k) detector.detect(frame);  // warm: the swarm has seen the planes
    double detection = 0, extraction = 0, synthesis = 0, integration = 0, planes = 0;
    for (auto _ : state) {
        const FrameResult r = detector.detect(frame);
        benchmark::DoNotOptimize(r.planes.data());
        detection += r.detection_ms;
        extraction += r.extraction_ms;
        synthesis += r.synthesis_ms;
        integration += r.integration_ms;
        planes += double(r.planes.size());
    }
    const double n = double(state.iterations());
    state.counters["detection_ms"] = detection / n;
    state.counters["extraction_ms"] = extraction / n;
    state.counters["synthesis_ms"] = synthesis / n;
    state.counters["integration_ms"] = integration / n;
    state.counters["planes"] = planes / n;
    state.counters["points"] = double(frame.size());
}

void BM_Region_Detector_SR3000_Ideal(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::sr3000().ideal(), 7);
    run_detector(state, frame, PsoPlaneDetectorOptions{});
}
BENCHMARK(BM_Region_Detector_SR3000_Ideal)->Unit(benchmark::kMillisecond);

void BM_Region_Detector_SR3000_RawTof(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::sr3000(), 7);
    run_detector(state, frame, PsoPlaneDetectorOptions::for_raw_tof());
}
BENCHMARK(BM_Region_Detector_SR3000_RawTof)->Unit(benchmark::kMillisecond);

/// Detection only (PSO + SPD + growing): its CPU time is the detection cost
/// on a loaded machine, where the wall-clock counters above also count waiting.
void BM_Region_Detection_SR3000_Ideal(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::sr3000().ideal(), 7);
    PsoPlaneDetectorOptions o;
    o.extract = false;
    o.synthesize = false;
    o.temporal_integration = false;
    run_detector(state, frame, o);
}
BENCHMARK(BM_Region_Detection_SR3000_Ideal)->Unit(benchmark::kMillisecond);

/// Detection only on the noisy SR-3000 frame with the raw-ToF preset (smoothing,
/// refits, the point-by-point walk).
void BM_Region_Detection_SR3000_RawTof(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::sr3000(), 7);
    PsoPlaneDetectorOptions o = PsoPlaneDetectorOptions::for_raw_tof();
    o.extract = false;
    o.synthesize = false;
    o.temporal_integration = false;
    run_detector(state, frame, o);
}
BENCHMARK(BM_Region_Detection_SR3000_RawTof)->Unit(benchmark::kMillisecond);

/// Detection only (PSO + SPD + growing) on a VGA frame.
void BM_Region_Detection_VGA(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::kinect_v1().ideal(), 7);
    PsoPlaneDetectorOptions o;
    o.extract = false;
    o.synthesize = false;
    o.temporal_integration = false;
    run_detector(state, frame, o);
}
BENCHMARK(BM_Region_Detection_VGA)->Unit(benchmark::kMillisecond);

/// The pieces on the VGA frame: SPD field, then growing from every point.
void BM_Region_SpdField_VGA(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::kinect_v1().ideal(), 7);
    const PixelGrid grid(frame);
    for (auto _ : state) {
        const SpdField field = spd_field(frame, grid);
        benchmark::DoNotOptimize(field.valid.data());
    }
    state.counters["points"] = double(frame.size());
}
BENCHMARK(BM_Region_SpdField_VGA)->Unit(benchmark::kMillisecond);

void BM_Region_GrowAll_VGA(benchmark::State& state) {
    static const PointCloud frame = tabletop_frame(sim::DepthCameraModel::kinect_v1().ideal(), 7);
    const PixelGrid grid(frame);
    const SpdField field = spd_field(frame, grid);
    const GridNeighbours query(grid);
    double regions = 0;
    for (auto _ : state) {
        IndexOrder order(frame.size());
        const PlaneRegions planes = grow_planes(query, frame, field, order);
        regions += double(planes.regions.size());
    }
    state.counters["regions"] = regions / double(state.iterations());
    state.counters["points"] = double(frame.size());
}
BENCHMARK(BM_Region_GrowAll_VGA)->Unit(benchmark::kMillisecond);

}  // namespace
