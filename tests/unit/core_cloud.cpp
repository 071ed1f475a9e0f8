// Core: the point cloud, views over user memory, the seeded generator.
#include <doctest/doctest.h>

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/radix_sort.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/core/result.hpp>
#include <shapesac/core/scratch_buffer.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

using namespace shapesac;

TEST_CASE("PointCloud drops non-finite rows and counts them") {
    PointMatrix p(5, 3);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    p << 0, 0, 0, nan, 1, 1, 2, 2, 2, 3, -inf, 3, 4, 4, 4;
    const PointCloud cloud(p);
    CHECK(cloud.size() == 3);
    CHECK(cloud.dropped_non_finite() == 2);
    CHECK(cloud.point(1).isApprox(Eigen::Vector3f(2, 2, 2)));
    CHECK(cloud.source_index(1) == 2);
    CHECK(cloud.source_index(2) == 4);
    CHECK(cloud.view().known_finite());
    CHECK_FALSE(cloud.has_normals());
    CHECK_THROWS_AS(cloud.normals(), InvalidArgument);
}

TEST_CASE("organized PointCloud maps pixels to points and back") {
    const int w = 4, h = 3;
    PointMatrix px(w * h, 3);
    for (int i = 0; i < w * h; ++i) px.row(i) << float(i), float(i), 1.f;
    px.row(5).setConstant(std::numeric_limits<float>::quiet_NaN());
    const auto cloud = PointCloud::organized(w, h, px);
    CHECK(cloud.is_organized());
    CHECK(cloud.size() == 11);
    CHECK(cloud.index_at_pixel(1, 1) == -1);  // pixel 5
    CHECK(cloud.index_at_pixel(1, 2) == 5);   // pixel 6 is the 6th valid point
    CHECK(cloud.source_index(5) == 6);
    CHECK(cloud.index_at_pixel(-1, 0) == -1);
    CHECK(cloud.index_at_pixel(0, 4) == -1);

    const auto sub = cloud.select({0, 5, 10});
    CHECK(sub.size() == 3);
    CHECK(sub.is_organized());
    CHECK(sub.index_at_pixel(1, 2) == 1);
    CHECK(sub.index_at_pixel(0, 1) == -1);
    CHECK(sub.source_index(2) == cloud.source_index(10));

    CHECK_THROWS_AS(PointCloud::organized(0, 3, px), InvalidArgument);
    CHECK_THROWS_AS(PointCloud::organized(5, 3, px), InvalidArgument);
    CHECK_THROWS_AS(cloud.select({11}), InvalidArgument);
    CHECK_THROWS_AS(PointCloud(px).index_at_pixel(0, 0), InvalidArgument);
}

TEST_CASE("normals travel with their points") {
    PointMatrix p(3, 3), n(3, 3);
    p << 0, 0, 0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 1, 1, 1;
    n << 0, 0, 1, 0, 1, 0, 1, 0, 0;
    const PointCloud cloud(p, n);
    REQUIRE(cloud.has_normals());
    CHECK(cloud.normal(1).isApprox(Eigen::Vector3f(1, 0, 0)));
    CHECK_THROWS_AS(PointCloud(p, PointMatrix(2, 3)), InvalidArgument);
}

TEST_CASE("views over an array of structs (PCL PointXYZ layout) need no copy") {
    struct alignas(16) PointXYZ {
        float x, y, z, pad;
    };
    std::vector<PointXYZ> pts{{1, 2, 3, 0}, {4, 5, 6, 0}, {7, 8, 9, 0}};
    const auto view = view_of_structs(pts.data(), pts.size(), sizeof(PointXYZ));
    CHECK(view.size() == 3);
    CHECK(view.point(1).isApprox(Eigen::Vector3f(4, 5, 6)));
    CHECK(view.points().data() == &pts[0].x);  // the same memory
    pts[0].y = 42;
    CHECK(view.point(0).y() == 42);

    struct WithNormal {
        float x, y, z, nx, ny, nz;
    };
    std::vector<WithNormal> wn{{0, 0, 0, 0, 0, 1}};
    const auto v2 = view_of_structs(wn.data(), wn.size(), sizeof(WithNormal), 0, offsetof(WithNormal, nx));
    CHECK(v2.normal(0).isApprox(Eigen::Vector3f(0, 0, 1)));

    CHECK_THROWS_AS(view_of_structs(pts.data(), 3, 10), InvalidArgument);  // stride not a float multiple
    CHECK_THROWS_AS(view_of_structs(pts.data(), 3, 8), InvalidArgument);   // x y z do not fit
    CHECK_THROWS_AS(view_of_structs(nullptr, 3, 16), InvalidArgument);

    const auto owned = PointCloud::from_view(view);
    CHECK(owned.size() == 3);
}

