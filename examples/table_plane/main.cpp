// shapesac_table_plane — paper 000's table plane of one depth frame, or its
// Table 1 reproduced over a simulator dataset.
//
//   shapesac_table_plane FRAME.png|FRAME.pgm [--intrinsics FX,FY,CX,CY] [--depth-scale S]
//   shapesac_table_plane CLOUD.pcd
//       [--approach msac|prosac|prosac_algorithm3|...] [--gravity X,Y,Z] [--output TABLE.png]
//   shapesac_table_plane --evaluate DIR [--approaches a,b,...] [--limit N]
//   shapesac_table_plane --simulate N [--sim-seed S] [--sim-pitch MIN,MAX] [--sim-above MIN,MAX] [--sim-pan DEG]
//
// DIR is a dataset written by `shapesac_simulate --kind tabletop` (or any
// folder in its format: scene_NNNNNN.json ground truth beside the depth PNG or
// the PCD), or a folder of labelled PCDs (mOSD: label 1-9 = table; the true
// plane is fitted to the labelled points). --simulate draws the scenes in
// memory, with other seeds and wider camera ranges than the default dataset's.
// A detection is true by paper 000's rule (Sec. IV.B): the angle between the
// detected and the true table normal is below 5 degrees and the true centre of
// the table top lies on the detected plane (within 2 cm).
#include <shapesac/eval/progress.hpp>
#include <shapesac/eval/scene_metrics.hpp>
#include <shapesac/io/io.hpp>
#include <shapesac/pipelines/table_plane.hpp>
#include <shapesac/pipelines/table_plane/labelled_truth.hpp>
#include <shapesac/sim/dataset.hpp>
#include <shapesac/sim/dataset_scenes.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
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

/// One frame to judge: the cloud and what a true detection is on it.
struct EvalFrame {
    PointCloud cloud;
    bool has_table = false;
    Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d table_centre = Eigen::Vector3d::Zero();  ///< on the true plane: paper 000's "centre of the table"
    std::size_t table_points = 0;                            ///< visible table points (paper 000's premise: >= 10 %)
    bool near_wall = false, chairs = false;
    std::optional<Eigen::Vector3d> gravity;                  ///< simulated frames: the true gravity
    std::vector<std::uint32_t> labels;                       ///< real labelled frames: per point (mOSD: 1-9 = table)
};

/// One row of the reproduced Table 1.
struct Tally {
    pipelines::TableApproach approach;
    std::size_t true_all = 0, frames_all = 0;   ///< every scene with a table
    std::size_t true_rule = 0, frames_rule = 0; ///< scenes whose table holds >= 10 % of the points (paper 000's premise)
    std::size_t found = 0;
    std::size_t pure = 0;                       ///< labelled frames: found, and >= 95 % of the inliers carry a table label
    std::vector<double> ms;
};

/// Scenes of a simulator dataset folder (scene_NNNNNN.json beside the depth PNG or the PCD).
std::vector<EvalFrame> simulated_frames(const std::vector<fs::path>& scenes, std::size_t& no_table) {
    std::vector<EvalFrame> frames;
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        eval::print_progress(s, scenes.size(), " reading");
        const sim::GroundTruth truth = sim::read_ground_truth(scenes[s].string());
        if (!truth.table_plane) {
            ++no_table;
            continue;
        }
        EvalFrame f;
        f.cloud = sim::read_scene_cloud(scenes[s], truth);
        f.has_table = true;
        f.table_normal = truth.table_plane->normal;
        f.table_centre = truth.table_centre;
        f.table_points = truth.table_plane->visible_points;
        f.near_wall = truth.environment == "near_wall";
        for (const auto& l : truth.labels) f.chairs = f.chairs || l.object_class == sim::ObjectClass::Chair;
        f.gravity = truth.gravity;
        frames.push_back(std::move(f));
    }
    eval::print_progress(scenes.size(), scenes.size(), " reading");
    return frames;
}

