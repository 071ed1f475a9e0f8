// shapesac/core/point_cloud.hpp — the owning point cloud.
//
// Structure-of-arrays float storage (x, y, z each contiguous) with optional
// normals. Non-finite points are dropped at construction and counted, so every
// engine can trust a PointCloud without re-checking it. Organized frames
// (depth images) keep the map between valid points and pixels, so a result can
// be drawn back onto the image and image-neighbour algorithms can walk it.
#pragma once

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace shapesac {

namespace detail {
struct OrganizedCloudAssembly;
}

class PointCloud {
public:
    PointCloud() = default;

    /// Takes N x 3 points; rows with a non-finite coordinate are dropped.
    explicit PointCloud(const PointMatrix& points) { assign(points, nullptr, 0, 0); }

    /// Moves the points in when every row is finite (no copy); otherwise as above.
    explicit PointCloud(PointMatrix&& points) {
        if (all_finite(points)) {
            points_ = std::move(points);
        } else {
            assign(points, nullptr, 0, 0);
        }
    }

    /// Moves points and normals in when every point is finite.
    PointCloud(PointMatrix&& points, PointMatrix&& normals) {
        if (normals.rows() != points.rows())
            detail::throw_invalid("normals have " + std::to_string(normals.rows()) + " rows but points have " +
                                  std::to_string(points.rows()));
        if (all_finite(points)) {
            points_ = std::move(points);
            normals_ = std::move(normals);
        } else {
            assign(points, &normals, 0, 0);
        }
    }

    /// Points with normals of the same row count; a row is dropped when its
    /// point is non-finite. Normals may be NaN where they are unknown.
    PointCloud(const PointMatrix& points, const PointMatrix& normals) {
        if (normals.rows() != points.rows())
            detail::throw_invalid("normals have " + std::to_string(normals.rows()) + " rows but points have " +
                                  std::to_string(points.rows()));
        assign(points, &normals, 0, 0);
    }

    /// An organized frame: `pixels` holds width * height rows in row-major
    /// pixel order (row * width + col), NaN where the sensor saw nothing.
    static PointCloud organized(int width, int height, const PointMatrix& pixels, const PointMatrix* normals = nullptr) {
        if (width <= 0 || height <= 0)
            detail::throw_invalid("organized cloud needs width > 0 and height > 0 (got " + std::to_string(width) + " x " +
                                  std::to_string(height) + ")");
        if (pixels.rows() != Eigen::Index(width) * height)
            detail::throw_invalid("organized cloud of " + std::to_string(width) + " x " + std::to_string(height) +
                                  " needs " + std::to_string(std::int64_t(width) * height) + " rows (got " +
                                  std::to_string(pixels.rows()) + ")");
        if (normals && normals->rows() != pixels.rows()) detail::throw_invalid("organized normals row count differs from points");
        PointCloud cloud;
        cloud.assign(pixels, normals, width, height);
        return cloud;
    }

    /// An organized frame from its valid points only: `points` row k is the
    /// point seen at pixel `pixels[k]` (row * width + col), pixels strictly
    /// increasing. Both buffers are moved in, so a depth image becomes a cloud
    /// without a width * height intermediate (paper 000, Eq. 2 callers).
    static PointCloud organized_valid(int width, int height, PointMatrix points, std::vector<std::uint32_t> pixels) {
        if (width <= 0 || height <= 0)
            detail::throw_invalid("organized cloud needs width > 0 and height > 0 (got " + std::to_string(width) + " x " +
                                  std::to_string(height) + ")");
        const std::uint64_t area = std::uint64_t(width) * std::uint64_t(height);
        if (area > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
            detail::throw_invalid("organized cloud of " + std::to_string(area) + " pixels exceeds 2^31 - 1");
        if (std::uint64_t(points.rows()) != pixels.size())
            detail::throw_invalid("organized_valid: " + std::to_string(points.rows()) + " points for " + std::to_string(pixels.size()) +
                                  " pixel indices");
        for (std::size_t k = 0; k < pixels.size(); ++k) {
            if (pixels[k] >= area || (k > 0 && pixels[k] <= pixels[k - 1]))
                detail::throw_invalid("organized_valid: pixel indices must be strictly increasing and below width * height (entry " +
                                      std::to_string(k) + ")");
        }
        for (Eigen::Index i = 0; i < points.rows(); ++i)
            if (!(std::isfinite(points(i, 0)) && std::isfinite(points(i, 1)) && std::isfinite(points(i, 2))))
                detail::throw_invalid("organized_valid: point " + std::to_string(i) + " is not finite");
        PointCloud cloud;
        cloud.width_ = width;
        cloud.height_ = height;
        cloud.dropped_ = std::size_t(area) - pixels.size();
        cloud.points_ = std::move(points);
        cloud.source_ = std::move(pixels);
        cloud.pixel_to_point_.assign(std::size_t(area), -1);
        for (std::size_t k = 0; k < cloud.source_.size(); ++k) cloud.pixel_to_point_[cloud.source_[k]] = std::int32_t(k);
        return cloud;
    }

    /// Copies any view, dropping non-finite points.
    template <class Map>
    static PointCloud from_view(const BasicCloudView<Map>& view) {
        PointMatrix points = view.points();
        if (view.has_normals()) {
            PointMatrix normals = view.normals();
            return PointCloud(points, normals);
        }
        return PointCloud(points);
    }

    Index size() const noexcept { return static_cast<Index>(points_.rows()); }
    bool empty() const noexcept { return points_.rows() == 0; }

    const PointMatrix& points() const noexcept { return points_; }
    auto x() const { return points_.col(0); }
    auto y() const { return points_.col(1); }
    auto z() const { return points_.col(2); }
    Eigen::Vector3f point(Index i) const { return points_.row(i).transpose(); }

    bool has_normals() const noexcept { return normals_.rows() == points_.rows() && normals_.rows() > 0; }
    const PointMatrix& normals() const {
        if (!has_normals()) detail::throw_invalid("this cloud has no normals; estimate them first (shapesac/spatial)");
        return normals_;
    }
    Eigen::Vector3f normal(Index i) const { return normals().row(i).transpose(); }
    /// Attaches one normal per point (NaN rows mark unknown normals).
    void set_normals(PointMatrix normals) {
        if (normals.rows() != points_.rows())
            detail::throw_invalid("set_normals: " + std::to_string(normals.rows()) + " normals for " +
                                  std::to_string(points_.rows()) + " points");
        normals_ = std::move(normals);
    }

    /// How many input rows were dropped because a coordinate was NaN or +-Inf.
    std::size_t dropped_non_finite() const noexcept { return dropped_; }

    bool is_organized() const noexcept { return width_ > 0; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }

    /// Row of the input this point came from (for organized frames: the pixel
    /// index row * width + col).
    std::int64_t source_index(Index i) const { return source_.empty() ? std::int64_t(i) : std::int64_t(source_[i]); }

    /// Point index at a pixel of an organized frame, or -1 where it was invalid.
    std::int64_t index_at_pixel(int row, int col) const {
        if (!is_organized()) detail::throw_invalid("index_at_pixel: the cloud is not organized");
        if (row < 0 || col < 0 || row >= height_ || col >= width_) return -1;
        return pixel_to_point_[std::size_t(row) * std::size_t(width_) + std::size_t(col)];
    }

    /// For organized clouds: the point index of every pixel (row-major), -1
    /// where the sensor saw nothing; empty for unorganized clouds.
    const std::vector<std::int32_t>& pixel_map() const noexcept { return pixel_to_point_; }

    /// The points at `indices`, with their normals and their source indices
    /// (an organized cloud stays organized: unselected pixels become invalid).
    PointCloud select(const std::vector<Index>& indices) const {
        PointCloud out;
        out.points_.resize(Eigen::Index(indices.size()), 3);
        const bool normals = has_normals();
        if (normals) out.normals_.resize(Eigen::Index(indices.size()), 3);
        out.source_.resize(indices.size());
        for (std::size_t k = 0; k < indices.size(); ++k) {
            const Index i = indices[k];
            if (i >= size()) detail::throw_invalid("select: index " + std::to_string(i) + " out of range " + std::to_string(size()));
            out.points_.row(Eigen::Index(k)) = points_.row(i);
            if (normals) out.normals_.row(Eigen::Index(k)) = normals_.row(i);
            out.source_[k] = static_cast<std::uint32_t>(source_index(i));
        }
        if (is_organized()) {
            out.width_ = width_;
            out.height_ = height_;
            out.pixel_to_point_.assign(pixel_to_point_.size(), -1);
            for (std::size_t k = 0; k < indices.size(); ++k) out.pixel_to_point_[out.source_[k]] = std::int32_t(k);
        }
        return out;
    }

    /// Zero-copy view for engines; marked finite because construction checked.
    CloudView view() const {
        const auto n = points_.rows();
        PointsMap p(points_.data(), n, 3, Eigen::OuterStride<>(n));
        if (has_normals()) return CloudView(p, PointsMap(normals_.data(), n, 3, Eigen::OuterStride<>(n)), true);
        return CloudView(p, std::nullopt, true);
    }

private:
    // Converters that construct the organized maps themselves (depth_to_cloud)
    // hand them over without the O(N) re-validation of organized_valid().
    friend struct detail::OrganizedCloudAssembly;

    static bool all_finite(const PointMatrix& p) {
        if (p.rows() > Eigen::Index(std::numeric_limits<std::int32_t>::max()))
            detail::throw_invalid("a cloud holds at most 2^31 - 1 points");
        return p.allFinite();
    }

    void assign(const PointMatrix& in, const PointMatrix* normals, int width, int height) {
        if (in.rows() > Eigen::Index(std::numeric_limits<std::int32_t>::max()))
            detail::throw_invalid("a cloud holds at most 2^31 - 1 points");
        const Eigen::Index n = in.rows();
        std::vector<std::uint32_t> keep;
        keep.reserve(std::size_t(n));
        for (Eigen::Index i = 0; i < n; ++i)
            if (std::isfinite(in(i, 0)) && std::isfinite(in(i, 1)) && std::isfinite(in(i, 2))) keep.push_back(std::uint32_t(i));
        dropped_ = std::size_t(n) - keep.size();
        width_ = width;
        height_ = height;
        if (dropped_ == 0) {
            points_ = in;
            if (normals) normals_ = *normals;
        } else {
            // Column by column: each gather reads and writes contiguous memory.
            const auto kept = Eigen::Index(keep.size());
            points_.resize(kept, 3);
            if (normals) normals_.resize(kept, 3);
            for (int c = 0; c < 3; ++c) {
                const float* src = in.col(c).data();
                float* dst = points_.col(c).data();
                for (Eigen::Index k = 0; k < kept; ++k) dst[k] = src[keep[std::size_t(k)]];
                if (normals) {
                    const float* nsrc = normals->col(c).data();
                    float* ndst = normals_.col(c).data();
                    for (Eigen::Index k = 0; k < kept; ++k) ndst[k] = nsrc[keep[std::size_t(k)]];
                }
            }
        }
        if (dropped_ != 0 || width > 0) source_ = std::move(keep);
        if (width > 0) {
            pixel_to_point_.assign(std::size_t(width) * std::size_t(height), -1);
            for (std::size_t k = 0; k < source_.size(); ++k) pixel_to_point_[source_[k]] = std::int32_t(k);
        }
    }

    PointMatrix points_;
    PointMatrix normals_;
    std::vector<std::uint32_t> source_;         // empty: identity
    std::vector<std::int32_t> pixel_to_point_;  // organized only
    std::size_t dropped_ = 0;
    int width_ = 0;
    int height_ = 0;
};

namespace detail {

/// Library-internal: adopts clouds a converter or algorithm has built and
/// proven consistent (finite points; for organized maps, strictly increasing
/// pixels and pixel_to_point their inverse). Public callers use the
/// PointCloud constructors and PointCloud::organized_valid, which check.
struct OrganizedCloudAssembly {
    static PointCloud adopt(int width, int height, PointMatrix points, std::vector<std::uint32_t> pixels,
                            std::vector<std::int32_t> pixel_to_point) {
        PointCloud cloud;
        cloud.width_ = width;
        cloud.height_ = height;
        cloud.dropped_ = pixel_to_point.size() - pixels.size();
        cloud.points_ = std::move(points);
        cloud.source_ = std::move(pixels);
        cloud.pixel_to_point_ = std::move(pixel_to_point);
        return cloud;
    }

    /// An unorganized cloud whose points a library algorithm has produced
    /// finite (voxel centroids of finite points), without the O(N) check;
    /// `normals` empty or of the same rows (NaN allowed, as everywhere).
    static PointCloud adopt_finite(PointMatrix points, PointMatrix normals) {
        PointCloud cloud;
        cloud.points_ = std::move(points);
        if (normals.rows() > 0) cloud.normals_ = std::move(normals);
        return cloud;
    }
};

}  // namespace detail

}  // namespace shapesac
