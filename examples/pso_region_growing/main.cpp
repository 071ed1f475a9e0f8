// shapesac_pso_region_growing — paper 001's plane detector, frame by frame.
//
//   shapesac_pso_region_growing [--frames N] [--seed S] [--ideal] [--paper] [--out DIR]
//   shapesac_pso_region_growing --input a.pcd b.png ... [--fx F --fy F --cx C --cy C --depth-scale M]
//
// Without --input: a simulated SR-3000 (176 x 144 ToF, shapesac::sim) looking at
// boxes on a table, N frames of fresh sensor noise. With --input: organized PCD
// clouds or 16-bit depth PNGs (back-projected with the given intrinsics).
// Prints per frame the planes, the objects (sets of planes, §III-E) and the
// time split into detection and extraction (as paper 001 reports it); writes
// one PNG per frame with every plane in its own colour (Figs. 7c and 8c) and
// one of the steady planes after Eq. 9; at the end, the plane switches per
// frame with and without the temporal integration.
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace shapesac;

/// A distinct colour per id (golden-ratio hue walk); black for none.
void colour_of(std::int32_t id, std::uint8_t* rgb) {
    if (id < 0) {
        rgb[0] = rgb[1] = rgb[2] = 0;
        return;
    }
    const double h = std::fmod(0.618033988749895 * double(id) + 0.1, 1.0) * 6.0;
    const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
    double r = 0, g = 0, b = 0;
    switch (int(h)) {
        case 0: r = 1, g = x; break;
        case 1: r = x, g = 1; break;
        case 2: g = 1, b = x; break;
        case 3: g = x, b = 1; break;
        case 4: r = x, b = 1; break;
        default: r = 1, b = x; break;
    }
    rgb[0] = std::uint8_t(55 + 200 * r);
    rgb[1] = std::uint8_t(55 + 200 * g);
    rgb[2] = std::uint8_t(55 + 200 * b);
}

void write_labels(const std::filesystem::path& file, int width, int height, const std::vector<std::int32_t>& labels) {
    std::vector<std::uint8_t> rgb(std::size_t(width) * std::size_t(height) * 3);
    for (std::size_t i = 0; i < labels.size(); ++i) colour_of(labels[i], &rgb[3 * i]);
    io::write_png_rgb(file, width, height, rgb);
}

