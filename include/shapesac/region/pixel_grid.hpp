// shapesac/region/pixel_grid.hpp — the pixel <-> point maps of an organized frame.
//
// Paper 001 works in image coordinates (w, h): the PSO particles, the SPD
// stencils and the region growing all walk the pixel grid. PointCloud keeps
// its own map but answers one pixel per call with checks; the engines here
// need the map in a tight loop, so they build it once per frame (one int per
// pixel).
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace shapesac::region {

class PixelGrid {
public:
    /// An empty grid (0 x 0), to be assign()ed a frame.
    PixelGrid() = default;

    /// Throws InvalidArgument unless `cloud` is organized. `who` names the caller in the message.
    explicit PixelGrid(const PointCloud& cloud, const char* who = "PixelGrid") { assign(cloud, who); }

    /// The maps of another frame, reusing this grid's storage (a frame loop
    /// keeps one grid). Throws InvalidArgument unless `cloud` is organized.
    void assign(const PointCloud& cloud, const char* who = "PixelGrid") {
        if (!cloud.is_organized())
            shapesac::detail::throw_invalid(std::string(who) + ": the cloud must be organized (an image-shaped frame); "
                                                               "use the kd-tree neighbourhood for unorganized clouds");
        const std::uint64_t area = std::uint64_t(cloud.width()) * std::uint64_t(cloud.height());
        if (area > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
            shapesac::detail::throw_invalid(std::string(who) + ": a frame of " + std::to_string(area) + " pixels exceeds 2^31 - 1");
        width_ = cloud.width();
        height_ = cloud.height();
        set_divisor(std::uint32_t(width_));
        // The cloud keeps the same pixel -> point map (-1 where nothing was seen).
        if (cloud.pixel_map().size() == area) {
            pixel_to_point_ = cloud.pixel_map();
        } else {
            pixel_to_point_.assign(std::size_t(area), -1);
            for (Index i = 0; i < cloud.size(); ++i) pixel_to_point_[std::size_t(cloud.source_index(i))] = std::int32_t(i);
        }
        point_to_pixel_.resize(cloud.size());
        ascending_ = true;
        std::uint32_t previous = 0;
        for (Index i = 0; i < cloud.size(); ++i) {
            const auto pixel = std::uint32_t(cloud.source_index(i));
            point_to_pixel_[i] = pixel;
            ascending_ &= i == 0 || pixel > previous;
            previous = pixel;
        }
    }

    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    std::size_t pixels() const noexcept { return pixel_to_point_.size(); }
    Index points() const noexcept { return Index(point_to_pixel_.size()); }

    /// Point at (row, col), or -1 outside the image or where the pixel is invalid.
    std::int32_t at(int row, int col) const noexcept {
        if (row < 0 || col < 0 || row >= height_ || col >= width_) return -1;
        return pixel_to_point_[std::size_t(row) * std::size_t(width_) + std::size_t(col)];
    }
    /// Point at a pixel index known to be inside the image (no check).
    std::int32_t at_unchecked(std::size_t pixel) const noexcept { return pixel_to_point_[pixel]; }
    /// True when (row, col) is at least `margin` pixels from every border.
    bool interior(int row, int col, int margin) const noexcept {
        return row >= margin && col >= margin && row < height_ - margin && col < width_ - margin;
    }
    std::int32_t at_pixel(std::uint32_t pixel) const noexcept {
        return pixel < pixel_to_point_.size() ? pixel_to_point_[pixel] : -1;
    }
    std::uint32_t pixel_of(Index i) const noexcept { return point_to_pixel_[i]; }
    /// pixel / width, as a multiply and a shift: exact for every pixel below
    /// 2^31 (the constant is ceil(2^k / width) with k = 31 + ceil(log2 width),
    /// whose rounding error stays below 1 / width; Granlund and Montgomery
    /// 1994). Cheaper than a division, and than a per-point row array, which
    /// costs a frame-sized write per frame and a load per lookup.
    std::uint32_t row_of_pixel(std::uint32_t pixel) const noexcept {
        return std::uint32_t((std::uint64_t(pixel) * row_multiplier_) >> row_shift_);
    }
    int row_of(Index i) const noexcept { return int(row_of_pixel(point_to_pixel_[i])); }
    int col_of(Index i) const noexcept {
        const std::uint32_t pixel = point_to_pixel_[i];
        return int(pixel - row_of_pixel(pixel) * std::uint32_t(width_));
    }
    /// True when the points come in strictly ascending pixel order (PointCloud::organized
    /// and its filters keep that order): the points of a row's valid pixels are then
    /// consecutive indices, which the frame-wide passes use to work a block at a time.
    bool ascending() const noexcept { return ascending_; }
    /// True when every pixel holds a point, in pixel order (point i is pixel i).
    bool dense() const noexcept { return ascending_ && point_to_pixel_.size() == pixel_to_point_.size(); }

private:
    int width_ = 0;
    int height_ = 0;
    std::vector<std::int32_t> pixel_to_point_;
    std::vector<std::uint32_t> point_to_pixel_;
    std::uint64_t row_multiplier_ = 1;
    int row_shift_ = 0;
    bool ascending_ = true;

    void set_divisor(std::uint32_t width) {
        int log2_ceil = 0;
        while ((std::uint64_t(1) << log2_ceil) < width) ++log2_ceil;
        row_shift_ = 31 + log2_ceil;
        const std::uint64_t power = std::uint64_t(1) << row_shift_;
        row_multiplier_ = (power + width - 1) / width;  // <= 2^32 + 1, so pixel * multiplier < 2^64
    }
};

}  // namespace shapesac::region
