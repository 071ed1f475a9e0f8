#include "simulate_command.hpp"

#include "json_writing.hpp"

#include <shapesac/core/result.hpp>
#include <shapesac/sim/dataset_writer.hpp>

#include <cstdio>
#include <filesystem>

namespace shapesac::cli {

CLI::App* SimulateCommand::attach(CLI::App& parent) {
    CLI::App* app = parent.add_subcommand("simulate", "write a simulated dataset with ground truth (tabletop Kinect, SR-3000 or LiDAR frames)");
    app->add_option("--kind", kind, "tabletop (Kinect v1, papers 000/003), tabletop_tof (SR-3000, paper 001) or lidar (paper 002)")
        ->check(CLI::IsMember({"tabletop", "tabletop_tof", "tof", "lidar"}));
    app->add_option("--count", count, "number of scenes (frames), default 1")->check(CLI::Range(std::uint64_t(1), std::uint64_t(10000000)));
    app->add_option("--seed", seed, "random seed (same seed, same files; default 1)");
    app->add_option("--out", out, "output folder (created if missing)")->required();
    app->add_flag("--no-pcd", no_pcd, "skip the PCD clouds");
    app->add_flag("--no-png", no_png, "skip the depth PNGs");
    app->add_flag("--json", json, "print what was written as one JSON document");
    return app;
}

int SimulateCommand::run() const {
    sim::DatasetWriteOptions opt;
    opt.write_pcd = !no_pcd;
    opt.write_png = !no_png;
    const Stopwatch clock;
    sim::write_dataset(out, count, seed, kind, opt);
    const double ms = clock.elapsed_ms();
    const std::filesystem::path folder(out);
    nlohmann::json scenes = nlohmann::json::array();
    for (std::uint64_t i = 0; i < count; ++i) {
        const std::string stem = sim::scene_stem(i);
        nlohmann::json s{{"truth", (folder / (stem + ".json")).string()}};
        if (opt.write_pcd) s["pcd"] = (folder / (stem + ".pcd")).string();
        if (opt.write_png && std::filesystem::exists(folder / (stem + ".png"))) s["png"] = (folder / (stem + ".png")).string();
        scenes.push_back(s);
    }
    if (json) {
        print_json_line({{"out", out}, {"kind", kind}, {"count", count}, {"seed", seed}, {"scenes", scenes}, {"time_ms", ms}});
    } else {
        std::printf("wrote %llu %s scene(s) to %s in %.2f s (first: %s)\n", static_cast<unsigned long long>(count), kind.c_str(), out.c_str(),
                    ms / 1000.0, scenes.front().value("png", scenes.front().value("pcd", scenes.front()["truth"].get<std::string>())).c_str());
    }
    return 0;
}

}  // namespace shapesac::cli
