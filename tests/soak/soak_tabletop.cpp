// Soak test (issue 12, CTest label `soak`, built only with -DSHAPESAC_SOAK=ON):
// the tabletop pipeline over 10,000 simulated Kinect frames, as a robot runs
// it for hours, checking that memory stays flat.
//
// 20 random tabletop scenes, each watched for 50 consecutive frames with fresh
// sensor noise, in a cycle of 1,000 frames repeated ten times, rendered into
// one reused frame buffer. The pipeline is paper 003's detect_tabletop_objects
// when its header is present, else paper 000's detect_table_plane. The first
// cycle is the warm-up: every scene, so every buffer size and allocation
// pattern, has been seen once. Then the resident set size (/proc/self/statm)
// is sampled at the end of every cycle, and with glibc also the heap's live bytes
// (mallinfo2, which fragmentation and trimming do not move). The test fails
// when the RSS grows by more than 8 MiB from the first sample to the last (a
// leak of 1 KiB per frame would add 9 MiB), the live heap by more than 1 MiB,
// or when the pipeline stops finding tables (garbage is no soak pass either).
//
//   cmake -S . -B build -DSHAPESAC_SOAK=ON && cmake --build build --target shapesac_soak
//   ctest --test-dir build -L soak --output-on-failure        # or: build/tests/shapesac_soak [frames]
#if __has_include(<shapesac/pipelines/tabletop_objects.hpp>)
#include <shapesac/pipelines/tabletop_objects.hpp>
#define SHAPESAC_SOAK_OBJECTS 1
#else
#include <shapesac/pipelines/table_plane.hpp>
#define SHAPESAC_SOAK_OBJECTS 0
#endif
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <unistd.h>
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
#include <malloc.h>
#define SHAPESAC_SOAK_MALLINFO 1
#else
#define SHAPESAC_SOAK_MALLINFO 0
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

/// Resident set size in bytes (the second field of /proc/self/statm, in pages).
double resident_bytes() {
    std::ifstream statm("/proc/self/statm");
    long size = 0, resident = 0;
    statm >> size >> resident;
    return double(resident) * double(sysconf(_SC_PAGESIZE));
}

/// Bytes the program holds on the heap (glibc's arena and mmapped chunks in use); -1 unknown.
double heap_live_bytes() {
#if SHAPESAC_SOAK_MALLINFO
    const struct mallinfo2 m = mallinfo2();
    return double(m.uordblks) + double(m.hblkhd);
#else
    return -1.0;
#endif
}

constexpr double kMiB = 1024.0 * 1024.0;

}  // namespace

int main(int argc, char** argv) {
    using namespace shapesac;
    const long frames = argc > 1 ? std::atol(argv[1]) : 10000;
    constexpr long kScenes = 20, kFramesPerScene = 50, kWarmup = kScenes * kFramesPerScene;
    // Once per cycle, on its last frame: the same scene each time, so the live
    // heap (which holds the current frame's cloud) is compared like for like.
    constexpr long kSampleEvery = kWarmup;
    constexpr double kMaxGrowthMiB = 8.0, kMaxHeapGrowthMiB = 1.0;
    // Some random scenes hide the table below paper 000's 10 % rule; most do not.
    constexpr double kMinTableShare = 0.5;
    if (frames <= kWarmup) {
        std::fprintf(stderr, "soak: need more than %ld frames (got %ld)\n", kWarmup, frames);
        return 2;
    }
    const sim::DepthCameraModel camera = sim::DepthCameraModel::kinect_v1();
    sim::CameraFrame frame;
    Random scene_rng(20261213), noise_rng(7);
    std::vector<sim::TabletopScene> scenes;
    for (long k = 0; k < kScenes; ++k) scenes.push_back(sim::make_tabletop_scene(scene_rng));
    std::vector<double> samples, heap;
    long tables = 0, objects = 0;
    double pipeline_ms = 0.0;
    for (long f = 0; f < frames; ++f) {
        const sim::TabletopScene& scene = scenes[std::size_t((f / kFramesPerScene) % kScenes)];
        sim::render(camera, scene.scene, scene.world_from_camera, noise_rng, frame);
#if SHAPESAC_SOAK_OBJECTS
        const auto r = pipelines::detect_tabletop_objects(frame.cloud);
        tables += r.table.found();
        objects += long(r.objects.size());
        pipeline_ms += r.elapsed_ms;
#else
        const auto r = pipelines::detect_table_plane(frame.cloud);
        tables += r.found();
        pipeline_ms += r.elapsed_ms;
#endif
        if (f + 1 >= kWarmup && (f + 1) % kSampleEvery == 0) {
            samples.push_back(resident_bytes());
            heap.push_back(heap_live_bytes());
            std::printf("soak: frame %6ld  rss %8.2f MiB  heap %8.2f MiB  tables %ld  objects %ld  pipeline %.2f ms/frame\n", f + 1,
                        samples.back() / kMiB, heap.back() / kMiB, tables, objects, pipeline_ms / double(f + 1));
            std::fflush(stdout);
        }
    }
    const double growth = (samples.back() - samples.front()) / kMiB;
    const double heap_growth = (heap.back() - heap.front()) / kMiB;
    double peak = 0.0;
    for (const double s : samples) peak = std::max(peak, s);
    const double table_share = double(tables) / double(frames);
    std::printf("soak: %s over %ld frames; rss %.2f -> %.2f MiB (peak %.2f), growth %.2f MiB (limit %.1f); "
                "heap growth %.3f MiB (limit %.1f); tables in %.1f %% of frames\n",
                SHAPESAC_SOAK_OBJECTS ? "detect_tabletop_objects" : "detect_table_plane", frames, samples.front() / kMiB,
                samples.back() / kMiB, peak / kMiB, growth, kMaxGrowthMiB, heap_growth, kMaxHeapGrowthMiB, 100.0 * table_share);
    bool ok = true;
    if (growth > kMaxGrowthMiB) {
        std::printf("soak: FAIL memory grew by %.2f MiB after the warm-up\n", growth);
        ok = false;
    }
    if (SHAPESAC_SOAK_MALLINFO && heap_growth > kMaxHeapGrowthMiB) {
        std::printf("soak: FAIL the live heap grew by %.3f MiB after the warm-up\n", heap_growth);
        ok = false;
    }
    if (table_share < kMinTableShare) {
        std::printf("soak: FAIL the table was found in only %.1f %% of frames\n", 100.0 * table_share);
        ok = false;
    }
    return ok ? 0 : 1;
}
