// shapesac/adapters/point_cloud2.hpp — sensor_msgs/PointCloud2 layout without ROS.
// Links nothing (header-only, Eigen only).
//
// A template over any message type with the members of sensor_msgs/PointCloud2
// (ROS 1 and ROS 2 alike): height, width, fields (each with name, offset,
// datatype, count), is_bigendian, point_step, row_step, data, is_dense.
// Reading copies the points into a PointCloud (x y z required; normal_x/y/z,
// rgb/rgba, intensity, label, curvature to io::PointFields); any datatype,
// padding between fields and rows, and big-endian data are handled, and
// non-finite points are dropped whatever is_dense says. A message whose
// layout contradicts itself throws shapesac::InvalidArgument naming the defect.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/detail/bytes.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::adapters {

/// sensor_msgs/PointField datatype constants.
namespace point_field {
inline constexpr std::uint8_t INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6, FLOAT32 = 7, FLOAT64 = 8;
}

namespace detail {

inline std::optional<io::detail::Scalar> scalar_of(unsigned datatype) {
    using io::detail::Scalar;
    switch (datatype) {
        case point_field::INT8: return Scalar::I8;
        case point_field::UINT8: return Scalar::U8;
        case point_field::INT16: return Scalar::I16;
        case point_field::UINT16: return Scalar::U16;
        case point_field::INT32: return Scalar::I32;
        case point_field::UINT32: return Scalar::U32;
        case point_field::FLOAT32: return Scalar::F32;
        case point_field::FLOAT64: return Scalar::F64;
        default: return std::nullopt;
    }
}

[[noreturn]] inline void bad_message(const std::string& what) { shapesac::detail::throw_invalid("PointCloud2: " + what); }

}  // namespace detail

