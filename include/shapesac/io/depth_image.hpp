// shapesac/io/depth_image.hpp — 16-bit depth frames, pinhole intrinsics,
// depth -> organized cloud and projection of points back to pixels.
// Links nothing (Eigen only). File formats: io/png.hpp (libpng), io/pgm.hpp.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shapesac::io {

/// A 16-bit depth frame, row-major (pixels[row * width + col]); 0 = no depth.
struct DepthImage {
    int width = 0, height = 0;
    std::vector<std::uint16_t> pixels;

    std::uint16_t at(int row, int col) const { return pixels[std::size_t(row) * std::size_t(width) + std::size_t(col)]; }
};

/// Metres per depth unit of the common recorders.
inline constexpr double depth_scale_millimetres = 0.001;   // Kinect / OpenNI / libfreenect registered depth
inline constexpr double depth_scale_tum = 1.0 / 5000.0;    // TUM RGB-D benchmark PNGs

/// Pinhole camera, pixel centres at integer coordinates (cx = 319.5 is the
/// middle of a 640-pixel row). Defaults: Kinect v1 as the TUM benchmark and
/// PCL's OpenNI grabber use them.
struct PinholeIntrinsics {
    double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
};

namespace detail {

inline void check_intrinsics(const PinholeIntrinsics& k, const char* who) {
    if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) && std::isfinite(k.cy)))
        shapesac::detail::throw_invalid(std::string(who) + ": intrinsics must have finite fx > 0, fy > 0 and finite cx, cy (got fx " +
                                        std::to_string(k.fx) + ", fy " + std::to_string(k.fy) + ")");
}

inline void check_depth_image(const DepthImage& img, const char* who) {
    if (img.width <= 0 || img.height <= 0)
        shapesac::detail::throw_invalid(std::string(who) + ": depth image needs width > 0 and height > 0 (got " + std::to_string(img.width) +
                                        " x " + std::to_string(img.height) + ")");
    if (img.pixels.size() != std::size_t(img.width) * std::size_t(img.height))
        shapesac::detail::throw_invalid(std::string(who) + ": depth image of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                                        " has " + std::to_string(img.pixels.size()) + " pixels");
}

}  // namespace detail

namespace detail {

// Paper 000, Eq. 2 for every pixel, in two passes over the depth image: a
// count (vectorised) sizes the structure-of-arrays columns exactly, then one
// pass writes the points, their pixels and the pixel -> point map. Valid
// depth comes in runs along a row (a Kinect loses pixels in clusters: shadows
// behind edges, dark or shiny patches), and within a run the points land
// contiguously, so the inner loop has no branch and vectorises; only run
// ends cost a branch. On a VGA frame with clustered holes this is about
// 1.7x faster than a compaction with a branch-free cursor, and no slower
// when the holes are scattered at random (benchmarks/io/bench_io.cpp).
inline PointCloud depth_to_cloud_impl(const DepthImage& depth, const PinholeIntrinsics& k, double metres_per_unit) {
    const int w = depth.width, h = depth.height;
    const std::size_t width = std::size_t(w);
    const std::size_t n = width * std::size_t(h);
    const std::uint16_t* d = depth.pixels.data();
    std::size_t valid = 0;
    for (std::size_t i = 0; i < n; ++i) valid += d[i] != 0;
    // Per-column factors once: the inner loop is two multiplies.
    std::vector<float> ax(width);
    for (int u = 0; u < w; ++u) ax[std::size_t(u)] = float((u - k.cx) / k.fx);
    const float scale = float(metres_per_unit);

    PointMatrix points(Eigen::Index(valid), 3);
    std::vector<std::uint32_t> pixels(valid);
    std::vector<std::int32_t> pixel_to_point(n);
    // Distinct allocations: promising the compiler they don't alias lets it
    // vectorise the run loop without runtime overlap checks.
    float* __restrict X = points.col(0).data();
    float* __restrict Y = points.col(1).data();
    float* __restrict Z = points.col(2).data();
    std::uint32_t* __restrict P = pixels.data();
    std::int32_t* __restrict M = pixel_to_point.data();
    const float* __restrict A = ax.data();
    std::size_t j = 0;
    for (int v = 0; v < h; ++v) {
        const float ay = float((v - k.cy) / k.fy);
        const std::size_t row = std::size_t(v) * width;
        const std::uint16_t* D = d + row;
        std::size_t u = 0;
        while (u < width) {
            if (!D[u]) {
                M[row + u] = -1;
                ++u;
                continue;
            }
            std::size_t end = u + 1;
            while (end < width && D[end]) ++end;
            const std::size_t run = end - u;
            for (std::size_t t = 0; t < run; ++t) {
                const float z = float(D[u + t]) * scale;
                X[j + t] = z * A[u + t];
                Y[j + t] = z * ay;
                Z[j + t] = z;
                P[j + t] = std::uint32_t(row + u + t);
                M[row + u + t] = std::int32_t(j + t);
            }
            j += run;
            u = end;
        }
    }
    // Every value is finite (checked intrinsics, 16-bit depth), pixels rise
    // strictly and pixel_to_point is their inverse: no re-validation needed.
    return shapesac::detail::OrganizedCloudAssembly::adopt(w, h, std::move(points), std::move(pixels), std::move(pixel_to_point));
}

}  // namespace detail

