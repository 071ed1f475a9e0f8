// Depth frames: 16-bit PNG and PGM round trips, depth -> organized cloud
// (paper 000, Eq. 2) against a hand computation, projection back to pixels,
// and malformed images.
#include "io_test_support.hpp"
#include "support/rapidcheck_doctest.hpp"

#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/pgm.hpp>
#include <shapesac/io/png.hpp>
#include <shapesac/io/read_input.hpp>

using namespace shapesac;
using namespace shapesac::io;
using shapesac::iotest::parse_error_of;

namespace {

DepthImage synthetic_depth(std::uint64_t seed, int w, int h) {
    Random rng(seed);
    DepthImage d;
    d.width = w;
    d.height = h;
    d.pixels.resize(std::size_t(w) * std::size_t(h));
    for (auto& p : d.pixels) p = rng.uniform_index(8) == 0 ? 0 : std::uint16_t(rng.uniform_index(65535) + 1);
    return d;
}

void expect_error(const std::string& msg, std::initializer_list<std::string> parts) {
    CAPTURE(msg);
    REQUIRE(!msg.empty());
    for (const auto& p : parts) CHECK(msg.find(p) != std::string::npos);
}

}  // namespace

TEST_CASE("png16 / pgm16: round trips keep every pixel, including 0 and 65535") {
    DepthImage d = synthetic_depth(21, 37, 23);
    d.pixels[0] = 0;
    d.pixels[1] = 65535;
    d.pixels[2] = 256;
    const DepthImage a = read_png16_buffer(encode_png16(d));
    CHECK(a.width == 37);
    CHECK(a.height == 23);
    CHECK(a.pixels == d.pixels);
    const DepthImage b = read_pgm16_buffer(encode_pgm16(d));
    CHECK(b.width == 37);
    CHECK(b.height == 23);
    CHECK(b.pixels == d.pixels);
    const auto dir = iotest::scratch_dir();
    write_png16(dir / "depth.png", d);
    write_pgm16(dir / "depth.pgm", d);
    CHECK(read_png16(dir / "depth.png").pixels == d.pixels);
    CHECK(read_pgm16(dir / "depth.pgm").pixels == d.pixels);
}

TEST_CASE("pgm: 8-bit P5 and ascii P2 with comments are read and widened") {
    const DepthImage a = read_pgm16_buffer(std::string("P5\n# c\n3 1\n255\n\x01\x02\xff", 18));
    CHECK(a.pixels == std::vector<std::uint16_t>{1, 2, 255});
    const DepthImage b = read_pgm16_buffer("P2 2 2 # size\n 65535\n0 1\n 65535 300\n");
    CHECK(b.pixels == std::vector<std::uint16_t>{0, 1, 65535, 300});
    // 16-bit samples are big-endian.
    const DepthImage c = read_pgm16_buffer(std::string("P5 1 1 1000\n\x03\xe8", 14));
    CHECK(c.pixels == std::vector<std::uint16_t>{1000});
}

