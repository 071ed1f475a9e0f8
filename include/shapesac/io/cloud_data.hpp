// shapesac/io/cloud_data.hpp — what a point-cloud file holds besides x, y, z.
// Links nothing (Eigen only); shared by the readers in io/ and the adapters.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace shapesac::io {

/// Extra per-point channels, aligned with the PointCloud's (valid) points:
/// channel[i] belongs to cloud.point(i). An empty vector means "absent".
///
/// Colour is packed as PCL packs it: rgba = a << 24 | r << 16 | g << 8 | b
/// (PCD `rgb` float bits and `rgba` uint32; PLY red/green/blue/alpha).
struct PointFields {
    std::vector<std::uint32_t> rgba;
    std::vector<std::uint32_t> label;
    std::vector<float> intensity;
    std::vector<float> curvature;

    bool empty() const noexcept { return rgba.empty() && label.empty() && intensity.empty() && curvature.empty(); }
};

/// A cloud with its channels and the sensor pose the file declares (PCD
/// VIEWPOINT; identity elsewhere).
struct CloudData {
    PointCloud cloud;
    PointFields fields;
    Eigen::Vector3f viewpoint_origin = Eigen::Vector3f::Zero();
    Eigen::Quaternionf viewpoint_orientation = Eigen::Quaternionf::Identity();
};

inline std::uint32_t pack_rgba(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t a = 255) {
    return std::uint32_t(a) << 24 | std::uint32_t(r) << 16 | std::uint32_t(g) << 8 | std::uint32_t(b);
}
inline std::uint8_t red_of(std::uint32_t rgba) { return std::uint8_t(rgba >> 16); }
inline std::uint8_t green_of(std::uint32_t rgba) { return std::uint8_t(rgba >> 8); }
inline std::uint8_t blue_of(std::uint32_t rgba) { return std::uint8_t(rgba); }
inline std::uint8_t alpha_of(std::uint32_t rgba) { return std::uint8_t(rgba >> 24); }

namespace detail {

/// Keeps the channel rows of the points the cloud kept (PointCloud drops
/// non-finite rows; source_index maps a kept point to its input row).
template <class T>
inline void keep_rows(std::vector<T>& channel, const PointCloud& cloud) {
    if (channel.empty() || channel.size() == cloud.size()) return;
    std::vector<T> kept(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) kept[i] = channel[std::size_t(cloud.source_index(i))];
    channel = std::move(kept);
}

inline void keep_rows(PointFields& fields, const PointCloud& cloud) {
    keep_rows(fields.rgba, cloud);
    keep_rows(fields.label, cloud);
    keep_rows(fields.intensity, cloud);
    keep_rows(fields.curvature, cloud);
}

/// Writers accept a channel only when it has one value per point.
inline void check_fields(const PointFields& fields, const PointCloud& cloud, const char* writer) {
    auto check = [&](std::size_t n, const char* name) {
        if (n != 0 && n != cloud.size())
            shapesac::detail::throw_invalid(std::string(writer) + ": fields." + name + " has " + std::to_string(n) + " values for " +
                          std::to_string(cloud.size()) + " points (give one per point, or none)");
    };
    check(fields.rgba.size(), "rgba");
    check(fields.label.size(), "label");
    check(fields.intensity.size(), "intensity");
    check(fields.curvature.size(), "curvature");
}

/// Input row of each output row: for an organized cloud the full grid with -1
/// where the pixel holds no point, otherwise the points in order.
inline std::vector<std::int64_t> rows_for_writing(const PointCloud& cloud) {
    if (!cloud.is_organized()) {
        std::vector<std::int64_t> rows(cloud.size());
        for (Index i = 0; i < cloud.size(); ++i) rows[i] = i;
        return rows;
    }
    std::vector<std::int64_t> rows(std::size_t(cloud.width()) * std::size_t(cloud.height()), -1);
    for (Index i = 0; i < cloud.size(); ++i) rows[std::size_t(cloud.source_index(i))] = i;
    return rows;
}

}  // namespace detail
}  // namespace shapesac::io
