// Shared synthetic frames for the benchmarks (deterministic from a seed).
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::bench {

/// The real frames' folder (../shared/data/real, MANIFEST.md there): the
/// SHAPESAC_DATA environment variable, else the path configured at build time
/// (CMake's SHAPESAC_DATA_DIR).
inline std::filesystem::path real_data_dir() {
    if (const char* env = std::getenv("SHAPESAC_DATA")) return env;
#ifdef SHAPESAC_DATA_DIR
    return SHAPESAC_DATA_DIR;
#else
    return {};
#endif
}

/// A file of that folder when it exists, else nullopt (the row skips with
/// state.SkipWithError naming the file).
inline std::optional<std::filesystem::path> real_file(const std::string& relative) {
    const auto path = real_data_dir() / relative;
    std::error_code ec;
    if (!real_data_dir().empty() && std::filesystem::exists(path, ec)) return path;
    return std::nullopt;
}

/// A room-like frame of `points` points: a dominant plane holding
/// `dominant_share` of them, two smaller planes, uniform clutter for the rest.
struct Frame {
    PointCloud cloud;
    Plane<double> dominant;
    std::size_t dominant_points = 0;
    std::vector<float> quality;  ///< simulated sensor confidence (for PROSAC)
};

inline Frame make_frame(std::size_t points, double dominant_share, std::uint64_t seed = 1, double noise = 0.005) {
    Random rng(seed);
    Frame f;
    f.dominant = Plane<double>(Eigen::Vector3d(0.0, -0.8, -0.6), 1.2);  // a table seen from above and in front
    const std::size_t n_dom = std::size_t(double(points) * dominant_share);
    const std::size_t n_other = std::size_t(double(points) * (1.0 - dominant_share) * 0.5);
    const std::size_t n_clutter = points - n_dom - 2 * (n_other / 2);
    PointMatrix all(Eigen::Index(points), 3);
    f.quality.resize(points);
    const auto dom = testing::make_plane_scene(rng, f.dominant, Eigen::Vector3d(0, 0.8, 1.6), testing::PlaneSceneSpec{n_dom, 1.0, noise, 0.8, 0.8});
    const auto wall = testing::make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitZ(), -3.0), Eigen::Vector3d(0, 0, 3),
                                                testing::PlaneSceneSpec{n_other / 2, 1.0, noise, 1.5, 1.5});
    const auto side = testing::make_plane_scene(rng, Plane<double>(Eigen::Vector3d::UnitX(), -1.5), Eigen::Vector3d(1.5, 0, 2),
                                                testing::PlaneSceneSpec{n_other / 2, 1.0, noise, 1.0, 1.0});
    Eigen::Index row = 0;
    for (const auto* s : {&dom, &wall, &side}) {
        all.middleRows(row, s->points.rows()) = s->points;
        for (Eigen::Index k = 0; k < s->points.rows(); ++k) f.quality[std::size_t(row + k)] = float(rng.uniform(0.3, 1.0));
        row += s->points.rows();
    }
    for (std::size_t k = 0; k < n_clutter; ++k, ++row) {
        all.row(row) << float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.2, 1.2)), float(rng.uniform(0.5, 3.0));
        f.quality[std::size_t(row)] = float(rng.uniform(0.0, 0.7));
    }
    f.cloud = PointCloud(all);
    f.dominant_points = n_dom;
    return f;
}

}  // namespace shapesac::bench
