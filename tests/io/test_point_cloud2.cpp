// PointCloud2 adapter: a message struct shaped like sensor_msgs/PointCloud2
// (no ROS), with padding, big-endian data, mixed datatypes, row padding,
// non-dense organized clouds and self-contradicting layouts.
#include "io_test_support.hpp"

#include <shapesac/adapters/point_cloud2.hpp>

#include <algorithm>

using namespace shapesac;
using namespace shapesac::adapters;

namespace {

// Same member names and types as sensor_msgs::msg::PointField / PointCloud2.
struct TestPointField {
    std::string name;
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;
    std::uint32_t count = 0;
};
struct TestPointCloud2 {
    std::uint32_t height = 0, width = 0;
    std::vector<TestPointField> fields;
    bool is_bigendian = false;
    std::uint32_t point_step = 0, row_step = 0;
    std::vector<std::uint8_t> data;
    bool is_dense = false;
};

template <class T>
void put(std::vector<std::uint8_t>& d, std::size_t at, T v, bool big) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big == io::detail::host_is_little_endian) std::reverse(b, b + sizeof(T));
    std::copy(b, b + sizeof(T), d.begin() + std::ptrdiff_t(at));
}

// Layout of a typical driver: x y z float32, 4 bytes padding, intensity as
// float64, ring uint16 (ignored), rgb float32 bits; point_step 40 with tail
// padding; each row padded by 8 bytes.
TestPointCloud2 driver_message(int width, int height, bool big) {
    TestPointCloud2 m;
    m.width = std::uint32_t(width);
    m.height = std::uint32_t(height);
    m.is_bigendian = big;
    m.fields = {{"x", 0, point_field::FLOAT32, 1},          {"y", 4, point_field::FLOAT32, 1},
                {"z", 8, point_field::FLOAT32, 1},          {"intensity", 16, point_field::FLOAT64, 1},
                {"ring", 24, point_field::UINT16, 1},       {"rgb", 28, point_field::FLOAT32, 1},
                {"label", 32, point_field::INT16, 1}};
    m.point_step = 40;
    m.row_step = m.point_step * m.width + 8;
    m.data.assign(std::size_t(m.row_step) * m.height, 0xAB);  // garbage in the padding
    for (int r = 0; r < height; ++r)
        for (int c = 0; c < width; ++c) {
            const std::size_t at = std::size_t(r) * m.row_step + std::size_t(c) * m.point_step;
            const int i = r * width + c;
            const bool hole = i % 5 == 2;
            put(m.data, at + 0, hole ? NAN : float(c) * 0.5f, big);
            put(m.data, at + 4, float(r) * 0.25f, big);
            put(m.data, at + 8, 1.0f + float(i), big);
            put(m.data, at + 16, double(i) / 8.0, big);
            put(m.data, at + 24, std::uint16_t(7), big);
            put(m.data, at + 28, std::uint32_t(0xff000000u | std::uint32_t(i)), big);
            put(m.data, at + 32, std::int16_t(i - 3), big);
        }
    m.is_dense = false;
    return m;
}

void check_driver(const io::CloudData& d, int width, int height) {
    const int n = width * height;
    int kept = 0;
    for (int i = 0; i < n; ++i) kept += i % 5 != 2;
    REQUIRE(d.cloud.size() == Index(kept));
    CHECK(d.cloud.is_organized() == (height > 1));
    Index k = 0;
    for (int i = 0; i < n; ++i) {
        if (i % 5 == 2) continue;
        const int r = i / width, c = i % width;
        CHECK(d.cloud.point(k) == Eigen::Vector3f(float(c) * 0.5f, float(r) * 0.25f, 1.0f + float(i)));
        CHECK(d.fields.intensity[k] == float(double(i) / 8.0));
        CHECK(d.fields.rgba[k] == (0xff000000u | std::uint32_t(i)));
        CHECK(d.fields.label[k] == std::uint32_t(std::max(0, i - 3)));
        if (height > 1) CHECK(d.cloud.index_at_pixel(r, c) == std::int64_t(k));
        ++k;
    }
}

}  // namespace

