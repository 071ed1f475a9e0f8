// benchmarks/io/real_frame.hpp — the shared real frames (../shared/data/real),
// read once per process: mOSD and PCL PCDs (with their per-point labels),
// TUM depth PNGs, KITTI scans. A row whose file is absent skips with the
// reason in `missing`.
#pragma once

#include "frames.hpp"

#include <shapesac/io/depth_image.hpp>
#include <shapesac/io/kitti.hpp>
#include <shapesac/io/pcd.hpp>
#include <shapesac/io/png.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shapesac::bench {

/// A real frame; empty (and `missing` set) when its file is absent.
struct RealFrame {
    PointCloud cloud;
    std::vector<std::uint32_t> labels;  ///< mOSD: per point of `cloud`
    std::string missing;
};

inline const RealFrame& real_frame(const std::string& relative) {
    namespace io = shapesac::io;
    static std::map<std::string, RealFrame> cache;
    auto it = cache.find(relative);
    if (it != cache.end()) return it->second;
    RealFrame f;
    const auto path = real_file(relative);
    if (!path) {
        f.missing = "real data file " + relative + " not found under " + real_data_dir().string();
    } else if (path->extension() == ".png") {
        // TUM: 16-bit depth, metres = value / 5000, intrinsics about (525, 525, 319.5, 239.5).
        f.cloud = io::depth_to_cloud(io::read_png16(*path), io::PinholeIntrinsics{525.0, 525.0, 319.5, 239.5}, 1.0 / 5000.0);
    } else if (path->extension() == ".bin") {
        f.cloud = io::read_kitti_bin(*path).cloud;
    } else {
        auto data = io::read_pcd(*path);
        f.cloud = std::move(data.cloud);
        f.labels = std::move(data.fields.label);
    }
    return cache.emplace(relative, std::move(f)).first->second;
}

}  // namespace shapesac::bench
