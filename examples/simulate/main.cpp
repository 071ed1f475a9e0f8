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
    bool no_pcd = false, no_png = false;
    app.add_option("--kind", kind, "tabletop, tabletop_tof or lidar")
        ->check(CLI::IsMember({"tabletop", "tabletop_tof", "tof", "lidar"}));
    app.add_option("--count", count, "number of scenes (frames)")->check(CLI::Range(std::uint64_t(1), std::uint64_t(10000000)));
    app.add_option("--seed", seed, "random seed (same seed, same files)");
    app.add_option("--out", out, "output folder (created if missing)")->required();
    app.add_flag("--no-pcd", no_pcd, "skip the PCD clouds");
    app.add_flag("--no-png", no_png, "skip the depth PNGs");
    CLI11_PARSE(app, argc, argv);
    try {
        shapesac::sim::DatasetWriteOptions opt;
        opt.write_pcd = !no_pcd;
        opt.write_png = !no_png;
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
