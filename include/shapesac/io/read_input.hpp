// shapesac/io/read_input.hpp — one input file to a cloud, whatever its format:
// PCD, PLY, KITTI Velodyne .bin, or a 16-bit PNG/PGM depth image
// back-projected by paper 000, Eq. 2. The tools and example pipelines all
// take their inputs through here, so a format is added in one place.
// Links liblzf and libpng; use CMake target shapesac::io.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/io/cloud_data.hpp>
#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/pgm.hpp>
#include <shapesac/io/ply.hpp>
#include <shapesac/io/png.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

namespace shapesac::io {

enum class InputFormat { Pcd, Ply, KittiBin, DepthPng, DepthPgm };

/// The file's extension in lower case, with its dot (".pcd"); empty when none.
inline std::string lower_extension(const std::filesystem::path& path) {
    std::string e = path.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

/// The format from the extension; throws InvalidArgument naming the choices.
inline InputFormat input_format_of(const std::filesystem::path& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".pcd") return InputFormat::Pcd;
    if (ext == ".ply") return InputFormat::Ply;
    if (ext == ".bin") return InputFormat::KittiBin;
    if (ext == ".png") return InputFormat::DepthPng;
    if (ext == ".pgm") return InputFormat::DepthPgm;
    shapesac::detail::throw_invalid(path.string() + ": unknown input format '" + ext +
                                    "' (expected .pcd, .ply, .bin (KITTI), or a 16-bit depth image .png / .pgm)");
}

/// A loaded input: the cloud in the file's frame (metres) with its channels,
/// and, for depth images, the image and the camera that back-projected it
/// (so that a result can be drawn over the image).
struct InputFrame {
    std::filesystem::path path;
    InputFormat format = InputFormat::Pcd;
    CloudData data;
    std::optional<DepthImage> depth;
    PinholeIntrinsics intrinsics;
    double depth_scale = depth_scale_millimetres;

    const PointCloud& cloud() const noexcept { return data.cloud; }
    bool is_depth_image() const noexcept { return depth.has_value(); }
};

/// Reads `path`; depth images are back-projected with `intrinsics` and
/// `depth_scale` metres per unit (Kinect defaults). Throws InvalidArgument /
/// ParseError naming the file and the defect.
inline InputFrame read_input(const std::filesystem::path& path, const PinholeIntrinsics& intrinsics = {},
                             double depth_scale = depth_scale_millimetres) {
    const InputFormat format = input_format_of(path);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) shapesac::detail::throw_invalid(path.string() + ": no such file");
    InputFrame in;
    in.path = path;
    in.format = format;
    in.intrinsics = intrinsics;
    in.depth_scale = depth_scale;
    switch (format) {
        case InputFormat::Pcd: in.data = read_pcd(path); break;
        case InputFormat::Ply: in.data = read_ply(path); break;
        case InputFormat::KittiBin: in.data = read_kitti_bin(path); break;
        case InputFormat::DepthPng: in.depth = read_png16(path); break;
        case InputFormat::DepthPgm: in.depth = read_pgm16(path); break;
    }
    if (in.depth) in.data.cloud = depth_to_cloud(*in.depth, intrinsics, depth_scale);
    return in;
}

}  // namespace shapesac::io
