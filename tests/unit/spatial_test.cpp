// Tests of shapesac/spatial: every result is compared with brute force or an
// analytic truth.
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/spatial/crops.hpp>
#include <shapesac/spatial/euclidean_clustering.hpp>
#include <shapesac/spatial/kd_tree.hpp>
#include <shapesac/spatial/normal_estimation.hpp>
#include <shapesac/spatial/plane_hull.hpp>
#include <shapesac/spatial/voxel_grid.hpp>

#include "spatial_synthetic_frame.hpp"
#include "support/rapidcheck_doctest.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <thread>
#include <tuple>
#include <vector>

using namespace shapesac;
using namespace shapesac::spatial;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

/// Points on a coarse lattice (many exact distance ties) or uniform.
PointMatrix random_points(Random& rng, int n, bool lattice, float scale = 1.f) {
    PointMatrix p(n, 3);
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d)
            p(i, d) = lattice ? scale * 0.125f * float(rng.uniform_index(9)) : scale * float(rng.uniform(-1.0, 1.0));
    return p;
}

float brute_d2(const Eigen::Vector3f& q, const PointMatrix& p, int i) {
    const float qq[3] = {q.x(), q.y(), q.z()};
    return spatial::detail::squared_distance(qq, p(i, 0), p(i, 1), p(i, 2));
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    const double c = std::clamp(double(a.normalized().dot(b.normalized())), -1.0, 1.0);
    return std::acos(c) * 180.0 / kPi;
}

std::vector<Index> iota_indices(Index n) {
    std::vector<Index> v(n);
    std::iota(v.begin(), v.end(), Index(0));
    return v;
}

}  // namespace

// ---------------------------------------------------------------- kd-tree

TEST_CASE("kd-tree: k nearest and radius equal brute force, ties by index") {
    SHAPESAC_PROPERTY("knn/radius == brute force", [] {
        const int n = *rc::gen::inRange(1, 400);
        const bool lattice = *rc::gen::arbitrary<bool>();
        const auto seed = *rc::gen::arbitrary<std::uint32_t>();
        const Index k = Index(*rc::gen::inRange(1, 40));
        const int leaf = *rc::gen::inRange(1, 30);
        Random rng(seed);
        const PointMatrix pts = random_points(rng, n, lattice);
        const PointCloud cloud(pts);
        const KdTree tree(cloud, leaf);
        RC_ASSERT(tree.size() == Index(n));
        for (int rep = 0; rep < 5; ++rep) {
            // Queries on data points (zero distance, many ties) and off them.
            const Eigen::Vector3f q = rep % 2 == 0 ? Eigen::Vector3f(pts.row(int(rng.uniform_index(Index(n)))).transpose())
                                                   : Eigen::Vector3f(random_points(rng, 1, lattice).row(0).transpose());
            std::vector<std::pair<float, Index>> all;
            for (int i = 0; i < n; ++i) all.emplace_back(brute_d2(q, pts, i), Index(i));
            std::sort(all.begin(), all.end());
            const Neighbours nb = tree.knn(q, k);
            const std::size_t m = std::min<std::size_t>(k, std::size_t(n));
            RC_ASSERT(nb.size() == m);
            for (std::size_t j = 0; j < m; ++j) {
                RC_ASSERT(nb.indices[j] == all[j].second);
                RC_ASSERT(nb.squared_distances[j] == all[j].first);
            }
            const float r = lattice ? 0.125f * float(1 + rng.uniform_index(6)) : float(rng.uniform(0.01, 1.5));
            const Neighbours rn = tree.radius(q, r);
            std::size_t expect = 0;
            while (expect < all.size() && all[expect].first <= r * r) ++expect;
            RC_ASSERT(rn.size() == expect);
            for (std::size_t j = 0; j < expect; ++j) {
                RC_ASSERT(rn.indices[j] == all[j].second);
                RC_ASSERT(rn.squared_distances[j] == all[j].first);
            }
        }
    });
}

TEST_CASE("kd-tree: indexes a user's matrix in place; hostile input is rejected") {
    PointMatrix pts(4, 3);
    pts << 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3;
    const KdTree tree(view_of(pts));
    CHECK(tree.knn(Eigen::Vector3f(0.9f, 0, 0), 1).indices == std::vector<Index>{1});
    pts(1, 0) = 10.f;  // no copy: the tree reads the matrix itself (a real user must not edit it under a tree)
    CHECK(tree.point(1).x() == 10.f);

    PointMatrix bad = pts;
    bad(2, 1) = kNaN;
    CHECK_THROWS_AS(KdTree(view_of(bad)), InvalidArgument);
    const PointCloud empty;
    CHECK_THROWS_WITH_AS(KdTree{empty}, doctest::Contains("empty"), InvalidArgument);
    CHECK_THROWS_WITH_AS(KdTree(view_of(pts), 0), doctest::Contains("leaf_size"), InvalidArgument);
    CHECK_THROWS_WITH_AS(tree.knn(Eigen::Vector3f::Zero(), 0), doctest::Contains("k must be"), InvalidArgument);
    CHECK_THROWS_WITH_AS(tree.radius(Eigen::Vector3f::Zero(), 0.f), doctest::Contains("radius"), InvalidArgument);
    CHECK_THROWS_AS(tree.radius(Eigen::Vector3f::Zero(), -1.f), InvalidArgument);
    CHECK_THROWS_AS(tree.radius(Eigen::Vector3f::Zero(), kNaN), InvalidArgument);
    CHECK_THROWS_AS(tree.knn(Eigen::Vector3f(kNaN, 0, 0), 1), InvalidArgument);
    // k larger than the cloud: all points, not an error.
    CHECK(tree.knn(Eigen::Vector3f::Zero(), 100).size() == 4);
}

// ---------------------------------------------------------------- voxel grid

namespace {

using VoxelKey = std::tuple<std::int64_t, std::int64_t, std::int64_t>;  // (k, j, i): the documented output order

VoxelKey voxel_key(const Eigen::Vector3f& p, const Eigen::Vector3f& leaf) {
    auto f = [&](int a) { return std::int64_t(std::floor(double(p[a]) * (1.0 / double(leaf[a])))); };
    return {f(2), f(1), f(0)};
}

void check_voxels_against_brute_force(const PointCloud& cloud, const Eigen::Vector3f& leaf, Index min_points = 1) {
    std::map<VoxelKey, std::vector<Index>> groups;
    for (Index i = 0; i < cloud.size(); ++i) groups[voxel_key(cloud.point(i), leaf)].push_back(i);
    VoxelGridOptions opt;
    opt.leaf_size = leaf;
    opt.min_points_per_voxel = min_points;
    const VoxelGridResult r = voxel_grid(cloud, opt);
    REQUIRE(r.cloud.size() == r.counts.size());
    REQUIRE(r.voxel_of.size() == cloud.size());
    std::size_t out = 0;
    for (const auto& [key, members] : groups) {
        if (members.size() < min_points) {
            for (Index i : members) REQUIRE(r.voxel_of[i] == VoxelGridResult::kDropped);
            continue;
        }
        REQUIRE(out < r.cloud.size());
        REQUIRE(r.counts[out] == members.size());
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (Index i : members) {
            sum += cloud.point(i).cast<double>();
            REQUIRE(r.voxel_of[i] == out);
        }
        const Eigen::Vector3d centroid = sum / double(members.size());
        const Eigen::Vector3d got = r.cloud.point(Index(out)).cast<double>();
        REQUIRE((got - centroid).norm() <= 1e-6 * std::max(1.0, centroid.norm()));
        ++out;
    }
    REQUIRE(out == r.cloud.size());
}

}  // namespace