TEST_CASE("count_non_finite finds the first bad row") {
    PointMatrix p = PointMatrix::Zero(4, 3);
    p(2, 1) = std::numeric_limits<float>::infinity();
    p(3, 0) = std::numeric_limits<float>::quiet_NaN();
    const auto [bad, first] = count_non_finite(view_of(p).points());
    CHECK(bad == 2);
    CHECK(first == 2);
}

TEST_CASE("Random is the same sequence on every platform") {
    // PCG32 reference: seed 42, stream 54 (O'Neill's pcg32-demo first outputs).
    Random rng(42, 54);
    const std::uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
    for (const auto e : expected) CHECK(rng.next_u32() == e);

    Random a(7), b(7), c(8);
    bool differs = false;
    for (int i = 0; i < 100; ++i) {
        const auto x = a.next_u32();
        CHECK(x == b.next_u32());
        differs = differs || x != c.next_u32();
    }
    CHECK(differs);
}

TEST_CASE("Random's bounded integers, uniforms and normals are in range and unbiased") {
    Random rng(1);
    std::vector<int> hist(7, 0);
    for (int i = 0; i < 70000; ++i) {
        const auto k = rng.uniform_index(7);
        REQUIRE(k < 7);
        ++hist[k];
    }
    for (const int h : hist) CHECK(std::abs(h - 10000) < 500);
    CHECK(rng.uniform_index(0) == 0);
    CHECK(rng.uniform_index(1) == 0);
    double sum = 0, sum2 = 0;
    for (int i = 0; i < 100000; ++i) {
        const double u = rng.uniform01();
        REQUIRE(u >= 0.0);
        REQUIRE(u < 1.0);
        const double z = rng.normal();
        sum += z;
        sum2 += z * z;
    }
    CHECK(std::abs(sum / 1e5) < 0.02);
    CHECK(std::abs(sum2 / 1e5 - 1.0) < 0.02);
    // Split streams are reproducible and distinct.
    const Random base(99);
    CHECK(base.split(3).split(0).uniform01() == base.split(3).split(0).uniform01());
    Random s1 = base.split(1), s2 = base.split(2);
    CHECK(s1.next_u64() != s2.next_u64());
}

TEST_CASE("StopReason names are stable strings") {
    CHECK(std::string(to_string(StopReason::Converged)) == "converged");
    CHECK(std::string(to_string(StopReason::MaxIterations)) == "max_iterations");
    CHECK(std::string(to_string(StopReason::Deadline)) == "deadline");
    CHECK(std::string(to_string(StopReason::TooFewPoints)) == "too_few_points");
    CHECK(std::string(to_string(StopReason::NoValidModel)) == "no_valid_model");
}