TEST_CASE("write_png_rgb writes an 8-bit RGB PNG that libpng reads back") {
    std::vector<std::uint8_t> rgb(4 * 3 * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::uint8_t(i * 7);
    const std::string png = encode_png_rgb(4, 3, rgb);
    CHECK(png.substr(1, 3) == "PNG");
    // Our depth reader refuses it clearly: it is not 16-bit grayscale.
    expect_error(parse_error_of([&] { read_png16_buffer(png, "pic.png"); }), {"pic.png", "16-bit grayscale", "bit depth 8", "colour type 2"});
    CHECK_THROWS_AS(encode_png_rgb(4, 3, std::vector<std::uint8_t>(5)), InvalidArgument);
}

TEST_CASE("depth_to_cloud follows paper 000 Eq. 2 and keeps the pixel map") {
    DepthImage d;
    d.width = 4;
    d.height = 3;
    d.pixels = {1000, 0, 1500, 2000, 0, 0, 0, 0, 500, 65535, 1, 0};
    const PinholeIntrinsics k{500, 400, 1.5, 1.0};
    const PointCloud c = depth_to_cloud(d, k, 0.001);
    REQUIRE(c.is_organized());
    CHECK(c.width() == 4);
    CHECK(c.height() == 3);
    REQUIRE(c.size() == 6);
    for (int v = 0; v < 3; ++v)
        for (int u = 0; u < 4; ++u) {
            const std::uint16_t raw = d.at(v, u);
            const auto idx = c.index_at_pixel(v, u);
            CHECK((idx >= 0) == (raw != 0));
            if (idx < 0) continue;
            const double z = raw * 0.001;
            const Eigen::Vector3f p = c.point(Index(idx));
            CHECK(p.z() == doctest::Approx(z).epsilon(1e-6));
            CHECK(p.x() == doctest::Approx(z * (u - 1.5) / 500).epsilon(1e-5));
            CHECK(p.y() == doctest::Approx(z * (v - 1.0) / 400).epsilon(1e-5));
            // Projection is the inverse.
            const auto px = pixel_of(p, k, 4, 3);
            REQUIRE(px);
            CHECK(px->row == v);
            CHECK(px->col == u);
        }
    // TUM scale: 5000 units per metre.
    CHECK(depth_to_cloud(d, k, depth_scale_tum).point(0).z() == doctest::Approx(0.2));
}

TEST_CASE("cloud_to_depth inverts depth_to_cloud exactly (VGA, default Kinect intrinsics)") {
    const DepthImage d = synthetic_depth(22, 640, 480);
    for (double scale : {depth_scale_millimetres, depth_scale_tum}) {
        const PointCloud c = depth_to_cloud(d, PinholeIntrinsics{}, scale);
        const DepthImage back = cloud_to_depth(c, 640, 480, PinholeIntrinsics{}, scale);
        CHECK(back.pixels == d.pixels);
    }
}

TEST_CASE("projection: behind the camera, outside the image, non-finite") {
    const PinholeIntrinsics k;
    CHECK_FALSE(project(Eigen::Vector3f(0, 0, -1), k));
    CHECK_FALSE(project(Eigen::Vector3f(0, 0, 0), k));
    CHECK_FALSE(project(Eigen::Vector3f(NAN, 0, 1), k));
    const auto uv = project(Eigen::Vector3f(0, 0, 2), k);
    REQUIRE(uv);
    CHECK((*uv)(0) == 319.5);
    CHECK((*uv)(1) == 239.5);
    CHECK_FALSE(pixel_of(Eigen::Vector3f(10, 0, 1), k, 640, 480));
    CHECK(pixel_of(Eigen::Vector3f(0, 0, 1), k, 640, 480)->col == 320);  // 319.5 rounds up
}

TEST_CASE("depth_to_cloud: hostile arguments are InvalidArgument") {
    DepthImage d;
    CHECK_THROWS_AS(depth_to_cloud(d, {}), InvalidArgument);
    d.width = 2;
    d.height = 2;
    d.pixels = {1, 2, 3};
    CHECK_THROWS_AS(depth_to_cloud(d, {}), InvalidArgument);
    d.pixels.push_back(4);
    CHECK_THROWS_AS(depth_to_cloud(d, {}, 0.0), InvalidArgument);
    CHECK_THROWS_AS(depth_to_cloud(d, {}, -1.0), InvalidArgument);
    CHECK_THROWS_AS(depth_to_cloud(d, PinholeIntrinsics{0, 525, 1, 1}), InvalidArgument);
    CHECK_THROWS_AS(depth_to_cloud(d, PinholeIntrinsics{NAN, 525, 1, 1}), InvalidArgument);
    CHECK_THROWS_AS(cloud_to_depth(PointCloud(), 0, 10, {}), InvalidArgument);
}

TEST_CASE("depth round trip property: PNG and PGM keep random frames") {
    SHAPESAC_PROPERTY("png16/pgm16 identity", [](std::uint32_t seed, std::uint8_t w, std::uint8_t h) {
        const DepthImage d = synthetic_depth(seed, 1 + w % 64, 1 + h % 64);
        RC_ASSERT(read_png16_buffer(encode_png16(d)).pixels == d.pixels);
        RC_ASSERT(read_pgm16_buffer(encode_pgm16(d)).pixels == d.pixels);
    });
}

TEST_CASE("png malformed: wrong magic, truncation, corrupt data, absurd sizes") {
    const std::string good = encode_png16(synthetic_depth(23, 64, 64));
    expect_error(parse_error_of([] { read_png16_buffer("P5 1 1 255\n\x01", "a.png"); }), {"a.png", "byte 0", "PNG signature"});
    expect_error(parse_error_of([&] { read_png16_buffer(good.substr(0, good.size() / 2), "a.png"); }), {"a.png", "byte", "truncated"});
    expect_error(parse_error_of([&] { read_png16_buffer(good.substr(0, 20), "a.png"); }), {"a.png", "libpng"});
    std::string corrupt = good;
    corrupt[40] = char(corrupt[40] ^ 0x55);  // inside IDAT: CRC or inflate error
    expect_error(parse_error_of([&] { read_png16_buffer(corrupt, "a.png"); }), {"a.png", "libpng"});
    // IHDR claiming 60000 x 60000 in a tiny file (CRC fixed so libpng accepts the header).
    std::string huge = good.substr(0, 33);
    auto be32 = [](std::string& s, std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) s[at + std::size_t(i)] = char((v >> (24 - 8 * i)) & 0xff);
    };
    be32(huge, 16, 60000);
    be32(huge, 20, 60000);
    std::uint32_t crc = 0xffffffffu;  // CRC-32 of "IHDR" + 13 data bytes
    for (std::size_t i = 12; i < 29; ++i) {
        crc ^= std::uint8_t(huge[i]);
        for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    be32(huge, 29, ~crc);
    huge += good.substr(33);
    expect_error(parse_error_of([&] { read_png16_buffer(huge, "a.png"); }), {"a.png", "60000 x 60000", "cannot be held"});
}

TEST_CASE("pgm malformed: wrong magic, bad header, truncated samples") {
    auto err = [](const std::string& s) { return parse_error_of([&] { read_pgm16_buffer(s, "b.pgm"); }); };
    expect_error(err("P6 1 1 255\n\x01\x02\x03"), {"b.pgm", "byte 0", "'P5' or 'P2'"});
    expect_error(err("P5 1 x 255\n"), {"b.pgm", "byte 5", "the height", "'x'"});
    expect_error(err("P5 0 1 255\n"), {"width and height"});
    expect_error(err("P5 1 1 70000\n\x01"), {"maxval must be"});
    expect_error(err("P5 60000 60000 65535\n\x01\x02"), {"byte 21", "need 7200000000 bytes", "truncated"});
    expect_error(err("P5 2 1 65535\n\x01\x02\x03"), {"need 4 bytes", "3 remain"});
    expect_error(err("P2 2 1 100\n5 101\n"), {"exceeds maxval"});
    expect_error(err("P2 2 1 100\n5 five\n"), {"a sample", "'five'"});
    expect_error(err("P2 1000 1000 100\n5\n"), {"cannot fit", "truncated"});
}

TEST_CASE("read_input: every format by its extension, depth images back-projected, bad names refused") {
    DepthImage d;
    d.width = 8;
    d.height = 6;
    d.pixels.assign(48, 1000);
    d.pixels[5] = 0;  // one missing pixel
    const PinholeIntrinsics k{500.0, 500.0, 3.5, 2.5};
    const PointCloud reference = depth_to_cloud(d, k);
    const auto dir = iotest::scratch_dir();
    write_png16(dir / "frame.PNG", d);  // extensions are case-blind
    write_pgm16(dir / "frame.pgm", d);
    write_pcd(dir / "frame.pcd", reference);
    write_ply(dir / "frame.ply", reference);
    write_kitti_bin(dir / "frame.bin", reference);
    for (const char* name : {"frame.PNG", "frame.pgm", "frame.pcd", "frame.ply", "frame.bin"}) {
        CAPTURE(name);
        const InputFrame in = read_input(dir / name, k);
        REQUIRE(in.cloud().size() == reference.size());
        CHECK(in.cloud().size() == 47);
        CHECK((in.cloud().points() - reference.points()).cwiseAbs().maxCoeff() <= 1e-6f);
        CHECK(in.is_depth_image() == (std::string(name) == "frame.PNG" || std::string(name) == "frame.pgm"));
    }
    CHECK(read_input(dir / "frame.PNG", k).cloud().is_organized());
    CHECK_THROWS_WITH_AS(read_input(dir / "frame.xyz"), doctest::Contains("unknown input format '.xyz'"), InvalidArgument);
    CHECK_THROWS_WITH_AS(read_input(dir / "missing.pcd"), doctest::Contains("missing.pcd: no such file"), InvalidArgument);
    CHECK_THROWS_AS(read_input(dir), InvalidArgument);  // a folder has no extension we read
}
