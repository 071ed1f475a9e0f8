// Thread safety: one estimator object shared by many threads on separate
// inputs gives each thread what a serial run gives, and parallel hypothesis
// scoring equals serial scoring. Also built alone under ThreadSanitizer.
#include <doctest/doctest.h>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/testing/plane_scene.hpp>

#include <atomic>
#include <thread>
#include <vector>

using namespace shapesac;

TEST_CASE("stress: 8 threads x 1,000 fits share one estimator and match the serial results") {
    constexpr int kThreads = 8, kFits = 1000, kScenes = 16;
    std::vector<PointCloud> clouds;
    for (int s = 0; s < kScenes; ++s) {
        Random rng(std::uint64_t(s) + 100);
        clouds.emplace_back(testing::make_random_plane_scene(rng, testing::PlaneSceneSpec{300, 0.6, 0.003, 1.0, 1.0}).points);
    }
    const Msac<Plane<float>> shared(ConsensusOptions{0.01});
    const auto constraint = normal_within_deg(Eigen::Vector3d::UnitZ(), 90.0);  // a constraint object shared as well
    std::vector<Result<Plane<float>>> serial;
    for (int s = 0; s < kScenes; ++s) serial.push_back(shared.fit(clouds[std::size_t(s)], std::uint64_t(s), constraint));

    std::atomic<int> mismatches{0}, fits{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t)
        pool.emplace_back([&, t] {
            for (int k = 0; k < kFits; ++k) {
                const int s = (k * 7 + t) % kScenes;
                const auto r = shared.fit(clouds[std::size_t(s)], std::uint64_t(s), constraint);
                const auto& e = serial[std::size_t(s)];
                if (!r.found() || r.inliers != e.inliers || r.model->normal() != e.model->normal()) ++mismatches;
                ++fits;
            }
        });
    for (auto& th : pool) th.join();
    CHECK(fits.load() == kThreads * kFits);
    CHECK(mismatches.load() == 0);
}

TEST_CASE("parallel hypothesis scoring equals serial scoring under load") {
    Random rng(77);
    const auto scene = testing::make_random_plane_scene(rng, testing::PlaneSceneSpec{50000, 0.3, 0.004, 1.0, 1.0});
    const PointCloud cloud(scene.points);
    ConsensusOptions o{0.012};
    const auto serial = Ransac<Plane<float>, LocalOptimization>(o).fit(cloud, 5);
    REQUIRE(serial.found());
    for (const unsigned threads : {2u, 4u, 7u}) {
        o.threads = threads;
        // Two estimators running their own pools at the same time.
        Result<Plane<float>> a, b;
        std::thread other([&] { b = Ransac<Plane<float>, LocalOptimization>(o).fit(cloud, 5); });
        a = Ransac<Plane<float>, LocalOptimization>(o).fit(cloud, 5);
        other.join();
        CHECK(a.inliers == serial.inliers);
        CHECK(b.inliers == serial.inliers);
        CHECK(a.iterations == serial.iterations);
    }
}
