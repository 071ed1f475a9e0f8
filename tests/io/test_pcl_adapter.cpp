// PCL adapter against the real PCL headers: round trips through
// pcl::PointCloud<PointXYZ / PointXYZRGBA / PointNormal>, the zero-copy view's
// stride, NaN points dropped on the way in, and index translation.
//
// tests/CMakeLists.txt compiles this file alone with PCL's include folder
// (Debian: /usr/include/pcl-1.13) and SHAPESAC_TEST_PCL_FOUND=1 when it finds
// <pcl/point_types.h>; then the adapter must compile (an #error otherwise, not
// a silent skip). Without PCL the file is one test that says it skipped.
#include "io_test_support.hpp"

#include <shapesac/adapters/pcl.hpp>

#if defined(SHAPESAC_TEST_PCL_FOUND) && !SHAPESAC_HAVE_PCL_ADAPTER
#error "CMake found PCL's headers but shapesac/adapters/pcl.hpp did not compile its adapter"
#endif

#if SHAPESAC_HAVE_PCL_ADAPTER

#include <shapesac/spatial/voxel_grid.hpp>

#include <cmath>
#include <limits>

using namespace shapesac;
using namespace shapesac::adapters;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A PCL cloud built the way PCL users build one: push_back, NaN for points
/// the sensor did not see (y = NaN at points 2, 2 + nan_every, ...; none when
/// nan_every is 0), is_dense false.
pcl::PointCloud<pcl::PointNormal> pcl_cloud_with_nan(Random& rng, int n, int nan_every) {
    pcl::PointCloud<pcl::PointNormal> c;
    for (int i = 0; i < n; ++i) {
        pcl::PointNormal p;
        p.x = float(rng.uniform(-2, 2));
        p.y = float(rng.uniform(-2, 2));
        p.z = float(rng.uniform(0.5, 4));
        Eigen::Vector3f nm(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 1.f);
        nm.normalize();
        p.normal_x = nm.x();
        p.normal_y = nm.y();
        p.normal_z = nm.z();
        p.curvature = float(rng.uniform(0, 0.1));
        if (nan_every > 0 && i % nan_every == 2) p.y = kNaN;
        c.push_back(p);
    }
    c.is_dense = false;
    return c;
}

/// Where the view reads coordinate c of point i (its data pointer and strides).
const float* address(const StridedPointsMap& m, Index i, int c) { return m.data() + Eigen::Index(i) * m.innerStride() + c * m.outerStride(); }

}  // namespace

TEST_CASE("pcl adapter: the PCL types are PCL's own (layout the view relies on)") {
    // PCL's SSE-aligned layouts: x y z + pad, then normal + pad, curvature.
    CHECK(sizeof(pcl::PointXYZ) == 16);
    CHECK(sizeof(pcl::PointNormal) == 48);
    CHECK(pcl::traits::has_normal_v<pcl::PointNormal>);
    CHECK_FALSE(pcl::traits::has_normal_v<pcl::PointXYZ>);
}

TEST_CASE("pcl adapter: PointXYZ, PointXYZRGBA and PointNormal round trips") {
    const auto s = iotest::make_sample(51, 80, true, true);
    {
        const auto p = to_pcl<pcl::PointXYZ>(s.cloud);
        REQUIRE(p.size() == std::size_t(s.cloud.size()));
        CHECK(p.is_dense);
        CHECK(p.height == 1);
        for (Index i = 0; i < s.cloud.size(); ++i) {
            CHECK(p[i].x == s.cloud.points()(i, 0));
            CHECK(p[i].z == s.cloud.points()(i, 2));
        }
        const auto back = from_pcl(p);
        CHECK(back.cloud.points() == s.cloud.points());
        CHECK_FALSE(back.cloud.has_normals());
        CHECK(back.fields.empty());
    }
    {
        const auto back = from_pcl(to_pcl<pcl::PointXYZRGBA>(s.cloud, s.fields));
        CHECK(back.cloud.points() == s.cloud.points());
        CHECK(back.fields.rgba == s.fields.rgba);
    }
    {
        const auto p = to_pcl<pcl::PointNormal>(s.cloud, s.fields);
        CHECK(p[5].normal_y == s.cloud.normals()(5, 1));
        CHECK(p[7].curvature == s.fields.curvature[7]);
        const auto back = from_pcl(p);
        CHECK(back.cloud.points() == s.cloud.points());
        REQUIRE(back.cloud.has_normals());
        CHECK(back.cloud.normals() == s.cloud.normals());
        CHECK(iotest::same_bits(back.fields.curvature, s.fields.curvature));
    }
}

