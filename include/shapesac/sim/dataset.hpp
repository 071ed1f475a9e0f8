// shapesac/sim/dataset.hpp — scene i of a simulated dataset, without any file I/O.
//
// A dataset is (kind, count, seed). Scene i depends only on (kind, seed, i)
// for the camera kinds (Random(seed).split(i)), so scene 17 is the same in a
// dataset of 20 and one of 1000. LiDAR datasets are rolling sequences: the
// count is split into 8 consecutive runs, one per paper 002 experiment A - H
// (run e covers indices [e * count / 8, (e + 1) * count / 8)), each a sequence
// of consecutive 20 Hz frames of one random environment instance.
// Files are written by sim/dataset_writer.hpp (which needs shapesac::io).
#pragma once

#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <string>

namespace shapesac::sim {

enum class DatasetKind : std::uint8_t {
    Tabletop,
    TabletopTof,
    Lidar,
    // The earlier spellings, kept for existing code (the strings of to_string are unchanged).
    tabletop [[deprecated("use DatasetKind::Tabletop")]] = Tabletop,
    tabletop_tof [[deprecated("use DatasetKind::TabletopTof")]] = TabletopTof,
    lidar [[deprecated("use DatasetKind::Lidar")]] = Lidar
};

inline const char* to_string(DatasetKind k) noexcept {
    return k == DatasetKind::Tabletop ? "tabletop" : k == DatasetKind::TabletopTof ? "tabletop_tof" : "lidar";
}

inline DatasetKind dataset_kind_from_string(const std::string& s) {
    if (s == "tabletop") return DatasetKind::Tabletop;
    if (s == "tabletop_tof" || s == "tof") return DatasetKind::TabletopTof;
    if (s == "lidar") return DatasetKind::Lidar;
    shapesac::detail::throw_invalid("unknown dataset kind '" + s + "' (expected tabletop, tabletop_tof or lidar)");
}

/// One rendered scene: the cloud, its labels and (cameras) the depth image.
struct DatasetSample {
    GroundTruth truth;
    PointCloud cloud;                        // organized
    std::vector<std::int32_t> point_labels;  // aligned with cloud points
    std::vector<std::int32_t> pixel_labels;  // width * height
    std::vector<std::uint16_t> depth_mm;     // cameras only
    int width = 0, height = 0;
};

/// The sensor of a camera kind (Kinect v1 or SR-3000).
inline DepthCameraModel camera_for(DatasetKind kind) {
    return kind == DatasetKind::TabletopTof ? DepthCameraModel::sr3000() : DepthCameraModel::kinect_v1();
}

/// Which LiDAR run index i of `count` belongs to, and its frame in that run.
inline void lidar_run_of(std::uint64_t index, std::uint64_t count, int& environment, std::uint64_t& first, std::uint64_t& frames) {
    environment = int((index * kLidarEnvironmentCount) / count);
    first = (std::uint64_t(environment) * count + kLidarEnvironmentCount - 1) / kLidarEnvironmentCount;
    while (first > index) {  // integer rounding: the run's first index is the smallest j with j * 8 / count == e
        --environment;
        first = (std::uint64_t(environment) * count + kLidarEnvironmentCount - 1) / kLidarEnvironmentCount;
    }
    const std::uint64_t next = (std::uint64_t(environment + 1) * count + kLidarEnvironmentCount - 1) / kLidarEnvironmentCount;
    frames = next - first;
}

/// The rolling sequence of LiDAR run `environment` in a dataset of `frames`-frame runs.
inline LidarSequence lidar_run_sequence(std::uint64_t seed, int environment, std::uint64_t frames) {
    Random scene_rng = Random(seed).split(std::uint64_t(1) << 40 | std::uint64_t(environment));
    LidarSequenceParams prm;
    prm.frames = int(std::min<std::uint64_t>(std::max<std::uint64_t>(frames, 1), 1000000));
    return make_lidar_sequence(LidarEnvironment(environment), scene_rng, prm);
}

namespace detail {

inline void finish_sample(DatasetSample& out, std::uint64_t seed, std::uint64_t index) {
    out.truth.seed = seed;
    out.truth.index = index;
    out.truth.width = out.width;
    out.truth.height = out.height;
}

}  // namespace detail

/// Frame `frame` of a LiDAR run (its sequence from lidar_run_sequence) as dataset scene `index`.
inline DatasetSample make_lidar_sample(const LidarSequence& seq, std::size_t frame, std::uint64_t seed, std::uint64_t index) {
    DatasetSample out;
    const Scene scene = seq.scene_at(frame);
    Random noise = Random(seed).split(index);
    LidarFrame f;
    render(LidarModel::hesai_xt32(), scene, seq.frames.at(frame).world_from_sensor, noise, f);
    out.truth = seq.ground_truth(frame, f.point_labels);
    out.width = f.width;
    out.height = f.height;
    out.cloud = std::move(f.cloud);
    out.point_labels = std::move(f.point_labels);
    out.pixel_labels = std::move(f.pixel_labels);
    detail::finish_sample(out, seed, index);
    return out;
}

/// How the camera datasets draw their scenes. The defaults are the datasets'
/// own (TabletopParams{}, no pan); wider ranges test a pipeline's defaults on
/// scenes they were not chosen on.
struct TabletopDatasetOptions {
    TabletopParams scene;
    /// The camera is panned about the vertical through its eye by an angle drawn
    /// in [-camera_pan_max_deg, camera_pan_max_deg] after the scene is drawn, so
    /// that the table moves toward the image border and partly out of view (the
    /// Kinect's horizontal field of view is about 57 degrees). 0: no pan, and the
    /// scenes are those of the default dataset.
    double camera_pan_max_deg = 0.0;

