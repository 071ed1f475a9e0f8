// shapesac/adapters/pcl.hpp — conversion to and from pcl::PointCloud<PointT>.
// Needs PCL's headers only (pcl::PointCloud, the point types and
// pcl::PointIndices are templates and inline code: nothing to link); compiled
// only where those headers are on the include path (Debian puts them in
// /usr/include/pcl-1.13; tests/CMakeLists.txt finds them for the test):
// without them this header is empty and SHAPESAC_HAVE_PCL_ADAPTER is 0.
//
// Works with any PCL point type with x, y, z; normal_x/y/z, rgb/rgba, label,
// intensity and curvature are carried when the type has them (PCL's
// pcl::traits, PCL >= 1.11). view_of_pcl sees a PCL cloud's points in place
// (no copy) through core/cloud_view.hpp's StridedCloudView. Our cloud keeps
// only finite points, so indices differ from PCL's wherever PCL kept NaN
// points: to_pcl_indices and from_pcl_indices translate inlier sets between
// the two numberings.
#pragma once

#if __has_include(<pcl/point_cloud.h>) && __has_include(<pcl/point_types.h>) && __has_include(<pcl/PointIndices.h>)

#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/io/cloud_data.hpp>

#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#define SHAPESAC_HAVE_PCL_ADAPTER 1

