// PCD reader/writer: round trips of every encoding, hand-built files with
// COUNT > 1, padding and mixed types, and one test per class of malformed
// input.
#include "io_test_support.hpp"
#include "support/rapidcheck_doctest.hpp"

#include <shapesac/io/pcd.hpp>

#include <cstdlib>

using namespace shapesac;
using namespace shapesac::io;
using shapesac::iotest::check_same;
using shapesac::iotest::make_sample;
using shapesac::iotest::parse_error_of;

namespace {

const PcdEncoding all_encodings[] = {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed};

const char* encoding_name(PcdEncoding e) {
    return e == PcdEncoding::Ascii ? "ascii" : e == PcdEncoding::Binary ? "binary" : "binary_compressed";
}

void round_trip(const iotest::Sample& s) {
    for (PcdEncoding e : all_encodings) {
        CAPTURE(encoding_name(e));
        const CloudData back = read_pcd_buffer(encode_pcd(s.cloud, s.fields, e), "round-trip");
        check_same(s.cloud, s.fields, back.cloud, back.fields);
    }
}

template <class T>
void put(std::string& s, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));
}

// Header shared by the hand-built files: a double x, a 3-wide padding field
// "_", a float rgb, a 2-wide uint16 histogram, a signed byte label.
const char* mixed_header =
    "# hand-built\nVERSION .7\nFIELDS x y z _ rgb hist label\nSIZE 8 4 4 1 4 2 1\nTYPE F F F U F U I\nCOUNT 1 1 1 3 1 2 1\n"
    "WIDTH 2\nHEIGHT 1\nVIEWPOINT 1 2 3 0 0 0 1\nPOINTS 2\n";

struct MixedPoint {
    double x;
    float y, z;
    std::uint32_t rgb;
    std::int8_t label;
};
const MixedPoint mixed[2] = {{1.5, -2.25f, 3.0f, 0x00ff8040u, -3}, {-0.125, 0.5f, 7.75f, 0x12345678u, 100}};

void check_mixed(const CloudData& d) {
    REQUIRE(d.cloud.size() == 2);
    for (Index i = 0; i < 2; ++i) {
        CHECK(d.cloud.point(i).x() == float(mixed[i].x));
        CHECK(d.cloud.point(i).y() == mixed[i].y);
        CHECK(d.cloud.point(i).z() == mixed[i].z);
        CHECK(d.fields.rgba[i] == mixed[i].rgb);
        CHECK(d.fields.label[i] == std::uint32_t(std::max<int>(0, mixed[i].label)));  // negative saturates to 0
    }
    CHECK(d.viewpoint_origin == Eigen::Vector3f(1, 2, 3));
    CHECK(d.viewpoint_orientation.z() == 1.0f);
}

std::string mixed_record(const MixedPoint& p) {
    std::string r;
    put(r, p.x), put(r, p.y), put(r, p.z);
    r += std::string("\x01\x02\x03", 3);
    put(r, p.rgb);
    put(r, std::uint16_t(7)), put(r, std::uint16_t(9));
    put(r, p.label);
    return r;
}

}  // namespace

TEST_CASE("pcd: round trip of every encoding, plain / with normals and channels / organized / empty") {
    round_trip(make_sample(1, 500, false, false, 0, 0, false));
    round_trip(make_sample(2, 500, true, true));
    round_trip(make_sample(3, 0, true, true, 32, 24));
    round_trip(make_sample(4, 0, false, true, 17, 5));
    round_trip(iotest::Sample{});
}

TEST_CASE("pcd: organized frames are written as the full grid with NaN holes") {
    const auto s = make_sample(5, 0, false, false, 8, 4);
    REQUIRE(s.cloud.size() < 32);
    const std::string bytes = encode_pcd(s.cloud, {}, PcdEncoding::Ascii);
    CHECK(bytes.find("WIDTH 8\nHEIGHT 4\n") != std::string::npos);
    CHECK(bytes.find("POINTS 32\n") != std::string::npos);
    CHECK(bytes.find("nan") != std::string::npos);
    const CloudData back = read_pcd_buffer(bytes);
    CHECK(back.cloud.dropped_non_finite() == 32 - s.cloud.size());
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 8; ++c) CHECK(back.cloud.index_at_pixel(r, c) == s.cloud.index_at_pixel(r, c));
}

