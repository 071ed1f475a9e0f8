// shapesac/sim/dataset_writer.hpp — N simulated scenes to a folder.
//
// Needs shapesac::io (liblzf for the PCD, libpng for the depth PNG); the rest
// of sim/ needs no I/O library. Per scene i (six digits):
//   scene_000017.json  ground truth (sim/ground_truth_json.hpp)
//   scene_000017.pcd   organized cloud, binary_compressed, x y z label
//                      (label = primitive id as uint32; 4294967294 = -2 = shell return)
//   scene_000017.png   16-bit depth in millimetres, 0 = no depth (cameras only)
// plus dataset.json (kind, count, seed, sensor, file list). Same (kind, count,
// seed) -> byte-identical files.
#pragma once

#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/sim/dataset.hpp>
#include <shapesac/sim/ground_truth_json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace shapesac::sim {

struct DatasetWriteOptions {
    bool write_pcd = true;
    bool write_png = true;  // cameras only
    TabletopDatasetOptions tabletop;  // camera kinds: how the scenes are drawn (defaults: the datasets' own)
};

/// "scene_000017" (the stem of scene i's files).
inline std::string scene_stem(std::uint64_t index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "scene_%06llu", static_cast<unsigned long long>(index));
    return buf;
}

namespace detail {

inline void write_text(const std::filesystem::path& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) shapesac::detail::throw_invalid("write_dataset: cannot create " + file.string());
    out << text;
    if (!out) shapesac::detail::throw_invalid("write_dataset: cannot write " + file.string());
}

}  // namespace detail

/// Writes one rendered sample under `folder` (which must exist).
inline void write_sample(const std::filesystem::path& folder, const DatasetSample& s, const DatasetWriteOptions& opt = {}) {
    const std::string stem = scene_stem(s.truth.index);
    detail::write_text(folder / (stem + ".json"), ground_truth_json_string(s.truth));
    if (opt.write_pcd) {
        io::PointFields fields;
        fields.label.resize(s.point_labels.size());
        for (std::size_t k = 0; k < s.point_labels.size(); ++k) fields.label[k] = static_cast<std::uint32_t>(s.point_labels[k]);
        io::write_pcd(folder / (stem + ".pcd"), s.cloud, fields, io::PcdEncoding::BinaryCompressed);
    }
    if (opt.write_png && !s.depth_mm.empty()) io::write_png16(folder / (stem + ".png"), io::DepthImage{s.width, s.height, s.depth_mm});
}

/// Renders and writes scenes 0 .. count-1 of (kind, count, seed) into `folder` (created if missing).
inline void write_dataset(const std::filesystem::path& folder, std::uint64_t count, std::uint64_t seed, DatasetKind kind,
                          const DatasetWriteOptions& opt = {}) {
    if (count == 0 || count > 10000000)
        shapesac::detail::throw_invalid("write_dataset: count must be in [1, 1e7] (got " + std::to_string(count) + ")");
    std::filesystem::create_directories(folder);
    nlohmann::json index;
    index["format"] = "shapesac-dataset-1";
    index["kind"] = to_string(kind);
    index["count"] = count;
    index["seed"] = seed;
    index["sensor"] = kind == DatasetKind::Lidar ? "hesai_xt32" : kind == DatasetKind::TabletopTof ? "sr3000" : "kinect_v1";
    if (kind != DatasetKind::Lidar) {
        // Camera ranges other than the defaults are recorded, so the folder says how it was drawn
        // (a default dataset's index stays as it was).
        const TabletopParams defaults;
        const TabletopParams& p = opt.tabletop.scene;
        if (p.camera_pitch_min_deg != defaults.camera_pitch_min_deg || p.camera_pitch_max_deg != defaults.camera_pitch_max_deg)
            index["camera_pitch_deg"] = {p.camera_pitch_min_deg, p.camera_pitch_max_deg};
        if (p.camera_above_table_min != defaults.camera_above_table_min || p.camera_above_table_max != defaults.camera_above_table_max)
            index["camera_above_table"] = {p.camera_above_table_min, p.camera_above_table_max};
        if (opt.tabletop.camera_pan_max_deg > 0) index["camera_pan_max_deg"] = opt.tabletop.camera_pan_max_deg;
    }
    nlohmann::json scenes = nlohmann::json::array();
    int run = -1;  // LiDAR: build each run's sequence once, not once per frame
    LidarSequence seq;
    for (std::uint64_t i = 0; i < count; ++i) {
        if (kind == DatasetKind::Lidar) {
            int env = 0;
            std::uint64_t first = 0, frames = 0;
            lidar_run_of(i, count, env, first, frames);
            if (env != run) {
                seq = lidar_run_sequence(seed, env, frames);
                run = env;
            }
            write_sample(folder, make_lidar_sample(seq, std::size_t(i - first), seed, i), opt);
        } else {
            write_sample(folder, make_sample(kind, seed, i, count, opt.tabletop), opt);
        }
        scenes.push_back(scene_stem(i));
    }
    index["scenes"] = scenes;
    detail::write_text(folder / "dataset.json", index.dump(2) + "\n");
}

inline void write_dataset(const std::filesystem::path& folder, std::uint64_t count, std::uint64_t seed, const std::string& kind,
                          const DatasetWriteOptions& opt = {}) {
    write_dataset(folder, count, seed, dataset_kind_from_string(kind), opt);
}

}  // namespace shapesac::sim