namespace shapesac::adapters {

/// Copies a PCL cloud; height > 1 gives an organized cloud. The sensor pose
/// (sensor_origin_, sensor_orientation_) becomes the viewpoint.
template <class PointT>
io::CloudData from_pcl(const pcl::PointCloud<PointT>& in) {
    static_assert(pcl::traits::has_xyz_v<PointT>, "from_pcl needs a point type with x, y, z");
    const std::size_t n = in.points.size();
    if (n > std::size_t(std::numeric_limits<std::int32_t>::max())) shapesac::detail::throw_invalid("from_pcl: more than 2^31-1 points");
    PointMatrix points(Eigen::Index(n), 3), normals;
    for (std::size_t i = 0; i < n; ++i) points.row(Eigen::Index(i)) << in.points[i].x, in.points[i].y, in.points[i].z;
    io::CloudData out;
    if constexpr (pcl::traits::has_normal_v<PointT>) {
        normals.resize(Eigen::Index(n), 3);
        for (std::size_t i = 0; i < n; ++i) normals.row(Eigen::Index(i)) << in.points[i].normal_x, in.points[i].normal_y, in.points[i].normal_z;
    }
    if constexpr (pcl::traits::has_color_v<PointT>)
        for (const auto& p : in.points) out.fields.rgba.push_back(p.rgba);
    if constexpr (pcl::traits::has_label_v<PointT>)
        for (const auto& p : in.points) out.fields.label.push_back(p.label);
    if constexpr (pcl::traits::has_intensity_v<PointT>)
        for (const auto& p : in.points) out.fields.intensity.push_back(float(p.intensity));
    if constexpr (pcl::traits::has_curvature_v<PointT>)
        for (const auto& p : in.points) out.fields.curvature.push_back(p.curvature);
    const bool organized = in.height > 1 && std::size_t(in.width) * std::size_t(in.height) == n && n > 0;
    constexpr bool with_normals = pcl::traits::has_normal_v<PointT>;
    if (organized) out.cloud = PointCloud::organized(int(in.width), int(in.height), points, with_normals ? &normals : nullptr);
    else out.cloud = with_normals ? PointCloud(points, normals) : PointCloud(points);
    io::detail::keep_rows(out.fields, out.cloud);
    out.viewpoint_origin = in.sensor_origin_.template head<3>();
    out.viewpoint_orientation = in.sensor_orientation_;
    return out;
}

/// A PCL cloud of `cloud` with the channels PointT can hold. An organized
/// cloud keeps its grid, NaN at pixels without a point (is_dense false).
template <class PointT>
pcl::PointCloud<PointT> to_pcl(const PointCloud& cloud, const io::PointFields& fields = {}) {
    static_assert(pcl::traits::has_xyz_v<PointT>, "to_pcl needs a point type with x, y, z");
    io::detail::check_fields(fields, cloud, "to_pcl");
    const std::vector<std::int64_t> rows = io::detail::rows_for_writing(cloud);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    pcl::PointCloud<PointT> out;
    out.points.resize(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
        PointT& p = out.points[r];
        const std::int64_t i = rows[r];
        if (i < 0) {
            p.x = p.y = p.z = nan;
            if constexpr (pcl::traits::has_normal_v<PointT>) p.normal_x = p.normal_y = p.normal_z = nan;
            continue;
        }
        const Index k = Index(i);
        p.x = cloud.points()(k, 0), p.y = cloud.points()(k, 1), p.z = cloud.points()(k, 2);
        if constexpr (pcl::traits::has_normal_v<PointT>) {
            if (cloud.has_normals()) p.normal_x = cloud.normals()(k, 0), p.normal_y = cloud.normals()(k, 1), p.normal_z = cloud.normals()(k, 2);
            else p.normal_x = p.normal_y = p.normal_z = nan;
        }
        if constexpr (pcl::traits::has_color_v<PointT>)
            if (!fields.rgba.empty()) p.rgba = fields.rgba[k];
        if constexpr (pcl::traits::has_label_v<PointT>)
            if (!fields.label.empty()) p.label = fields.label[k];
        if constexpr (pcl::traits::has_intensity_v<PointT>)
            if (!fields.intensity.empty()) p.intensity = fields.intensity[k];
        if constexpr (pcl::traits::has_curvature_v<PointT>)
            if (!fields.curvature.empty()) p.curvature = fields.curvature[k];
    }
    out.width = std::uint32_t(cloud.is_organized() ? cloud.width() : rows.size());
    out.height = std::uint32_t(cloud.is_organized() ? cloud.height() : 1);
    out.is_dense = rows.size() == cloud.size();
    return out;
}

/// A view of a PCL cloud's points (and normals, when PointT has them) in
/// place, without a copy: PCL's array of structs seen through a byte stride
/// of sizeof(PointT) (PointXYZ: 16 bytes). NaN points stay in the view
/// (known_finite is false), so engines check once per call; from_pcl copies
/// and drops them instead. Valid while `in.points` is neither resized nor
/// destroyed.
template <class PointT>
StridedCloudView view_of_pcl(const pcl::PointCloud<PointT>& in) {
    static_assert(pcl::traits::has_xyz_v<PointT>, "view_of_pcl needs a point type with x, y, z");
    // Offsets from a probe, not offsetof: PCL's point types are unions of
    // structs (not standard-layout), where offsetof is only conditionally
    // supported.
    const PointT probe{};
    const auto offset = [&probe](const float& member) {
        return std::size_t(reinterpret_cast<const unsigned char*>(&member) - reinterpret_cast<const unsigned char*>(&probe));
    };
    std::optional<std::size_t> normal_offset;
    if constexpr (pcl::traits::has_normal_v<PointT>) normal_offset = offset(probe.normal_x);
    return view_of_structs(in.points.data(), in.points.size(), sizeof(PointT), offset(probe.x), normal_offset);
}

/// Our point indices -> indices into the PCL cloud the points came from.
inline pcl::PointIndices to_pcl_indices(const PointCloud& cloud, const std::vector<Index>& indices) {
    pcl::PointIndices out;
    out.indices.reserve(indices.size());
    for (Index i : indices) {
        if (i >= cloud.size()) shapesac::detail::throw_invalid("to_pcl_indices: index " + std::to_string(i) + " out of range " + std::to_string(cloud.size()));
        out.indices.push_back(int(cloud.source_index(i)));
    }
    return out;
}

/// Indices into the PCL cloud -> our point indices; PCL indices of points we
/// dropped (NaN) are skipped.
inline std::vector<Index> from_pcl_indices(const PointCloud& cloud, const pcl::PointIndices& indices) {
    std::unordered_map<std::int64_t, Index> of_source;
    of_source.reserve(cloud.size());
    for (Index i = 0; i < cloud.size(); ++i) of_source.emplace(cloud.source_index(i), i);
    std::vector<Index> out;
    out.reserve(indices.indices.size());
    for (int s : indices.indices) {
        const auto it = of_source.find(s);
        if (it != of_source.end()) out.push_back(it->second);
    }
    return out;
}

}  // namespace shapesac::adapters

#else
#define SHAPESAC_HAVE_PCL_ADAPTER 0
#endif
