// A tiny exact renderer for the region tests: a pinhole camera (176 x 144,
// f = 250 px) tilted down over a floor with yawed boxes on it, rendered by
// exact ray-plane and ray-box intersection. Points are in the camera frame
// (x right, y down, z forward; depth = ray parameter). Labels: 0 floor,
// 1 + 5 b + f for box b's face f (0: -x, 1: +x, 2: -y, 3: +y, 4: top), -1 none.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/types.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace region_test {

struct Box {
    double cx, cy;     // centre on the floor, world metres (z up, y away from the camera)
    double yaw;        // radians about world z
    double sx, sy, h;  // full sizes
};

struct Camera {
    int width = 176, height = 144;
    double f = 250.0;
    double height_m = 0.8;   // above the floor
    double tilt_deg = 40.0;  // down from horizontal
    double max_range = 6.0;
};

struct Frame {
    shapesac::PointMatrix pixels;  // width * height rows, NaN where nothing was hit
    std::vector<int> label;        // per pixel
    int width = 0, height = 0;
    shapesac::PointCloud cloud() const { return shapesac::PointCloud::organized(width, height, pixels); }
};

inline Frame render(const std::vector<Box>& boxes, const Camera& cam = {}) {
    const double a = cam.tilt_deg * 3.14159265358979323846 / 180.0;
    const Eigen::Vector3d xc(1, 0, 0), zc(0, std::cos(a), -std::sin(a)), yc = zc.cross(xc);
    const Eigen::Vector3d origin(0, 0, cam.height_m);
    Frame fr;
    fr.width = cam.width;
    fr.height = cam.height;
    fr.pixels.setConstant(Eigen::Index(cam.width) * cam.height, 3, std::numeric_limits<float>::quiet_NaN());
    fr.label.assign(std::size_t(cam.width) * std::size_t(cam.height), -1);
    const double cx = 0.5 * (cam.width - 1), cy = 0.5 * (cam.height - 1);
    for (int v = 0; v < cam.height; ++v)
        for (int u = 0; u < cam.width; ++u) {
            const double dx = (u - cx) / cam.f, dy = (v - cy) / cam.f;
            const Eigen::Vector3d d = xc * dx + yc * dy + zc;  // world direction; camera depth = t
            double best = std::numeric_limits<double>::infinity();
            int label = -1;
            if (d.z() < 0) {
                best = -origin.z() / d.z();
                label = 0;
            }
            for (std::size_t b = 0; b < boxes.size(); ++b) {
                const Box& bx = boxes[b];
                const double c = std::cos(bx.yaw), s = std::sin(bx.yaw);
                // Ray in the box frame (centred on the floor footprint).
                const Eigen::Vector3d o0 = origin - Eigen::Vector3d(bx.cx, bx.cy, 0);
                const Eigen::Vector3d o(c * o0.x() + s * o0.y(), -s * o0.x() + c * o0.y(), o0.z());
                const Eigen::Vector3d dd(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
                const double lo[3] = {-bx.sx / 2, -bx.sy / 2, 0.0}, hi[3] = {bx.sx / 2, bx.sy / 2, bx.h};
                double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
                int face = -1;
                bool miss = false;
                for (int k = 0; k < 3 && !miss; ++k) {
                    if (std::abs(dd[k]) < 1e-15) {
                        miss = o[k] < lo[k] || o[k] > hi[k];
                        continue;
                    }
                    double ta = (lo[k] - o[k]) / dd[k], tb = (hi[k] - o[k]) / dd[k];
                    int fa = 2 * k, fb = 2 * k + 1;  // entering through lo (-axis) or hi (+axis)
                    if (ta > tb) {
                        std::swap(ta, tb);
                        std::swap(fa, fb);
                    }
                    if (ta > t0) {
                        t0 = ta;
                        face = fa;
                    }
                    t1 = std::min(t1, tb);
                }
                if (miss || t0 > t1 || t0 <= 0 || face == 4 /* bottom */) continue;
                if (t0 < best) {
                    best = t0;
                    label = 1 + 5 * int(b) + (face == 5 ? 4 : face);
                }
            }
            if (label < 0 || best > cam.max_range) continue;
            const std::size_t pix = std::size_t(v) * std::size_t(cam.width) + std::size_t(u);
            fr.pixels.row(Eigen::Index(pix)) << float(dx * best), float(dy * best), float(best);
            fr.label[pix] = label;
        }
    return fr;
}

/// One yawed box on the floor, about 1.1 m in front of the camera.
inline std::vector<Box> one_box() { return {Box{0.05, 1.0, 0.5, 0.30, 0.22, 0.16}}; }
/// Two boxes well apart.
inline std::vector<Box> two_boxes() {
    return {Box{-0.22, 1.0, 0.4, 0.18, 0.16, 0.14}, Box{0.25, 1.15, -0.3, 0.20, 0.15, 0.18}};
}

}  // namespace region_test
