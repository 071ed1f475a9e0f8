// Shared fixtures of the I/O tests: seeded synthetic clouds with every
// channel, exact comparisons, and a scratch folder under the system temp dir.
#pragma once

#include <doctest/doctest.h>
#include <support/skip.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/io/cloud_data.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace shapesac::iotest {

/// A cloud of n points (every 7th NaN when `holes`), with normals when asked.
inline PointMatrix random_points(Random& rng, Index n, bool holes) {
    PointMatrix p(Eigen::Index(n), 3);
    for (Index i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) p(i, c) = float(rng.uniform(-5.0, 5.0));
    if (holes)
        for (Index i = 3; i < n; i += 7) p(i, 1) = std::numeric_limits<float>::quiet_NaN();
    return p;
}

struct Sample {
    PointCloud cloud;
    io::PointFields fields;
};

/// Unorganized (width = 0) or organized width x height cloud with all channels.
inline Sample make_sample(std::uint64_t seed, Index n, bool normals, bool channels, int width = 0, int height = 0, bool holes = true) {
    Random rng(seed);
    const Index rows = width > 0 ? Index(width * height) : n;
    const PointMatrix p = random_points(rng, rows, holes);
    PointMatrix nm = random_points(rng, rows, false);
    for (Index i = 0; i < rows; ++i) nm.row(i).normalize();
    Sample s;
    if (width > 0) s.cloud = PointCloud::organized(width, height, p, normals ? &nm : nullptr);
    else s.cloud = normals ? PointCloud(p, nm) : PointCloud(p);
    if (channels) {
        for (Index i = 0; i < s.cloud.size(); ++i) {
            s.fields.rgba.push_back(rng.next_u32());
            s.fields.label.push_back(rng.uniform_index(1000));
            s.fields.intensity.push_back(float(rng.uniform(0, 1)));
            s.fields.curvature.push_back(float(rng.uniform(0, 0.1)));
        }
    }
    return s;
}

inline bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

/// Bitwise equality of the points, normals, organisation and channels.
inline void check_same(const PointCloud& a, const io::PointFields& fa, const PointCloud& b, const io::PointFields& fb) {
    REQUIRE(a.size() == b.size());
    CHECK(a.is_organized() == b.is_organized());
    CHECK(a.width() == b.width());
    CHECK(a.height() == b.height());
    CHECK(a.has_normals() == b.has_normals());
    if (!a.empty()) CHECK(std::memcmp(a.points().data(), b.points().data(), sizeof(float) * 3 * a.size()) == 0);
    if (!a.empty() && a.has_normals() && b.has_normals())
        CHECK(std::memcmp(a.normals().data(), b.normals().data(), sizeof(float) * 3 * a.size()) == 0);
    // Unorganized files hold only the kept points: source indices restart.
    for (Index i = 0; i < a.size() && a.is_organized(); ++i)
        if (a.source_index(i) != b.source_index(i)) {
            CHECK(a.source_index(i) == b.source_index(i));
            break;
        }
    CHECK(fa.rgba == fb.rgba);
    CHECK(fa.label == fb.label);
    CHECK(same_bits(fa.intensity, fb.intensity));  // NaN-aware: files hold NaN curvature
    CHECK(same_bits(fa.curvature, fb.curvature));
}

inline std::filesystem::path scratch_dir() {
    const auto dir = std::filesystem::temp_directory_path() / "shapesac_io_tests";
    std::filesystem::create_directories(dir);
    return dir;
}

/// The ParseError message of `f()`, or "" when it did not throw one.
template <class F>
inline std::string parse_error_of(F&& f) {
    try {
        f();
    } catch (const ParseError& e) {
        return e.what();
    }
    return "";
}

}  // namespace shapesac::iotest