TEST_CASE("voxel grid: centroids, counts and order equal a brute-force grouping") {
    SHAPESAC_PROPERTY("voxel grid == brute force", [] {
        const int n = *rc::gen::inRange(1, 2000);
        const auto seed = *rc::gen::arbitrary<std::uint32_t>();
        Random rng(seed);
        const float scale = float(rng.uniform(0.1, 20.0));
        const PointMatrix pts = random_points(rng, n, false, scale);
        const Eigen::Vector3f leaf(float(rng.uniform(0.01, 1.0)) * scale, float(rng.uniform(0.01, 1.0)) * scale,
                                   float(rng.uniform(0.01, 1.0)) * scale);
        check_voxels_against_brute_force(PointCloud(pts), leaf, 1 + rng.uniform_index(3));
        RC_SUCCEED();
    });
}

TEST_CASE("voxel grid: 1 mm leaves over a 1 km extent, and beyond 64-bit keys") {
    Random rng(7);
    const int n = 20000;
    PointMatrix pts(n, 3);
    for (int i = 0; i < n; i += 2) {
        for (int d = 0; d < 3; ++d) pts(i, d) = float(rng.uniform(-500.0, 500.0));
        // A partner a fraction of a millimetre away: often in the same voxel.
        for (int d = 0; d < 3; ++d) pts(i + 1, d) = pts(i, d) + float(rng.uniform(0.0, 0.0004));
    }
    const PointCloud cloud(pts);
    check_voxels_against_brute_force(cloud, Eigen::Vector3f::Constant(0.001f));
    // 1 micrometre over 1 km: 1e9 voxels per axis, 2^90 in all -> the
    // triple-key path, same answer as brute force.
    check_voxels_against_brute_force(cloud, Eigen::Vector3f::Constant(1e-6f));
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Constant(0.001f);
    CHECK(voxel_grid(cloud, opt).cloud.size() < cloud.size());  // some pairs merged
}

TEST_CASE("voxel grid: normals are averaged and renormalised; NaN normals are skipped") {
    PointMatrix pts(5, 3), nrm(5, 3);
    pts << 0.1f, 0.1f, 0.1f, 0.2f, 0.2f, 0.2f, 0.3f, 0.3f, 0.3f, 1.5f, 0.5f, 0.5f, 2.5f, 0.5f, 0.5f;
    nrm << 1, 0, 0, 0, 1, 0, kNaN, kNaN, kNaN, 0, 0, 2, kNaN, kNaN, kNaN;
    const PointCloud cloud(pts, nrm);
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Ones();
    const auto r = voxel_grid(cloud, opt);
    REQUIRE(r.cloud.size() == 3);
    REQUIRE(r.cloud.has_normals());
    CHECK(r.counts == std::vector<Index>{3, 1, 1});
    CHECK(r.cloud.point(0).isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.2f)));
    CHECK(r.cloud.normal(0).isApprox(Eigen::Vector3f(1, 1, 0).normalized()));
    CHECK(r.cloud.normal(1).isApprox(Eigen::Vector3f(0, 0, 1)));
    CHECK(std::isnan(r.cloud.normal(2).x()));
}

TEST_CASE("voxel grid: a reused VoxelGrid gives the one-shot answer on clouds of any size") {
    Random rng(3);
    const PointCloud big(random_points(rng, 5000, false, 3.f));
    const PointCloud small(random_points(rng, 40, true));
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f(0.1f, 0.2f, 0.15f);
    VoxelGrid grid(opt);
    for (const PointCloud* c : {&big, &small, &big, &small}) {
        const VoxelGridResult once = voxel_grid(*c, opt);
        const VoxelGridResult again = grid.apply(*c);
        CHECK(again.counts == once.counts);
        CHECK(again.voxel_of == once.voxel_of);
        CHECK(again.cloud.points() == once.cloud.points());
        // voxel_downsample keeps labels and counts in a per-thread result: a
        // smaller cloud after a larger one must not see the larger one's.
        VoxelGridOptions cube;
        cube.leaf_size = Eigen::Vector3f::Constant(0.15f);
        CHECK(voxel_downsample(*c, 0.15f).points() == voxel_grid(*c, cube).cloud.points());
    }
}

namespace {

/// The documented answer, bit for bit: voxels in (k, j, i) order; each
/// centroid is float(double sum in input order * (1.0 / count)); each normal
/// the renormalised double sum of the finite normals in input order.
void check_voxels_bit_exact(const PointCloud& cloud, const VoxelGridResult& r, const Eigen::Vector3f& leaf) {
    std::map<VoxelKey, std::vector<Index>> groups;
    for (Index i = 0; i < cloud.size(); ++i) groups[voxel_key(cloud.point(i), leaf)].push_back(i);
    REQUIRE(r.cloud.size() == groups.size());
    REQUIRE(r.cloud.has_normals() == cloud.has_normals());
    Index out = 0;
    for (const auto& [key, members] : groups) {
        REQUIRE(r.counts[out] == members.size());
        double sum[3] = {0, 0, 0}, nsum[3] = {0, 0, 0};
        for (Index i : members) {
            REQUIRE(r.voxel_of[i] == out);
            for (int a = 0; a < 3; ++a) sum[a] += double(cloud.point(i)[a]);
            if (cloud.has_normals() && cloud.normal(i).allFinite())
                for (int a = 0; a < 3; ++a) nsum[a] += double(cloud.normal(i)[a]);
        }
        const double w = 1.0 / double(members.size());
        for (int a = 0; a < 3; ++a) REQUIRE(r.cloud.point(out)[a] == float(sum[a] * w));
        if (cloud.has_normals()) {
            const double len = std::sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] + nsum[2] * nsum[2]);
            for (int a = 0; a < 3; ++a) {
                if (len > 1e-12) REQUIRE(r.cloud.normal(out)[a] == float(nsum[a] / len));
                else REQUIRE(std::isnan(r.cloud.normal(out)[a]));
            }
        }
        ++out;
    }
}

}  // namespace