TEST_CASE("point_cloud2: padding, row padding, float64 and int16 fields, non-dense, both byte orders") {
    for (bool big : {false, true}) {
        CAPTURE(big);
        check_driver(from_point_cloud2(driver_message(7, 1, big)), 7, 1);
        check_driver(from_point_cloud2(driver_message(6, 4, big)), 6, 4);
        CHECK(to_cloud(driver_message(6, 4, big)).size() == 24 - 5);
    }
}

TEST_CASE("point_cloud2: to_point_cloud2 -> from_point_cloud2 is the identity (organized and not)") {
    for (const auto& s : {iotest::make_sample(41, 50, true, true), iotest::make_sample(42, 0, false, true, 9, 7), iotest::Sample{}}) {
        TestPointCloud2 m;
        to_point_cloud2(s.cloud, s.fields, m);
        CHECK(m.is_dense == (s.cloud.dropped_non_finite() == 0 || !s.cloud.is_organized()));
        const io::CloudData back = from_point_cloud2(m);
        iotest::check_same(s.cloud, s.fields, back.cloud, back.fields);
    }
}

TEST_CASE("point_cloud2: normals and a count-0 field (seen in the wild, meaning 1)") {
    TestPointCloud2 m;
    m.width = 2;
    m.height = 1;
    m.point_step = 24;
    m.row_step = 48;
    m.fields = {{"x", 0, point_field::FLOAT32, 0}, {"y", 4, point_field::FLOAT32, 1}, {"z", 8, point_field::FLOAT32, 1},
                {"normal_x", 12, point_field::FLOAT32, 1}, {"normal_y", 16, point_field::FLOAT32, 1}, {"normal_z", 20, point_field::FLOAT32, 1}};
    m.data.assign(48, 0);
    put(m.data, 8, 2.0f, false);
    put(m.data, 20, 1.0f, false);
    put(m.data, 24 + 12, -1.0f, false);
    const io::CloudData d = from_point_cloud2(m);
    REQUIRE(d.cloud.has_normals());
    CHECK(d.cloud.point(0) == Eigen::Vector3f(0, 0, 2));
    CHECK(d.cloud.normal(0) == Eigen::Vector3f(0, 0, 1));
    CHECK(d.cloud.normal(1) == Eigen::Vector3f(-1, 0, 0));
}

TEST_CASE("point_cloud2: self-contradicting layouts are InvalidArgument naming the defect") {
    auto message_of = [](const TestPointCloud2& m) -> std::string {
        try {
            from_point_cloud2(m);
        } catch (const InvalidArgument& e) {
            return e.what();
        }
        return "";
    };
    auto m = driver_message(4, 2, false);
    m.data.resize(m.data.size() - 1);
    CHECK(message_of(m).find("data holds") != std::string::npos);
    m = driver_message(4, 2, false);
    m.row_step = 100;
    CHECK(message_of(m).find("row_step 100 is smaller") != std::string::npos);
    m = driver_message(4, 2, false);
    m.fields[3].offset = 36;  // float64 at 36 overruns point_step 40
    CHECK(message_of(m).find("field intensity at offset 36 does not fit") != std::string::npos);
    m = driver_message(4, 2, false);
    m.fields[0].datatype = 9;
    CHECK(message_of(m).find("unknown datatype 9") != std::string::npos);
    m = driver_message(4, 2, false);
    m.fields.erase(m.fields.begin() + 2);
    CHECK(message_of(m).find("x, y and z") != std::string::npos);
    m = driver_message(4, 2, false);
    m.point_step = 0;
    CHECK(message_of(m).find("point_step is 0") != std::string::npos);
    m = driver_message(4, 2, false);
    m.width = 100000;
    m.height = 100000;
    CHECK(message_of(m).find("exceeds 2^31-1") != std::string::npos);
    // An empty message is an empty cloud, not an error.
    CHECK(from_point_cloud2(TestPointCloud2{}).cloud.empty());
}
