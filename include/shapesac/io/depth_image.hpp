// shapesac/io/depth_image.hpp — 16-bit depth frames, pinhole intrinsics,
// depth -> organized cloud and projection of points back to pixels.
// Links nothing (Eigen only). File formats: io/png.hpp (libpng), io/pgm.hpp.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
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

// Detects PointCloud::organized_valid(width, height, points, pixels) — an
// organized cloud built from its valid points and their pixel indices, which
// skips the NaN grid and the compaction pass (requested from core; used as
// soon as it exists).
template <class C, class = void>
struct has_organized_valid : std::false_type {};
template <class C>
struct has_organized_valid<C, std::void_t<decltype(C::organized_valid(1, 1, std::declval<PointMatrix>(), std::declval<std::vector<std::uint32_t>>()))>>
    : std::true_type {};

template <class Cloud>
Cloud depth_to_cloud_impl(const DepthImage& depth, const PinholeIntrinsics& k, double metres_per_unit) {
    const int w = depth.width, h = depth.height;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    // Per-column factors once: the inner loop is two multiplies.
    std::vector<float> ax(static_cast<std::size_t>(w));
    for (int u = 0; u < w; ++u) ax[std::size_t(u)] = float((u - k.cx) / k.fx);
    const float scale = float(metres_per_unit);
    const std::uint16_t* d = depth.pixels.data();
    if constexpr (has_organized_valid<Cloud>::value) {
        std::size_t valid = 0;
        for (std::size_t i = 0; i < n; ++i) valid += d[i] != 0;
        PointMatrix points(Eigen::Index(valid), 3);
        std::vector<std::uint32_t> pixels(valid);
        float* X = points.col(0).data();
        float* Y = points.col(1).data();
        float* Z = points.col(2).data();
        std::size_t j = 0;
        for (int v = 0; v < h; ++v) {
            const float ay = float((v - k.cy) / k.fy);
            const std::size_t row = std::size_t(v) * std::size_t(w);
            for (int u = 0; u < w; ++u) {
                const std::uint16_t raw = d[row + std::size_t(u)];
                if (!raw) continue;
                const float z = float(raw) * scale;
                X[j] = z * ax[std::size_t(u)];
                Y[j] = z * ay;
                Z[j] = z;
                pixels[j++] = std::uint32_t(row + std::size_t(u));
            }
        }
        return Cloud::organized_valid(w, h, std::move(points), std::move(pixels));
    } else {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        PointMatrix grid(Eigen::Index(n), 3);
        float* X = grid.col(0).data();
        float* Y = grid.col(1).data();
        float* Z = grid.col(2).data();
        for (int v = 0; v < h; ++v) {
            const float ay = float((v - k.cy) / k.fy);
            const std::size_t row = std::size_t(v) * std::size_t(w);
            for (int u = 0; u < w; ++u) {
                const std::size_t i = row + std::size_t(u);
                const float z = d[i] ? float(d[i]) * scale : nan;
                X[i] = z * ax[std::size_t(u)];
                Y[i] = z * ay;
                Z[i] = z;
            }
        }
        return Cloud::organized(w, h, grid);
    }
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
    return detail::depth_to_cloud_impl<PointCloud>(depth, k, metres_per_unit);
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