TEST_CASE("voxel grid: bit-exact against brute force on every key path, near 2^31 voxels and on voxel faces") {
    // The paths: keys of at most 27 bits counted into buckets (a frame near
    // the origin), int32 voxel indices packed with the index and radix-sorted
    // (wider keys), int64 indices (a cloud 2e9 leaves from the origin), 64-bit
    // keys beside the index (1 mm over 1 km), and (k, j, i) triples (beyond
    // 2^64 cells). All must give the same, exactly specified answer.
    struct Case {
        double offset, spread;
        float leaf;
    };
    const Case cases[] = {
        {0.0, 3.0, 0.05f},           // buckets (20 key bits)
        {0.0, 3.0, 0.01f},           // buckets (26 key bits: 2^13 buckets of 2^13 keys)
        {0.5, 0.001, 1.0f},          // buckets: one voxel, no key bits
        {0.0, 20.0, 0.002f},         // int32 packed and radix-sorted (43 key bits)
        {-2.0, 1.0, 0.25f},          // negative coordinates, many exactly on voxel faces (see below)
        {2147483.75, 0.5, 0.001f},   // indices straddling +2^31 (the int32 limit): int64 path
        {-2147483.75, 0.5, 0.001f},  // ... and -2^31 (floats 0.25 m apart here)
        {0.0, 500.0, 0.001f},        // 60-bit keys: (key, index) pairs
        {0.0, 500.0, 1e-6f},         // 2^90 cells: triples
    };
    Random rng(2026);
    VoxelGrid reused;
    for (const Case& c : cases) {
        CAPTURE(c.offset);
        CAPTURE(c.leaf);
        const int n = 3000;
        PointMatrix pts(n, 3), nrm(n, 3);
        for (int i = 0; i < n; ++i) {
            for (int a = 0; a < 3; ++a) {
                // A third of the points on multiples of the leaf (voxel faces:
                // floor must not round them into the voxel below).
                const double v = i % 3 == 0 ? c.offset + double(c.leaf) * double(int(rng.uniform_index(16)) - 8)
                                            : c.offset + rng.uniform(-c.spread, c.spread);
                pts(i, a) = float(v);
                nrm(i, a) = i % 11 == 0 ? kNaN : float(rng.uniform(-1, 1));
            }
            if (i % 2 == 1) pts.row(i) = pts.row(i - 1);  // duplicates: voxels of several points
        }
        const PointCloud plain(pts), with_normals(pts, nrm);
        const Eigen::Vector3f leaf(c.leaf, c.leaf * 1.5f, c.leaf);
        VoxelGridOptions opt;
        opt.leaf_size = leaf;
        check_voxels_bit_exact(plain, voxel_grid(plain, opt), leaf);
        check_voxels_bit_exact(with_normals, voxel_grid(with_normals, opt), leaf);
        reused.set_options(opt);
        check_voxels_bit_exact(with_normals, reused.apply(with_normals), leaf);
    }
}

TEST_CASE("voxel grid: applying into a kept result gives a fresh result's answer") {
    // apply(cloud, out) reuses out's memory; nothing of the previous frame may
    // leak into the next (labels, counts, normals, dropped voxels).
    Random rng(41);
    const PointCloud big(random_points(rng, 6000, false, 3.f));
    const PointCloud small(random_points(rng, 50, true));
    PointMatrix pts = random_points(rng, 4000, false, 2.f), nrm = random_points(rng, 4000, false, 1.f);
    const PointCloud with_normals(pts, nrm);
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f(0.1f, 0.2f, 0.15f);
    VoxelGrid grid(opt), fresh_grid(opt);
    VoxelGridResult kept;
    for (Index min_points : {Index(1), Index(2)}) {
        opt.min_points_per_voxel = min_points;
        grid.set_options(opt);
        fresh_grid.set_options(opt);
        for (const PointCloud* c : {&big, &small, &with_normals, &big, &with_normals, &small}) {
            grid.apply(*c, kept);
            const VoxelGridResult fresh = fresh_grid.apply(*c);
            CHECK(kept.counts == fresh.counts);
            CHECK(kept.voxel_of == fresh.voxel_of);
            CHECK(kept.cloud.points() == fresh.cloud.points());
            REQUIRE(kept.cloud.has_normals() == c->has_normals());
            if (c->has_normals()) CHECK(kept.cloud.normals() == fresh.cloud.normals());  // finite normals in: no NaN out
        }
    }
}

TEST_CASE("voxel grid: one-shot calls from several threads at once give the serial answers") {
    // voxel_grid() keeps one VoxelGrid per thread: threads must not share it.
    Random rng(31);
    std::vector<PointCloud> clouds;
    for (int k = 0; k < 4; ++k) clouds.emplace_back(random_points(rng, 20000 + 5000 * k, false, 2.f));
    VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Constant(0.05f);
    std::vector<VoxelGridResult> serial;
    for (const auto& c : clouds) serial.push_back(voxel_grid(c, opt));
    std::vector<VoxelGridResult> parallel(clouds.size());
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < clouds.size(); ++k)
        threads.emplace_back([&, k] {
            for (int rep = 0; rep < 3; ++rep) parallel[k] = voxel_grid(clouds[k], opt);
        });
    for (auto& t : threads) t.join();
    for (std::size_t k = 0; k < clouds.size(); ++k) {
        CHECK(parallel[k].counts == serial[k].counts);
        CHECK(parallel[k].voxel_of == serial[k].voxel_of);
        CHECK(parallel[k].cloud.points() == serial[k].cloud.points());
    }
}

TEST_CASE("voxel grid: hostile input") {
    const PointCloud cloud(PointMatrix::Random(10, 3));
    VoxelGridOptions opt;
    for (float bad : {0.f, -0.01f, kNaN, std::numeric_limits<float>::infinity()}) {
        opt.leaf_size = Eigen::Vector3f(0.1f, bad, 0.1f);
        CHECK_THROWS_WITH_AS(voxel_grid(cloud, opt), doctest::Contains("leaf_size.y"), InvalidArgument);
    }
    opt.leaf_size = Eigen::Vector3f::Constant(0.1f);
    opt.min_points_per_voxel = 0;
    CHECK_THROWS_AS(voxel_grid(cloud, opt), InvalidArgument);
    CHECK_THROWS_WITH_AS(voxel_downsample(PointCloud(), 0.1f), doctest::Contains("empty"), InvalidArgument);
    PointMatrix far(1, 3);
    far << 1e10f, 0, 0;
    CHECK_THROWS_WITH_AS(voxel_downsample(PointCloud(far), 1e-30f), doctest::Contains("too small"), InvalidArgument);
    PointMatrix with_nan = PointMatrix::Zero(3, 3);
    with_nan(1, 2) = kNaN;
    opt.min_points_per_voxel = 1;
    CHECK_THROWS_WITH_AS(voxel_grid(view_of(with_nan), opt), doctest::Contains("not finite"), InvalidArgument);
}

// ---------------------------------------------------------------- clustering