    void validate() const {
        scene.validate();
        shapesac::detail::require(camera_pan_max_deg >= 0 && camera_pan_max_deg <= 180, "camera_pan_max_deg", "in [0, 180]",
                                  camera_pan_max_deg);
    }
};

/// Scene `index` of the dataset (kind, count, seed), its tabletop scenes drawn with `options`.
inline DatasetSample make_sample(DatasetKind kind, std::uint64_t seed, std::uint64_t index, std::uint64_t count,
                                 const TabletopDatasetOptions& options) {
    if (count == 0 || index >= count)
        shapesac::detail::throw_invalid("make_sample: index " + std::to_string(index) + " must be < count " + std::to_string(count));
    if (kind == DatasetKind::Lidar) {
        int env = 0;
        std::uint64_t first = 0, frames = 0;
        lidar_run_of(index, count, env, first, frames);
        return make_lidar_sample(lidar_run_sequence(seed, env, frames), std::size_t(index - first), seed, index);
    }
    DatasetSample out;
    Random rng = Random(seed).split(index);
    Random scene_rng = rng.split(0), noise = rng.split(1);
    options.validate();
    TabletopScene scene = make_tabletop_scene(scene_rng, options.scene);
    if (options.camera_pan_max_deg > 0) {
        // Its own stream: the default datasets' scene and noise draws are untouched.
        Random pan_rng = rng.split(2);
        const double pan = pan_rng.uniform(-options.camera_pan_max_deg, options.camera_pan_max_deg) * 3.14159265358979323846 / 180.0;
        scene.world_from_camera.linear() = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()).toRotationMatrix() * scene.world_from_camera.linear();
    }
    const DepthCameraModel cam = camera_for(kind);
    CameraFrame frame;
    render(cam, scene.scene, scene.world_from_camera, noise, frame);
    out.truth = scene.ground_truth(frame.point_labels);
    out.truth.kind = to_string(kind);
    out.truth.sensor = kind == DatasetKind::TabletopTof ? "sr3000" : "kinect_v1";
    out.truth.intrinsics = Eigen::Vector4d(cam.fx, cam.fy, cam.cx, cam.cy);
    out.width = frame.width;
    out.height = frame.height;
    out.cloud = std::move(frame.cloud);
    out.point_labels = std::move(frame.point_labels);
    out.pixel_labels = std::move(frame.pixel_labels);
    out.depth_mm = std::move(frame.depth_mm);
    detail::finish_sample(out, seed, index);
    return out;
}

/// Scene `index` of the dataset (kind, count, seed) with the default scene draws.
inline DatasetSample make_sample(DatasetKind kind, std::uint64_t seed, std::uint64_t index, std::uint64_t count) {
    return make_sample(kind, seed, index, count, TabletopDatasetOptions{});
}

}  // namespace shapesac::sim