TEST_CASE("organized_valid builds the same cloud as organized, from valid points only") {
    const int w = 5, h = 4;
    PointMatrix px(w * h, 3);
    PointMatrix valid(0, 3);
    std::vector<std::uint32_t> pixels;
    for (int i = 0; i < w * h; ++i) px.row(i) << float(i), float(2 * i), 1.f;
    for (const int hole : {0, 7, 8, 19}) px.row(hole).setConstant(std::numeric_limits<float>::quiet_NaN());
    for (int i = 0; i < w * h; ++i)
        if (std::isfinite(px(i, 0))) pixels.push_back(std::uint32_t(i));
    valid.resize(Eigen::Index(pixels.size()), 3);
    for (std::size_t k = 0; k < pixels.size(); ++k) valid.row(Eigen::Index(k)) = px.row(pixels[k]);
    const auto a = PointCloud::organized(w, h, px);
    const auto b = PointCloud::organized_valid(w, h, valid, pixels);
    REQUIRE(a.size() == b.size());
    CHECK(a.points() == b.points());
    CHECK(a.dropped_non_finite() == b.dropped_non_finite());
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) CHECK(a.index_at_pixel(r, c) == b.index_at_pixel(r, c));
    CHECK_THROWS_AS(PointCloud::organized_valid(w, h, valid, std::vector<std::uint32_t>(pixels.rbegin(), pixels.rend())), InvalidArgument);
    CHECK_THROWS_AS(PointCloud::organized_valid(w, h, valid, {1, 2}), InvalidArgument);
    PointMatrix bad = valid;
    bad(0, 0) = std::numeric_limits<float>::infinity();
    CHECK_THROWS_AS(PointCloud::organized_valid(w, h, bad, pixels), InvalidArgument);
}

TEST_CASE("moving points in keeps them; non-finite rows are still dropped") {
    PointMatrix p = PointMatrix::Random(10, 3);
    const PointMatrix copy = p;
    const PointCloud moved(std::move(p));
    CHECK(moved.points() == copy);
    PointMatrix q = copy, n = PointMatrix::Zero(10, 3);
    q(3, 2) = std::numeric_limits<float>::quiet_NaN();
    const PointCloud dropped(std::move(q), std::move(n));
    CHECK(dropped.size() == 9);
    CHECK(dropped.has_normals());
    CHECK(dropped.dropped_non_finite() == 1);
    const auto org = PointCloud::organized(5, 2, copy);
    REQUIRE(org.pixel_map().size() == 10);
    CHECK(org.pixel_map()[7] == 7);
    CHECK(moved.pixel_map().empty());
}

TEST_CASE("scratch buffers: grow without losing memory, swap, and let go only above their bound") {
    detail::ScratchBuffer<double> a, b;
    double* first = a.get(100);
    REQUIRE(first != nullptr);
    CHECK(a.capacity() == 100);
    CHECK(a.get(50) == first);  // smaller requests reuse the memory
    CHECK(a.get(100) == first);
    double* grown = a.get(1000);
    CHECK(a.capacity() == 1000);
    b.get(10);
    a.swap(b);
    CHECK(a.capacity() == 10);
    CHECK(b.capacity() == 1000);
    CHECK(b.get(1000) == grown);
    b.trim(1000 * sizeof(double));  // at the bound: kept
    CHECK(b.capacity() == 1000);
    b.trim(1000 * sizeof(double) - 1);  // above it: freed
    CHECK(b.capacity() == 0);
    const detail::ScratchBuffer<double> copy(a);  // a copy starts empty
    CHECK(copy.capacity() == 0);

    std::vector<float> v(1000);
    detail::trim_vector(v, 4000);
    CHECK(v.capacity() >= 1000);
    detail::trim_vector(v, 3999);
    CHECK(v.capacity() == 0);
}

TEST_CASE("sort_indices: the radix sort of point indices equals std::sort") {
    // Sizes either side of the std::sort cut-off; indices spanning all three
    // digits, only the low ones (the top digit skipped), all equal (every
    // digit skipped), and repeats.
    Random rng(31);
    for (const std::size_t n : {std::size_t(0), std::size_t(3), std::size_t(255), std::size_t(256), std::size_t(4097), std::size_t(300000)}) {
        for (const std::uint32_t range : {std::uint32_t(0x7fffffff), std::uint32_t(307200), std::uint32_t(1)}) {
            CAPTURE(n);
            CAPTURE(range);
            std::vector<Index> v(n);
            for (std::size_t i = 0; i < n; ++i) v[i] = i % 7 == 3 && i > 0 ? v[i - 1] : Index(rng.uniform_index(range));
            std::vector<Index> expected = v;
            std::sort(expected.begin(), expected.end());
            detail::sort_indices(v);
            CHECK(v == expected);
        }
    }
}