/// Scenes drawn in memory (sim::make_sample), each back-projected from its
/// millimetre depth image as a dataset's PNG would be.
std::vector<EvalFrame> drawn_frames(std::size_t count, std::uint64_t seed, const sim::TabletopDatasetOptions& options,
                                    std::size_t& no_table) {
    std::vector<EvalFrame> frames;
    for (std::size_t i = 0; i < count; ++i) {
        eval::print_progress(i, count, " drawing");
        const sim::DatasetSample s = sim::make_sample(sim::DatasetKind::Tabletop, seed, i, count, options);
        if (!s.truth.table_plane) {
            ++no_table;
            continue;
        }
        EvalFrame f;
        const Eigen::Vector4d k = *s.truth.intrinsics;
        f.cloud = io::depth_to_cloud(io::DepthImage{s.width, s.height, s.depth_mm}, io::PinholeIntrinsics{k[0], k[1], k[2], k[3]});
        f.has_table = true;
        f.table_normal = s.truth.table_plane->normal;
        f.table_centre = s.truth.table_centre;
        f.table_points = s.truth.table_plane->visible_points;
        f.near_wall = s.truth.environment == "near_wall";
        for (const auto& l : s.truth.labels) f.chairs = f.chairs || l.object_class == sim::ObjectClass::Chair;
        f.gravity = s.truth.gravity;
        frames.push_back(std::move(f));
    }
    eval::print_progress(count, count, " drawing");
    return frames;
}

/// Labelled PCDs (mOSD: label 1-9 = table): the true plane from the labelled points.
std::vector<EvalFrame> labelled_frames(const std::vector<fs::path>& files, std::size_t& no_table) {
    std::vector<EvalFrame> frames;
    for (std::size_t k = 0; k < files.size(); ++k) {
        eval::print_progress(k, files.size(), " reading");
        io::CloudData data = io::read_pcd(files[k]);
        if (data.fields.label.size() != std::size_t(data.cloud.size()))
            detail::throw_invalid("--evaluate: " + files[k].string() + " has no label field (a labelled folder needs one per point)");
        const auto truth = pipelines::labelled_table_truth(data.cloud, data.fields.label);
        if (!truth) {
            ++no_table;
            continue;
        }
        EvalFrame f;
        f.cloud = std::move(data.cloud);
        f.has_table = true;
        f.table_normal = truth->normal;
        f.table_centre = truth->centre;
        for (const auto l : data.fields.label) f.table_points += l >= 1 && l <= 9;
        f.labels = std::move(data.fields.label);
        frames.push_back(std::move(f));
    }
    eval::print_progress(files.size(), files.size(), " reading");
    return frames;
}

/// The .pcd files of `dir` in a natural order (learn2 before learn10), at most `limit`.
std::vector<fs::path> pcd_files(const fs::path& dir, std::size_t limit) {
    auto files = sim::list_pcd_files(dir, limit, "--evaluate");
    if (files.empty()) detail::throw_invalid("--evaluate: " + dir.string() + " holds neither scene_*.json nor *.pcd files");
    return files;
}

