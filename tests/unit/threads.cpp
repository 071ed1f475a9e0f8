// Thread safety: one estimator object shared by many threads on separate
// inputs gives each thread what a serial run gives, and parallel hypothesis
// scoring equals serial scoring. Also built alone under ThreadSanitizer.
#include <doctest/doctest.h>

#include <shapesac/consensus/estimators.hpp>
#include <shapesac/core/task_pool.hpp>
#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/hough/randomized_hough.hpp>
#include <shapesac/hough/standard_hough.hpp>
#include <shapesac/models/cylinder.hpp>
#include <shapesac/models/plane.hpp>
#include <shapesac/region/neighbour_query.hpp>
#include <shapesac/region/plane_region.hpp>
#include <shapesac/testing/plane_scene.hpp>
#include <shapesac/testing/shape_scenes.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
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

namespace {
/// What a fit returned, flattened: inliers (or labels) and a count, enough to
/// tell two runs apart.
using Signature = std::vector<std::int64_t>;
template <class M>
Signature signature(const Result<M>& r) {
    Signature s{r.found() ? 1 : 0, std::int64_t(r.iterations)};
    s.insert(s.end(), r.inliers.begin(), r.inliers.end());
    return s;
}
Signature signature(const hough::HoughResult& r) {
    Signature s{std::int64_t(r.planes.size()), std::int64_t(r.iterations)};
    for (const auto& p : r.planes) s.insert(s.end(), p.inliers.begin(), p.inliers.end());
    return s;
}
}  // namespace