TEST_CASE("pcd: the viewpoint survives a round trip through files on disk") {
    const auto dir = iotest::scratch_dir();
    CloudData d;
    d.cloud = make_sample(6, 50, true, false).cloud;
    d.viewpoint_origin = Eigen::Vector3f(0.5f, -1.0f, 2.0f);
    d.viewpoint_orientation = Eigen::Quaternionf(0.5f, 0.5f, -0.5f, 0.5f);
    for (PcdEncoding e : all_encodings) {
        const auto file = dir / (std::string("viewpoint_") + encoding_name(e) + ".pcd");
        write_pcd(file, d, e);
        const CloudData back = read_pcd(file);
        CHECK(back.viewpoint_origin == d.viewpoint_origin);
        CHECK(back.viewpoint_orientation.coeffs() == d.viewpoint_orientation.coeffs());
        check_same(d.cloud, d.fields, back.cloud, back.fields);
    }
}

TEST_CASE("pcd: mixed sizes, COUNT > 1, padding and signed types decode the same in all three encodings") {
    const std::string ascii = std::string(mixed_header) + "DATA ascii\n1.5 -2.25 3 1 2 3 16744512 7 9 -3\n-0.125 0.5 7.75 1 2 3 305419896 7 9 100\n";
    check_mixed(read_pcd_buffer(ascii, "mixed.pcd"));

    std::string binary = std::string(mixed_header) + "DATA binary\n";
    for (const auto& p : mixed) binary += mixed_record(p);
    check_mixed(read_pcd_buffer(binary, "mixed.pcd"));

    // binary_compressed stores field after field (structure of arrays).
    std::string soa;
    for (const auto& p : mixed) put(soa, p.x);
    for (const auto& p : mixed) put(soa, p.y);
    for (const auto& p : mixed) put(soa, p.z);
    for (int i = 0; i < 2; ++i) soa += std::string("\x01\x02\x03", 3);
    for (const auto& p : mixed) put(soa, p.rgb);
    for (int i = 0; i < 2; ++i) put(soa, std::uint16_t(7)), put(soa, std::uint16_t(9));
    for (const auto& p : mixed) put(soa, p.label);
    std::string packed(soa.size() * 2 + 64, '\0');
    const unsigned c = lzf_compress(soa.data(), unsigned(soa.size()), packed.data(), unsigned(packed.size()));
    REQUIRE(c > 0);
    std::string compressed = std::string(mixed_header) + "DATA binary_compressed\n";
    put(compressed, std::uint32_t(c));
    put(compressed, std::uint32_t(soa.size()));
    compressed.append(packed.data(), c);
    check_mixed(read_pcd_buffer(compressed, "mixed.pcd"));
}

TEST_CASE("pcd: ascii rgb may be written as uint32 bits (PCL >= 1.8) or as the float with those bits") {
    float as_float;
    const std::uint32_t bits = 0xff102030u;
    std::memcpy(&as_float, &bits, 4);
    std::string f;
    shapesac::io::detail::append_number(f, as_float);
    const std::string head = "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nPOINTS 2\nDATA ascii\n";
    const CloudData d = read_pcd_buffer(head + "0 0 1 " + std::to_string(bits) + "\n0 0 2 " + f + "\n");
    REQUIRE(d.fields.rgba.size() == 2);
    CHECK(d.fields.rgba[0] == bits);
    CHECK(d.fields.rgba[1] == bits);
}

