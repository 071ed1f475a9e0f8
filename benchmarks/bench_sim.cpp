// Simulator speed: one VGA Kinect frame of a tabletop room, one SR-3000
// frame, one XT32 LiDAR frame in a rolling sphere, and a whole dataset sample
// (scene building + render + ground truth, no file I/O).
#include <shapesac/sim/dataset.hpp>

#include <benchmark/benchmark.h>

using namespace shapesac;
using namespace shapesac::sim;

namespace {

void BM_SimRenderKinectVGA(benchmark::State& state) {
    Random rng(42);
    const TabletopScene ts = make_tabletop_scene(rng);
    DepthCameraModel cam = DepthCameraModel::kinect_v1();
    if (state.range(0) == 0) cam = cam.ideal();
    CameraFrame frame;
    for (auto _ : state) {
        render(cam, ts.scene, ts.world_from_camera, rng, frame);
        benchmark::DoNotOptimize(frame.cloud.size());
    }
    state.counters["points"] = double(frame.cloud.size());
    state.counters["primitives"] = double(ts.scene.size());
    state.SetLabel(state.range(0) ? "noisy" : "ideal");
}
BENCHMARK(BM_SimRenderKinectVGA)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_SimRenderSR3000(benchmark::State& state) {
    Random rng(42);
    const TabletopScene ts = make_tabletop_scene(rng);
    const DepthCameraModel cam = DepthCameraModel::sr3000();
    CameraFrame frame;
    for (auto _ : state) {
        render(cam, ts.scene, ts.world_from_camera, rng, frame);
        benchmark::DoNotOptimize(frame.cloud.size());
    }
    state.counters["points"] = double(frame.cloud.size());
}
BENCHMARK(BM_SimRenderSR3000)->Unit(benchmark::kMillisecond);

void BM_SimRenderLidarXT32(benchmark::State& state) {
    Random rng(42);
    LidarSequenceParams prm;
    prm.frames = 20;
    const LidarSequence seq = make_lidar_sequence(LidarEnvironment(state.range(0)), rng, prm);
    const Scene scene = seq.scene_at(10);
    const LidarModel lidar = LidarModel::hesai_xt32();
    LidarFrame frame;
    for (auto _ : state) {
        render(lidar, scene, seq.frames[10].world_from_sensor, rng, frame);
        benchmark::DoNotOptimize(frame.cloud.size());
    }
    state.counters["points"] = double(frame.cloud.size());
    state.SetLabel(to_string(LidarEnvironment(state.range(0))));
}
BENCHMARK(BM_SimRenderLidarXT32)->DenseRange(0, kLidarEnvironmentCount - 1)->Unit(benchmark::kMillisecond);

void BM_SimDatasetSample(benchmark::State& state) {
    const DatasetKind kind = DatasetKind(state.range(0));
    std::uint64_t i = 0;
    for (auto _ : state) {
        const DatasetSample s = make_sample(kind, 1, i % 1000, 1000);
        benchmark::DoNotOptimize(s.cloud.size());
        ++i;
    }
    state.SetLabel(to_string(kind));
}
BENCHMARK(BM_SimDatasetSample)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
