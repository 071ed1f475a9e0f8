// A room for the Hough tests (camera frame: x right, y down, z forward): a
// floor 1.2 m below the camera, a back wall, a left wall and a table top
// 0.75 m above the floor, built from shapesac::testing::make_plane_scene
// patches (the walls end at the floor), plus uniform clutter. Labels: plane k's points carry k, clutter -1.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <string>
#include <vector>

namespace hough_test {

struct TruePlane {
    std::string name;
    shapesac::Plane<double> plane;
    Eigen::Vector3d center;
    std::size_t points;
};

struct Room {
    std::vector<TruePlane> planes;
    shapesac::PointMatrix points;
    std::vector<int> label;
    shapesac::PointCloud cloud() const { return shapesac::PointCloud(points); }
};

/// `scale` multiplies every point count (1: about 15k points).
inline Room make_room(std::uint64_t seed, double scale = 1.0, double noise = 0.005) {
    using shapesac::Plane;
    shapesac::Random rng(seed);
    Room room;
    const auto count = [&](double k) { return std::size_t(k * scale); };
    room.planes = {
        {"floor", Plane<double>(Eigen::Vector3d(0, -1, 0), 1.2), {0, 1.2, 2.5}, count(6000)},
        {"back wall", Plane<double>(Eigen::Vector3d(0, 0, -1), 4.0), {0, -0.3, 4.0}, count(4000)},
        {"left wall", Plane<double>(Eigen::Vector3d(1, 0, 0), 2.0), {-2.0, -0.1, 2.5}, count(3000)},
        {"table", Plane<double>(Eigen::Vector3d(0, -1, 0), 0.45), {0.2, 0.45, 2.3}, count(1500)},
    };
    const std::vector<double> extent = {1.5, 1.5, 1.3, 0.4};
    std::vector<Eigen::Vector3f> rows;
    for (std::size_t k = 0; k < room.planes.size(); ++k) {
        shapesac::testing::PlaneSceneSpec spec;
        spec.points = room.planes[k].points;
        spec.inlier_share = 1.0;
        spec.noise_sigma = noise;
        spec.extent = extent[k];
        const auto patch = shapesac::testing::make_plane_scene(rng, room.planes[k].plane, room.planes[k].center, spec);
        for (Eigen::Index i = 0; i < patch.points.rows(); ++i) {
            rows.push_back(patch.points.row(i).transpose());
            room.label.push_back(int(k));
        }
    }
    const std::size_t clutter = count(1000);
    for (std::size_t i = 0; i < clutter; ++i) {
        rows.emplace_back(float(rng.uniform(-1.8, 1.8)), float(rng.uniform(-1.0, 1.1)), float(rng.uniform(1.0, 3.8)));
        room.label.push_back(-1);
    }
    room.points.resize(Eigen::Index(rows.size()), 3);
    for (std::size_t i = 0; i < rows.size(); ++i) room.points.row(Eigen::Index(i)) = rows[i].transpose();
    return room;
}

}  // namespace hough_test
