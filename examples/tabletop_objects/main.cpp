// shapesac_tabletop_objects — paper 003's cups and boxes on the table of one
// depth frame, or its Table I reproduced over a simulator dataset.
//
//   shapesac_tabletop_objects FRAME.png|FRAME.pgm [--intrinsics FX,FY,CX,CY] [--depth-scale S]
//   shapesac_tabletop_objects CLOUD.pcd [--gravity X,Y,Z] [--output OBJECTS.png]
//   shapesac_tabletop_objects --evaluate DIR [--scenes N] [--limit N]
//
// DIR is a dataset written by `shapesac_simulate --kind tabletop` (or any
// folder in its format: scene_NNNNNN.json ground truth beside the depth PNG or
// the PCD). Matching (eval/object_detection.hpp): a detection is true when it
// has the class of a true object whose centre lies within 5 cm of it in the
// table plane, one to one; every object with a rendered point counts (a
// missed one is a miss; --min-visible N leaves out objects with fewer than N
// rendered points). Labelled real frames (PCDs with mOSD's per-point labels)
// are judged by the points instead (eval/labelled_detection.hpp). Table I's rows are
// the dataset split into --scenes consecutive blocks, as paper 003 groups its
// 911 frames into 5 scenes.
#include <shapesac/eval/labelled_detection.hpp>
#include <shapesac/eval/object_detection.hpp>
#include <shapesac/eval/progress.hpp>
#include <shapesac/io/io.hpp>
#include <shapesac/pipelines/tabletop_objects.hpp>
#include <shapesac/sim/dataset_scenes.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <map>
#include <filesystem>
#include <limits>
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

/// The frame in grey by depth, the table red (as in the papers' figures), each cylinder a green, each box a blue.
void write_overlay(const fs::path& file, const PointCloud& cloud, const pipelines::TabletopObjectsResult& r) {
    if (!cloud.is_organized())
        detail::throw_invalid("--output needs an organized input (a depth image or an organized PCD); " + file.string() + " not written");
    const int w = cloud.width(), h = cloud.height();
    std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3, 0);
    const auto px = [&](Index i) { return rgb.data() + 3 * std::size_t(cloud.source_index(i)); };
    for (Index i = 0; i < cloud.size(); ++i) {
        const auto g = std::uint8_t(std::clamp(255.0f - (cloud.point(i).z() - 0.3f) * 80.0f, 40.0f, 255.0f));
        std::uint8_t* p = px(i);
        p[0] = p[1] = p[2] = g;
    }
    for (const Index i : r.table.inliers) {
        std::uint8_t* p = px(i);
        p[0] = std::uint8_t(std::min(255, p[0] / 3 + 200));
        p[1] = p[2] = std::uint8_t(p[1] / 4);
    }
    // Each object its own shade: boxes blue, cylinders green, lighter and darker by index.
    for (std::size_t k = 0; k < r.objects.size(); ++k) {
        const auto& o = r.objects[k];
        const bool cylinder = o.shape == pipelines::SolidShape::Cylinder;
        const auto shade = std::uint8_t(40 + (k * 97) % 160);
        for (const Index i : o.indices) {
            std::uint8_t* p = px(i);
            p[0] = shade / 2;
            p[1] = cylinder ? 230 : shade;
            p[2] = cylinder ? shade / 2 : 240;
        }
    }
    for (const auto& u : r.unidentified)  // neither cuboid nor cylinder: yellow
        for (const Index i : u.indices) {
            std::uint8_t* p = px(i);
            p[0] = 230, p[1] = 190, p[2] = 40;
        }
    io::write_png_rgb(file, w, h, rgb);
}


/// One row of Table I.
struct Row {
    std::size_t frames = 0, cups = 0, boxes = 0;
    eval::ClassCounts cup, box;
    Row& operator+=(const Row& o) {
        frames += o.frames;
        cups += o.cups;
        boxes += o.boxes;
        cup += o.cup;
        box += o.box;
        return *this;
    }
};

std::string percent(double v) {
    if (!(v == v)) return "  n/a";
    char b[16];
    std::snprintf(b, sizeof b, "%5.1f", 100.0 * v);
    return b;
}

