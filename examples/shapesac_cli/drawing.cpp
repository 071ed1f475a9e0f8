#include "drawing.hpp"

#include "cli_arguments.hpp"

#include <shapesac/core/error.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/io/png.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace shapesac::cli {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

Rgb colour_of(PointClass c) {
    switch (c) {
        case PointClass::Plane: return {230, 30, 30};
        case PointClass::Cylinder: return {40, 200, 70};
        case PointClass::Box: return {40, 110, 240};
        case PointClass::Other: return {230, 190, 40};
        case PointClass::None: break;
    }
    return {150, 150, 150};
}

/// Class colour over the grey shading, so the surface stays readable.
Rgb blend(std::uint8_t grey, PointClass c) {
    if (c == PointClass::None) return {grey, grey, grey};
    const Rgb k = colour_of(c);
    Rgb out{};
    for (int i = 0; i < 3; ++i) out[std::size_t(i)] = std::uint8_t(0.3 * grey + 0.7 * k[std::size_t(i)] + 0.5);
    return out;
}

/// Grey levels from a per-point value: its 2nd..98th percentile mapped to 235..45 (near bright).
std::vector<std::uint8_t> shade(const std::vector<float>& value) {
    std::vector<std::uint8_t> grey(value.size(), 0);
    if (value.empty()) return grey;
    std::vector<float> sorted = value;
    const std::size_t lo_k = sorted.size() * 2 / 100, hi_k = sorted.size() - 1 - sorted.size() * 2 / 100;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(lo_k), sorted.end());
    const float lo = sorted[lo_k];
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(hi_k), sorted.end());
    const float hi = sorted[hi_k];
    const float span = hi > lo ? hi - lo : 1.0f;
    for (std::size_t i = 0; i < value.size(); ++i) {
        const float t = std::clamp((value[i] - lo) / span, 0.0f, 1.0f);
        grey[i] = std::uint8_t(235.0f - 190.0f * t + 0.5f);
    }
    return grey;
}

void write_picture(const std::string& path, const LoadedInput& in, const Overlay& ov) {
    const PointCloud& cloud = in.cloud();
    if (cloud.empty()) shapesac::detail::throw_invalid(path + ": nothing to draw (the input has no valid points)");
    const std::size_t n = std::size_t(cloud.size());
    // A camera's grid is drawn as it is; a spinning LiDAR's (32 rows of a
    // thousand columns) would be a thin strip, so it gets the projection.
    if (cloud.is_organized() && cloud.width() <= 4 * cloud.height()) {
        // On the sensor's own pixel grid: grey by range.
        std::vector<float> range(n);
        for (std::size_t i = 0; i < n; ++i) range[i] = cloud.point(Index(i)).norm();
        const auto grey = shade(range);
        const int w = cloud.width(), h = cloud.height();
        std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t pixel = std::size_t(cloud.source_index(Index(i)));
            const Rgb c = blend(grey[i], ov.classes[i]);
            std::copy(c.begin(), c.end(), rgb.begin() + std::ptrdiff_t(pixel * 3));
        }
        io::write_png_rgb(path, w, h, rgb);
        return;
    }
    // Orthographic view along the thinnest principal axis: image x = largest,
    // image y = middle axis. Signs fixed (largest component positive) so the
    // same cloud always gives the same picture.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) mean += cloud.point(Index(i)).cast<double>();
    mean /= double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = cloud.point(Index(i)).cast<double>() - mean;
        cov.noalias() += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Matrix3d axes = eig.eigenvectors();  // ascending eigenvalues
    for (int k = 0; k < 3; ++k) {
        Eigen::Index big = 0;
        axes.col(k).cwiseAbs().maxCoeff(&big);
        if (axes(big, k) < 0) axes.col(k) = -axes.col(k);
    }
    std::vector<float> depth(n);
    std::vector<Eigen::Vector2d> uv(n);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max()), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = cloud.point(Index(i)).cast<double>() - mean;
        uv[i] = Eigen::Vector2d(d.dot(axes.col(2)), -d.dot(axes.col(1)));
        depth[i] = float(d.dot(axes.col(0)));
        lo = lo.cwiseMin(uv[i]);
        hi = hi.cwiseMax(uv[i]);
    }
    const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
    const double scale = 780.0 / extent;
    const int w = std::max(1, int((hi.x() - lo.x()) * scale) + 21), h = std::max(1, int((hi.y() - lo.y()) * scale) + 21);
    const auto grey = shade(depth);
    std::vector<std::uint8_t> rgb(std::size_t(w) * std::size_t(h) * 3, 0);
    const auto paint = [&](std::size_t i) {
        const int col = int((uv[i].x() - lo.x()) * scale) + 10, row = int((uv[i].y() - lo.y()) * scale) + 10;
        const Rgb c = blend(grey[i], ov.classes[i]);
        for (int dr = 0; dr < 2; ++dr)
            for (int dc = 0; dc < 2; ++dc) {
                const int r = std::min(row + dr, h - 1), cc = std::min(col + dc, w - 1);
                std::copy(c.begin(), c.end(), rgb.begin() + std::ptrdiff_t((std::size_t(r) * std::size_t(w) + std::size_t(cc)) * 3));
            }
    };
    for (std::size_t i = 0; i < n; ++i)
        if (ov.classes[i] == PointClass::None) paint(i);
    for (std::size_t i = 0; i < n; ++i)  // labelled points last, so they stay visible
        if (ov.classes[i] != PointClass::None) paint(i);
    io::write_png_rgb(path, w, h, rgb);
}

void write_labelled_cloud(const std::string& path, const LoadedInput& in, const Overlay& ov) {
    io::PointFields fields = in.data.fields;
    const std::size_t n = std::size_t(in.cloud().size());
    fields.rgba.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Rgb c = colour_of(ov.classes[i]);
        fields.rgba[i] = io::pack_rgba(c[0], c[1], c[2]);
    }
    fields.label = ov.labels;
    io::write_ply(path, in.cloud(), fields);
}

}  // namespace

void Overlay::mark(const std::vector<Index>& indices, PointClass c, std::uint32_t label) {
    for (const Index i : indices) {
        if (std::size_t(i) >= classes.size()) continue;
        classes[std::size_t(i)] = c;
        labels[std::size_t(i)] = label;
    }
}

void write_output(const std::string& path, const LoadedInput& input, const Overlay& overlay) {
    if (overlay.classes.size() != std::size_t(input.cloud().size()))
        shapesac::detail::throw_invalid("write_output: the overlay has " + std::to_string(overlay.classes.size()) + " entries for " +
                                        std::to_string(input.cloud().size()) + " points");
    const std::string ext = lower_extension(path);
    if (ext == ".png") write_picture(path, input, overlay);
    else if (ext == ".ply") write_labelled_cloud(path, input, overlay);
    else shapesac::detail::throw_invalid("--output: '" + path + "' must end in .png or .ply");
}

}  // namespace shapesac::cli
