// PCL adapter: round trips through pcl::PointCloud<PointXYZ / PointXYZRGBA /
// PointNormal> and index translation. Compiled to a skip message when PCL's
// headers are not on the include path.
#include "io_test_support.hpp"

#include <shapesac/adapters/pcl.hpp>

#if SHAPESAC_HAVE_PCL_ADAPTER

using namespace shapesac;
using namespace shapesac::adapters;

TEST_CASE("pcl adapter: PointXYZ, PointXYZRGBA and PointNormal round trips") {
    const auto s = iotest::make_sample(51, 80, true, true);
    {
        const auto back = from_pcl(to_pcl<pcl::PointXYZ>(s.cloud));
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
        const auto back = from_pcl(to_pcl<pcl::PointNormal>(s.cloud, s.fields));
        CHECK(back.cloud.points() == s.cloud.points());
        REQUIRE(back.cloud.has_normals());
        CHECK(back.cloud.normals() == s.cloud.normals());
        CHECK(iotest::same_bits(back.fields.curvature, s.fields.curvature));
    }
}

TEST_CASE("pcl adapter: organized clouds keep the grid; indices translate both ways") {
    const auto s = iotest::make_sample(52, 0, false, false, 12, 9);
    const auto p = to_pcl<pcl::PointXYZ>(s.cloud);
    CHECK(p.width == 12);
    CHECK(p.height == 9);
    CHECK_FALSE(p.is_dense);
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

#else

TEST_CASE("pcl adapter: skipped") { MESSAGE("skipped: PCL headers (<pcl/point_cloud.h>) not found; the PCL adapter is not compiled"); }

#endif