int evaluate(const fs::path& dir, std::size_t groups, std::size_t limit, std::size_t min_visible,
             const pipelines::TabletopObjectsOptions& options, bool use_gravity) {
    const std::vector<fs::path> scenes = sim::list_scene_files(dir, limit, "--evaluate");
    groups = std::max<std::size_t>(1, std::min(groups, scenes.size()));

    std::vector<Row> rows(groups);
    std::vector<double> ms;
    std::size_t no_table = 0, distractors = 0, on_distractors = 0;
    struct {
        std::size_t reported = 0, on_distractors = 0, on_cups_boxes = 0, on_nothing = 0;
    } unidentified;
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        eval::print_progress(s, scenes.size());
        const sim::GroundTruth truth = sim::read_ground_truth(scenes[s].string());
        const PointCloud cloud = sim::read_scene_cloud(scenes[s], truth);
        auto opt = options;
        if (use_gravity) opt.table.gravity = truth.gravity;
        const auto r = pipelines::detect_tabletop_objects(cloud, opt);
        ms.push_back(r.elapsed_ms);
        if (!r.table.found()) ++no_table;
        std::vector<eval::DetectedObject> dets;
        for (const auto& o : r.objects)
            dets.push_back({o.shape == pipelines::SolidShape::Cylinder ? sim::ObjectClass::Cup : sim::ObjectClass::Box, o.center.cast<double>()});
        eval::MatchRule rule;
        rule.min_visible_points = min_visible;
        if (truth.table_plane) rule.table_normal = truth.table_plane->normal;
        auto ev = eval::evaluate_detections(truth.objects, dets, rule);
        // Distractors (balls, blobs: class other): how many are in view, and
        // how many unmatched detections lie on one (within a distractor's radius of
        // its centre, plus the 5 cm of the matching rule).
        std::vector<char> matched(dets.size(), 0);
        for (const auto& m : ev.matches) matched[m.second] = 1;
        for (const auto& t : truth.objects) distractors += t.object_class == sim::ObjectClass::Other && t.visible_points > 0;
        for (std::size_t k = 0; k < dets.size(); ++k) {
            if (matched[k]) continue;
            for (const auto& t : truth.objects)
                if (t.object_class == sim::ObjectClass::Other && t.visible_points > 0 &&
                    (t.centre - dets[k].centre).norm() <= 0.5 * t.size.maxCoeff() + 0.05) {
                    ++on_distractors;
                    break;
                }
        }
        // Unidentified objects (neither cuboid nor cylinder): on a distractor,
        // on a cup or box the solids missed, or on nothing (by their points' centroid).
        for (const auto& u : r.unidentified) {
            Eigen::Vector3d c = Eigen::Vector3d::Zero();
            for (const Index i : u.indices) c += cloud.point(i).cast<double>();
            c /= double(std::max<std::size_t>(1, u.indices.size()));
            const sim::ObjectTruth* near = nullptr;
            double best = std::numeric_limits<double>::infinity();
            for (const auto& t : truth.objects) {
                const double d = (t.centre - c).norm();
                if (t.visible_points > 0 && d <= 0.5 * t.size.maxCoeff() + 0.05 && d < best) best = d, near = &t;
            }
            ++unidentified.reported;
            if (!near) ++unidentified.on_nothing;
            else if (near->object_class == sim::ObjectClass::Other) ++unidentified.on_distractors;
            else if (near->object_class == sim::ObjectClass::Cup || near->object_class == sim::ObjectClass::Box) ++unidentified.on_cups_boxes;
            else ++unidentified.on_nothing;
        }
        Row& row = rows[s * groups / scenes.size()];
        ++row.frames;
        for (const auto& t : truth.objects) {
            if (t.visible_points < min_visible) continue;
            row.cups += t.object_class == sim::ObjectClass::Cup;
            row.boxes += t.object_class == sim::ObjectClass::Box;
        }
        row.cup += ev.per_class[sim::ObjectClass::Cup];
        row.box += ev.per_class[sim::ObjectClass::Box];
    }
    eval::print_progress(scenes.size(), scenes.size());

    std::printf("Table I (paper 003) on %s: %zu frames in %zu scenes\n", dir.string().c_str(), scenes.size(), groups);
    std::printf("%-7s %7s | %7s %7s | %13s | %15s | %13s\n", "", "", "Objects", "", "True detection", "False detection", "Missed");
    std::printf("%-7s %7s | %7s %7s | %6s %6s | %7s %7s | %6s %6s\n", "Scene", "Frames", "Cups", "Boxes", "Cups", "Boxes", "Cups",
                "Boxes", "Cups", "Boxes");
    Row total;
    const auto print = [](const std::string& name, const Row& r) {
        std::printf("%-7s %7zu | %7zu %7zu | %6zu %6zu | %7zu %7zu | %6zu %6zu\n", name.c_str(), r.frames, r.cups, r.boxes,
                    r.cup.true_positives, r.box.true_positives, r.cup.false_positives, r.box.false_positives, r.cup.false_negatives,
                    r.box.false_negatives);
    };
    for (std::size_t g = 0; g < groups; ++g) {
        print(std::to_string(g + 1), rows[g]);
        total += rows[g];
    }
    print("Total", total);
    std::printf("\nprecision / recall (paper 003 Eq. 8): cups %s %% / %s %%, boxes %s %% / %s %%  (paper 003, MICA: 81.2 %% and 82.4 %% precision)\n",
                percent(total.cup.precision()).c_str(), percent(total.cup.recall()).c_str(), percent(total.box.precision()).c_str(),
                percent(total.box.recall()).c_str());
    std::sort(ms.begin(), ms.end());
    double mean = 0;
    for (const double v : ms) mean += v;
    mean /= double(ms.size());
    std::printf("frames without a table: %zu; time per frame: mean %.2f ms, median %.2f ms\n", no_table, mean, ms[ms.size() / 2]);
    if (distractors > 0)
        std::printf("distractors (balls, blobs) in view: %zu; false detections on them: %zu\n", distractors, on_distractors);
    std::printf("unidentified objects (neither cuboid nor cylinder): %zu; on distractors %zu, on cups or boxes %zu, on nothing %zu\n",
                unidentified.reported, unidentified.on_distractors, unidentified.on_cups_boxes, unidentified.on_nothing);
    return 0;
}

