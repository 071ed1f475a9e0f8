// shapesac/io/kitti.hpp — KITTI Velodyne scans (.bin: float32 x y z
// reflectance per point, little-endian, no header). Links nothing
// (header-only); part of CMake target shapesac::io. LiDAR frame: x forward,
// y left, z up, metres.
#pragma once

#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace shapesac::io {

/// Parses a KITTI scan held in memory; reflectance goes to fields.intensity.
inline CloudData read_kitti_bin_buffer(std::string_view bytes, const std::string& name_for_errors = "<kitti buffer>") {
    using namespace detail;
    if (bytes.size() % 16 != 0)
        parse_error_at_byte(name_for_errors, bytes.size() - bytes.size() % 16,
                            "size " + std::to_string(bytes.size()) + " is not a multiple of 16 bytes (float32 x y z reflectance per point; truncated?)");
    const std::size_t n = bytes.size() / 16;
    if (n > std::size_t(std::numeric_limits<std::int32_t>::max())) parse_error(name_for_errors, "more than 2^31-1 points");
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
    const bool swap = !host_is_little_endian;
    PointMatrix points(Eigen::Index(n), 3);
    for (int c = 0; c < 3; ++c) extract(p + 4 * c, 16, n, Scalar::F32, swap, points.col(c).data());
    CloudData out;
    out.fields.intensity.resize(n);
    extract(p + 12, 16, n, Scalar::F32, swap, out.fields.intensity.data());
    out.cloud = PointCloud(points);
    keep_rows(out.fields, out.cloud);
    return out;
}

inline CloudData read_kitti_bin(const std::filesystem::path& file) { return read_kitti_bin_buffer(detail::read_file_bytes(file), file.string()); }

/// KITTI .bin bytes (reflectance from fields.intensity, 0 where absent).
inline std::string encode_kitti_bin(const PointCloud& cloud, const PointFields& fields = {}) {
    detail::check_fields(fields, cloud, "write_kitti_bin");
    std::string s(std::size_t(cloud.size()) * 16, '\0');
    auto* d = reinterpret_cast<unsigned char*>(s.data());
    const bool swap = !detail::host_is_little_endian;
    for (Index i = 0; i < cloud.size(); ++i, d += 16) {
        for (int c = 0; c < 3; ++c) detail::store(d + 4 * c, cloud.points()(i, c), swap);
        detail::store(d + 12, fields.intensity.empty() ? 0.0f : fields.intensity[i], swap);
    }
    return s;
}

inline void write_kitti_bin(const std::filesystem::path& file, const PointCloud& cloud, const PointFields& fields = {}) {
    detail::write_file_bytes(file, encode_kitti_bin(cloud, fields));
}

}  // namespace shapesac::io
