// The clouds every peer benchmark runs on, built once per process (before any
// peer runs in a child process, so the children share them copy-on-write).
//
// Simulated: a Kinect-like depth camera looking at a random table top
// (sim/tabletop_scene.hpp), its resolution scaled so that the frame holds
// about N points, and a spinning LiDAR in a hall (sim/lidar_scene.hpp), its
// columns and channels scaled the same way. Real: the frames of
// ../shared/data/real (MANIFEST.md), skipped when the directory is absent.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/sim/depth_camera.hpp>
#include <shapesac/sim/lidar.hpp>
#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace shapesac::peers {

/// Nominal sizes of the simulated frames (30k, 300k, 1M, 10M points).
inline const std::vector<std::size_t>& simulated_sizes() {
    static const std::vector<std::size_t> sizes{30000, 300000, 1000000, 10000000};
    return sizes;
}

struct PeerFrame {
    std::string name;
    PointCloud cloud;
};

/// The first `n` points of an unorganized copy (a frame rendered a little
/// larger than asked is cut to the nominal size, so rows compare across N).
inline PointCloud first_points(const PointCloud& c, std::size_t n) {
    const Eigen::Index k = Eigen::Index(std::min<std::size_t>(n, c.size()));
    return PointCloud(PointMatrix(c.points().topRows(k)));
}

/// A depth-camera frame of about `n` points: 640 x 480 scaled by s, focal
/// length scaled with it, so the field of view (and the scene) stay the same.
inline PointCloud simulated_camera_frame(std::size_t n, std::uint64_t seed = 7) {
    Random rng(seed);
    const sim::TabletopScene ts = sim::make_tabletop_scene(rng);
    sim::DepthCameraModel cam = sim::DepthCameraModel::kinect_v1();
    cam.dropout_probability = 0.0;
    // Valid share of a VGA render of this scene, measured on a small render.
    double scale = std::sqrt(double(n) / (640.0 * 480.0));
    for (int pass = 0; pass < 2; ++pass) {
        sim::DepthCameraModel m = cam;
        m.width = std::max(8, int(std::ceil(640 * scale)));
        m.height = std::max(6, int(std::ceil(480 * scale)));
        m.fx = m.fy = 525.0 * m.width / 640.0;
        m.cx = 0.5 * (m.width - 1);
        m.cy = 0.5 * (m.height - 1);
        Random r(seed + 1);
        const sim::CameraFrame f = sim::render(m, ts.scene, ts.world_from_camera, r);
        if (f.cloud.size() >= n || pass == 1) return first_points(f.cloud, n);
        scale *= std::sqrt(1.05 * double(n) / double(std::max<std::size_t>(f.cloud.size(), 1)));
    }
    return {};
}

/// A LiDAR frame of about `n` points in paper 002's hall: 64 channels from
/// -25 to +15 degrees (128 above 5M points, the renderer's column cap).
inline PointCloud simulated_lidar_frame(std::size_t n, std::uint64_t seed = 11) {
    Random rng(seed);
    sim::LidarSequenceParams prm;
    prm.frames = 1;
    prm.hands = false;
    const sim::LidarSequence seq = sim::make_lidar_sequence(sim::LidarEnvironment::Hall, rng, prm);
    sim::LidarModel lidar = sim::LidarModel::hesai_xt32();
    lidar.shell = false;
    const int channels = n > 5000000 ? 128 : 64;
    lidar.elevations_deg.clear();
    for (int k = 0; k < channels; ++k) lidar.elevations_deg.push_back(15.0 - 40.0 * k / (channels - 1));
    double columns = double(n) / channels;
    for (int pass = 0; pass < 2; ++pass) {
        lidar.columns = std::min(100000, std::max(16, int(std::ceil(columns))));
        Random r(seed + 1);
        const sim::LidarFrame f = sim::render(lidar, seq.scene_at(0), seq.frames[0].world_from_sensor, r);
        if (f.cloud.size() >= n || pass == 1) return first_points(f.cloud, n);
        columns *= 1.02 * double(n) / double(std::max<std::size_t>(f.cloud.size(), 1));
    }
    return {};
}

/// The real frames of MANIFEST.md that hold a dominant plane, as found.
inline std::vector<std::string> real_plane_frames(const std::string& dir) {
    std::vector<std::string> out;
    for (const char* f : {"pcl/table_scene_mug_stereo_textured.pcd", "kitti/velodyne/000000.bin", "mosd-learn/learn0.pcd",
                          "pyransac3d/caixa.ply"})
        if (!dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / f)) out.push_back(f);
    return out;
}

inline PointCloud read_real_frame(const std::string& dir, const std::string& file) {
    const std::filesystem::path p = std::filesystem::path(dir) / file;
    if (p.extension() == ".bin") return io::read_kitti_bin(p).cloud;
    if (p.extension() == ".ply") return io::read_ply(p).cloud;
    return io::read_pcd(p).cloud;
}

/// Cached frame by key ("camera/300000", "lidar/1000000", "real/<file>").
inline const PointCloud& frame(const std::string& key, const std::string& data_dir) {
    static std::map<std::string, std::unique_ptr<PointCloud>> cache;
    auto& slot = cache[key];
    if (!slot) {
        const auto slash = key.find('/');
        const std::string kind = key.substr(0, slash), rest = key.substr(slash + 1);
        if (kind == "camera") slot = std::make_unique<PointCloud>(simulated_camera_frame(std::stoul(rest)));
        else if (kind == "lidar") slot = std::make_unique<PointCloud>(simulated_lidar_frame(std::stoul(rest)));
        else slot = std::make_unique<PointCloud>(read_real_frame(data_dir, rest));
    }
    return *slot;
}

/// Points a key stands for before it is built (real frames: about VGA).
inline std::size_t nominal_points(const std::string& key) {
    const auto slash = key.find('/');
    if (key.compare(0, slash, "real") == 0) return 300000;
    return std::stoul(key.substr(slash + 1));
}

/// Keys of every plane input: simulated sizes, then the real frames present.
inline std::vector<std::string> plane_inputs(const std::string& data_dir) {
    std::vector<std::string> keys;
    for (const char* kind : {"camera", "lidar"})
        for (const std::size_t n : simulated_sizes()) keys.push_back(std::string(kind) + "/" + std::to_string(n));
    for (const auto& f : real_plane_frames(data_dir)) keys.push_back("real/" + f);
    return keys;
}

}  // namespace shapesac::peers
