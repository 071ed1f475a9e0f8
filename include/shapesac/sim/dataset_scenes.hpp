// shapesac/sim/dataset_scenes.hpp — the scenes of a dataset folder written by
// sim::write_dataset (or any folder in its format: scene_NNNNNN.json ground
// truth beside the frame files), for the examples' --evaluate runs.
#pragma once

#include <shapesac/core/error.hpp>

#include <algorithm>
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

}  // namespace shapesac::sim
