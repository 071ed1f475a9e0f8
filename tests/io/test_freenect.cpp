// libfreenect adapter, exercised for real through libfreenect's fakenect
// replay library: the test writes a fakenect recording of a generated depth
// frame, streams it through the adapter and compares the cloud with
// depth_to_cloud of the same frame. Skipped, saying why, without libfreenect.
#include "io_test_support.hpp"

#include <shapesac/adapters/freenect.hpp>

#include <cstdlib>
#include <fstream>

#if SHAPESAC_HAVE_FREENECT_ADAPTER

using namespace shapesac;
using namespace shapesac::adapters;

namespace {

std::optional<std::string> fakenect_library() {
    for (const char* p : {"/usr/lib/x86_64-linux-gnu/fakenect/libfreenect.so.0.5", "/usr/lib/aarch64-linux-gnu/fakenect/libfreenect.so.0.5",
                          "/usr/lib/fakenect/libfreenect.so.0.5", "/usr/local/lib/fakenect/libfreenect.so.0.5"})
        if (std::filesystem::exists(p)) return std::string(p);
    return std::nullopt;
}

io::DepthImage kinect_frame(std::uint64_t seed) {
    Random rng(seed);
    io::DepthImage d;
    d.width = 640;
    d.height = 480;
    d.pixels.resize(640 * 480);
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u)  // a floor below a wall, with holes
            d.pixels[std::size_t(v) * 640 + std::size_t(u)] =
                rng.uniform_index(10) == 0 ? 0 : std::uint16_t(v > 300 ? 800 + (480 - v) * 10 : 2500 + u % 7);
    return d;
}

// fakenect's format: INDEX.txt names one file per event, "d-<time>-<timestamp>-..."
// for depth: a one-line PGM header, then the frame as the driver delivered it
// (native-endian uint16).
void write_recording(const std::filesystem::path& dir, const std::vector<io::DepthImage>& frames) {
    std::filesystem::create_directories(dir);
    std::ofstream index(dir / "INDEX.txt", std::ios::binary);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::string name = "d-" + std::to_string(1.0 + 0.001 * double(i)) + "-" + std::to_string(1000 * (i + 1)) + "-shapesac.pgm";
        std::ofstream f(dir / name, std::ios::binary);
        f << "P5 640 480 65535\n";
        f.write(reinterpret_cast<const char*>(frames[i].pixels.data()), std::streamsize(frames[i].pixels.size() * 2));
        index << name << "\n";
    }
}

}  // namespace

TEST_CASE("freenect adapter: a fakenect recording streams back as organized clouds") {
    const auto lib = fakenect_library();
    if (!lib) SHAPESAC_SKIP("libfreenect's fakenect library (Debian libfreenect-bin) is not installed");
    const auto dir = iotest::scratch_dir() / "fakenect_recording";
    std::filesystem::remove_all(dir);
    const std::vector<io::DepthImage> frames{kinect_frame(61), kinect_frame(62)};
    write_recording(dir, frames);
    ::setenv("FAKENECT_PATH", dir.c_str(), 1);

    FreenectOptions opt;
    opt.library = *lib;
    FreenectDepthStream stream(opt);
    CHECK_FALSE(stream.registered());  // fakenect 0.5 replays the recorded buffers
    for (const auto& f : frames) {
        const auto cloud = stream.next_cloud();
        REQUIRE(cloud);
        const PointCloud expected = io::depth_to_cloud(f, io::PinholeIntrinsics{});
        REQUIRE(cloud->size() == expected.size());
        CHECK(cloud->is_organized());
        CHECK(cloud->points() == expected.points());
        CHECK(cloud->index_at_pixel(479, 639) == expected.index_at_pixel(479, 639));
    }
    CHECK_FALSE(stream.next_depth());  // end of the recording
}

TEST_CASE("freenect adapter: clear errors — no device, missing library, missing recording") {
    try {
        FreenectDepthStream stream;  // the real driver: CI machines have no Kinect
        MESSAGE("a Kinect is attached; the no-device error path was not exercised");
    } catch (const FreenectError& e) {
        const std::string msg = e.what();
        CHECK((msg.find("no Kinect found") != std::string::npos || msg.find("cannot load") != std::string::npos ||
               msg.find("freenect_init failed") != std::string::npos));
    }
    FreenectOptions bad;
    bad.library = "/nonexistent/libfreenect.so.0.5";
    CHECK_THROWS_WITH_AS(FreenectDepthStream{bad}, doctest::Contains("cannot load /nonexistent/libfreenect.so.0.5"), FreenectError);
    if (const auto lib = fakenect_library()) {
        ::setenv("FAKENECT_PATH", "/nonexistent_recording", 1);
        FreenectOptions fk;
        fk.library = *lib;
        CHECK_THROWS_WITH_AS(FreenectDepthStream{fk}, doctest::Contains("FAKENECT_PATH"), FreenectError);
    }
    FreenectOptions neg;
    neg.device_index = -1;
    CHECK_THROWS_AS(FreenectDepthStream{neg}, InvalidArgument);
}

#else

TEST_CASE("freenect adapter: skipped") {
    SHAPESAC_SKIP("<libfreenect.h> (Debian libfreenect-dev) not found; the libfreenect adapter is not compiled");
}

#endif