int evaluate(const std::string& source, std::vector<EvalFrame> frames, std::size_t no_table,
             const std::vector<pipelines::TableApproach>& approaches, const pipelines::TablePlaneOptions& base, bool use_gravity,
             const std::string& per_frame_csv) {
    std::FILE* csv = nullptr;
    if (!per_frame_csv.empty()) {
        csv = std::fopen(per_frame_csv.c_str(), "w");
        if (!csv) detail::throw_invalid("--per-frame: cannot create " + per_frame_csv);
        std::fprintf(csv, "frame,approach,found,true,height_true,pitch_true_deg,table_share,offset,angle_to_truth_deg,centre_distance\n");
    }
    std::vector<Tally> rows;
    for (const auto a : approaches) rows.push_back(Tally{a, 0, 0, 0, 0, 0, 0, {}});
    std::size_t near_wall = 0, with_chairs = 0;
    const bool labelled = !frames.empty() && !frames.front().labels.empty();
    for (std::size_t s = 0; s < frames.size(); ++s) {
        eval::print_progress(s, frames.size());
        const EvalFrame& f = frames[s];
        near_wall += f.near_wall;
        with_chairs += f.chairs;
        const bool premise = double(f.table_points) >= 0.1 * double(f.cloud.size());
        for (Tally& row : rows) {
            pipelines::TablePlaneOptions o = base;
            o.approach = row.approach;
            if (use_gravity && f.gravity) o.gravity = f.gravity;
            const auto r = pipelines::detect_table_plane(f.cloud, o);
            row.ms.push_back(r.elapsed_ms);
            const bool ok = r.found() && eval::is_true_table_detection(r.plane->normal().cast<double>(), double(r.plane->offset()),
                                                                       f.table_normal, f.table_centre);
            if (csv) {
                // The truth in the detector's terms: the camera's height above the table and its pitch.
                const double h = std::abs(f.table_normal.dot(f.table_centre));
                const Eigen::Vector3d up = f.table_normal.dot(f.table_centre) < 0 ? f.table_normal : Eigen::Vector3d(-f.table_normal);
                const double pitch = std::acos(std::clamp(-up.y(), -1.0, 1.0)) * 180.0 / 3.14159265358979;
                double angle = -1, distance = -1, offset = 0;
                if (r.found()) {
                    const Eigen::Vector3d n = r.plane->normal().cast<double>();
                    angle = std::acos(std::min(1.0, std::abs(n.dot(f.table_normal)))) * 180.0 / 3.14159265358979;
                    distance = std::abs(n.dot(f.table_centre) + double(r.plane->offset()));
                    offset = double(r.plane->offset());
                }
                std::fprintf(csv, "%zu,%s,%d,%d,%.3f,%.1f,%.4f,%.3f,%.2f,%.3f\n", s, pipelines::to_string(row.approach), int(r.found()), int(ok), h,
                             pitch, double(f.table_points) / double(std::max<Index>(f.cloud.size(), 1)), offset, angle, distance);
            }
            row.found += r.found();
            ++row.frames_all;
            row.true_all += ok;
            if (premise) {
                ++row.frames_rule;
                row.true_rule += ok;
            }
            if (labelled && r.found() && !r.inliers.empty()) {
                std::size_t on_table = 0;
                for (const Index i : r.inliers) on_table += f.labels[std::size_t(i)] >= 1 && f.labels[std::size_t(i)] <= 9;
                row.pure += double(on_table) >= 0.95 * double(r.inliers.size());
            }
        }
    }
    eval::print_progress(frames.size(), frames.size());
    if (csv) std::fclose(csv);

    std::printf("Table 1 (paper 000) on %s: %zu frames with a table", source.c_str(), frames.size());
    if (!labelled) std::printf(" (%zu near a wall, %zu with chairs)", near_wall, with_chairs);
    if (no_table) std::printf(", %zu without", no_table);
    std::printf("\ntrue detection: normal within 5 deg of the truth and the true table centre within 2 cm of the plane%s\n",
                labelled ? " (truth: the plane of the points labelled table)" : "");
    std::printf("%-34s %7s %9s %13s %9s %9s | %8s %9s\n", "approach", "found", "true (%)", "true, >=10%", "ms/frame", "total s",
                "paper %", "paper ms");
    for (const Tally& row : rows) {
        double total = 0;
        for (const double m : row.ms) total += m;
        const auto paper = pipelines::paper000_reported(row.approach);
        const double pct = row.frames_all ? 100.0 * double(row.true_all) / double(row.frames_all) : 0.0;
        const double pct_rule = row.frames_rule ? 100.0 * double(row.true_rule) / double(row.frames_rule) : 0.0;
        std::printf("%-34s %7zu %8.1f%% %7.1f%% %-4zu %9.2f %9.2f | %7.1f%% %9.0f\n", pipelines::paper_label(row.approach), row.found,
                    pct, pct_rule, row.frames_rule, row.ms.empty() ? 0.0 : total / double(row.ms.size()), total / 1000.0,
                    paper.true_detection_percent, paper.ms_per_frame());
    }
    if (labelled) {
        std::printf("inliers >= 95 %% table-labelled (of the frames):");
        for (const Tally& row : rows) std::printf(" %s %zu", pipelines::to_string(row.approach), row.pure);
        std::printf("\n");
    }
    std::printf("(\"true, >=10%%\": frames whose table holds >= 10 %% of the points, paper 000's premise, count beside it;\n"
                " ms/frame: detect_table_plane's own time, from the cloud (Eq. 2) to the plane and its inliers, one core;\n"
                " reading and back-projecting the frame are not counted. Paper: MICA set, 800 Kinect frames, Core i5)\n");
    return 0;
}