/// Back-projects every pixel: paper 000, Eq. 2,
///   Z = depth(u, v) * metres_per_unit,  X = Z (u - cx) / fx,  Y = Z (v - cy) / fy,
/// in the camera frame (x right, y down, z forward). Depth 0 is a missing
/// pixel: the organized PointCloud has no point there (index_at_pixel = -1).
inline PointCloud depth_to_cloud(const DepthImage& depth, const PinholeIntrinsics& k, double metres_per_unit = depth_scale_millimetres) {
    detail::check_depth_image(depth, "depth_to_cloud");
    detail::check_intrinsics(k, "depth_to_cloud");
    shapesac::detail::require(std::isfinite(metres_per_unit) && metres_per_unit > 0, "metres_per_unit", "finite and > 0", metres_per_unit);
    return detail::depth_to_cloud_impl(depth, k, metres_per_unit);
}

/// Continuous pixel coordinates (u = column, v = row) of a camera-frame
/// point, the inverse of Eq. 2; nullopt when the point is not in front of
/// the camera (z <= 0 or not finite).
inline std::optional<Eigen::Vector2d> project(const Eigen::Vector3f& p, const PinholeIntrinsics& k) {
    if (!(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && p.z() > 0)) return std::nullopt;
    return Eigen::Vector2d(k.fx * double(p.x()) / double(p.z()) + k.cx, k.fy * double(p.y()) / double(p.z()) + k.cy);
}

struct Pixel {
    int row = 0, col = 0;
};

/// The pixel a point falls into (nearest centre) in a width x height image,
/// or nullopt when it projects outside or lies behind the camera.
inline std::optional<Pixel> pixel_of(const Eigen::Vector3f& p, const PinholeIntrinsics& k, int width, int height) {
    const auto uv = project(p, k);
    if (!uv) return std::nullopt;
    const double u = std::floor((*uv)(0) + 0.5), v = std::floor((*uv)(1) + 0.5);
    if (!(u >= 0 && v >= 0 && u < width && v < height)) return std::nullopt;
    return Pixel{int(v), int(u)};
}

/// Renders points into a depth image (the nearest point wins a pixel; depth
/// in units of metres_per_unit, rounded; points whose depth does not fit 1..65535 units are
/// skipped). depth_to_cloud of the result gives the points back up to the
/// rounding of depth to whole units.
inline DepthImage cloud_to_depth(const PointCloud& cloud, int width, int height, const PinholeIntrinsics& k,
                                 double metres_per_unit = depth_scale_millimetres) {
    shapesac::detail::require(width > 0 && height > 0, "cloud_to_depth: width and height", "> 0", std::int64_t(width) * height);
    detail::check_intrinsics(k, "cloud_to_depth");
    shapesac::detail::require(std::isfinite(metres_per_unit) && metres_per_unit > 0, "metres_per_unit", "finite and > 0", metres_per_unit);
    DepthImage out;
    out.width = width;
    out.height = height;
    out.pixels.assign(std::size_t(width) * std::size_t(height), 0);
    for (Index i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3f p = cloud.point(i);
        const auto px = pixel_of(p, k, width, height);
        if (!px) continue;
        const double units = std::round(double(p.z()) / metres_per_unit);
        if (!(units >= 1 && units <= 65535)) continue;
        std::uint16_t& dst = out.pixels[std::size_t(px->row) * std::size_t(width) + std::size_t(px->col)];
        if (dst == 0 || std::uint16_t(units) < dst) dst = std::uint16_t(units);
    }
    return out;
}

}  // namespace shapesac::io
