// Paper 003's tabletop objects end to end (the table plane, the object
// points, the surfaces, the solids) on the real Kinect frames of the mOSD
// learn set, one frame per iteration in turn, each of the 45 once per run
// (the frames' times differ by a factor of three: a run that stopped short
// would leave the last, cylindric, scenes out). The row reports an error
// naming the file when ../shared/data/real is absent.
#include <shapesac/io/pcd.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace shapesac;

namespace {

struct MosdFrames {
    std::vector<PointCloud> clouds;
    std::string missing;
};

const MosdFrames& mosd_frames() {
    static const MosdFrames frames = [] {
        MosdFrames f;
        const char* env = std::getenv("SHAPESAC_DATA");
        const std::filesystem::path dir = std::filesystem::path(env ? env : SHAPESAC_DATA_DIR) / "mosd-learn";
        for (int k = 0; k < 45; ++k) {
            const auto path = dir / ("learn" + std::to_string(k) + ".pcd");
            if (!std::filesystem::exists(path)) {
                f.missing = "real data absent: " + path.string();
                return f;
            }
            f.clouds.push_back(io::read_pcd(path).cloud);
        }
        return f;
    }();
    return frames;
}

void BM_TabletopObjects_Real_MOSD(benchmark::State& state) {
    const MosdFrames& f = mosd_frames();
    if (!f.missing.empty()) return state.SkipWithError(f.missing.c_str());
    std::size_t k = 0, objects = 0;
    for (auto _ : state) {
        const auto r = pipelines::detect_tabletop_objects(f.clouds[k++ % f.clouds.size()]);
        benchmark::DoNotOptimize(r.objects.data());
        objects += r.objects.size();
    }
    state.counters["objects"] = benchmark::Counter(double(objects), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TabletopObjects_Real_MOSD)->Iterations(45)->Unit(benchmark::kMillisecond);

}  // namespace