namespace {

/// Lattice blobs (spacing 1 cm, so connected at tolerance 1.5 cm) of distinct
/// sizes, at least 0.5 m apart, plus isolated noise points.
PointMatrix blob_scene(Random& rng, std::vector<std::vector<Eigen::Vector3f>>& blobs, int noise) {
    blobs.clear();
    std::vector<Eigen::Vector3f> all;
    const int count = 5;
    for (int b = 0; b < count; ++b) {
        const Eigen::Vector3f origin(float(b) * 1.0f, float(rng.uniform(-0.2, 0.2)), 2.f);
        const int nx = 3 + b * 2, ny = 4 + b, nz = 2;
        std::vector<Eigen::Vector3f> blob;
        for (int i = 0; i < nx; ++i)
            for (int j = 0; j < ny; ++j)
                for (int k = 0; k < nz; ++k)
                    blob.push_back(origin + 0.01f * Eigen::Vector3f(float(i), float(j), float(k)) +
                                   Eigen::Vector3f::Constant(float(rng.uniform(-0.001, 0.001))));
        all.insert(all.end(), blob.begin(), blob.end());
        blobs.push_back(blob);
    }
    for (int i = 0; i < noise; ++i) all.emplace_back(float(i) + 0.5f, 3.f, 5.f);  // > 0.5 m from everything
    PointMatrix p(Eigen::Index(all.size()), 3);
    for (std::size_t i = 0; i < all.size(); ++i) p.row(Eigen::Index(i)) = all[i].transpose();
    return p;
}

std::set<std::vector<float>> as_point_sets(const PointCloud& cloud, const std::vector<Index>& members) {
    std::set<std::vector<float>> s;
    for (Index i : members) s.insert({cloud.point(i).x(), cloud.point(i).y(), cloud.point(i).z()});
    return s;
}

}  // namespace

TEST_CASE("clustering: recovers synthetic clusters exactly, largest first, invariant to point order") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        Random rng(seed);
        std::vector<std::vector<Eigen::Vector3f>> blobs;
        const PointMatrix pts = blob_scene(rng, blobs, 6);
        const PointCloud cloud(pts);
        ClusteringOptions opt;
        opt.tolerance = 0.015f;
        opt.min_size = 2;  // drops the noise points
        const Clusters c = euclidean_clusters(cloud, opt);
        REQUIRE(c.size() == blobs.size());
        // Largest first: blob sizes grow with b, so cluster j is blob 4 - j.
        for (std::size_t j = 0; j < c.size(); ++j) {
            const auto& blob = blobs[blobs.size() - 1 - j];
            REQUIRE(c[j].size() == blob.size());
            CHECK(std::is_sorted(c[j].begin(), c[j].end()));
            std::set<std::vector<float>> truth;
            for (const auto& p : blob) truth.insert({p.x(), p.y(), p.z()});
            CHECK(as_point_sets(cloud, c[j]) == truth);
        }
        // Shuffle the points: the same clusters (as point sets) in the same order.
        std::vector<Index> perm = iota_indices(cloud.size());
        for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.uniform_index(Index(i))]);
        const PointCloud shuffled = cloud.select(perm);
        const Clusters cs = euclidean_clusters(shuffled, opt);
        REQUIRE(cs.size() == c.size());
        for (std::size_t j = 0; j < c.size(); ++j) CHECK(as_point_sets(shuffled, cs[j]) == as_point_sets(cloud, c[j]));
        // Size limits.
        opt.min_size = 1;
        CHECK(euclidean_clusters(cloud, opt).size() == blobs.size() + 6);
        opt.min_size = Index(blobs[1].size());
        opt.max_size = Index(blobs[3].size());
        const Clusters mid = euclidean_clusters(cloud, opt);
        REQUIRE(mid.size() == 3);
        CHECK(mid[0].size() == blobs[3].size());
        CHECK(mid[2].size() == blobs[1].size());
    }
}

TEST_CASE("clustering: ties in size are ordered by smallest index") {
    PointMatrix pts(4, 3);
    pts << 5, 0, 0, 0, 0, 0, 5.01f, 0, 0, 0.01f, 0, 0;
    ClusteringOptions opt;
    opt.tolerance = 0.02f;
    const Clusters c = euclidean_clusters(PointCloud(pts), opt);
    REQUIRE(c.size() == 2);
    CHECK(c[0] == std::vector<Index>{0, 2});
    CHECK(c[1] == std::vector<Index>{1, 3});
}

TEST_CASE("clustering: organized and kd-tree paths agree on a depth frame after table removal") {
    const test::SynthFrame frame = test::render_frame(test::table_scene());
    const PointCloud full = frame.cloud();
    std::vector<Index> objects;
    for (Index i = 0; i < full.size(); ++i)
        if (frame.label[std::size_t(full.source_index(i))] >= test::kFirstObject) objects.push_back(i);
    const PointCloud cloud = full.select(objects);
    REQUIRE(cloud.is_organized());
    ClusteringOptions opt;
    opt.tolerance = 0.02f;
    opt.min_size = 50;
    opt.search = ClusterSearch::Organized;
    const Clusters organized = euclidean_clusters(cloud, opt);
    opt.search = ClusterSearch::KdTree;
    const Clusters kd = euclidean_clusters(cloud, opt);
    REQUIRE(organized.size() == 4);
    CHECK(organized == kd);
    // Each cluster is exactly one object.
    std::set<int> seen;
    for (const auto& c : organized) {
        const int lab = frame.label[std::size_t(cloud.source_index(c.front()))];
        for (Index i : c) REQUIRE(frame.label[std::size_t(cloud.source_index(i))] == lab);
        seen.insert(lab);
    }
    CHECK(seen.size() == 4);
    opt.search = ClusterSearch::Automatic;
    CHECK(euclidean_clusters(cloud, opt) == organized);
}

