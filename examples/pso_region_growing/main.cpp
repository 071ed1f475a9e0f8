// shapesac_pso_region_growing — paper 001's plane detector, frame by frame.
//
//   shapesac_pso_region_growing [--frames N] [--seed S] [--ideal] [--paper] [--out DIR]
//   shapesac_pso_region_growing --input a.pcd b.png ... [--fx F --fy F --cx C --cy C --depth-scale M]
//   shapesac_pso_region_growing --evaluate DIR [--steps K] [--limit N] [--paper]
//
// Without --input: a simulated SR-3000 (176 x 144 ToF, shapesac::sim) looking at
// boxes on a table, N frames of fresh sensor noise. With --input: organized PCD
// clouds or 16-bit depth PNGs (back-projected with the given intrinsics).
// Prints per frame the planes, the objects (sets of planes, §III-E) and the
// time split into detection and extraction (as paper 001 reports it); writes
// one PNG per frame with every plane in its own colour (Figs. 7c and 8c) and
// one of the steady planes after Eq. 9; at the end, the plane switches per
// frame with and without the temporal integration.
//
// --evaluate DIR: a dataset written by `shapesac_simulate --kind tabletop_tof`
// (SR-3000 scenes; each scene's PCD carries the primitive labels). Each scene
// is shown K times to a fresh detector (a static scene, as paper 001's 50-step
// runs), and the planar faces of the truth (floor, walls, table top, box faces)
// that hold at least min_face_points points are judged: found when one
// detected plane holds at least half of the face's pixels and its normal is
// within 10 degrees of the face's. Prints the detection rate after the first
// and the last step and the time per frame beside paper 001's.
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/region/pso_plane_detector.hpp>
#include <shapesac/eval/progress.hpp>
#include <shapesac/sim/dataset_scenes.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/ground_truth_json.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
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

/// A planar face of the truth: its pixels and its plane (normal toward nothing in particular).
struct Face {
    std::string kind;  ///< "table", "box", "floor", "wall"
    Eigen::Vector3d normal;
    std::vector<std::uint32_t> pixels;
};

/// The planar faces of one simulated scene, from the per-point primitive labels:
/// plane primitives (floor, walls) whole, the table top's points on its plane,
/// and each box's points split by the face they lie on (the largest
/// |local coordinate| / half extent). Cups are not planar and are not judged.
std::vector<Face> truth_faces(const sim::GroundTruth& truth, const PointCloud& cloud, const std::vector<std::uint32_t>& label) {
    std::map<std::int32_t, std::size_t> face_of_plane;
    std::vector<Face> faces;
    for (const auto& p : truth.planes) {
        if (p.object_class != sim::ObjectClass::Floor && p.object_class != sim::ObjectClass::Wall && !(truth.table_plane && p.id == truth.table_plane->id))
            continue;
        face_of_plane[p.id] = faces.size();
        faces.push_back(Face{p.object_class == sim::ObjectClass::Floor ? "floor" : p.object_class == sim::ObjectClass::Wall ? "wall" : "table",
                             p.normal, {}});
    }
    std::map<std::int32_t, std::size_t> first_box_face;
    std::map<std::int32_t, const sim::ObjectTruth*> box_of;
    for (const auto& o : truth.objects)
        if (o.shape == sim::Shape::Box) {
            first_box_face[o.id] = faces.size();
            box_of[o.id] = &o;
            for (int k = 0; k < 6; ++k) faces.push_back(Face{"box", (k & 1 ? -1.0 : 1.0) * o.rotation.col(k / 2), {}});
        }
    for (Index i = 0; i < cloud.size(); ++i) {
        const auto id = std::int32_t(label[std::size_t(i)]);
        const Eigen::Vector3d p = cloud.point(i).cast<double>();
        if (auto f = face_of_plane.find(id); f != face_of_plane.end()) {
            const bool on_top = !(truth.table_plane && id == truth.table_plane->id) || std::abs(truth.table_plane->signed_distance(p)) < 0.015;
            if (on_top) faces[f->second].pixels.push_back(std::uint32_t(cloud.source_index(i)));
        } else if (auto b = box_of.find(id); b != box_of.end()) {
            const sim::ObjectTruth& o = *b->second;
            const Eigen::Vector3d q = o.rotation.transpose() * (p - o.centre);
            int axis = 0;
            double best = -1;
            for (int a = 0; a < 3; ++a) {
                const double r = std::abs(q[a]) / std::max(1e-9, 0.5 * o.size[a]);
                if (r > best) best = r, axis = a;
            }
            faces[first_box_face[id] + std::size_t(2 * axis + (q[axis] < 0))].pixels.push_back(std::uint32_t(cloud.source_index(i)));
        }
    }
    return faces;
}

struct FaceScore {
    std::size_t faces = 0, found = 0;
};

