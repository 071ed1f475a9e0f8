// PLY reader/writer: round trips of the three encodings, double coordinates,
// float colours, faces and list properties skipped, malformed input.
#include "io_test_support.hpp"

#include <shapesac/io/ply.hpp>

using namespace shapesac;
using namespace shapesac::io;
using shapesac::iotest::check_same;
using shapesac::iotest::make_sample;
using shapesac::iotest::parse_error_of;

namespace {

const PlyEncoding all_encodings[] = {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian};

template <class T>
void put(std::string& s, T v, bool big) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != !io::detail::host_is_little_endian) std::reverse(b, b + sizeof(T));
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

void expect_error(const std::string& bytes, std::initializer_list<std::string> parts) {
    const std::string msg = parse_error_of([&] { read_ply_buffer(bytes, "bad.ply"); });
    CAPTURE(msg);
    REQUIRE(!msg.empty());
    CHECK(msg.find("bad.ply") != std::string::npos);
    for (const auto& p : parts) CHECK(msg.find(p) != std::string::npos);
}

}  // namespace

TEST_CASE("ply: round trip of every encoding, with and without normals and channels") {
    for (PlyEncoding e : all_encodings) {
        CAPTURE(int(e));
        for (const auto& s : {make_sample(11, 300, false, false), make_sample(12, 300, true, true), iotest::Sample{}}) {
            const CloudData back = read_ply_buffer(encode_ply(s.cloud, s.fields, e));
            check_same(s.cloud, s.fields, back.cloud, back.fields);
        }
    }
}

TEST_CASE("ply: files on disk; an organized cloud is written as its valid points") {
    const auto s = make_sample(13, 0, true, true, 10, 6);
    const auto file = iotest::scratch_dir() / "organized.ply";
    write_ply(file, s.cloud, s.fields, PlyEncoding::BinaryBigEndian);
    const CloudData back = read_ply(file);
    REQUIRE(back.cloud.size() == s.cloud.size());
    CHECK_FALSE(back.cloud.is_organized());
    CHECK(back.cloud.points() == s.cloud.points());
    CHECK(back.fields.rgba == s.fields.rgba);
}

TEST_CASE("ply: double coordinates, float colours, extra properties and faces (both byte orders)") {
    for (bool big : {false, true}) {
        CAPTURE(big);
        std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\ncomment mesh\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                        "property short quality\nproperty float red\nproperty float green\nproperty float blue\n"
                        "property list uchar int vertex_index_on_vertex\n"
                        "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n";
        const double xyz[3][3] = {{0.1, 0.2, 0.3}, {-1e3, 2.5, 1e-3}, {4, 5, 6}};
        for (int i = 0; i < 3; ++i) {
            for (double v : xyz[i]) put(s, v, big);
            put(s, std::int16_t(-i), big);
            put(s, 1.0f, big), put(s, 0.5f, big), put(s, 0.0f, big);
            put(s, std::uint8_t(i), big);  // a list of i ints inside the vertex
            for (int k = 0; k < i; ++k) put(s, std::int32_t(k), big);
        }
        for (int f = 0; f < 2; ++f) {
            put(s, std::uint8_t(3), big);
            for (int k = 0; k < 3; ++k) put(s, std::int32_t(k), big);
            put(s, std::uint8_t(1), big);
        }
        const CloudData d = read_ply_buffer(s, "mesh.ply");
        REQUIRE(d.cloud.size() == 3);
        for (Index i = 0; i < 3; ++i)
            for (int c = 0; c < 3; ++c) CHECK(d.cloud.points()(i, c) == float(xyz[i][c]));
        REQUIRE(d.fields.rgba.size() == 3);
        CHECK(d.fields.rgba[0] == pack_rgba(255, 128, 0, 255));
        // Truncating the last face is detected, not read past.
        expect_error(s.substr(0, s.size() - 3), {"element 'face' record 1", "truncated"});
    }
}

TEST_CASE("ply: ascii with faces, comments and uchar colours") {
    const std::string s =
        "ply\r\nformat ascii 1.0\ncomment x\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n1 2 3 10 20 30 40\n-4 5e-1 nan 1 2 3 4\n3 0 1 1\n";
    const CloudData d = read_ply_buffer(s);
    REQUIRE(d.cloud.size() == 1);  // the NaN vertex is dropped with its colour
    CHECK(d.cloud.point(0) == Eigen::Vector3f(1, 2, 3));
    CHECK(d.fields.rgba == std::vector<std::uint32_t>{pack_rgba(10, 20, 30, 40)});
}

TEST_CASE("ply malformed: wrong magic, bad header, unknown types") {
    expect_error("PLY\nformat ascii 1.0\n", {"byte 0", "magic line 'ply'"});
    expect_error("# .PCD v0.7\n", {"byte 0", "not a PLY file"});
    expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", {"end_header", "truncated"});
    expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n1\n", {"line 4", "unknown type 'float128'"});
    expect_error("ply\nformat ebcdic 1.0\nend_header\n", {"line 2", "'ebcdic'"});
    expect_error("ply\nformat ascii 1.0\nelement vertex many\nend_header\n", {"line 3", "element <name> <non-negative count>"});
    expect_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n", {"line 3", "before any 'element'"});
    expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n", {"x, y and z"});
    expect_error("ply\nformat ascii 1.0\nelement face 1\nproperty list float int v\nend_header\n", {"line 4", "integer count type"});
    expect_error("ply\nformat ascii 1.0\nelement face 0\nend_header\n", {"no element 'vertex'"});
    expect_error("ply\nelement vertex 0\nend_header\n", {"no 'format' line"});
}

TEST_CASE("ply malformed: data disagreeing with the header, non-numeric, sizes beyond the file") {
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    expect_error(head + "1 2 3\n4 x 6\n", {"line 9", "record 1 property y", "'x'"});
    expect_error(head + "1 2 3\n4 5 6 7 8\n", {"line 9", "more data than the header declares", "'7'"});
    expect_error(head + "1 2 3 4 5\n", {"truncated"});
    const std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    expect_error(bin + std::string(24, '\0'), {"byte " + std::to_string(bin.size()), "need 48000000000 bytes", "truncated"});
    const std::string asc = "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    expect_error(asc + "1 2 3\n", {"cannot fit", "truncated"});
    const std::string lists = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                              "element face 1\nproperty list uint int v\nend_header\n";
    std::string l = lists + std::string(12, '\0');
    put(l, std::uint32_t(1000000000), false);
    expect_error(l + std::string(8, '\0'), {"list items", "truncated"});
}