TEST_CASE("clustering (organized): union-find equals a breadth-first search over the pixel window, in any point order") {
    SHAPESAC_PROPERTY("organized clusters == BFS reference", [] {
        const int w = *rc::gen::inRange(1, 41), h = *rc::gen::inRange(1, 31);
        const int window = *rc::gen::inRange(1, 4);
        const auto seed = *rc::gen::arbitrary<std::uint32_t>();
        Random rng(seed);
        // A stepped surface with holes: depth levels 0.05 apart against a
        // 0.04 tolerance make edges everywhere; near-ties sit on both sides.
        PointMatrix px(Eigen::Index(w) * h, 3);
        for (int r = 0; r < h; ++r)
            for (int c = 0; c < w; ++c) {
                const Eigen::Index p = Eigen::Index(r) * w + c;
                if (rng.uniform(0.0, 1.0) < 0.2) {
                    px.row(p).setConstant(std::numeric_limits<float>::quiet_NaN());
                    continue;
                }
                px.row(p) << 0.01f * float(c), 0.01f * float(r), 0.05f * float(rng.uniform_index(3)) + float(rng.uniform(0.0, 0.005));
            }
        PointCloud cloud = PointCloud::organized(w, h, px);
        if (cloud.empty()) return;
        if (*rc::gen::arbitrary<bool>()) {  // points out of pixel order
            std::vector<Index> perm = iota_indices(cloud.size());
            for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.uniform_index(Index(i))]);
            cloud = cloud.select(perm);
        }
        ClusteringOptions opt;
        opt.tolerance = 0.04f;
        opt.pixel_window = window;
        opt.min_size = Index(*rc::gen::inRange(1, 4));
        opt.search = ClusterSearch::Organized;
        const Clusters got = euclidean_clusters(cloud, opt);
        // Reference: breadth-first search over the window's pixels.
        std::vector<std::int32_t> at(std::size_t(w) * std::size_t(h), -1);
        for (Index i = 0; i < cloud.size(); ++i) at[std::size_t(cloud.source_index(i))] = std::int32_t(i);
        std::vector<char> seen(cloud.size(), 0);
        Clusters expect;
        for (Index s = 0; s < cloud.size(); ++s) {
            if (seen[s]) continue;
            std::vector<Index> members{s};
            seen[s] = 1;
            for (std::size_t head = 0; head < members.size(); ++head) {
                const Index i = members[head];
                const int r = int(cloud.source_index(i) / w), c = int(cloud.source_index(i) % w);
                for (int dr = -window; dr <= window; ++dr)
                    for (int dc = -window; dc <= window; ++dc) {
                        if (r + dr < 0 || r + dr >= h || c + dc < 0 || c + dc >= w) continue;
                        const std::int32_t j = at[std::size_t(r + dr) * std::size_t(w) + std::size_t(c + dc)];
                        if (j < 0 || seen[Index(j)]) continue;
                        const Eigen::Vector3f d = cloud.point(i) - cloud.point(Index(j));
                        if (d.x() * d.x() + d.y() * d.y() + d.z() * d.z() > opt.tolerance * opt.tolerance) continue;
                        seen[Index(j)] = 1;
                        members.push_back(Index(j));
                    }
            }
            if (members.size() < opt.min_size) continue;
            std::sort(members.begin(), members.end());
            expect.push_back(std::move(members));
        }
        std::sort(expect.begin(), expect.end(), [](const std::vector<Index>& a, const std::vector<Index>& b) {
            return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
        });
        RC_ASSERT(got == expect);
    });
}

TEST_CASE("clustering: hostile input") {
    const PointCloud cloud(PointMatrix::Random(10, 3));
    ClusteringOptions opt;
    for (float bad : {0.f, -1.f, kNaN}) {
        opt.tolerance = bad;
        CHECK_THROWS_WITH_AS(euclidean_clusters(cloud, opt), doctest::Contains("tolerance"), InvalidArgument);
    }
    opt.tolerance = 0.1f;
    opt.min_size = 0;
    CHECK_THROWS_WITH_AS(euclidean_clusters(cloud, opt), doctest::Contains("min_size"), InvalidArgument);
    opt.min_size = 5;
    opt.max_size = 4;
    CHECK_THROWS_WITH_AS(euclidean_clusters(cloud, opt), doctest::Contains("max_size"), InvalidArgument);
    opt.max_size = 100;
    CHECK_THROWS_WITH_AS(euclidean_clusters(PointCloud(), opt), doctest::Contains("empty"), InvalidArgument);
    CHECK_THROWS_WITH_AS(euclidean_clusters_organized(cloud, opt), doctest::Contains("not organized"), InvalidArgument);
    opt.pixel_window = 0;
    CHECK_THROWS_AS(euclidean_clusters(cloud, opt), InvalidArgument);
}

// ---------------------------------------------------------------- normals

namespace {

struct Surface {
    PointMatrix points;
    PointMatrix truth;  // unit normals, facing the origin
};

Surface sample_plane(Random& rng, int n) {
    const Eigen::Vector3f nrm = Eigen::Vector3f(0.3f, -0.2f, -1.f).normalized();  // faces the origin (z = 2 plane-ish)
    Eigen::Vector3f u = nrm.unitOrthogonal(), v = nrm.cross(u);
    Surface s{PointMatrix(n, 3), PointMatrix(n, 3)};
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3f p = Eigen::Vector3f(0, 0, 2) + float(rng.uniform(-1, 1)) * u + float(rng.uniform(-1, 1)) * v;
        s.points.row(i) = p.transpose();
        s.truth.row(i) = nrm.transpose();
    }
    return s;
}

Surface sample_sphere(Random& rng, int n, const Eigen::Vector3f& c, float r) {
    Surface s{PointMatrix(n, 3), PointMatrix(n, 3)};
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3f d(float(rng.normal()), float(rng.normal()), float(rng.normal()));
        d.normalize();
        s.points.row(i) = (c + r * d).transpose();
        const Eigen::Vector3f p = c + r * d;
        s.truth.row(i) = (d.dot(-p) >= 0 ? d : Eigen::Vector3f(-d)).transpose();
    }
    return s;
}

Surface sample_cylinder(Random& rng, int n, float r) {
    // Axis through (0, 0, 3) along (1, 1, 0)/sqrt(2).
    const Eigen::Vector3f c(0, 0, 3), a = Eigen::Vector3f(1, 1, 0).normalized();
    const Eigen::Vector3f e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    Surface s{PointMatrix(n, 3), PointMatrix(n, 3)};
    for (int i = 0; i < n; ++i) {
        const double th = rng.uniform(0, 2 * kPi);
        const Eigen::Vector3f d = float(std::cos(th)) * e1 + float(std::sin(th)) * e2;
        const Eigen::Vector3f p = c + float(rng.uniform(-0.5, 0.5)) * a + r * d;
        s.points.row(i) = p.transpose();
        s.truth.row(i) = (d.dot(-p) >= 0 ? d : Eigen::Vector3f(-d)).transpose();
    }
    return s;
}

/// Largest angle (degrees) between estimated and true normals, and whether
/// every estimate faces the viewpoint (the origin).
std::pair<double, bool> worst_angle(const PointCloud& cloud, const PointMatrix& est, const PointMatrix& truth) {
    double worst = 0;
    bool facing = true;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f e = est.row(i).transpose();
        REQUIRE(e.allFinite());
        // Accuracy of the line (sign-free): at a silhouette the true normal is
        // perpendicular to the view ray and either sign faces the viewpoint.
        const double a = angle_deg(e, truth.row(i).transpose());
        worst = std::max(worst, std::min(a, 180.0 - a));
        facing = facing && e.dot(-cloud.point(i)) >= 0.f;
    }
    return {worst, facing};
}

}  // namespace

