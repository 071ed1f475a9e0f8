// A downstream project: find_package(shapesac CONFIG), fit one plane.
#include <shapesac/shapesac.hpp>

#include <cmath>
#include <cstdio>

int main() {
    shapesac::Random rng(7);
    shapesac::PointMatrix points(500, 3);
    for (int i = 0; i < 500; ++i)
        points.row(i) << float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(0.5 + 0.001 * rng.normal());
    const shapesac::PointCloud cloud(points);
    shapesac::Ransac<shapesac::Plane<float>> ransac(shapesac::ConsensusOptions{/*threshold=*/0.01});
    const auto result = ransac.fit(cloud, /*seed=*/1);
    if (!result.found() || std::abs(std::abs(result.model->normal().z()) - 1.0f) > 1e-3f) return 1;
    std::printf("consumer: plane with %zu inliers\n", result.inlier_count());
    return 0;
}
