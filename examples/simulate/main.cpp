// shapesac_simulate — write a simulated dataset with exact ground truth.
//
//   shapesac_simulate --kind tabletop|tabletop_tof|lidar --count N --seed S --out DIR
//
// tabletop: Kinect v1 kitchen-table scenes (papers 000, 003); tabletop_tof: the
// same seen by an SR-3000 (paper 001); lidar: paper 002's experiments A - H as
// rolling-sphere sequences. See docs/simulator.md for the file format.
#include <shapesac/sim/dataset_writer.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    CLI::App app{"Write a simulated point-cloud dataset with ground truth (shapesac::sim)"};
    std::string kind = "tabletop";
    std::uint64_t count = 10;
    std::uint64_t seed = 1;
    std::string out;
    bool no_pcd = false, no_png = false, cluttered = false;
    app.add_option("--kind", kind, "tabletop, tabletop_tof or lidar")
        ->check(CLI::IsMember({"tabletop", "tabletop_tof", "tof", "lidar"}));
    app.add_option("--count", count, "number of scenes (frames)")->check(CLI::Range(std::uint64_t(1), std::uint64_t(10000000)));
    app.add_option("--seed", seed, "random seed (same seed, same files)");
    app.add_option("--out", out, "output folder (created if missing)")->required();
    app.add_flag("--no-pcd", no_pcd, "skip the PCD clouds");
    app.add_flag("--no-png", no_png, "skip the depth PNGs");
    app.add_flag("--cluttered", cluttered,
                 "tabletop: harder scenes than paper 003's: objects that may touch, 0-1 lying cylinders, a box on a box, 1-2 balls or blobs");
    CLI11_PARSE(app, argc, argv);
    try {
        shapesac::sim::DatasetWriteOptions opt;
        opt.write_pcd = !no_pcd;
        opt.write_png = !no_png;
        if (cluttered) {
            auto& sc = opt.tabletop.scene;
            sc.object_gap = 0.0;
            sc.lying_cylinders_max = 1;
            sc.stacked_boxes_max = 1;
            sc.distractors_min = 1;
            sc.distractors_max = 2;
        }
        const auto t0 = std::chrono::steady_clock::now();
        shapesac::sim::write_dataset(out, count, seed, kind, opt);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("wrote %llu %s scenes to %s in %.2f s\n", static_cast<unsigned long long>(count), kind.c_str(), out.c_str(), s);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shapesac_simulate: %s\n", e.what());
        return 1;
    }
    return 0;
}