TEST_CASE("normals (k-nearest PCA): plane, sphere, cylinder within stated angles, oriented to the viewpoint") {
    Random rng(11);
    KnnNormalOptions opt;
    opt.k = 16;
    {
        const Surface s = sample_plane(rng, 3000);
        const PointCloud cloud(s.points);
        const NormalEstimate e = estimate_normals(cloud, opt);
        const auto [worst, facing] = worst_angle(cloud, e.normals, s.truth);
        CHECK(worst < 0.05);  // exact plane: only rounding
        CHECK(facing);
        CHECK(e.curvature.maxCoeff() < 1e-6f);
    }
    {
        const Surface s = sample_sphere(rng, 20000, Eigen::Vector3f(0.2f, -0.1f, 3.f), 0.5f);
        const PointCloud cloud(s.points);
        const NormalEstimate e = estimate_normals(cloud, opt);
        const auto [worst, facing] = worst_angle(cloud, e.normals, s.truth);
        CHECK(worst < 3.0);  // neighbourhood ~ 3 cm on a 50 cm sphere
        CHECK(facing);
        // Curvature of a sphere is small but positive.
        CHECK(e.curvature.minCoeff() > 0.f);
    }
    {
        const Surface s = sample_cylinder(rng, 20000, 0.3f);
        const PointCloud cloud(s.points);
        const NormalEstimate e = estimate_normals(cloud, opt);
        const auto [worst, facing] = worst_angle(cloud, e.normals, s.truth);
        CHECK(worst < 3.0);
        CHECK(facing);
    }
    {
        // Viewpoint on the other side flips every normal.
        const Surface s = sample_plane(rng, 500);
        const PointCloud cloud(s.points);
        opt.viewpoint = Eigen::Vector3f(0, 0, 10);
        const NormalEstimate e = estimate_normals(cloud, opt);
        for (Index i = 0; i < cloud.size(); ++i) REQUIRE(e.normals.row(i).dot(s.truth.row(i)) < -0.999f);
        PointMatrix flipped = e.normals;
        orient_toward_viewpoint(cloud, flipped, Eigen::Vector3f::Zero());
        for (Index i = 0; i < cloud.size(); ++i) REQUIRE(flipped.row(i).dot(s.truth.row(i)) > 0.999f);
    }
}

TEST_CASE("normals (k-nearest PCA): degenerate neighbourhoods give NaN; hostile input") {
    PointMatrix line(20, 3);
    for (int i = 0; i < 20; ++i) line.row(i) << 0.1f * float(i), 0.2f * float(i), 1.f;
    const NormalEstimate e = estimate_normals(PointCloud(line));
    for (Index i = 0; i < 20; ++i) CHECK(std::isnan(e.normals(i, 0)));
    CHECK(std::isnan(e.curvature[0]));
    PointMatrix two(2, 3);
    two << 0, 0, 1, 1, 0, 1;
    CHECK(std::isnan(estimate_normals(PointCloud(two)).normals(0, 2)));
    KnnNormalOptions opt;
    opt.k = 0;
    CHECK_THROWS_WITH_AS(estimate_normals(PointCloud(line), opt), doctest::Contains("k must be"), InvalidArgument);
    opt.k = 2;
    CHECK_THROWS_AS(estimate_normals(PointCloud(line), opt), InvalidArgument);
    CHECK_THROWS_WITH_AS(estimate_normals(PointCloud()), doctest::Contains("empty"), InvalidArgument);
}

TEST_CASE("normals (organized): analytic plane and sphere in a rendered frame, oriented to the camera") {
    using test::SynthPrimitive;
    const std::vector<SynthPrimitive> scene = {
        {SynthPrimitive::plane, Eigen::Vector3f(0.2f, -0.3f, -1.f).normalized(), Eigen::Vector3f(2.5f, 0, 0), 1},
        {SynthPrimitive::sphere, Eigen::Vector3f(0.3f, 0.1f, 1.5f), Eigen::Vector3f(0.3f, 0, 0), 2},
    };
    const test::SynthFrame f = test::render_frame(scene);
    const PointCloud cloud = f.cloud();
    const PointMatrix est = estimate_normals_organized(cloud);
    REQUIRE(est.rows() == Eigen::Index(cloud.size()));
    std::vector<double> plane_err, sphere_err;
    std::size_t invalid = 0;
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f e = est.row(i).transpose();
        if (!e.allFinite()) {
            ++invalid;
            continue;
        }
        REQUIRE(std::abs(e.norm() - 1.f) < 1e-4f);
        REQUIRE(e.dot(-cloud.point(i)) >= 0.f);
        const std::size_t px = std::size_t(cloud.source_index(i));
        const double err = angle_deg(e, f.normals.row(Eigen::Index(px)).transpose());
        (f.label[px] == 1 ? plane_err : sphere_err).push_back(err);
    }
    // Invalid only near the depth jump at the sphere's outline.
    CHECK(double(invalid) < 0.03 * double(cloud.size()));
    std::sort(plane_err.begin(), plane_err.end());
    std::sort(sphere_err.begin(), sphere_err.end());
    REQUIRE(plane_err.size() > 100000);
    REQUIRE(sphere_err.size() > 10000);
    const auto pct = [](const std::vector<double>& v, double q) { return v[std::size_t(q * double(v.size() - 1))]; };
    // Stated accuracy (measured: plane 0.03 deg at p99, sphere 0.08 deg median,
    // 1.0 deg p95): the plane within 0.5 deg for 99 % of its pixels; the
    // sphere within 0.5 deg at the median and 2 deg at the 95th percentile
    // (the smoothing blurs the rim, where the surface turns away).
    CHECK(pct(plane_err, 0.99) < 0.5);
    CHECK(pct(sphere_err, 0.5) < 0.5);
    CHECK(pct(sphere_err, 0.95) < 2.0);
}

TEST_CASE("normals (organized): a reused estimator gives the one-shot answer on frames of any content") {
    const test::SynthFrame a = test::render_frame(test::table_scene());
    const test::SynthFrame b = test::render_frame(
        {{test::SynthPrimitive::sphere, Eigen::Vector3f(0.f, 0.f, 1.f), Eigen::Vector3f(0.4f, 0, 0), 1}});
    OrganizedNormalEstimator estimator;
    for (const test::SynthFrame* f : {&a, &b, &a}) {
        const PointCloud cloud = f->cloud();
        const PointMatrix once = estimate_normals_organized(cloud);
        const PointMatrix again = estimator.compute(cloud);
        REQUIRE(once.rows() == again.rows());
        // NaN != NaN: compare the NaN patterns, then the values.
        CHECK((once.array().isNaN() == again.array().isNaN()).all());
        CHECK((once.array().isNaN() || once.array() == again.array()).all());
        // The one-shot function keeps one estimator per thread: other options
        // in between must not leak into the next call.
        OrganizedNormalOptions wide;
        wide.half_window = 6;
        wide.smoothing_radius = 2;
        const PointMatrix wide_once = estimate_normals_organized(cloud, wide);
        const PointMatrix wide_fresh = OrganizedNormalEstimator(wide).compute(cloud);
        CHECK((wide_once.array().isNaN() == wide_fresh.array().isNaN()).all());
        CHECK((wide_once.array().isNaN() || wide_once.array() == wide_fresh.array()).all());
        const PointMatrix back = estimate_normals_organized(cloud);
        CHECK((back.array().isNaN() || back.array() == once.array()).all());
    }
    // Points out of pixel order (select with shuffled indices) take the
    // gather path: the same normals, point for point.
    const PointCloud cloud = a.cloud();
    std::vector<Index> perm = iota_indices(cloud.size());
    Random rng(9);
    for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.uniform_index(Index(i))]);
    const PointCloud shuffled = cloud.select(perm);
    REQUIRE(shuffled.is_organized());
    const PointMatrix ref = estimate_normals_organized(cloud);
    const PointMatrix got = estimator.compute(shuffled);
    for (Index k = 0; k < shuffled.size(); ++k) {
        const Eigen::Vector3f e = got.row(k).transpose(), r = ref.row(perm[k]).transpose();
        REQUIRE(e.allFinite() == r.allFinite());
        if (e.allFinite()) REQUIRE(e == r);
    }
}