/// Labelled real frames (mOSD: PCDs with a per-point `label`): precision and
/// recall per OSD category (eval/labelled_detection.hpp), by the overlap
/// criterion and by paper 003's, and the table found or not.
int evaluate_labelled(const std::vector<fs::path>& files, const pipelines::TabletopObjectsOptions& options, const fs::path& pictures) {
    std::map<eval::OsdCategory, eval::LabelledCounts> per, identified;
    std::map<eval::OsdCategory, std::size_t> frames, tables, unidentified;
    std::vector<double> ms;
    for (std::size_t f = 0; f < files.size(); ++f) {
        eval::print_progress(f, files.size());
        const auto data = io::read_pcd(files[f]);
        if (data.fields.label.size() != std::size_t(data.cloud.size()))
            detail::throw_invalid(files[f].string() + ": no per-point label field (an mOSD frame has one)");
        const auto r = pipelines::detect_tabletop_objects(data.cloud, options);
        ms.push_back(r.elapsed_ms);
        // Every object reported once: the cuboids and cylinders claim their
        // objects first, then the unidentified ones (neither).
        std::vector<std::vector<Index>> dets;
        for (const auto& o : r.objects) dets.push_back(o.indices);
        const auto c = eval::osd_category_of_name(files[f].stem().string());
        identified[c] += eval::evaluate_labelled_detections(data.fields.label, dets);
        for (const auto& o : r.unidentified) dets.push_back(o.indices);
        const auto counts = eval::evaluate_labelled_detections(data.fields.label, dets);
        per[c] += counts;
        unidentified[c] += r.unidentified.size();
        ++frames[c];
        // The table is found when nearly all its inliers carry a table label.
        std::size_t on_table = 0;
        for (const Index i : r.table.inliers) on_table += data.fields.label[std::size_t(i)] >= 1 && data.fields.label[std::size_t(i)] <= 9;
        tables[c] += r.table.found() && double(on_table) >= 0.95 * double(r.table.inliers.size());
        if (!pictures.empty()) {
            fs::create_directories(pictures);
            write_overlay(pictures / (files[f].stem().string() + ".png"), data.cloud, r);
        }
        if (std::getenv("SHAPESAC_EVAL_VERBOSE"))
            std::fprintf(stderr, "%s: %zu objects, %zu detections, %zu true, %zu strict; %s\n", files[f].stem().string().c_str(),
                         counts.objects, counts.detections, counts.true_detections, counts.strict_true, r.message.c_str());
    }
    eval::print_progress(files.size(), files.size());
    std::printf("Labelled frames: %zu; a detection is true when >= 50 %% of its points are one object's and it holds >= 50 %% of that object's "
                "points (paper 003: >= 95 %% both ways)\n",
                files.size());
    std::printf("found: cuboids, cylinders and unidentified objects (unid: of them, neither cuboid nor cylinder); "
                "the last two columns: cuboids and cylinders alone\n");
    std::printf("%-10s %6s %6s %7s %6s %5s %6s %6s | %9s %7s | %9s %7s | %9s %7s\n", "category", "frames", "tables", "objects", "found", "unid",
                "true", "false", "precision", "recall", "paper P", "paper R", "solids P", "solids R");
    eval::LabelledCounts all, all_identified;
    std::size_t all_frames = 0, all_tables = 0, all_unidentified = 0;
    const auto row = [](const char* name, std::size_t fr, std::size_t tb, std::size_t unid, const eval::LabelledCounts& k,
                        const eval::LabelledCounts& solids) {
        std::printf("%-10s %6zu %6zu %7zu %6zu %5zu %6zu %6zu | %8s%% %6s%% | %8s%% %6s%% | %8s%% %6s%%\n", name, fr, tb, k.objects, k.detections, unid,
                    k.true_detections, k.false_detections(), percent(k.precision()).c_str(), percent(k.recall()).c_str(),
                    percent(k.strict_precision()).c_str(), percent(k.strict_recall()).c_str(), percent(solids.precision()).c_str(),
                    percent(solids.recall()).c_str());
    };
    for (const auto& [c, k] : per) {
        row(eval::to_string(c), frames[c], tables[c], unidentified[c], k, identified[c]);
        all += k;
        all_identified += identified[c];
        all_frames += frames[c];
        all_tables += tables[c];
        all_unidentified += unidentified[c];
    }
    row("all", all_frames, all_tables, all_unidentified, all, all_identified);
    std::sort(ms.begin(), ms.end());
    double mean = 0;
    for (const double v : ms) mean += v;
    mean /= double(ms.size());
    std::printf("time per frame: mean %.2f ms, median %.2f ms, max %.2f ms\n", mean, ms[ms.size() / 2], ms.back());
    return 0;
}

