// shapesac/sim/dataset_scenes.hpp — the scenes of a dataset folder written by
// sim::write_dataset (or any folder in its format: scene_NNNNNN.json ground
// truth beside the frame files), for the examples' --evaluate runs.
// read_scene_cloud reads PNG and PCD files: link shapesac::io.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/sim/ground_truth.hpp>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace shapesac::sim {

/// The scene_*.json files of `dir` in name order, at most `limit` (0: all).
/// Throws InvalidArgument when `dir` is not a folder or holds no scene;
/// `who` starts the message (the flag that named the folder).
inline std::vector<std::filesystem::path> list_scene_files(const std::filesystem::path& dir, std::size_t limit = 0,
                                                           const std::string& who = "dataset") {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) shapesac::detail::throw_invalid(who + ": " + dir.string() + " is not a folder");
    std::vector<fs::path> scenes;
    for (const auto& entry : fs::directory_iterator(dir)) {
        const fs::path& p = entry.path();
        if (p.extension() == ".json" && p.stem().string().rfind("scene_", 0) == 0) scenes.push_back(p);
    }
    std::sort(scenes.begin(), scenes.end());
    if (limit && scenes.size() > limit) scenes.resize(limit);
    if (scenes.empty())
        shapesac::detail::throw_invalid(who + ": no scene_*.json in " + dir.string() + " (write a dataset with shapesac simulate)");
    return scenes;
}

/// The .pcd files of `dir` in a natural order (learn2 before learn10: the
/// number at the end of a name compares as a number), at most `limit` (0: all).
/// Empty when there are none; throws InvalidArgument when `dir` is not a folder.
inline std::vector<std::filesystem::path> list_pcd_files(const std::filesystem::path& dir, std::size_t limit = 0,
                                                         const std::string& who = "dataset") {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) shapesac::detail::throw_invalid(who + ": " + dir.string() + " is not a folder");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    const auto key = [](const fs::path& p) {
        const std::string stem = p.stem().string();
        std::size_t digits = stem.size();
        while (digits > 0 && std::isdigit(static_cast<unsigned char>(stem[digits - 1]))) --digits;
        const long number = digits < stem.size() ? std::stol(stem.substr(digits)) : -1;
        return std::make_pair(stem.substr(0, digits), number);
    };
    std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) { return key(a) < key(b); });
    if (limit && files.size() > limit) files.resize(limit);
    return files;
}

/// The frame of a scene: its depth PNG back-projected with the intrinsics the
/// ground truth records (paper 000, Eq. 2: the pipelines start from the
/// depth image), else the PCD beside it. Throws InvalidArgument when neither is there.
inline PointCloud read_scene_cloud(const std::filesystem::path& scene_json, const GroundTruth& truth) {
    std::filesystem::path png = scene_json, pcd = scene_json;
    png.replace_extension(".png");
    pcd.replace_extension(".pcd");
    if (std::filesystem::exists(png) && truth.intrinsics) {
        const Eigen::Vector4d k = *truth.intrinsics;
        return io::depth_to_cloud(io::read_png16(png), io::PinholeIntrinsics{k[0], k[1], k[2], k[3]});
    }
    if (std::filesystem::exists(pcd)) return io::read_pcd(pcd).cloud;
    shapesac::detail::throw_invalid(scene_json.string() + ": neither a depth PNG (with intrinsics) nor a PCD beside it");
}

}  // namespace shapesac::sim