TEST_CASE("organized paths: tiny frames (smaller than the windows) neither crash nor invent normals") {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 7}, {7, 1}, {3, 2}, {9, 9}}) {
        PointMatrix px(w * h, 3);
        for (int r = 0; r < h; ++r)
            for (int c = 0; c < w; ++c) px.row(r * w + c) << 0.01f * float(c), 0.01f * float(r), 1.f;
        const PointCloud cloud = PointCloud::organized(w, h, px);
        const PointMatrix n = estimate_normals_organized(cloud);
        REQUIRE(n.rows() == Eigen::Index(cloud.size()));
        if (w == 9) CHECK(n.row(4 * 9 + 4).allFinite());  // the centre of a 9 x 9 patch has its full window
        for (Index i = 0; i < cloud.size(); ++i) {
            const Eigen::Vector3f e = n.row(i).transpose();
            if (w == 1 || h == 1) REQUIRE(!e.allFinite());                          // a line has no normal
            if (e.allFinite()) REQUIRE(angle_deg(e, Eigen::Vector3f(0, 0, -1)) < 1e-3);  // the plane z = 1
        }
        ClusteringOptions opt;
        opt.tolerance = 0.015f;
        opt.pixel_window = 3;
        const Clusters c = euclidean_clusters(cloud, opt);
        REQUIRE(c.size() == 1);
        CHECK(c[0].size() == cloud.size());
    }
}

TEST_CASE("normals (organized): hostile input") {
    const PointCloud cloud(PointMatrix::Random(10, 3));
    CHECK_THROWS_WITH_AS(estimate_normals_organized(cloud), doctest::Contains("not organized"), InvalidArgument);
    const test::SynthFrame f = test::render_frame(test::table_scene());
    OrganizedNormalOptions opt;
    opt.half_window = 0;
    CHECK_THROWS_WITH_AS(estimate_normals_organized(f.cloud(), opt), doctest::Contains("half_window"), InvalidArgument);
    opt.half_window = 4;
    opt.max_depth_change_factor = -1.f;
    CHECK_THROWS_AS(estimate_normals_organized(f.cloud(), opt), InvalidArgument);
}

// ---------------------------------------------------------------- crops

TEST_CASE("crops: pass-through, radius removal (both variants), height-limited sphere, k nearest") {
    Random rng(5);
    const PointCloud cloud(random_points(rng, 3000, false, 2.f));
    const auto& P = cloud.points();
    // Pass-through along y.
    std::vector<Index> expect;
    for (Index i = 0; i < cloud.size(); ++i)
        if (P(i, 1) >= -0.5f && P(i, 1) <= 0.25f) expect.push_back(i);
    CHECK(pass_through(cloud, Axis::Y, -0.5f, 0.25f) == expect);
    const auto outside = pass_through(cloud, Axis::Y, -0.5f, 0.25f, true);
    CHECK(outside.size() + expect.size() == cloud.size());

    // Paper 002 §IV-B1: the two filter variants and brute force agree.
    const Eigen::Vector3f origin(0.1f, 0.f, -0.2f);
    const float r_fil = 0.35f * 2.f;
    expect.clear();
    for (Index i = 0; i < cloud.size(); ++i)
        if ((cloud.point(i) - origin).squaredNorm() > r_fil * r_fil) expect.push_back(i);
    const KdTree tree(cloud);
    const auto geo = remove_within_radius(cloud, origin, r_fil);
    CHECK(geo == remove_within_radius(cloud, tree, origin, r_fil));
    CHECK(std::abs(int(geo.size()) - int(expect.size())) <= 1);  // float rounding at the boundary at most

    // Eq. 2.
    const Eigen::Vector3f n = Eigen::Vector3f(0.f, 1.f, 0.2f).normalized();
    const Eigen::Vector3f p_q = ground_contact_point(n, 0.6f);
    CHECK((p_q - 0.6f * n).norm() < 1e-6f);
    const auto hs = height_limited_sphere(cloud, p_q, n * 3.f, 1.0f, 0.4f);
    expect.clear();
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f d = cloud.point(i) - p_q;
        if (d.squaredNorm() <= 1.0f && std::abs(d.dot(n)) <= 0.2f) expect.push_back(i);
    }
    CHECK(hs == expect);
    CHECK(!hs.empty());

    // k nearest as a sub-cloud.
    const auto kn = k_nearest(cloud, tree, p_q, 50);
    REQUIRE(kn.size() == 50);
    std::vector<std::pair<float, Index>> all;
    for (Index i = 0; i < cloud.size(); ++i) all.emplace_back(brute_d2(p_q, P, int(i)), i);
    std::sort(all.begin(), all.end());
    std::vector<Index> first50;
    for (int j = 0; j < 50; ++j) first50.push_back(all[std::size_t(j)].second);
    std::sort(first50.begin(), first50.end());
    CHECK(kn == first50);
    const PointCloud sub = cloud.select(kn);
    CHECK(sub.size() == 50);
    CHECK(k_nearest(cloud, p_q, 5000).size() == cloud.size());
}

TEST_CASE("crops: hostile input") {
    const PointCloud cloud(PointMatrix::Random(10, 3));
    const KdTree tree(cloud);
    CHECK_THROWS_WITH_AS(pass_through(cloud, Axis::X, 1.f, 0.f), doctest::Contains("min <= max"), InvalidArgument);
    CHECK_THROWS_AS(pass_through(cloud, Axis::X, kNaN, 0.f), InvalidArgument);
    CHECK_THROWS_WITH_AS(pass_through(PointCloud(), Axis::X, 0.f, 1.f), doctest::Contains("empty"), InvalidArgument);
    CHECK_THROWS_WITH_AS(remove_within_radius(cloud, Eigen::Vector3f::Zero(), 0.f), doctest::Contains("r_fil"), InvalidArgument);
    CHECK_THROWS_AS(remove_within_radius(cloud, tree, Eigen::Vector3f::Zero(), -1.f), InvalidArgument);
    CHECK_THROWS_AS(remove_within_radius(cloud, Eigen::Vector3f(kNaN, 0, 0), 1.f), InvalidArgument);
    CHECK_THROWS_WITH_AS(height_limited_sphere(cloud, Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), 1.f, 1.f),
                         doctest::Contains("non-zero"), InvalidArgument);
    CHECK_THROWS_WITH_AS(height_limited_sphere(cloud, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(), 1.f, 0.f),
                         doctest::Contains("h must be"), InvalidArgument);
    CHECK_THROWS_WITH_AS(k_nearest(cloud, tree, Eigen::Vector3f::Zero(), 0), doctest::Contains("k must be"), InvalidArgument);
    const PointCloud other(PointMatrix::Random(11, 3));
    CHECK_THROWS_AS(k_nearest(other, tree, Eigen::Vector3f::Zero(), 1), InvalidArgument);
}