/// Pixels whose id differs from the previous frame's (both frames with an id or not).
std::size_t switches(const std::vector<std::int32_t>& previous, const std::vector<std::int32_t>& now) {
    if (previous.size() != now.size()) return 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < now.size(); ++i) n += previous[i] != now[i];
    return n;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Paper 001: PSO-seeded region growing over the simplified plane detector"};
    int frames = 10;
    std::uint64_t seed = 1;
    bool ideal = false, paper = false;
    std::string out = "pso_region_growing_out";
    std::vector<std::string> inputs;
    io::PinholeIntrinsics k{200.0, 200.0, 87.5, 71.5};  // SR-3000 (sim::DepthCameraModel::sr3000)
    double depth_scale = io::depth_scale_millimetres;
    app.add_option("--frames", frames, "simulated frames")->check(CLI::Range(1, 100000));
    app.add_option("--seed", seed, "scene, noise and PSO seed");
    app.add_flag("--ideal", ideal, "simulate without sensor noise");
    app.add_flag("--paper", paper, "the paper's literal SPD (no smoothing; for smoothed or noise-free frames)");
    app.add_option("--out", out, "folder for the PNGs (created)");
    app.add_option("--input", inputs, "organized .pcd clouds or 16-bit depth .png images");
    app.add_option("--fx", k.fx, "depth PNG intrinsics");
    app.add_option("--fy", k.fy);
    app.add_option("--cx", k.cx);
    app.add_option("--cy", k.cy);
    app.add_option("--depth-scale", depth_scale, "metres per depth unit of the PNGs");
    CLI11_PARSE(app, argc, argv);
    try {
        std::filesystem::create_directories(out);
        // Frames: files, or a simulated SR-3000 sequence of one tabletop scene.
        std::vector<PointCloud> clouds;
        for (const auto& name : inputs) {
            const std::filesystem::path p(name);
            if (p.extension() == ".png") clouds.push_back(io::depth_to_cloud(io::read_png16(p), k, depth_scale));
            else clouds.push_back(io::read_pcd(p).cloud);
            if (!clouds.back().is_organized()) throw InvalidArgument(name + ": the cloud is not organized (width x height)");
        }
        const bool simulate = inputs.empty();
        Random rng(seed);
        sim::TabletopParams params;
        params.boxes_min = 2;
        params.boxes_max = 4;
        const auto scene = sim::make_tabletop_scene(rng, params);
        const auto camera = ideal ? sim::DepthCameraModel::sr3000().ideal() : sim::DepthCameraModel::sr3000();
        const int count = simulate ? frames : int(clouds.size());

        region::PsoPlaneDetectorOptions options =
            paper || (simulate && ideal) ? region::PsoPlaneDetectorOptions{} : region::PsoPlaneDetectorOptions::for_raw_tof();
        region::PsoPlaneDetector detector(options, seed);
        std::vector<std::int32_t> previous_raw, previous_steady;
        std::size_t raw_switches = 0, steady_switches = 0;
        double detection = 0, extraction = 0;
        for (int f = 0; f < count; ++f) {
            const PointCloud cloud = simulate ? sim::render(camera, scene.scene, scene.world_from_camera, rng).cloud : clouds[std::size_t(f)];
            const region::FrameResult r = detector.detect(cloud);
            detection += r.detection_ms;
            extraction += r.extraction_ms;
            std::printf("frame %3d: %2zu planes, %2zu objects, detection %.2f ms, extraction %.2f ms", f, r.planes.size(), r.objects.size(),
                        r.detection_ms, r.extraction_ms);
            if (!r.found()) std::printf("  (%s: %s)", to_string(r.stop_reason), r.message.c_str());
            std::printf("\n");
            for (std::size_t p = 0; p < r.planes.size(); ++p) {
                const auto& plane = r.planes[p];
                const Eigen::Vector3f n = plane.result.model->normal();
                std::printf("    plane %2zu: %5zu points, n = (%+.3f %+.3f %+.3f), rho = %.3f m, hull %.4f m^2, track %d\n", p,
                            plane.result.inliers.size(), n.x(), n.y(), n.z(), -plane.result.model->offset(),
                            plane.hull ? plane.hull->area : 0.0, plane.track);
            }
            for (std::size_t o = 0; o < r.objects.size(); ++o) {
                if (r.objects[o].size() < 2) continue;
                std::printf("    object:");
                for (const std::size_t p : r.objects[o]) std::printf(" %zu", p);
                std::printf("\n");
            }
            // Per-pixel track ids without Eq. 9 (this frame's detection) and with it (steady).
            std::vector<std::int32_t> raw(r.labels.size(), -1);
            for (std::size_t i = 0; i < raw.size(); ++i)
                if (r.labels[i] >= 0) raw[i] = r.planes[std::size_t(r.labels[i])].track;
            if (f > 0) {
                raw_switches += switches(previous_raw, raw);
                steady_switches += switches(previous_steady, r.steady);
            }
            previous_raw = raw;
            previous_steady = r.steady;
            char name[64];
            std::snprintf(name, sizeof name, "frame_%04d.png", f);
            write_labels(std::filesystem::path(out) / name, r.width, r.height, r.labels);
            std::snprintf(name, sizeof name, "frame_%04d_steady.png", f);
            write_labels(std::filesystem::path(out) / name, r.width, r.height, r.steady);
        }
        std::printf("mean over %d frames: detection %.2f ms, extraction %.2f ms\n", count, detection / count, extraction / count);
        if (count > 1)
            std::printf("pixel switches per frame: %.1f without Eq. 9, %.1f with Eq. 9 (steady planes)\n",
                        double(raw_switches) / (count - 1), double(steady_switches) / (count - 1));
        std::printf("pictures in %s/\n", out.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shapesac_pso_region_growing: %s\n", e.what());
        return 1;
    }
    return 0;
}
