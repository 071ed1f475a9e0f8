// I/O benchmarks: a VGA binary_compressed PCD and a 16-bit PNG depth frame
// read from disk, depth -> organized cloud on VGA (target <= 1 ms, one core),
// and the real mug scene when ../shared/data/real is present.
#include <benchmark/benchmark.h>
#include <shapesac/core/random.hpp>
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>

#include <cmath>
#include <filesystem>

using namespace shapesac;
using namespace shapesac::io;

namespace {

// A synthetic Kinect-like VGA frame: a floor and a wall, 1/8 of the pixels
// missing, depth in millimetres with a little noise.
DepthImage synthetic_frame() {
    Random rng(2026);
    DepthImage d;
    d.width = 640;
    d.height = 480;
    d.pixels.resize(640 * 480);
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
            double z = v > 300 ? 1200.0 * 180.0 / double(v - 300 + 40) : 3000.0;
            z += rng.normal(0, 3);
            d.pixels[std::size_t(v) * 640 + std::size_t(u)] = rng.uniform_index(8) == 0 ? 0 : std::uint16_t(std::lround(z));
        }
    return d;
}

const std::filesystem::path& pcd_file() {
    static const std::filesystem::path file = [] {
        const auto f = std::filesystem::temp_directory_path() / "shapesac_bench_vga.pcd";
        const DepthImage d = synthetic_frame();
        PointFields fields;
        const PointCloud c = depth_to_cloud(d, PinholeIntrinsics{});
        fields.rgba.assign(c.size(), 0xff808080u);
        write_pcd(f, c, fields, PcdEncoding::BinaryCompressed);
        return f;
    }();
    return file;
}

const std::filesystem::path& png_file() {
    static const std::filesystem::path file = [] {
        const auto f = std::filesystem::temp_directory_path() / "shapesac_bench_vga_depth.png";
        write_png16(f, synthetic_frame());
        return f;
    }();
    return file;
}

void BM_read_pcd_vga_binary_compressed(benchmark::State& state) {
    const auto& f = pcd_file();
    for (auto _ : state) {
        CloudData d = read_pcd(f);
        benchmark::DoNotOptimize(d.cloud.points().data());
    }
    state.counters["bytes"] = double(std::filesystem::file_size(f));
}
BENCHMARK(BM_read_pcd_vga_binary_compressed)->Unit(benchmark::kMillisecond);

void BM_write_pcd_vga_binary_compressed(benchmark::State& state) {
    const PointCloud c = depth_to_cloud(synthetic_frame(), PinholeIntrinsics{});
    for (auto _ : state) {
        std::string s = encode_pcd(c, {}, PcdEncoding::BinaryCompressed);
        benchmark::DoNotOptimize(s.data());
    }
}
BENCHMARK(BM_write_pcd_vga_binary_compressed)->Unit(benchmark::kMillisecond);

void BM_read_png16_vga(benchmark::State& state) {
    const auto& f = png_file();
    for (auto _ : state) {
        DepthImage d = read_png16(f);
        benchmark::DoNotOptimize(d.pixels.data());
    }
    state.counters["bytes"] = double(std::filesystem::file_size(f));
}
BENCHMARK(BM_read_png16_vga)->Unit(benchmark::kMillisecond);

void BM_depth_to_cloud_vga(benchmark::State& state) {
    const DepthImage d = synthetic_frame();
    for (auto _ : state) {
        PointCloud c = depth_to_cloud(d, PinholeIntrinsics{});
        benchmark::DoNotOptimize(c.points().data());
    }
    state.SetItemsProcessed(state.iterations() * 640 * 480);
}
BENCHMARK(BM_depth_to_cloud_vga)->Unit(benchmark::kMicrosecond);

// Holes as a Kinect makes them: in clusters (shadow bands behind edges,
// blocks of unreturned light), about 1 in 6 pixels, rather than scattered.
void BM_depth_to_cloud_vga_clustered_holes(benchmark::State& state) {
    DepthImage d = synthetic_frame();
    for (int v = 0; v < d.height; ++v)
        for (int u = 0; u < d.width; ++u) {
            std::uint16_t& px = d.pixels[std::size_t(v) * std::size_t(d.width) + std::size_t(u)];
            const bool shadow = (u % 97) < 3, block = (u / 40 + v / 30) % 7 == 0;
            px = (shadow || block) ? 0 : std::uint16_t(px ? px : 1500);
        }
    for (auto _ : state) {
        PointCloud c = depth_to_cloud(d, PinholeIntrinsics{});
        benchmark::DoNotOptimize(c.points().data());
    }
    state.SetItemsProcessed(state.iterations() * 640 * 480);
}
BENCHMARK(BM_depth_to_cloud_vga_clustered_holes)->Unit(benchmark::kMicrosecond);

void BM_read_pcd_real_mug_scene(benchmark::State& state) {
    const auto f = std::filesystem::path(SHAPESAC_DATA_DIR) / "pcl/table_scene_mug_stereo_textured.pcd";
    if (!std::filesystem::exists(f)) {
        state.SkipWithError("real data not found");
        return;
    }
    for (auto _ : state) {
        CloudData d = read_pcd(f);
        benchmark::DoNotOptimize(d.cloud.points().data());
    }
}
BENCHMARK(BM_read_pcd_real_mug_scene)->Unit(benchmark::kMillisecond);

}  // namespace
