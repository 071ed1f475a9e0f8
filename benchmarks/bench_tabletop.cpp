// Paper 003's tabletop objects per simulated VGA Kinect frame (one core):
// the whole pipeline (table plane included) and the part after the table
// (Steps 3-5), for comparison with the issue's <= 5 ms target and paper 003's
// "1 scene per second" on a Core i3.
#include <benchmark/benchmark.h>

#include <shapesac/pipelines/tabletop_objects.hpp>
#include <shapesac/sim/dataset.hpp>

#include <algorithm>
#include <vector>

using namespace shapesac;

namespace {

const std::vector<sim::DatasetSample>& frames() {
    static const std::vector<sim::DatasetSample> f = [] {
        std::vector<sim::DatasetSample> v;
        for (std::uint64_t i = 0; i < 8; ++i) v.push_back(sim::make_sample(sim::DatasetKind::Tabletop, 2026, i, 8));
        return v;
    }();
    return f;
}

void BM_TabletopObjects_VgaFrame(benchmark::State& state) {
    const auto& f = frames();
    std::size_t k = 0, objects = 0, points = 0;
    for (auto _ : state) {
        const auto& s = f[k++ % f.size()];
        const auto r = pipelines::detect_tabletop_objects(s.cloud);
        objects += r.objects.size();
        points += s.cloud.size();
        benchmark::DoNotOptimize(r.objects.data());
    }
    state.counters["objects/frame"] = benchmark::Counter(double(objects) / double(state.iterations()));
    state.counters["points/frame"] = benchmark::Counter(double(points) / double(state.iterations()));
}
BENCHMARK(BM_TabletopObjects_VgaFrame)->Unit(benchmark::kMillisecond);

/// Steps 3-5 alone: the table plane's time is reported by the table benchmark.
void BM_TabletopObjects_AfterTable(benchmark::State& state) {
    const auto& f = frames();
    std::size_t k = 0;
    for (auto _ : state) {
        const std::size_t i = k++ % f.size();
        const auto r = pipelines::detect_tabletop_objects(f[i].cloud);
        benchmark::DoNotOptimize(r.objects.data());
        state.SetIterationTime(std::max(0.0, (r.elapsed_ms - r.table.elapsed_ms) / 1000.0));
    }
}
BENCHMARK(BM_TabletopObjects_AfterTable)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