/// "A,B" -> {A, B}.
std::pair<double, double> range_of(const std::vector<double>& v) { return {v.at(0), v.at(1)}; }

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
    std::vector<double> height_range;
    app.add_option("--height-range", height_range, "camera height above the table the plane may have, metres (MIN,MAX; default 0.3,1.0)")
        ->delimiter(',')
        ->expected(2);
    app.add_option("--pixel-stride", options.pixel_stride, "depth frames: keep every N-th row and column")->check(CLI::Range(1, 16));
    app.add_option("--evaluate", evaluate_dir,
                   "reproduce Table 1 over a dataset folder (shapesac_simulate --kind tabletop) or a folder of labelled PCDs "
                   "(mOSD: label 1-9 = table)");
    app.add_option("--approaches", approaches_csv, "--evaluate: comma-separated approaches (default: all of Table 1)");
    app.add_option("--limit", limit, "--evaluate: at most this many scenes");
    app.add_flag("--truth-gravity", use_truth_gravity, "--evaluate: give each approach the scene's true gravity (an accelerometer)");
    std::string per_frame;
    app.add_option("--per-frame", per_frame, "--evaluate, --simulate: write one CSV line per frame and approach to this file");
    std::size_t simulate = 0;
    std::uint64_t sim_seed = 2026;
    std::vector<double> sim_pitch{20, 50}, sim_above{0.4, 0.9};
    double sim_pan = 0;
    app.add_option("--simulate", simulate, "reproduce Table 1 over N tabletop scenes drawn in memory (as shapesac_simulate --kind tabletop)");
    app.add_option("--sim-seed", sim_seed, "--simulate: the dataset seed");
    app.add_option("--sim-pitch", sim_pitch, "--simulate: camera pitch range below the horizontal, degrees (MIN,MAX)")
        ->delimiter(',')
        ->expected(2);
    app.add_option("--sim-above", sim_above, "--simulate: camera height range above the table, metres (MIN,MAX)")->delimiter(',')->expected(2);
    app.add_option("--sim-pan", sim_pan, "--simulate: pan the camera by up to this many degrees (tables partly out of view)");
    CLI11_PARSE(app, argc, argv);
    try {
        if (approach_name != "default") options.approach = pipelines::table_approach_from_string(approach_name);
        if (!gravity.empty()) options.gravity = Eigen::Vector3d(gravity[0], gravity[1], gravity[2]);
        if (!height_range.empty()) std::tie(options.height_min, options.height_max) = range_of(height_range);
        options.validate();
        if (!evaluate_dir.empty() || simulate) {
            std::vector<pipelines::TableApproach> approaches;
            std::string rest = approaches_csv;
            while (!rest.empty()) {
                const auto comma = rest.find(',');
                approaches.push_back(pipelines::table_approach_from_string(rest.substr(0, comma)));
                rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
            }
            if (approaches.empty()) approaches = pipelines::all_table_approaches();
            std::size_t no_table = 0;
            if (simulate) {
                sim::TabletopDatasetOptions so;
                std::tie(so.scene.camera_pitch_min_deg, so.scene.camera_pitch_max_deg) = range_of(sim_pitch);
                std::tie(so.scene.camera_above_table_min, so.scene.camera_above_table_max) = range_of(sim_above);
                so.camera_pan_max_deg = sim_pan;
                so.validate();
                char source[160];
                std::snprintf(source, sizeof source, "%zu drawn scenes (seed %llu, pitch %g-%g deg, %g-%g m above the table, pan +-%g deg)",
                              simulate, static_cast<unsigned long long>(sim_seed), sim_pitch[0], sim_pitch[1], sim_above[0], sim_above[1],
                              sim_pan);
                auto frames = drawn_frames(simulate, sim_seed, so, no_table);
                return evaluate(source, std::move(frames), no_table, approaches, options, use_truth_gravity, per_frame);
            }
            std::error_code ec;
            if (!fs::is_directory(evaluate_dir, ec)) detail::throw_invalid("--evaluate: " + evaluate_dir + " is not a folder");
            bool has_scenes = false;
            for (const auto& e : fs::directory_iterator(evaluate_dir))
                has_scenes = has_scenes || (e.path().extension() == ".json" && e.path().stem().string().rfind("scene_", 0) == 0);
            auto frames = has_scenes ? simulated_frames(sim::list_scene_files(evaluate_dir, limit, "--evaluate"), no_table)
                                     : labelled_frames(pcd_files(evaluate_dir, limit), no_table);
            return evaluate(evaluate_dir, std::move(frames), no_table, approaches, options, use_truth_gravity, per_frame);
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
