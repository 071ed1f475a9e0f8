// shapesac_table_plane — paper 000's table plane of one depth frame, or its
// Table 1 reproduced over a simulator dataset.
//
//   shapesac_table_plane FRAME.png|FRAME.pgm [--intrinsics FX,FY,CX,CY] [--depth-scale S]
//   shapesac_table_plane CLOUD.pcd
//       [--approach msac|prosac|prosac_algorithm3|...] [--gravity X,Y,Z] [--output TABLE.png]
//   shapesac_table_plane --evaluate DIR [--approaches a,b,...] [--limit N]
//
// DIR is a dataset written by `shapesac_simulate --kind tabletop` (or any
// folder in its format: scene_NNNNNN.json ground truth beside the depth PNG or
// the PCD). A detection is true by paper 000's rule (Sec. IV.B): the angle
// between the detected and the true table normal is below 5 degrees and the
// true centre of the table top lies on the detected plane (within 2 cm).
#include <shapesac/eval/progress.hpp>
#include <shapesac/eval/scene_metrics.hpp>
#include <shapesac/io/io.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/sim/dataset_scenes.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

using namespace shapesac;
namespace fs = std::filesystem;

namespace {

/// Any input the tools read (shapesac/io/read_input.hpp): a depth image
/// back-projected with the given intrinsics (paper 000, Eq. 2), PCD, PLY or KITTI.
PointCloud load_frame(const fs::path& file, const io::PinholeIntrinsics& k, double depth_scale) {
    return io::read_input(file, k, depth_scale).data.cloud;
}

/// Paper 000's figures: the frame in grey by depth, the table's inliers in red.
void write_overlay(const fs::path& file, const PointCloud& cloud, const std::vector<Index>& inliers) {
    if (!cloud.is_organized())
        detail::throw_invalid("--output needs an organized input (a depth image or an organized PCD); " + file.string() + " not written");
    const int w = cloud.width(), h = cloud.height();
    std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3, 0);
    for (Index i = 0; i < cloud.size(); ++i) {
        const float z = cloud.point(i).z();
        const auto g = std::uint8_t(std::clamp(255.0f - (z - 0.3f) * 80.0f, 40.0f, 255.0f));
        std::uint8_t* px = rgb.data() + 3 * std::size_t(cloud.source_index(i));
        px[0] = px[1] = px[2] = g;
    }
    for (const Index i : inliers) {
        std::uint8_t* px = rgb.data() + 3 * std::size_t(cloud.source_index(i));
        px[0] = std::uint8_t(std::min(255, px[0] / 3 + 200));
        px[1] = px[2] = std::uint8_t(px[1] / 4);
    }
    io::write_png_rgb(file, w, h, rgb);
}

/// One row of the reproduced Table 1.
struct Tally {
    pipelines::TableApproach approach;
    std::size_t true_all = 0, frames_all = 0;   ///< every scene with a table
    std::size_t true_rule = 0, frames_rule = 0; ///< scenes whose table holds >= 10 % of the points (paper 000's premise)
    std::size_t found = 0;
    std::vector<double> ms;
};