// ---------------------------------------------------------------- plane hull

namespace {

/// Brute force: (i, j) is a counter-clockwise hull edge when every other point
/// lies strictly to its left (random points: no three collinear).
std::set<Index> brute_hull(const std::vector<Eigen::Vector2d>& q) {
    std::set<Index> v;
    for (std::size_t i = 0; i < q.size(); ++i)
        for (std::size_t j = 0; j < q.size(); ++j) {
            if (i == j) continue;
            bool edge = true;
            for (std::size_t k = 0; k < q.size() && edge; ++k)
                if (k != i && k != j) edge = spatial::detail::cross2(q[i], q[j], q[k]) > 0;
            if (edge) {
                v.insert(Index(i));
                v.insert(Index(j));
            }
        }
    return v;
}

}  // namespace

TEST_CASE("plane hull: equals a brute-force hull of points on a tilted plane") {
    SHAPESAC_PROPERTY("monotone chain == brute force", [] {
        // Past 32 points the eight-extremes filter runs before the sort.
        const int n = *rc::gen::inRange(3, 400);
        const auto seed = *rc::gen::arbitrary<std::uint32_t>();
        Random rng(seed);
        Eigen::Vector3f nrm(float(rng.normal()), float(rng.normal()), float(rng.normal()));
        RC_PRE(nrm.norm() > 0.1f);
        nrm.normalize();
        const float d = float(rng.uniform(-3, 3));
        const Eigen::Vector3f e1 = nrm.unitOrthogonal(), e2 = nrm.cross(e1);
        PointMatrix pts(n, 3);
        std::vector<Eigen::Vector2d> q(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1);
            // Off the plane by up to 1 cm: the hull works on the projection.
            const Eigen::Vector3f p = -d * nrm + float(a) * e1 + float(b) * e2 + float(rng.uniform(-0.01, 0.01)) * nrm;
            pts.row(i) = p.transpose();
            q[std::size_t(i)] = {double(p.dot(e1)), double(p.dot(e2))};
        }
        const PointCloud cloud(pts);
        const PlaneHull h = plane_hull(cloud, nrm, d);
        const std::set<Index> truth = brute_hull(q);
        RC_ASSERT(std::set<Index>(h.vertices.begin(), h.vertices.end()) == truth);
        RC_ASSERT(h.vertices.size() == truth.size());
        // Counter-clockwise around n: positive area, every turn to the left.
        double area2 = 0, perim = 0;
        const std::size_t m = h.vertices.size();
        for (std::size_t k = 0; k < m; ++k) {
            const auto& a = q[h.vertices[k]];
            const auto& b = q[h.vertices[(k + 1) % m]];
            area2 += a.x() * b.y() - b.x() * a.y();
            perim += (b - a).norm();
        }
        RC_ASSERT(std::abs(h.area - 0.5 * area2) < 1e-5);
        RC_ASSERT(std::abs(h.perimeter - perim) < 1e-5);
        RC_ASSERT(h.area > 0);
        for (const auto& p : h.polygon_3d) RC_ASSERT(std::abs(p.dot(nrm) + d) < 1e-4f);
    });
}

TEST_CASE("plane hull: square with interior points, collinear, tiny and duplicate inputs") {
    const Eigen::Vector3f n(0, 0, 1);
    {
        PointMatrix pts(9, 3);
        pts << 0.5f, 0.5f, 1, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0.5f, 0, 1, 0.2f, 0.7f, 1, 0, 0, 1, 1, 0.5f, 1;
        const PlaneHull h = plane_hull(PointCloud(pts), n, -1.f);
        CHECK(h.vertices == std::vector<Index>{1, 2, 3, 4});  // duplicate corner 7 and edge points 5, 8 left out
        CHECK(h.area == doctest::Approx(1.0));
        CHECK(h.perimeter == doctest::Approx(4.0));
        for (const auto& p : h.polygon_3d) CHECK(p.z() == doctest::Approx(1.0));
    }
    {
        PointMatrix line(5, 3);
        line << 0, 0, 0, 1, 1, 0, 0.5f, 0.5f, 0, 2, 2, 0.3f, 0.25f, 0.25f, 0;
        const PlaneHull h = plane_hull(PointCloud(line), n, 0.f);
        CHECK(h.vertices.size() == 2);
        CHECK(h.area == 0.0);
        CHECK(h.perimeter == doctest::Approx(2.0 * std::sqrt(8.0)).epsilon(1e-6));
    }
    {
        PointMatrix one(3, 3);
        one << 0.3f, 0.4f, 5, 0.3f, 0.4f, 5, 0.3f, 0.4f, -2;  // one spot, seen from above
        const PlaneHull h = plane_hull(PointCloud(one), n, 0.f);
        CHECK(h.vertices == std::vector<Index>{0});
        CHECK(h.area == 0.0);
        CHECK(h.perimeter == 0.0);
        CHECK(h.polygon_3d[0].isApprox(Eigen::Vector3f(0.3f, 0.4f, 0.f)));
    }
    {
        // A tiny triangle (micrometres) keeps its three vertices: no absolute epsilon.
        PointMatrix tiny(3, 3);
        tiny << 1, 1, 0, 1.000002f, 1, 0, 1, 1.000002f, 0;
        const PlaneHull h = plane_hull(PointCloud(tiny), n, 0.f);
        CHECK(h.vertices.size() == 3);
        CHECK(h.area > 0);
    }
    {
        // A subset of inliers only.
        PointMatrix pts(5, 3);
        pts << 0, 0, 0, 10, 0, 0, 1, 0, 0, 0, 1, 0, 10, 10, 0;
        const PlaneHull h = plane_hull(PointCloud(pts), std::vector<Index>{0, 2, 3}, n, 0.f);
        CHECK(h.area == doctest::Approx(0.5));
    }
}

TEST_CASE("plane hull: hostile input") {
    const PointCloud cloud(PointMatrix::Random(10, 3));
    CHECK_THROWS_WITH_AS(plane_hull(cloud, Eigen::Vector3f::Zero(), 0.f), doctest::Contains("non-zero"), InvalidArgument);
    CHECK_THROWS_AS(plane_hull(cloud, Eigen::Vector3f(kNaN, 0, 1), 0.f), InvalidArgument);
    CHECK_THROWS_AS(plane_hull(cloud, Eigen::Vector3f::UnitZ(), kNaN), InvalidArgument);
    CHECK_THROWS_WITH_AS(plane_hull(cloud, std::vector<Index>{}, Eigen::Vector3f::UnitZ(), 0.f), doctest::Contains("empty"),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(plane_hull(cloud, std::vector<Index>{3, 10}, Eigen::Vector3f::UnitZ(), 0.f),
                         doctest::Contains("out of range"), InvalidArgument);
    CHECK_THROWS_WITH_AS(plane_hull(PointCloud(), Eigen::Vector3f::UnitZ(), 0.f), doctest::Contains("empty"), InvalidArgument);
}