TEST_CASE("pcl adapter: NaN points are dropped on the way in and their indices translate") {
    Random rng(53);
    const auto p = pcl_cloud_with_nan(rng, 200, 9);  // points 2, 11, 20, ... have y = NaN
    const auto in = from_pcl(p);
    std::size_t finite = 0;
    for (const auto& q : p.points) finite += std::isfinite(q.y) ? 1 : 0;
    REQUIRE(finite < p.size());
    REQUIRE(std::size_t(in.cloud.size()) == finite);
    REQUIRE(in.cloud.has_normals());
    REQUIRE(in.fields.curvature.size() == finite);  // channels follow the kept points
    for (Index i = 0; i < in.cloud.size(); ++i) {
        const auto& src = p[std::size_t(in.cloud.source_index(i))];
        REQUIRE(std::isfinite(src.y));
        CHECK(in.cloud.points()(i, 0) == src.x);
        CHECK(in.cloud.points()(i, 1) == src.y);
        CHECK(in.cloud.normals()(i, 2) == src.normal_z);
        CHECK(in.fields.curvature[i] == src.curvature);
    }
    // Every PCL index of a finite point maps to ours and back; NaN ones vanish.
    pcl::PointIndices all;
    for (int k = 0; k < int(p.size()); ++k) all.indices.push_back(k);
    const std::vector<Index> ours = from_pcl_indices(in.cloud, all);
    REQUIRE(ours.size() == finite);
    for (std::size_t k = 0; k < ours.size(); ++k) CHECK(ours[k] == Index(k));
    const pcl::PointIndices theirs = to_pcl_indices(in.cloud, ours);
    for (int s : theirs.indices) CHECK(std::isfinite(p[std::size_t(s)].y));
    CHECK_THROWS_AS(to_pcl_indices(in.cloud, {Index(in.cloud.size())}), InvalidArgument);
}

TEST_CASE("pcl adapter: view_of_pcl sees PCL's memory in place with its stride") {
    Random rng(54);
    pcl::PointCloud<pcl::PointXYZ> xyz;
    for (int i = 0; i < 50; ++i) xyz.push_back(pcl::PointXYZ(float(i), float(rng.uniform(-1, 1)), float(2 * i)));
    const StridedCloudView v = view_of_pcl(xyz);
    REQUIRE(v.size() == 50);
    CHECK_FALSE(v.has_normals());
    CHECK_FALSE(v.known_finite());
    CHECK(v.points().innerStride() == 4);  // 16-byte structs, in floats
    for (Index i = 0; i < v.size(); ++i) {
        CHECK(address(v.points(), i, 0) == &xyz[i].x);  // no copy: PCL's own floats
        CHECK(address(v.points(), i, 2) == &xyz[i].z);
        CHECK(v.points()(i, 1) == xyz[i].y);
    }
    xyz[7].y = 42.f;  // a write through PCL shows in the view
    CHECK(v.points()(7, 1) == 42.f);

    const auto pn = pcl_cloud_with_nan(rng, 30, 0);  // no NaN
    const StridedCloudView vn = view_of_pcl(pn);
    REQUIRE(vn.has_normals());
    CHECK(vn.points().innerStride() == 12);  // 48-byte PointNormal
    for (Index i = 0; i < vn.size(); ++i) {
        CHECK(address(vn.normals(), i, 0) == &pn[i].normal_x);
        CHECK(address(vn.points(), i, 1) == &pn[i].y);
        CHECK(vn.normals()(i, 1) == pn[i].normal_y);
    }
    // The view's NaN points are there (not dropped: nothing is copied).
    const auto with_nan = pcl_cloud_with_nan(rng, 20, 9);
    const StridedCloudView vnan = view_of_pcl(with_nan);
    CHECK(vnan.size() == 20);
    CHECK(count_non_finite(vnan.points()).first == 2);  // points 2 and 11
    CHECK(count_non_finite(vnan.points()).second == 2);
}

TEST_CASE("pcl adapter: organized clouds keep the grid; indices translate both ways") {
    const auto s = iotest::make_sample(52, 0, false, false, 12, 9);
    const auto p = to_pcl<pcl::PointXYZ>(s.cloud);
    CHECK(p.width == 12);
    CHECK(p.height == 9);
    CHECK_FALSE(p.is_dense);
    CHECK(std::isnan(p.at(3, 0).x));  // make_sample's hole at pixel 3
    const auto back = from_pcl(p);
    iotest::check_same(s.cloud, s.fields, back.cloud, back.fields);
    std::vector<Index> ours{0, 3, 5, Index(s.cloud.size() - 1)};
    const pcl::PointIndices theirs = to_pcl_indices(s.cloud, ours);
    for (std::size_t k = 0; k < ours.size(); ++k) CHECK(theirs.indices[k] == int(s.cloud.source_index(ours[k])));
    CHECK(from_pcl_indices(s.cloud, theirs) == ours);
    pcl::PointIndices with_nan = theirs;
    REQUIRE(s.cloud.index_at_pixel(0, 3) == -1);  // make_sample puts a NaN hole at pixel 3
    with_nan.indices.push_back(3);
    CHECK(from_pcl_indices(s.cloud, with_nan) == ours);  // PCL's NaN point has no index of ours
}

TEST_CASE("pcl adapter: a PCL cloud down-sampled through the adapter equals our own grid") {
    Random rng(55);
    const auto p = pcl_cloud_with_nan(rng, 3000, 7);
    const auto in = from_pcl(p);
    spatial::VoxelGridOptions opt;
    opt.leaf_size = Eigen::Vector3f::Constant(0.5f);
    const auto ours = spatial::voxel_grid(in.cloud, opt);
    const auto back = from_pcl(to_pcl<pcl::PointNormal>(ours.cloud));
    CHECK(back.cloud.points() == ours.cloud.points());
    CHECK(back.cloud.normals() == ours.cloud.normals());
    Index total = 0;
    for (Index c : ours.counts) total += c;
    CHECK(total == in.cloud.size());
}

#else

TEST_CASE("pcl adapter: skipped") { SHAPESAC_SKIP("PCL headers (<pcl/point_cloud.h>) not found; the PCL adapter is not compiled"); }

#endif