int evaluate(const fs::path& dir, const std::vector<pipelines::TableApproach>& approaches, std::size_t limit,
             const pipelines::TablePlaneOptions& base, bool use_gravity) {
    const std::vector<fs::path> scenes = sim::list_scene_files(dir, limit, "--evaluate");

    std::vector<Tally> rows;
    for (const auto a : approaches) rows.push_back(Tally{a, 0, 0, 0, 0, 0, {}});
    std::size_t near_wall = 0, with_chairs = 0, no_table = 0;
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        eval::print_progress(s, scenes.size());
        const sim::GroundTruth truth = sim::read_ground_truth(scenes[s].string());
        const PointCloud cloud = sim::read_scene_cloud(scenes[s], truth);
        if (!truth.table_plane) {
            ++no_table;
            continue;
        }
        near_wall += truth.environment == "near_wall";
        bool chairs = false;
        for (const auto& l : truth.labels) chairs = chairs || l.object_class == sim::ObjectClass::chair;
        with_chairs += chairs;
        const bool premise = double(truth.table_plane->visible_points) >= 0.1 * double(cloud.size());
        for (Tally& row : rows) {
            pipelines::TablePlaneOptions o = base;
            o.approach = row.approach;
            if (use_gravity) o.gravity = truth.gravity;
            const auto r = pipelines::detect_table_plane(cloud, o);
            row.ms.push_back(r.elapsed_ms);
            const bool ok = r.found() && eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()), truth);
            row.found += r.found();
            ++row.frames_all;
            row.true_all += ok;
            if (premise) {
                ++row.frames_rule;
                row.true_rule += ok;
            }
        }
    }
    eval::print_progress(scenes.size(), scenes.size());

    const std::size_t frames = rows.empty() ? 0 : rows.front().frames_all;
    std::printf("Table 1 (paper 000) on %s: %zu scenes with a table (%zu near a wall, %zu with chairs)%s\n", dir.string().c_str(),
                frames, near_wall, with_chairs, no_table ? (", " + std::to_string(no_table) + " without").c_str() : "");
    std::printf("true detection: normal within 5 deg of the truth and the true table centre within 2 cm of the plane\n");
    std::printf("%-30s %9s %13s %9s %9s | %8s %9s\n", "approach", "true (%)", "true, >=10%", "ms/frame", "total s", "paper %",
                "paper ms");
    for (const Tally& row : rows) {
        double total = 0;
        for (const double m : row.ms) total += m;
        const auto paper = pipelines::paper000_reported(row.approach);
        const double pct = row.frames_all ? 100.0 * double(row.true_all) / double(row.frames_all) : 0.0;
        const double pct_rule = row.frames_rule ? 100.0 * double(row.true_rule) / double(row.frames_rule) : 0.0;
        std::printf("%-30s %8.1f%% %7.1f%% %-4zu %9.2f %9.2f | %7.1f%% %9.0f\n", pipelines::paper_label(row.approach), pct, pct_rule,
                    row.frames_rule, row.ms.empty() ? 0.0 : total / double(row.ms.size()), total / 1000.0, paper.true_detection_percent,
                    paper.ms_per_frame());
    }
    std::printf("(\"true, >=10%%\": scenes whose table holds >= 10 %% of the points, paper 000's premise, count beside it;\n"
                " paper: MICA set, 800 Kinect frames, Core i5; ours: one core of this machine, the depth PNG to the plane)\n");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"The table plane of a depth frame (paper 000), or its Table 1 over a simulator dataset"};
    std::string input, evaluate_dir, output, approach_name = "default", approaches_csv;
    std::vector<double> intrinsics{525, 525, 319.5, 239.5};
    std::vector<double> gravity;
    double depth_scale = io::depth_scale_millimetres;
    std::size_t limit = 0;
    bool use_truth_gravity = false;
    pipelines::TablePlaneOptions options;
    app.add_option("input", input, "16-bit depth image (.png/.pgm) or organized cloud (.pcd)");
    app.add_option("--intrinsics", intrinsics, "FX,FY,CX,CY of a depth image (Kinect v1 when omitted)")->delimiter(',')->expected(4);
    app.add_option("--depth-scale", depth_scale, "metres per depth unit (0.001: millimetres)")->check(CLI::PositiveNumber);
    app.add_option("--approach", approach_name,
                   "default (constraints inside MSAC), baseline, least_squares, hough, ransac, mlesac, msac, prosac, prosac_algorithm3, lmeds");
    app.add_option("--gravity", gravity, "X,Y,Z gravity in the camera frame (the Kinect's accelerometer)")->delimiter(',')->expected(3);
    app.add_option("--output", output, "picture of the result (.png): the table's inliers in red");
    app.add_option("--seed", options.seed, "random seed");
    app.add_option("--threshold", options.threshold, "inlier distance, metres")->check(CLI::PositiveNumber);
    app.add_option("--min-share", options.min_scene_share, "share of the scene's points the table must hold (paper 000: 0.1)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--pixel-stride", options.pixel_stride, "depth frames: keep every N-th row and column")->check(CLI::Range(1, 16));
    app.add_option("--evaluate", evaluate_dir, "reproduce Table 1 over a dataset folder (shapesac_simulate --kind tabletop)");
    app.add_option("--approaches", approaches_csv, "--evaluate: comma-separated approaches (default: all of Table 1)");
    app.add_option("--limit", limit, "--evaluate: at most this many scenes");
    app.add_flag("--truth-gravity", use_truth_gravity, "--evaluate: give each approach the scene's true gravity (an accelerometer)");
    CLI11_PARSE(app, argc, argv);
    try {
        if (approach_name != "default") options.approach = pipelines::table_approach_from_string(approach_name);
        if (!gravity.empty()) options.gravity = Eigen::Vector3d(gravity[0], gravity[1], gravity[2]);
        options.validate();
        if (!evaluate_dir.empty()) {
            std::vector<pipelines::TableApproach> approaches;
            std::string rest = approaches_csv;
            while (!rest.empty()) {
                const auto comma = rest.find(',');
                approaches.push_back(pipelines::table_approach_from_string(rest.substr(0, comma)));
                rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
            }
            if (approaches.empty()) approaches = pipelines::all_table_approaches();
            return evaluate(evaluate_dir, approaches, limit, options, use_truth_gravity);
        }
        if (input.empty()) detail::throw_invalid("give an input frame or --evaluate DIR (see --help)");
        const io::PinholeIntrinsics k{intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3]};
        const PointCloud cloud = load_frame(input, k, depth_scale);
        const auto r = pipelines::detect_table_plane(cloud, options);
        std::printf("%s: %lld points, approach %s, %zu voxels, %zu regions\n", input.c_str(), static_cast<long long>(cloud.size()),
                    pipelines::to_string(r.approach), r.scene_points, r.regions);
        if (!r.found()) {
            std::printf("no table: %s (%.2f ms)\n", r.message.c_str(), r.elapsed_ms);
            return 2;
        }
        const Eigen::Vector3f n = r.plane->normal();
        std::printf("table: normal (%.4f, %.4f, %.4f), offset %.4f m, centroid (%.3f, %.3f, %.3f), %zu inliers, %.2f ms\n", n.x(), n.y(),
                    n.z(), r.plane->offset(), r.centroid.x(), r.centroid.y(), r.centroid.z(), r.inliers.size(), r.elapsed_ms);
        if (!output.empty()) write_overlay(output, cloud, r.inliers);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shapesac_table_plane: %s\n", e.what());
        return 1;
    }
}
