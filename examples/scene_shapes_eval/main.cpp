// shapesac_scene_shapes_eval — detect_scene_shapes on simulated rooms and
// tabletops (sim/shape_scene.hpp), seen by a Kinect v1, and streets around
// paper 002's XT32 LiDAR, scored against the scenes' primitives
// (eval/scene_shapes_eval.hpp): precision and recall by shape type, as a
// Markdown table.
//
// The camera sees out to the range where its disparity step q z^2 reaches
// the detector's threshold (beyond it a floor breaks into steps thicker than
// the threshold); the threshold is 2 cm in rooms (three times the Kinect's
// noise at 2.6 m) and 1 cm on tabletops (at 1.9 m).
#include <shapesac/eval/scene_shapes_eval.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace shapesac;

namespace {

double ratio(std::size_t a, std::size_t b) { return b ? 100.0 * double(a) / double(b) : 0.0; }

void print_row(const char* kind, const char* type, const eval::ShapeTypeCounts& c) {
    std::printf("| %s | %s | %zu | %zu | %.1f %% | %zu | %zu | %.1f %% |\n", kind, type, c.truths, c.found, ratio(c.found, c.truths),
                c.detections, c.true_detections, ratio(c.true_detections, c.detections));
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"the scene detector on simulated rooms, tabletops and streets, scored by shape type"};
    int frames = 20;
    std::string camera = "kinect", resolution = "vga";
    std::uint64_t seed = 1;
    app.add_option("--frames", frames, "scenes of each kind (default 20)")->check(CLI::Range(1, 100000));
    app.add_option("--camera", camera, "kinect or noisy (the Kinect's noise, disparity steps and dropouts; the LiDAR's range noise) or ideal (exact depth and range)")
        ->check(CLI::IsMember({"kinect", "noisy", "ideal"}));
    std::vector<std::string> kinds{"room", "tabletop", "street"};
    app.add_option("--kinds", kinds, "the scene kinds to run (default room tabletop street)")->check(CLI::IsMember({"room", "tabletop", "street"}));
    app.add_option("--resolution", resolution, "vga (640 x 480) or qvga (320 x 240)")->check(CLI::IsMember({"vga", "qvga"}));
    app.add_option("--seed", seed, "the first scene's seed (default 1)");
    CLI11_PARSE(app, argc, argv);

    std::printf("| scenes | type | truths | found | recall | detections | true | precision |\n|---|---|---|---|---|---|---|---|\n");
    for (const std::string& name : kinds) {
        const sim::ShapeSceneKind kind = name == "room" ? sim::ShapeSceneKind::Room : name == "tabletop" ? sim::ShapeSceneKind::Tabletop : sim::ShapeSceneKind::Street;
        sim::ShapeSceneParams params;
        params.kind = kind;
        SceneShapesOptions options;
        options.threshold = eval::shape_scene_threshold(kind);
        options.min_points = eval::shape_scene_min_points(kind);
        eval::ShapeSceneRun run;
        if (kind == sim::ShapeSceneKind::Street) {
            run = eval::evaluate_shape_scenes(params, eval::street_lidar(camera == "ideal"), options, frames, seed);
        } else {
            const sim::DepthCameraModel cam = eval::camera_to_threshold(
                resolution == "vga" ? sim::DepthCameraModel::kinect_v1() : sim::DepthCameraModel::kinect_v1_qvga(), options.threshold, camera == "ideal");
            run = eval::evaluate_shape_scenes(params, cam, options, frames, seed);
        }
        for (const auto type : {SceneShapeType::Plane, SceneShapeType::Cylinder, SceneShapeType::Sphere, SceneShapeType::Cone})
            print_row(name.c_str(), to_string(type), run.score.by_type[std::size_t(type)]);
        print_row(name.c_str(), "**all**", run.score.total());
        std::fprintf(stderr, "%s: %zu frames, %.0f points and %.0f ms per frame; %zu truths with fewer than %zu points not counted\n", name.c_str(),
                     run.frames, double(run.points) / double(run.frames), run.detect_ms / double(run.frames), run.score.small_truths,
                     options.min_points);
    }
    return 0;
}