TEST_CASE("pcd: readers drop NaN points and their channel rows together (unorganized)") {
    const std::string head = "FIELDS x y z intensity label\nSIZE 4 4 4 4 4\nTYPE F F F F U\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n";
    const CloudData d = read_pcd_buffer(head + "1 2 3 0.5 1\nnan nan nan 0.25 2\n4 5 6 0.125 3\n");
    REQUIRE(d.cloud.size() == 2);
    CHECK(d.cloud.dropped_non_finite() == 1);
    CHECK(d.fields.intensity == std::vector<float>{0.5f, 0.125f});
    CHECK(d.fields.label == std::vector<std::uint32_t>{1, 3});
}

TEST_CASE("pcd: property — write -> read is the identity for random clouds") {
SHAPESAC_PROPERTY("pcd: write -> read is the identity for random clouds in every encoding", [](std::uint32_t seed, std::uint8_t n8, bool normals, bool channels) {
    const auto s = make_sample(seed, Index(n8), normals, channels);
    for (PcdEncoding e : all_encodings) {
        const CloudData back = read_pcd_buffer(encode_pcd(s.cloud, s.fields, e));
        RC_ASSERT(back.cloud.size() == s.cloud.size());
        RC_ASSERT((s.cloud.empty() || std::memcmp(back.cloud.points().data(), s.cloud.points().data(), sizeof(float) * 3 * s.cloud.size()) == 0));
        RC_ASSERT(back.fields.rgba == s.fields.rgba);
        RC_ASSERT(back.fields.intensity == s.fields.intensity);
    }
});
}

// ---- malformed input: each class names the file, where, and what was expected

namespace {
const std::string good_head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

void expect_error(const std::string& bytes, std::initializer_list<std::string> parts) {
    const std::string msg = parse_error_of([&] { read_pcd_buffer(bytes, "bad.pcd"); });
    CAPTURE(msg);
    REQUIRE(!msg.empty());
    CHECK(msg.find("bad.pcd") != std::string::npos);
    for (const auto& p : parts) CHECK(msg.find(p) != std::string::npos);
}
}  // namespace

TEST_CASE("pcd malformed: wrong magic / not a PCD file") {
    expect_error("\x89PNG\r\n\x1a\n....", {"line 1", "expected a PCD header keyword", "is this a PCD file"});
    expect_error("ply\nformat ascii 1.0\n", {"line 1", "expected a PCD header keyword"});
    expect_error("", {"before the DATA line"});
}