/// Faces found by one frame's result (labels: per pixel, the plane index).
void score(const std::vector<Face>& faces, std::size_t min_points, const region::FrameResult& r, std::map<std::string, FaceScore>& out) {
    for (const Face& f : faces) {
        if (f.pixels.size() < min_points) continue;
        std::map<std::int32_t, std::size_t> votes;
        for (const auto px : f.pixels)
            if (px < r.labels.size() && r.labels[px] >= 0) ++votes[r.labels[px]];
        bool found = false;
        for (const auto& [plane, n] : votes) {
            if (2 * n < f.pixels.size()) continue;
            const Eigen::Vector3d pn = r.planes[std::size_t(plane)].result.model->normal().cast<double>();
            found = found || std::abs(pn.dot(f.normal)) >= std::cos(10.0 * 3.14159265358979 / 180.0);
        }
        for (const std::string& k : {f.kind, std::string("all")}) {
            ++out[k].faces;
            out[k].found += found;
        }
    }
}

int evaluate(const std::filesystem::path& dir, int steps, std::size_t limit, std::size_t min_points, bool paper, std::uint64_t seed) {
    const auto scenes = sim::list_scene_files(dir, limit, "--evaluate");
    std::map<std::string, FaceScore> first, last;
    double detection = 0, extraction = 0, planes = 0;
    std::size_t frames = 0;
    const region::PsoPlaneDetectorOptions options = paper ? region::PsoPlaneDetectorOptions{} : region::PsoPlaneDetectorOptions::for_raw_tof();
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        eval::print_progress(s, scenes.size());
        const sim::GroundTruth truth = sim::read_ground_truth(scenes[s].string());
        std::filesystem::path pcd = scenes[s];
        pcd.replace_extension(".pcd");
        if (!std::filesystem::exists(pcd))
            throw InvalidArgument("--evaluate: " + pcd.string() + " is missing (its labels are the truth; write the dataset with PCDs)");
        const io::CloudData data = io::read_pcd(pcd);
        if (data.fields.label.size() != std::size_t(data.cloud.size())) throw InvalidArgument("--evaluate: " + pcd.string() + " has no label field");
        const std::vector<Face> faces = truth_faces(truth, data.cloud, data.fields.label);
        // The frame the users' sensors give: the depth image (millimetres), back-projected.
        const PointCloud cloud = sim::read_scene_cloud(scenes[s], truth);
        region::PsoPlaneDetector detector(options, seed + s);
        for (int k = 0; k < steps; ++k) {
            const region::FrameResult r = detector.detect(cloud);
            detection += r.detection_ms;
            extraction += r.extraction_ms;
            planes += double(r.planes.size());
            ++frames;
            if (r.width * r.height != data.cloud.width() * data.cloud.height())
                throw InvalidArgument("--evaluate: " + scenes[s].string() + ": the depth image and the PCD differ in size");
            if (k == 0) score(faces, min_points, r, first);
            if (k == steps - 1) score(faces, min_points, r, last);
        }
    }
    eval::print_progress(scenes.size(), scenes.size());
    std::printf("paper 001's detector on %s: %zu scenes, %d steps each (a static scene, a fresh detector per scene), %s\n",
                dir.string().c_str(), scenes.size(), steps, paper ? "the paper's defaults" : "for_raw_tof()");
    std::printf("a face is found when one plane holds >= 50 %% of its pixels with its normal within 10 deg; faces of >= %zu points\n",
                min_points);
    std::printf("%-8s %7s %14s %14s\n", "faces", "count", "found, step 1", "found, last");
    for (const auto& [kind, sc] : last) {
        const FaceScore f1 = first[kind];
        std::printf("%-8s %7zu %13.1f%% %13.1f%%\n", kind.c_str(), sc.faces, sc.faces ? 100.0 * double(f1.found) / double(sc.faces) : 0.0,
                    sc.faces ? 100.0 * double(sc.found) / double(sc.faces) : 0.0);
    }
    const double n = double(std::max<std::size_t>(frames, 1));
    std::printf("per frame: %.1f planes, detection %.2f ms, extraction %.2f ms (wall clock, one core)\n", planes / n, detection / n,
                extraction / n);
    std::printf("paper 001 (Sec. IV, 50 steps, SR-3000, MATLAB on a Core i7-5600U): detection 45 ms, extraction 886 ms;\n"
                " it reports the planes of Figs. 7-8 (a box: top, side and table) and no detection rate\n");
    return 0;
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
    std::string evaluate_dir;
    int steps = 5;
    std::size_t limit = 0, min_points = 50;
    app.add_option("--evaluate", evaluate_dir, "detection rate and time over a dataset folder (shapesac_simulate --kind tabletop_tof)");
    app.add_option("--steps", steps, "--evaluate: frames shown per scene (the swarm converges over them)")->check(CLI::Range(1, 1000));
    app.add_option("--limit", limit, "--evaluate: at most this many scenes");
    app.add_option("--min-face-points", min_points, "--evaluate: judge only faces with at least this many points");
    CLI11_PARSE(app, argc, argv);
    try {
        if (!evaluate_dir.empty()) return evaluate(evaluate_dir, steps, limit, min_points, paper, seed);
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