/// Copies a PointCloud2-shaped message into a cloud with its channels.
/// height > 1 gives an organized cloud (pixel = row * width + col).
template <class Msg>
io::CloudData from_point_cloud2(const Msg& msg) {
    using io::detail::Scalar;
    const std::uint64_t width = msg.width, height = msg.height, point_step = msg.point_step, row_step = msg.row_step;
    const std::uint64_t n = width * height;
    if (width > std::uint64_t(std::numeric_limits<std::int32_t>::max()) || height > std::uint64_t(std::numeric_limits<std::int32_t>::max()) ||
        n > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
        detail::bad_message("width x height = " + std::to_string(width) + " x " + std::to_string(height) + " exceeds 2^31-1 points");
    if (n > 0) {
        if (point_step == 0) detail::bad_message("point_step is 0");
        if (row_step < width * point_step)
            detail::bad_message("row_step " + std::to_string(row_step) + " is smaller than width x point_step = " + std::to_string(width * point_step));
        if (std::uint64_t(msg.data.size()) / row_step < height)
            detail::bad_message("data holds " + std::to_string(msg.data.size()) + " bytes, row_step x height needs " + std::to_string(row_step * height));
    }
    if (n == 0) return {};  // an empty message (often with no fields at all)
    struct Field {
        Scalar type;
        std::uint64_t offset, count;
    };
    auto find = [&](const char* name) -> std::optional<Field> {
        for (const auto& f : msg.fields) {
            if (f.name != name) continue;
            const auto type = detail::scalar_of(unsigned(f.datatype));
            if (!type) detail::bad_message(std::string("field ") + name + ": unknown datatype " + std::to_string(unsigned(f.datatype)) + " (expected 1..8)");
            const std::uint64_t count = f.count == 0 ? 1 : std::uint64_t(f.count);  // count 0 is seen in the wild, meaning 1
            if (std::uint64_t(f.offset) + io::detail::scalar_size(*type) * count > point_step)
                detail::bad_message(std::string("field ") + name + " at offset " + std::to_string(f.offset) + " does not fit in point_step " + std::to_string(point_step));
            return Field{*type, std::uint64_t(f.offset), count};
        }
        return std::nullopt;
    };
    const bool swap = bool(msg.is_bigendian) == io::detail::host_is_little_endian;
    const auto* data = reinterpret_cast<const unsigned char*>(msg.data.data());
    // Row by row: rows may be padded beyond width * point_step.
    auto column = [&](const Field& f, Scalar as, auto* out) {
        for (std::uint64_t r = 0; r < height; ++r)
            io::detail::extract(data + r * row_step + f.offset, std::size_t(point_step), std::size_t(width), as, swap, out + r * width);
    };
    const auto x = find("x"), y = find("y"), z = find("z");
    if (!x || !y || !z) detail::bad_message("fields must include x, y and z");
    const auto nx = find("normal_x"), ny = find("normal_y"), nz = find("normal_z");
    const bool normals = nx && ny && nz;
    PointMatrix points(Eigen::Index(n), 3), nrm;
    column(*x, x->type, points.col(0).data());
    column(*y, y->type, points.col(1).data());
    column(*z, z->type, points.col(2).data());
    if (normals) {
        nrm.resize(Eigen::Index(n), 3);
        column(*nx, nx->type, nrm.col(0).data());
        column(*ny, ny->type, nrm.col(1).data());
        column(*nz, nz->type, nrm.col(2).data());
    }
    io::CloudData out;
    auto colour = find("rgba");
    if (!colour) colour = find("rgb");
    if (colour) {
        out.fields.rgba.resize(std::size_t(n));
        // A 4-byte rgb holds packed bits (PCL's float rgb), not a number.
        column(*colour, io::detail::scalar_size(colour->type) == 4 ? Scalar::U32 : colour->type, out.fields.rgba.data());
    }
    if (const auto f = find("intensity")) column(*f, f->type, (out.fields.intensity.resize(std::size_t(n)), out.fields.intensity.data()));
    if (const auto f = find("label")) column(*f, f->type, (out.fields.label.resize(std::size_t(n)), out.fields.label.data()));
    if (const auto f = find("curvature")) column(*f, f->type, (out.fields.curvature.resize(std::size_t(n)), out.fields.curvature.data()));
    if (height > 1 && n > 0)
        out.cloud = PointCloud::organized(int(width), int(height), points, normals ? &nrm : nullptr);
    else
        out.cloud = normals ? PointCloud(points, nrm) : PointCloud(points);
    io::detail::keep_rows(out.fields, out.cloud);
    return out;
}

/// Only the points of from_point_cloud2.
template <class Msg>
PointCloud to_cloud(const Msg& msg) {
    return from_point_cloud2(msg).cloud;
}

/// Fills a PointCloud2-shaped message: float32 x y z (+ normal_x/y/z), then
/// rgba (uint32), label (uint32), intensity, curvature (float32) for each
/// non-empty channel, little-endian, no padding. An organized cloud keeps its
/// grid with NaN at empty pixels (is_dense false).
template <class Msg>
void to_point_cloud2(const PointCloud& cloud, const io::PointFields& fields, Msg& msg) {
    io::detail::check_fields(fields, cloud, "to_point_cloud2");
    using FieldT = typename std::decay_t<decltype(msg.fields)>::value_type;
    const std::vector<std::int64_t> rows = io::detail::rows_for_writing(cloud);
    const bool normals = cloud.has_normals();
    struct Out {
        const char* name;
        std::uint8_t datatype;
    };
    std::vector<Out> out{{"x", point_field::FLOAT32}, {"y", point_field::FLOAT32}, {"z", point_field::FLOAT32}};
    if (normals) out.insert(out.end(), {{"normal_x", point_field::FLOAT32}, {"normal_y", point_field::FLOAT32}, {"normal_z", point_field::FLOAT32}});
    if (!fields.rgba.empty()) out.push_back({"rgba", point_field::UINT32});
    if (!fields.label.empty()) out.push_back({"label", point_field::UINT32});
    if (!fields.intensity.empty()) out.push_back({"intensity", point_field::FLOAT32});
    if (!fields.curvature.empty()) out.push_back({"curvature", point_field::FLOAT32});
    msg.fields.clear();
    for (std::size_t k = 0; k < out.size(); ++k) {
        FieldT f{};
        f.name = out[k].name;
        f.offset = decltype(f.offset)(4 * k);
        f.datatype = out[k].datatype;
        f.count = 1;
        msg.fields.push_back(f);
    }
    msg.width = decltype(msg.width)(cloud.is_organized() ? cloud.width() : rows.size());
    msg.height = decltype(msg.height)(cloud.is_organized() ? cloud.height() : 1);
    msg.is_bigendian = false;
    msg.point_step = decltype(msg.point_step)(4 * out.size());
    msg.row_step = decltype(msg.row_step)(std::size_t(msg.point_step) * std::size_t(msg.width));
    msg.is_dense = rows.size() == cloud.size();
    msg.data.assign(rows.size() * 4 * out.size(), 0);
    const bool swap = !io::detail::host_is_little_endian;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto* d = reinterpret_cast<unsigned char*>(msg.data.data());
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const std::int64_t i = rows[r];
        std::size_t k = 0;
        auto put_f = [&](float v) { io::detail::store(d + (r * out.size() + k++) * 4, i < 0 ? nan : v, swap); };
        auto put_u = [&](std::uint32_t v) { io::detail::store(d + (r * out.size() + k++) * 4, i < 0 ? 0u : v, swap); };
        const std::size_t p = i < 0 ? 0 : std::size_t(i);
        for (int c = 0; c < 3; ++c) put_f(i < 0 ? nan : cloud.points()(Eigen::Index(p), c));
        if (normals)
            for (int c = 0; c < 3; ++c) put_f(i < 0 ? nan : cloud.normals()(Eigen::Index(p), c));
        if (!fields.rgba.empty()) put_u(i < 0 ? 0u : fields.rgba[p]);
        if (!fields.label.empty()) put_u(i < 0 ? 0u : fields.label[p]);
        if (!fields.intensity.empty()) put_f(i < 0 ? nan : fields.intensity[p]);
        if (!fields.curvature.empty()) put_f(i < 0 ? nan : fields.curvature[p]);
    }
}

}  // namespace shapesac::adapters