std::vector<double> parse_list(const std::string& s, std::size_t n, const char* flag) {
    std::vector<double> v;
    std::size_t start = 0;
    while (start <= s.size()) {
        const std::size_t comma = s.find(',', start);
        const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        try {
            std::size_t used = 0;
            v.push_back(std::stod(item, &used));
            if (used != item.size()) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            detail::throw_invalid(std::string(flag) + ": '" + item + "' is not a number");
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (v.size() != n) detail::throw_invalid(std::string(flag) + ": expected " + std::to_string(n) + " comma-separated numbers");
    return v;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Cups and boxes on the table of a depth frame (paper 003), or its Table I over a simulator dataset"};
    std::string input, evaluate_dir, output, intrinsics, gravity, pictures;
    double depth_scale = 0.001;
    std::size_t groups = 5, limit = 0, min_visible = 1;
    bool use_truth_gravity = false;
    pipelines::TabletopObjectsOptions options;
    app.add_option("input", input, "depth image (.png/.pgm, 16 bit) or cloud (.pcd)");
    app.add_option("--intrinsics", intrinsics, "FX,FY,CX,CY of a depth image (default: Kinect v1)");
    app.add_option("--depth-scale", depth_scale, "metres per depth unit (default 0.001)");
    app.add_option("--gravity", gravity, "X,Y,Z gravity in the camera frame (an accelerometer); replaces the pitch range");
    app.add_option("--output", output, "write the frame with the table (red), cylinders (green), boxes (blue) and unidentified objects (yellow) to this PNG");
    app.add_option("--object-height-max", options.object_height_max, "T: object points lie below it (m)");
    app.add_option("--table-band", options.table_band, "t: points below it belong to the table (m)");
    app.add_option("--seed", options.seed, "random seed of the estimators");
    app.add_option("--evaluate", evaluate_dir, "reproduce Table I over a dataset folder (shapesac_simulate --kind tabletop)");
    app.add_option("--pictures", pictures, "--evaluate on labelled PCDs: write each frame's picture into this folder");
    app.add_option("--scenes", groups, "--evaluate: rows of Table I (consecutive blocks of frames)");
    app.add_option("--limit", limit, "--evaluate: at most this many frames");
    app.add_option("--min-visible", min_visible, "--evaluate: objects with fewer rendered points are not counted (default 1: every object in view counts)");
    app.add_flag("--truth-gravity", use_truth_gravity, "--evaluate: give the pipeline the scene's true gravity");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (!gravity.empty()) {
            const auto g = parse_list(gravity, 3, "--gravity");
            options.table.gravity = Eigen::Vector3d(g[0], g[1], g[2]);
        }
        options.validate();
        if (!evaluate_dir.empty() && fs::is_directory(evaluate_dir)) {
            // A simulator dataset (scene_*.json), else labelled real frames (PCDs with a label field).
            bool simulated = false;
            for (const auto& e : fs::directory_iterator(evaluate_dir))
                simulated = simulated || (e.path().extension() == ".json" && e.path().stem().string().rfind("scene_", 0) == 0);
            if (!simulated) {
                const auto files = sim::list_pcd_files(evaluate_dir, limit, "--evaluate");
                if (files.empty()) detail::throw_invalid("--evaluate: neither scene_*.json nor labelled .pcd frames in " + evaluate_dir);
                return evaluate_labelled(files, options, pictures);
            }
        }
        if (!evaluate_dir.empty()) return evaluate(evaluate_dir, groups, limit, min_visible, options, use_truth_gravity);
        if (input.empty()) detail::throw_invalid("give an input frame or --evaluate DIR (see --help)");
        io::PinholeIntrinsics k;  // Kinect v1
        if (!intrinsics.empty()) {
            const auto v = parse_list(intrinsics, 4, "--intrinsics");
            k = io::PinholeIntrinsics{v[0], v[1], v[2], v[3]};
        }
        const PointCloud cloud = load_frame(input, k, depth_scale);
        const auto r = pipelines::detect_tabletop_objects(cloud, options);
        if (r.table.found()) {
            const auto& n = r.table.plane->normal();
            std::printf("table: n = (%.4f, %.4f, %.4f), d = %.4f, %zu inliers\n", n.x(), n.y(), n.z(), r.table.plane->offset(),
                        r.table.inliers.size());
        }
        for (const auto& o : r.objects) {
            const std::string on = o.support < 0 ? std::string("the table") : "object " + std::to_string(o.support);
            if (o.shape == pipelines::SolidShape::Cylinder)
                std::printf("%s: centre (%.3f, %.3f, %.3f) m, axis (%.2f, %.2f, %.2f), radius %.3f m, length %.3f m, on %s, %zu points, inlier share %.2f\n",
                            pipelines::to_string(o.label), o.center.x(), o.center.y(), o.center.z(), o.axis.x(), o.axis.y(), o.axis.z(), o.radius,
                            o.size.z(), on.c_str(), o.indices.size(), o.inlier_share);
            else
                std::printf("box (on %s): centre (%.3f, %.3f, %.3f) m, size %.3f x %.3f x %.3f m, %zu points, inlier share %.2f\n", on.c_str(), o.center.x(),
                            o.center.y(), o.center.z(), o.size.x(), o.size.y(), o.size.z(), o.indices.size(), o.inlier_share);
        }
        for (const auto& u : r.unidentified)
            std::printf("unidentified (neither cuboid nor cylinder): centre (%.3f, %.3f, %.3f) m, footprint %.3f x %.3f m, height %.3f m, %zu points\n",
                        u.center.x(), u.center.y(), u.center.z(), u.size.x(), u.size.y(), u.height, u.indices.size());
        for (const auto& why : r.rejected) std::printf("not an object: %s\n", why.c_str());
        if (!r.message.empty()) std::printf("%s\n", r.message.c_str());
        std::printf("%zu solids, %.2f ms\n", r.clusters, r.elapsed_ms);
        if (!output.empty()) write_overlay(output, cloud, r);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shapesac_tabletop_objects: %s\n", e.what());
        return 1;
    }
}
