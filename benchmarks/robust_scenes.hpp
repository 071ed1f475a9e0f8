// The scenes of the robust-estimation rows (bench_robust.cpp), shared with
// the peer rows on the same clouds (peers/clutter_peer.cpp):
//  * noise_scene: a 1 m x 1 m plane patch, 10,000 points, Gaussian noise
//    along its normal, uniform outliers in the 2 m cube around it;
//  * clutter_scene: 300,000 points in which the wanted plane (1.5 m x 1.5 m,
//    5 mm noise) holds a given share, four smaller planes half as many each,
//    uniform clutter in a 4 m cube the rest, rows shuffled.
// A fit succeeds when its normal is within 1 degree and its offset at the
// patch centre within 1 cm of the truth.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <vector>

namespace shapesac::bench {

struct Scene {
    PointCloud cloud;
    Plane<double> truth;
    Eigen::Vector3d centre;
};

/// The noise case: one plane patch in its own cube of outliers.
inline Scene noise_scene(std::uint64_t seed, double sigma, double outliers) {
    Random rng(seed);
    testing::PlaneSceneSpec spec;
    spec.points = 10000;
    spec.inlier_share = 1.0 - outliers;
    spec.noise_sigma = sigma;
    spec.extent = 0.5;
    spec.outlier_extent = 1.0;
    const auto s = testing::make_random_plane_scene(rng, spec);
    return Scene{PointCloud(s.points), s.truth, s.center};
}

/// The clutter case (see the file comment): `share` of 300,000 points on the wanted plane.
inline Scene clutter_scene(std::uint64_t seed, double share) {
    Random rng(seed);
    const std::size_t n = 300000, wanted = std::size_t(double(n) * share), other = wanted / 2;
    PointMatrix all(Eigen::Index(n), 3);
    Eigen::Index row = 0;
    const auto add_plane = [&](std::size_t count, double half) {
        const Eigen::Vector3d normal = testing::random_unit_vector(rng);
        const Eigen::Vector3d point(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const auto p = Plane<double>::through(point, normal);
        const auto s = testing::make_plane_scene(rng, p, point, testing::PlaneSceneSpec{count, 1.0, 0.005, half, half});
        all.middleRows(row, s.points.rows()) = s.points;
        row += s.points.rows();
        return s;
    };
    const auto target = add_plane(wanted, 0.75);
    for (int k = 0; k < 4; ++k) add_plane(other, 0.5);
    while (row < Eigen::Index(n)) {
        all.row(row++) << float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2));
    }
    // Shuffle rows so no estimator sees the planes in blocks (Fisher-Yates, our generator).
    for (Eigen::Index i = all.rows(); i > 1; --i) all.row(i - 1).swap(all.row(Eigen::Index(rng.uniform_index(std::uint32_t(i)))));
    return Scene{PointCloud(all), target.truth, target.center};
}

/// Angle (degrees) between a fitted normal and the truth's, and the fit's
/// distance (mm) from the truth's patch centre: what a row's success reads.
struct PlaneError {
    double angle_deg = 180.0;
    double offset_mm = 1e3;
    bool success() const noexcept { return angle_deg < 1.0 && offset_mm < 10.0; }
};

inline PlaneError plane_error(const Scene& s, const Eigen::Vector3d& normal, double offset) {
    PlaneError e;
    const double len = normal.norm();
    if (!(len > 0.0)) return e;
    const Eigen::Vector3d n = normal / len;
    e.angle_deg = std::atan2(n.cross(s.truth.normal()).norm(), std::abs(n.dot(s.truth.normal()))) * 180.0 / 3.14159265358979323846;
    e.offset_mm = std::abs(n.dot(s.centre) + offset / len) * 1e3;
    return e;
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

/// CPU time of the calling thread, ms: a row does not depend on what else the machine runs.
inline double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

}  // namespace shapesac::bench
