// shapesac_custom_policy — a user's own scorer and model, fitted through the
// engine and through the run-time facade by name, beside the library's own.
//
//   shapesac_custom_policy [--seed S]
//
// The scene: a floor at 0.80 m (a table top) in a gravity-aligned frame, 60 %
// of 20000 points within 5 mm of it, the rest clutter above and below.
#include "floor_height.hpp"
#include "truncated_l1.hpp"

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/models/plane.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

shapesac::PointCloud floor_scene(std::uint64_t seed) {
    shapesac::Random rng(seed);
    const Eigen::Index n = 20000;
    shapesac::PointMatrix pts(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
        const float x = float(rng.uniform(-1.0, 1.0)), y = float(rng.uniform(-1.0, 1.0));
        const bool on_floor = rng.uniform(0.0, 1.0) < 0.6;
        const float z = on_floor ? float(0.80 + 0.005 * rng.normal()) : float(rng.uniform(0.0, 1.6));
        pts.row(i) << x, y, z;
    }
    return shapesac::PointCloud(std::move(pts));
}

}  // namespace

int main(int argc, char** argv) {
    std::uint64_t seed = 1;
    for (int i = 1; i + 1 < argc; i += 2)
        if (std::string(argv[i]) == "--seed") seed = std::strtoull(argv[i + 1], nullptr, 10);
    const shapesac::PointCloud cloud = floor_scene(seed);
    shapesac::ConsensusOptions options;
    options.threshold = 0.01;

    // The engine, composed at compile time with the user's scorer and model.
    shapesac::SampleConsensus<custom::FloorHeight, shapesac::UniformSampler, custom::TruncatedL1> engine(options);
    const auto direct = engine.fit(cloud, seed);
    std::printf("engine  l1sac  FloorHeight  h = %.4f m  %zu inliers  %zu hypotheses\n", direct.model ? direct.model->height : 0.0,
                direct.inliers.size(), direct.iterations);

    // The facade, by name: the user's scorer with the library's plane, the
    // library's scorer with the user's model.
    for (const std::string name : {"l1sac", "msac"}) {
        const auto floor = custom::Estimators::fit<custom::FloorHeight>(name, cloud, options, seed);
        const auto plane = custom::Estimators::fit<shapesac::Plane<float>>(name, cloud, options, seed);
        std::printf("facade  %-6s FloorHeight  h = %.4f m  %zu inliers  %zu hypotheses\n", name.c_str(),
                    floor.model ? floor.model->height : 0.0, floor.inliers.size(), floor.iterations);
        if (plane.model)
            std::printf("facade  %-6s Plane        n = (%.3f, %.3f, %.3f) d = %.4f  %zu inliers  %zu hypotheses\n", name.c_str(),
                        plane.model->normal().x(), plane.model->normal().y(), plane.model->normal().z(), plane.model->offset(),
                        plane.inliers.size(), plane.iterations);
    }
    std::printf("registry: %s\n", custom::Estimators::choices().c_str());
    return direct.model ? 0 : 1;
}