TEST_CASE("stress: 8 threads x 1,000 fits over every engine, shared objects, match the serial results") {
    constexpr int kThreads = 8, kFits = 1000, kScenes = 8;
    // Per scene: an unorganized plane scene, a cylinder scene with normals and an organized frame.
    std::vector<PointCloud> planes, cylinders, frames;
    std::vector<region::PixelGrid> grids;
    std::vector<region::SpdField> fields;
    for (int s = 0; s < kScenes; ++s) {
        Random rng(std::uint64_t(s) + 500);
        planes.emplace_back(testing::make_random_plane_scene(rng, testing::PlaneSceneSpec{200, 0.6, 0.003, 1.0, 1.0}).points);
        testing::CylinderSceneSpec cs;
        cs.points = 200;
        const auto c = testing::make_random_cylinder_scene(rng, cs);
        cylinders.emplace_back(c.points, c.normals);
        const int w = 24, h = 16;
        PointMatrix px(w * h, 3);
        const float tilt = 0.01f * float(s);
        for (int r = 0; r < h; ++r)
            for (int col = 0; col < w; ++col) {
                const float x = float(col) * 0.01f, y = float(r) * 0.01f;
                // Two planes meeting at a crease: two regions.
                px.row(r * w + col) << x, y, (col < w / 2 ? 1.f + tilt * x : 1.f + 0.5f * (x - 0.12f)) + 0.0005f * float(rng.normal());
            }
        frames.push_back(PointCloud::organized(w, h, px));
    }
    for (int s = 0; s < kScenes; ++s) {
        grids.emplace_back(frames[std::size_t(s)]);
        fields.push_back(region::spd_field(frames[std::size_t(s)], grids.back()));
    }
    std::vector<float> quality(200);
    for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = float((i * 37) % 200);

    // One object per engine, shared by every thread.
    const ConsensusOptions o{0.01, 0.99, 500};
    const Ransac<Plane<float>> ransac(o);
    const Msac<Plane<float>> msac(o);
    const Mlesac<Plane<float>> mlesac(o);
    const Lmeds<Plane<float>> lmeds(o);
    Prosac<Plane<float>> prosac_setup(o);
    prosac_setup.sampler().set_quality(quality);
    const auto& prosac = prosac_setup;
    const LoRansac<Plane<float>> lo_ransac(o);
    const Msac<Cylinder<float>> cylinder(ConsensusOptions{0.005, 0.99, 500});
    hough::RhtOptions rho;
    rho.max_planes = 2;
    rho.max_iterations = 2000;
    const hough::RandomizedHough rht(rho);
    hough::StandardHoughOptions sho;
    sho.ball.rho_num = 40;
    sho.ball.phi_num = 20;
    sho.ball.theta_num = 40;
    sho.max_planes = 2;
    const hough::StandardHough sht(sho);
    const auto up = normal_within_deg(Eigen::Vector3d::UnitZ(), 90.0);
    region::PlaneGrowingOptions grow;
    grow.min_region_size = 10;

    const std::vector<std::function<Signature(int)>> engines{
        [&](int s) { return signature(ransac.fit(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(msac.fit(planes[std::size_t(s)], std::uint64_t(s), up)); },
        [&](int s) { return signature(mlesac.fit(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(lmeds.fit(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(prosac.fit(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(lo_ransac.fit(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(cylinder.fit(cylinders[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(rht.detect(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) { return signature(sht.detect(planes[std::size_t(s)], std::uint64_t(s))); },
        [&](int s) {
            const region::GridNeighbours query(grids[std::size_t(s)]);
            region::IndexOrder order(frames[std::size_t(s)].size());
            const auto r = region::grow_planes(query, frames[std::size_t(s)], fields[std::size_t(s)], order, grow);
            Signature sig{std::int64_t(r.regions.size())};
            sig.insert(sig.end(), r.regions.labels.begin(), r.regions.labels.end());
            return sig;
        },
    };
    const int kEngines = int(engines.size());
    std::vector<Signature> serial;  // [engine * kScenes + scene]
    for (int e = 0; e < kEngines; ++e)
        for (int s = 0; s < kScenes; ++s) serial.push_back(engines[std::size_t(e)](s));
    // The scenes are not trivial: most engines find something.
    int found = 0;
    for (const auto& sig : serial) found += sig.front() > 0;
    CHECK(found >= kEngines * kScenes * 3 / 4);

    std::atomic<int> mismatches{0}, fits{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t)
        pool.emplace_back([&, t] {
            for (int k = 0; k < kFits; ++k) {
                const int e = (k + t) % kEngines, s = (k * 3 + t) % kScenes;
                if (engines[std::size_t(e)](s) != serial[std::size_t(e * kScenes + s)]) ++mismatches;
                ++fits;
            }
        });
    for (auto& th : pool) th.join();
    CHECK(fits.load() == kThreads * kFits);
    CHECK(mismatches.load() == 0);
}

namespace {

/// A plane scene large enough for the bail-out subset (>= 32k points).
struct LargePlaneCloud {
    testing::PlaneScene scene;
    PointCloud cloud;
    LargePlaneCloud(std::uint64_t seed, std::size_t points, double inlier_share) {
        Random rng(seed);
        scene = testing::make_random_plane_scene(rng, testing::PlaneSceneSpec{points, inlier_share, 0.004, 2.0, 2.0});
        cloud = PointCloud(scene.points);
    }
    double angle_deg(const Plane<float>& p) const { return double(p.angle_to(scene.truth.cast<float>())) * 180.0 / 3.14159265358979; }
};

/// Bit for bit the serial result: model, inliers, score, iterations, statistics.
void check_same_fit(const Result<Plane<float>>& r, const Result<Plane<float>>& serial) {
    REQUIRE(r.found());
    CHECK(r.model->normal() == serial.model->normal());
    CHECK(r.model->offset() == serial.model->offset());
    CHECK(r.inliers == serial.inliers);
    CHECK(r.score == serial.score);
    CHECK(r.iterations == serial.iterations);
    CHECK(r.statistics.early_exits == serial.statistics.early_exits);
    CHECK(r.statistics.scored_hypotheses == serial.statistics.scored_hypotheses);
}

}  // namespace

TEST_CASE("large clouds (bail-out test, split-cloud scoring, streamed refit): every thread count and a shared pool give the serial result") {
    const LargePlaneCloud large(31, 70000, 0.35);  // 35 % inliers
    const PointCloud& cloud = large.cloud;
    ConsensusOptions o{0.012};
    const auto serial = Ransac<Plane<float>>(o).fit(cloud, 3);
    REQUIRE(serial.found());
    CHECK(serial.statistics.early_exits > 0);
    CHECK(large.angle_deg(*serial.model) < 1.0);
    const auto check_same = [&](const Result<Plane<float>>& r) { check_same_fit(r, serial); };
    for (const unsigned threads : {2u, 3u, 5u}) {
        CAPTURE(threads);
        o.threads = threads;
        const Ransac<Plane<float>> ransac(o);
        check_same(ransac.fit(cloud, 3));
        check_same(ransac.fit(cloud, 3));  // the estimator's pool, reused
    }
    // One pool passed to two estimators that fit at the same time: the one
    // that finds it busy runs on its own thread, with the same answer.
    o.threads = 1;
    o.pool = std::make_shared<TaskPool>(2);
    Result<Plane<float>> a, b;
    std::thread other([&] { b = Ransac<Plane<float>>(o).fit(cloud, 3); });
    a = Ransac<Plane<float>>(o).fit(cloud, 3);
    other.join();
    check_same(a);
    check_same(b);
    // PROSAC and LO-RANSAC take the same paths with inliers on every new best.
    ConsensusOptions lo{0.012};
    const auto lo_serial = LoRansac<Plane<float>>(lo).fit(cloud, 4);
    lo.threads = 2;
    const auto lo_threads = LoRansac<Plane<float>>(lo).fit(cloud, 4);
    REQUIRE(lo_serial.found());
    REQUIRE(lo_threads.found());
    CHECK(lo_threads.inliers == lo_serial.inliers);
    CHECK(lo_threads.score == lo_serial.score);
}

TEST_CASE("MSAC on a large cloud: the cost bail-out test keeps the answer and every thread count agrees") {
    // MSAC's truncated quadratic is a sum of terms in [0, t^2], so the
    // bail-out subset bounds it as it bounds a count (bail_out_test.hpp).
    const LargePlaneCloud large(57, 80000, 0.2);
    ConsensusOptions o{0.012};
    const auto msac = Msac<Plane<float>>(o).fit(large.cloud, 5);
    const auto ransac = Ransac<Plane<float>>(o).fit(large.cloud, 5);
    REQUIRE(msac.found());
    REQUIRE(ransac.found());
    // Refused on the subset: most hypotheses of a 20 % plane never reach the cloud.
    CHECK(msac.statistics.early_exits * 2 > msac.statistics.scored_hypotheses);
    CHECK(large.angle_deg(*msac.model) < 1.0);
    CHECK(std::abs(double(msac.inlier_count()) - double(ransac.inlier_count())) <= 0.01 * double(ransac.inlier_count()));
    for (const unsigned threads : {2u, 3u}) {
        CAPTURE(threads);
        o.threads = threads;
        check_same_fit(Msac<Plane<float>>(o).fit(large.cloud, 5), msac);
    }
}

TEST_CASE("the pool's hand-over: jobs back to back, after naps longer than the spin, after prepare(), with a throwing job") {
    // The workers spin on an atomic before they sleep, and prepare() wakes
    // them to spin again: every item of every job must run exactly once,
    // whether a job finds the worker spinning, asleep, or nudged, and the
    // pool must neither hang nor lose a job's exception.
    for (const unsigned threads : {2u, 3u}) {
        CAPTURE(threads);
        TaskPool pool(threads);
        std::vector<std::atomic<int>> hits(257);
        std::size_t jobs = 0;
        for (int round = 0; round < 300; ++round) {
            if (round % 50 == 7) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // past the spin: workers asleep
            if (round % 3 == 0) pool.prepare();
            const std::size_t count = 1 + std::size_t(round % 257);
            pool.parallel_for(count, [&](std::size_t i, unsigned worker) {
                REQUIRE(worker < threads);
                hits[i].fetch_add(1);
            });
            ++jobs;
            for (std::size_t i = 0; i < count; ++i) REQUIRE(hits[i].exchange(0) == 1);
        }
        CHECK(jobs == 300);
        CHECK_THROWS_AS(pool.parallel_for(64, [](std::size_t i, unsigned) {
            if (i == 40) throw std::runtime_error("item 40");
        }), std::runtime_error);
        std::atomic<int> after{0};
        pool.parallel_for(16, [&](std::size_t, unsigned) { after.fetch_add(1); });
        CHECK(after.load() == 16);  // still serves jobs after an exception
    }
}
