// A tiny ray caster for the spatial tests and benchmarks: a pinhole VGA
// camera (fx = fy = 525, cx = 319.5, cy = 239.5; x right, y down, z forward)
// looking at axis-aligned boxes, spheres, vertical cylinders and planes. Each
// pixel records the hit point, the primitive's label and the true normal.
// Deliberately independent of shapesac/sim so that the spatial tests only
// test shapesac/spatial.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace shapesac::test {

struct SynthPrimitive {
    enum Kind { box, sphere, cylinder_y, plane } kind;
    Eigen::Vector3f a;  // box: min corner; sphere/cylinder: centre; plane: normal
    Eigen::Vector3f b;  // box: max corner; cylinder: (radius, y_min, y_max); sphere: (radius, -, -); plane: (offset, -, -)
    int label;
};

struct SynthFrame {
    static constexpr int width = 640, height = 480;
    static constexpr float fx = 525.f, fy = 525.f, cx = 319.5f, cy = 239.5f;
    PointMatrix pixels;    // width*height rows, NaN where nothing was hit
    PointMatrix normals;   // true normals, facing the camera
    std::vector<int> label;  // per pixel, 0 = nothing
    PointCloud cloud() const { return PointCloud::organized(width, height, pixels); }
};

inline bool synth_hit(const SynthPrimitive& s, const Eigen::Vector3f& d, float& t, Eigen::Vector3f& n) {
    const float inf = std::numeric_limits<float>::infinity();
    switch (s.kind) {
        case SynthPrimitive::box: {
            float t0 = 0.f, t1 = inf;
            int axis = -1;
            for (int k = 0; k < 3; ++k) {
                if (std::abs(d[k]) < 1e-12f) {
                    if (0.f < s.a[k] || 0.f > s.b[k]) return false;
                    continue;
                }
                float ta = s.a[k] / d[k], tb = s.b[k] / d[k];
                if (ta > tb) std::swap(ta, tb);
                if (ta > t0) {
                    t0 = ta;
                    axis = k;
                }
                t1 = std::min(t1, tb);
            }
            if (t0 > t1 || axis < 0) return false;
            t = t0;
            n = Eigen::Vector3f::Zero();
            n[axis] = d[axis] > 0 ? -1.f : 1.f;
            return true;
        }
        case SynthPrimitive::sphere: {
            const float r = s.b.x();
            const float bq = d.dot(s.a), cq = s.a.squaredNorm() - r * r, aq = d.squaredNorm();
            const float disc = bq * bq - aq * cq;
            if (disc < 0) return false;
            t = (bq - std::sqrt(disc)) / aq;
            if (t <= 0) return false;
            n = (t * d - s.a).normalized();
            return true;
        }
        case SynthPrimitive::cylinder_y: {
            const float r = s.b.x();
            const float aq = d.x() * d.x() + d.z() * d.z();
            const float bq = d.x() * s.a.x() + d.z() * s.a.z();
            const float cq = s.a.x() * s.a.x() + s.a.z() * s.a.z() - r * r;
            const float disc = bq * bq - aq * cq;
            if (aq <= 0 || disc < 0) return false;
            t = (bq - std::sqrt(disc)) / aq;
            const float y = t * d.y();
            if (t <= 0 || y < s.b.y() || y > s.b.z()) return false;
            const Eigen::Vector3f p = t * d;
            n = Eigen::Vector3f(p.x() - s.a.x(), 0.f, p.z() - s.a.z()).normalized();
            return true;
        }
        case SynthPrimitive::plane: {
            const float den = s.a.dot(d);
            if (std::abs(den) < 1e-9f) return false;
            t = -s.b.x() / den;
            if (t <= 0) return false;
            n = den < 0 ? s.a : Eigen::Vector3f(-s.a);
            return true;
        }
    }
    return false;
}

/// Renders the primitives; depth noise (along the ray) of `sigma` metres.
inline SynthFrame render_frame(const std::vector<SynthPrimitive>& scene, float max_depth = 8.f, double sigma = 0.0,
                               std::uint64_t seed = 1) {
    SynthFrame f;
    const int n = SynthFrame::width * SynthFrame::height;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    f.pixels.setConstant(n, 3, nan);
    f.normals.setConstant(n, 3, nan);
    f.label.assign(std::size_t(n), 0);
    Random rng(seed);
    for (int v = 0; v < SynthFrame::height; ++v)
        for (int u = 0; u < SynthFrame::width; ++u) {
            const Eigen::Vector3f d((float(u) - SynthFrame::cx) / SynthFrame::fx, (float(v) - SynthFrame::cy) / SynthFrame::fy, 1.f);
            float best = std::numeric_limits<float>::infinity();
            Eigen::Vector3f bn;
            int lab = 0;
            for (const auto& s : scene) {
                float t;
                Eigen::Vector3f nn;
                if (synth_hit(s, d, t, nn) && t < best) {
                    best = t;
                    bn = nn;
                    lab = s.label;
                }
            }
            if (lab == 0 || best > max_depth) continue;
            if (sigma > 0) best *= float(1.0 + sigma * rng.normal() / best);
            const int i = v * SynthFrame::width + u;
            f.pixels.row(i) = (best * d).transpose();
            f.normals.row(i) = bn.transpose();
            f.label[std::size_t(i)] = lab;
        }
    return f;
}

enum SynthLabel { kFloor = 1, kWall = 2, kTable = 3, kFirstObject = 4 };

/// The table-top scene: floor, wall, a table and four objects on it (two
/// boxes, a ball, a can) at least 7 cm apart. About 298k valid pixels.
inline std::vector<SynthPrimitive> table_scene() {
    using V = Eigen::Vector3f;
    return {
        {SynthPrimitive::box, V(-10.f, 1.0f, 0.f), V(10.f, 2.f, 10.f), kFloor},
        {SynthPrimitive::box, V(-10.f, -1.5f, 3.5f), V(10.f, 1.0f, 4.f), kWall},
        {SynthPrimitive::box, V(-0.7f, 0.3f, 1.3f), V(0.7f, 1.0f, 2.3f), kTable},
        {SynthPrimitive::box, V(-0.5f, 0.1f, 1.5f), V(-0.3f, 0.3f, 1.7f), kFirstObject + 0},
        {SynthPrimitive::box, V(0.0f, 0.05f, 1.6f), V(0.15f, 0.3f, 1.8f), kFirstObject + 1},
        {SynthPrimitive::sphere, V(-0.15f, 0.22f, 1.45f), V(0.08f, 0.f, 0.f), kFirstObject + 2},
        {SynthPrimitive::cylinder_y, V(0.4f, 0.f, 1.7f), V(0.05f, 0.12f, 0.3f), kFirstObject + 3},
    };
}

}  // namespace shapesac::test
