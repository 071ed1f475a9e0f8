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
        width_ = cloud.width();
        height_ = cloud.height();
        // The cloud keeps the same pixel -> point map (-1 where nothing was seen).
        const std::size_t area = std::size_t(width_) * std::size_t(height_);
        if (cloud.pixel_map().size() == area) {
            pixel_to_point_ = cloud.pixel_map();
        } else {
            pixel_to_point_.assign(area, -1);
            for (Index i = 0; i < cloud.size(); ++i) pixel_to_point_[std::size_t(cloud.source_index(i))] = std::int32_t(i);
        }
        point_to_pixel_.resize(cloud.size());
        row_.resize(cloud.size());
        col_.resize(cloud.size());
        // Rows and columns are kept (a division per lookup costs more than the
        // memory). Points usually come in pixel order, so the row is carried
        // from the previous point instead of divided out; a point before the
        // current row, or past the next one, falls back to the division.
        const auto w = std::uint32_t(width_);
        std::uint32_t row = 0, row_start = 0, previous = 0;
        ascending_ = true;
        for (Index i = 0; i < cloud.size(); ++i) {
            const auto pixel = std::uint32_t(cloud.source_index(i));
            point_to_pixel_[i] = pixel;
            if (i > 0 && pixel <= previous) ascending_ = false;
            previous = pixel;
            if (pixel < row_start || pixel - row_start >= 2 * w) {  // out of order, or rows skipped
                row = pixel / w;
                row_start = row * w;
            } else if (pixel - row_start >= w) {
                ++row;
                row_start += w;
            }
            row_[i] = std::int32_t(row);
            col_[i] = std::int32_t(pixel - row_start);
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
    int row_of(Index i) const noexcept { return row_[i]; }
    int col_of(Index i) const noexcept { return col_[i]; }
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
    std::vector<std::int32_t> row_, col_;
    bool ascending_ = true;
};

}  // namespace shapesac::region