TEST_CASE("pcd malformed: truncated header and header/header disagreement") {
    expect_error("VERSION 0.7\nFIELDS x y z\nSIZE 4 4", {"before the DATA line"});
    expect_error("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n0 0 0\n", {"line 5", "SIZE has 2"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n", {"POINTS 3 disagrees", "2 x 2"});
    expect_error("FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nDATA ascii\n0 0\n", {"must include x, y and z"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 1\nDATA ascii\n0 0 0\n", {"COUNT must be"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH many\nDATA ascii\n", {"line 4", "WIDTH", "non-negative integer", "'many'"});
    expect_error(good_head + "DATA lzma\n", {"line 9", "ascii, binary or binary_compressed", "'lzma'"});
}

TEST_CASE("pcd malformed: unknown types") {
    expect_error("FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nDATA ascii\n0 0 0\n", {"unknown TYPE F with SIZE 2"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nDATA ascii\n0 0 0\n", {"unknown TYPE Q"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F float\nWIDTH 1\nDATA ascii\n0 0 0\n", {"TYPE: expected I, U or F"});
}

TEST_CASE("pcd malformed: ascii body — non-numeric, wrong value count, truncated, out of range") {
    expect_error(good_head + "DATA ascii\n1 2 3\n4 five 6\n", {"line 11", "field 'y'", "expected a number", "'five'"});
    expect_error(good_head + "DATA ascii\n10 20 30\n40 50\n", {"line 11", "expected 3 values", "got 2"});
    expect_error(good_head + "DATA ascii\n1 2 3\n", {"truncated"});
    expect_error("FIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nDATA ascii\n1 2 3 300\n", {"line 6", "fits 1 unsigned bytes", "'300'"});
    expect_error("FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 1\nDATA ascii\n1 2 3 -1\n", {"non-negative integer"});
}

TEST_CASE("pcd malformed: binary sizes larger than the file are refused before allocating") {
    std::string body(24, '\0');
    expect_error(good_head + "DATA binary\n" + body.substr(0, 20), {"byte", "need 24 bytes", "has 20", "truncated"});
    // Two billion points declared, a few bytes present: refused without allocating.
    const std::string huge = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2000000000\nHEIGHT 1\nDATA ";
    expect_error(huge + "binary\n" + body, {"need 24000000000 bytes"});
    expect_error(huge + "ascii\n1 2 3\n", {"truncated"});
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 70000\nHEIGHT 70000\nDATA binary\n", {"exceeds 2^31-1"});
}

TEST_CASE("pcd malformed: binary_compressed with lying or corrupt sizes") {
    const std::string head = good_head + "DATA binary_compressed\n";
    const std::size_t data_at = head.size();
    std::string raw(24, '\0');
    std::string packed(64, '\0');
    const unsigned c = lzf_compress(raw.data(), 24, packed.data(), 64);
    REQUIRE(c > 0);
    auto file = [&](std::uint32_t comp, std::uint32_t uncomp, std::string payload) {
        std::string s = head;
        put(s, comp), put(s, uncomp);
        return s + payload;
    };
    const std::string ok = file(c, 24, packed.substr(0, c));
    CHECK(read_pcd_buffer(ok).cloud.size() == 2);
    expect_error(head + "abc", {"byte " + std::to_string(data_at), "two uint32 sizes"});
    expect_error(file(c, 23, packed.substr(0, c)), {"uncompressed size 23 disagrees", "24"});
    expect_error(file(c + 100, 24, packed.substr(0, c)), {"exceeds the", "truncated"});
    expect_error(file(c, 24, packed.substr(0, c - 1)), {"exceeds the"});
    std::string corrupt = packed.substr(0, c);
    corrupt[0] = char(0xff);  // a back reference before the start of the output
    expect_error(file(c, 24, corrupt), {"LZF", "expected 24"});
    // A claim that 8 bytes expand to 4 GB is refused before allocating.
    const std::string big = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 300000000\nHEIGHT 1\nDATA binary_compressed\n";
    std::string s = big;
    put(s, std::uint32_t(8)), put(s, std::uint32_t(3600000000u));
    expect_error(s + std::string(8, '\0'), {"cannot hold"});
}

TEST_CASE("pcd malformed: COUNT > 1 on a coordinate is refused, not misread") {
    expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 2 1 1\nWIDTH 1\nDATA ascii\n1 2 3 4\n", {"field 'x'", "expected COUNT 1"});
}

TEST_CASE("pcd writer: channels of the wrong length are an InvalidArgument") {
    const auto s = make_sample(9, 10, false, false, 0, 0, false);
    PointFields f;
    f.label.assign(3, 1);
    CHECK_THROWS_AS(encode_pcd(s.cloud, f), InvalidArgument);
}

TEST_CASE("pcd: PCL's own tools read our files (when pcl-tools is installed)") {
    if (std::system("command -v pcl_convert_pcd_ascii_binary > /dev/null 2>&1") != 0)
        SHAPESAC_SKIP("pcl_convert_pcd_ascii_binary (Debian pcl-tools) is not installed");
    const auto dir = iotest::scratch_dir();
    const auto s = make_sample(10, 0, true, true, 16, 12);
    for (PcdEncoding e : all_encodings) {
        const auto in = dir / (std::string("pcl_in_") + encoding_name(e) + ".pcd");
        const auto out = dir / (std::string("pcl_out_") + encoding_name(e) + ".pcd");
        write_pcd(in, s.cloud, s.fields, e);
        const std::string cmd = "pcl_convert_pcd_ascii_binary " + in.string() + " " + out.string() + " 1 > /dev/null 2>&1";
        REQUIRE(std::system(cmd.c_str()) == 0);
        const CloudData back = read_pcd(out);  // PCL wrote it as DATA binary
        check_same(s.cloud, s.fields, back.cloud, back.fields);
    }
}
