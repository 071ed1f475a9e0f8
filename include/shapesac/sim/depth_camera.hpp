// shapesac/sim/depth_camera.hpp — a pinhole depth camera (Kinect v1, SR-3000).
//
// Camera frame as in the papers: x right, y down, z forward; pixel (u, v) with
// u = column, v = row sees the ray ((u - cx) / fx, (v - cy) / fy, 1), so the
// ray parameter of a hit is the depth z itself (PCL's convention, paper 000 Eq. 2).
//
// Noise model (applied along the ray, in this order):
//  1. Gaussian depth noise sigma(z) = c0 + c1 z + c2 z^2. Kinect v1 default:
//     sigma(z) = 1.425e-3 z^2 m (random error grows with the square of depth,
//     Khoshelham & Elberink 2012, "Accuracy and resolution of Kinect depth data
//     for indoor mapping applications", Sensors 12(2); about 4 cm at 5 m).
//  2. Disparity quantisation: the Kinect measures disparity in 1/8 pixel steps,
//     so depth comes in steps dz = q z^2 (q = 1 / (8 f b) with f = 580 px,
//     b = 0.075 m: q = 2.874e-3 1/m; Khoshelham & Elberink 2012, Sec. 2.3).
//     Implemented as rounding 1/z to multiples of q.
//  3. Range limits on the measured depth, random dropouts with a fixed
//     probability, dropouts at grazing incidence (the speckle is not seen).
//  4. Millimetre depth: the 16-bit depth image holds round(z * 1000); with
//     millimetre_depth the cloud is back-projected from that image, so the PNG
//     and the PCD of a frame agree exactly.
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/sim/fast_normal.hpp>
#include <shapesac/sim/scene.hpp>

#include <cstdint>
#include <vector>

namespace shapesac::sim {

/// sigma(z) = constant + linear z + quadratic z^2 (metres).
struct DepthNoise {
    double constant = 0.0;
    double linear = 0.0;
    double quadratic = 0.0;
    double sigma(double z) const noexcept { return constant + z * (linear + z * quadratic); }
    bool enabled() const noexcept { return constant != 0.0 || linear != 0.0 || quadratic != 0.0; }
};

struct DepthCameraModel {
    int width = 640;
    int height = 480;
    double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
    double min_depth = 0.5;  // metres, on the measured z
    double max_depth = 4.5;
    DepthNoise noise{0.0, 0.0, 1.425e-3};  // Khoshelham & Elberink 2012
    double disparity_step = 2.874e-3;      // q in dz = q z^2 (1/m); 0 = no quantisation
    double dropout_probability = 0.005;
    double max_incidence_deg = 85.0;  // >= 90 disables the grazing-angle dropout
    bool millimetre_depth = true;

    /// Kinect v1 (the sensor of papers 000 and 003): 640 x 480, f = 525 px.
    static DepthCameraModel kinect_v1() { return DepthCameraModel{}; }

    /// The Kinect v1 in its 320 x 240 depth mode (f = 262.5 px), the same
    /// noise and disparity steps per pixel.
    static DepthCameraModel kinect_v1_qvga() {
        DepthCameraModel m;
        m.width = 320;
        m.height = 240;
        m.fx = m.fy = 262.5;
        m.cx = 159.5;
        m.cy = 119.5;
        return m;
    }

    /// MESA SR-3000 time-of-flight camera (paper 001): 176 x 144 (QCIF) pixels
    /// of 40 um behind an 8 mm lens (f = 200 px, 47.5 x 39.6 deg field of
    /// view), range up to 7.5 m (paper 001, Sec. 2). Noise: our assumption of
    /// sigma = 5 mm + 0.3 % of depth (the datasheet's order of magnitude, not a
    /// measured fit); no disparity quantisation (ToF measures phase).
    static DepthCameraModel sr3000() {
        DepthCameraModel m;
        m.width = 176;
        m.height = 144;
        m.fx = m.fy = 200.0;
        m.cx = 87.5;
        m.cy = 71.5;
        m.min_depth = 0.3;
        m.max_depth = 7.5;
        m.noise = DepthNoise{0.005, 0.003, 0.0};
        m.disparity_step = 0.0;
        m.dropout_probability = 0.01;
        m.max_incidence_deg = 80.0;
        return m;
    }

    /// The same geometry without noise, quantisation or dropouts: every point is exact.
    DepthCameraModel ideal() const {
        DepthCameraModel m = *this;
        m.noise = DepthNoise{};
        m.disparity_step = 0.0;
        m.dropout_probability = 0.0;
        m.max_incidence_deg = 90.0;
        m.millimetre_depth = false;
        return m;
    }

    void validate() const {
        shapesac::detail::require(width > 0 && width <= 16384, "camera width", "in [1, 16384]", width);
        shapesac::detail::require(height > 0 && height <= 16384, "camera height", "in [1, 16384]", height);
        shapesac::detail::require(fx > 0 && std::isfinite(fx), "camera fx", "finite and > 0", fx);
        shapesac::detail::require(fy > 0 && std::isfinite(fy), "camera fy", "finite and > 0", fy);
        shapesac::detail::require(std::isfinite(cx), "camera cx", "finite", cx);
        shapesac::detail::require(std::isfinite(cy), "camera cy", "finite", cy);
        shapesac::detail::require(min_depth >= 0 && std::isfinite(min_depth), "camera min_depth", "finite and >= 0", min_depth);
        shapesac::detail::require(max_depth > min_depth && std::isfinite(max_depth), "camera max_depth", "finite and > min_depth", max_depth);
        shapesac::detail::require(noise.constant >= 0 && noise.linear >= 0 && noise.quadratic >= 0, "camera noise coefficients",
                        "all >= 0", noise.constant);
        shapesac::detail::require(disparity_step >= 0 && std::isfinite(disparity_step), "camera disparity_step", "finite and >= 0",
                        disparity_step);
        shapesac::detail::require(dropout_probability >= 0 && dropout_probability <= 1, "camera dropout_probability", "in [0, 1]",
                        dropout_probability);
        shapesac::detail::require(max_incidence_deg > 0, "camera max_incidence_deg", "> 0", max_incidence_deg);
    }

    /// Pixel ray with z = 1 (so a hit's ray parameter is its depth).
    Eigen::Vector3d ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
};

/// One rendered camera frame. Buffers are reused by render() when a frame is rendered into again.
struct CameraFrame {
    int width = 0;
    int height = 0;
    PointCloud cloud;                       // organized, NaN pixels dropped (see PointCloud)
    std::vector<std::int32_t> pixel_labels; // width * height, row-major, kNoLabel where no point
    std::vector<std::int32_t> point_labels; // aligned with cloud points
    std::vector<std::uint16_t> depth_mm;    // width * height, 0 = no data
    std::vector<double> true_depth;         // noise-free depth of the first hit (+inf = miss), for tests and evaluation
    PointMatrix pixels;                     // the width * height rows the cloud was built from
};

namespace detail {

template <class Intersect>
inline void raster_primitive(const DepthCameraModel& m, const PreparedPrimitive& pp, int u0, int u1, int v0, int v1,
                             const std::vector<double>& ray_x, std::vector<double>& t_buf, std::vector<std::int32_t>& id_buf,
                             Intersect&& intersect) {
    const Eigen::Matrix3d& R = pp.local_from_sensor;
    const Eigen::Vector3d col_x = R.col(0);
    for (int v = v0; v <= v1; ++v) {
        const Eigen::Vector3d base = R.col(2) + R.col(1) * ((v - m.cy) / m.fy);
        const std::size_t row = std::size_t(v) * std::size_t(m.width);
        for (int u = u0; u <= u1; ++u) {
            const Eigen::Vector3d d = base + col_x * ray_x[std::size_t(u)];
            const double t = intersect(pp.origin_local, d);
            if (t < t_buf[row + std::size_t(u)]) {
                t_buf[row + std::size_t(u)] = t;
                id_buf[row + std::size_t(u)] = pp.primitive->id;
            }
        }
    }
}

/// Planes are the bulk of a frame (floor, walls): the hit is t = -o.z / d.z
/// with d.z affine in u; bounded planes add the rectangle test.
inline void raster_plane(const DepthCameraModel& m, const PreparedPrimitive& pp, int u0, int u1, int v0, int v1,
                         const std::vector<double>& ray_x, std::vector<double>& t_buf, std::vector<std::int32_t>& id_buf) {
    const Eigen::Matrix3d& R = pp.local_from_sensor;
    const Eigen::Vector3d& o = pp.origin_local;
    const Eigen::Vector3d& h = pp.primitive->half_extents;
    const bool bounded = pp.primitive->bounded();
    const std::int32_t id = pp.primitive->id;
    for (int v = v0; v <= v1; ++v) {
        const Eigen::Vector3d base = R.col(2) + R.col(1) * ((v - m.cy) / m.fy);
        const std::size_t row = std::size_t(v) * std::size_t(m.width);
        for (int u = u0; u <= u1; ++u) {
            const double x = ray_x[std::size_t(u)];
            const double dz = base.z() + R(2, 0) * x;
            if (dz == 0.0) continue;
            const double t = -o.z() / dz;
            if (!(t > 0.0) || !(t < t_buf[row + std::size_t(u)])) continue;
            if (bounded && (std::abs(o.x() + t * (base.x() + R(0, 0) * x)) > h.x() ||
                            std::abs(o.y() + t * (base.y() + R(1, 0) * x)) > h.y()))
                continue;
            t_buf[row + std::size_t(u)] = t;
            id_buf[row + std::size_t(u)] = id;
        }
    }
}

/// Pixel rectangle that can contain the primitive (false: it is entirely behind the camera).
inline bool pixel_bounds(const DepthCameraModel& m, const PreparedPrimitive& pp, int& u0, int& u1, int& v0, int& v1) {
    u0 = 0;
    v0 = 0;
    u1 = m.width - 1;
    v1 = m.height - 1;
    Eigen::Vector3d c[8];
    if (!bounding_corners(pp, c)) return true;
    bool all_front = true, all_behind = true;
    for (const auto& p : c) {
        all_front = all_front && p.z() > 1e-9;
        all_behind = all_behind && p.z() <= 0.0;
    }
    if (all_behind) return false;
    if (!all_front) return true;
    // Perspective projection keeps convex sets convex: the box projects inside
    // the hull of its projected corners.
    double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
    for (const auto& p : c) {
        const double u = m.fx * p.x() / p.z() + m.cx, v = m.fy * p.y() / p.z() + m.cy;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
    }
    u0 = int(std::max(0.0, std::floor(umin) - 1));
    v0 = int(std::max(0.0, std::floor(vmin) - 1));
    u1 = int(std::min(double(m.width - 1), std::ceil(umax) + 1));
    v1 = int(std::min(double(m.height - 1), std::ceil(vmax) + 1));
    return u0 <= u1 && v0 <= v1;
}

}  // namespace detail

namespace detail {

/// Rasterises a box. Seen from outside, a ray enters a box through one of the
/// (at most three) faces turned towards the origin: test only those, with the
/// bounds checked multiplied through by d_a (one division, on a hit).
inline void raster_box(const DepthCameraModel& m, const PreparedPrimitive& pp, int u0, int u1, int v0, int v1, const std::vector<double>& ray_x,
                       std::vector<double>& t_buf, std::vector<std::int32_t>& labels) {
    const Eigen::Vector3d h = pp.primitive->half_extents;
    const Eigen::Vector3d& o = pp.origin_local;
    int front[3], nf = 0;
    for (int a = 0; a < 3; ++a)
        if (std::abs(o[a]) > h[a]) front[nf++] = a;
    if (nf == 0) {  // the camera is inside the box
        raster_primitive(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels,
                         [&](const Eigen::Vector3d& oo, const Eigen::Vector3d& d) { return intersect_box(h, oo, d, 0.0); });
        return;
    }
    raster_primitive(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels, [&](const Eigen::Vector3d& oo, const Eigen::Vector3d& d) {
        for (int f = 0; f < nf; ++f) {
            const int a = front[f], b = (a + 1) % 3, c = (a + 2) % 3;
            const double side = oo[a] > 0 ? h[a] : -h[a];
            if (!(d[a] * oo[a] < 0.0)) continue;  // moving away from this face
            const double gap = side - oo[a], ad = std::abs(d[a]);
            if (std::abs(oo[b] * d[a] + gap * d[b]) <= h[b] * ad && std::abs(oo[c] * d[a] + gap * d[c]) <= h[c] * ad) return gap / d[a];
        }
        return kInf;
    });
}

/// The nearest surface of every primitive along every pixel's ray: t_buf
/// (depth along z), `labels` (the primitive's index).
inline void raster_scene(const DepthCameraModel& m, const std::vector<PreparedPrimitive>& prepared, const std::vector<double>& ray_x,
                         std::vector<double>& t_buf, std::vector<std::int32_t>& labels) {
    for (const auto& pp : prepared) {
        int u0, u1, v0, v1;
        if (!pixel_bounds(m, pp, u0, u1, v0, v1)) continue;
        const Eigen::Vector3d h = pp.primitive->half_extents;
        switch (pp.primitive->shape) {
            case Shape::Plane: raster_plane(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels); break;
            case Shape::Box: raster_box(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels); break;
            case Shape::Cylinder: {
                const bool capped = pp.primitive->capped;
                raster_primitive(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels, [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
                    return intersect_cylinder(h, capped, o, d, 0.0);
                });
                break;
            }
            case Shape::Sphere:
                raster_primitive(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels,
                                 [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) { return intersect_sphere(h, o, d, 0.0); });
                break;
            case Shape::Cone: {
                const double near = pp.primitive->cone_near;
                const bool capped = pp.primitive->capped;
                raster_primitive(m, pp, u0, u1, v0, v1, ray_x, t_buf, labels, [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
                    return intersect_cone(h, near, capped, o, d, 0.0);
                });
                break;
            }
        }
    }
}

/// What the sensor effects need, computed once per frame.
struct SensorEffects {
    double cos_max_incidence;
    double cos2_max_incidence;
    std::uint32_t dropout_threshold;
    bool drop_all;
    double inv_step;
    std::vector<double> quantised;               ///< the quantised depths 1 / (k q)
    std::vector<Eigen::Vector3d> plane_normals;  ///< sensor frame, planes only
};

inline SensorEffects sensor_effects(const DepthCameraModel& m, const std::vector<PreparedPrimitive>& prepared) {
    SensorEffects e;
    e.cos_max_incidence = m.max_incidence_deg >= 90.0 ? -1.0 : std::cos(m.max_incidence_deg * kPi / 180.0);
    e.cos2_max_incidence = e.cos_max_incidence * e.cos_max_incidence;
    // Dropout when a 32-bit draw falls below p * 2^32 (one draw, no division).
    e.dropout_threshold = m.dropout_probability >= 1.0 ? 0xffffffffu : std::uint32_t(m.dropout_probability * 4294967296.0);
    e.drop_all = m.dropout_probability >= 1.0;
    // Table of the quantised depths 1 / (k q) for k up to 1 / (min_depth q) + 2 (larger k: computed).
    e.inv_step = m.disparity_step > 0.0 ? 1.0 / m.disparity_step : 0.0;
    if (m.disparity_step > 0.0) {
        const double k_max = std::min(65536.0, e.inv_step / std::max(m.min_depth, 1e-6) + 2.0);
        e.quantised.resize(std::size_t(k_max));
        e.quantised[0] = kInf;  // k = 0: beyond any range
        for (std::size_t k = 1; k < e.quantised.size(); ++k) e.quantised[k] = 1.0 / (double(k) * m.disparity_step);
    }
    e.plane_normals.resize(prepared.size());
    for (std::size_t k = 0; k < prepared.size(); ++k) e.plane_normals[k] = prepared[k].local_from_sensor.row(2).transpose();
    return e;
}

/// Sensor effects, pixel by pixel, in a fixed order (determinism): incidence
/// cut-off, dropout, depth noise, disparity quantisation, range and
/// millimetre depth; out.pixels and out.depth_mm from out.true_depth.
inline void apply_sensor_effects(const DepthCameraModel& m, const std::vector<PreparedPrimitive>& prepared, const SensorEffects& e,
                                 const std::vector<double>& ray_x, Random& rng, CameraFrame& out) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<double>& t_buf = out.true_depth;
    const double cos_max_incidence = e.cos_max_incidence, cos2_max_incidence = e.cos2_max_incidence;
    const std::uint32_t dropout_threshold = e.dropout_threshold;
    const bool drop_all = e.drop_all;
    const double inv_step = e.inv_step;
    const std::vector<double>& quantised = e.quantised;
    const std::vector<Eigen::Vector3d>& plane_normals = e.plane_normals;
    for (int v = 0; v < m.height; ++v) {
        const double ray_y = (v - m.cy) / m.fy;
        for (int u = 0; u < m.width; ++u) {
            const std::size_t i = std::size_t(v) * std::size_t(m.width) + std::size_t(u);
            double z = t_buf[i];
            bool valid = std::isfinite(z);
            if (valid && cos_max_incidence > 0.0) {
                // Grazing rays lose the projected pattern: compare cos^2 (no sqrt).
                const std::size_t k = std::size_t(out.pixel_labels[i]);
                const auto& pp = prepared[k];
                const Eigen::Vector3d d(ray_x[std::size_t(u)], ray_y, 1.0);
                double nd;
                if (pp.primitive->shape == Shape::Plane) {
                    nd = plane_normals[k].dot(d);
                } else {
                    const Eigen::Vector3d dl = pp.local_from_sensor * d;
                    nd = pp.primitive->local_normal(pp.origin_local + dl * z).dot(dl);
                }
                valid = nd * nd >= cos2_max_incidence * d.squaredNorm();
            }
            if (valid && m.dropout_probability > 0.0) valid = !drop_all && rng.next_u32() >= dropout_threshold;
            if (valid && m.noise.enabled()) z += m.noise.sigma(z) * fast_normal(rng);
            if (valid && m.disparity_step > 0.0 && z > 0.0) {
                // Positive values: truncating x + 0.5 rounds (and avoids libm's round).
                const double kd = inv_step / z + 0.5;
                if (kd < double(quantised.size())) {
                    z = quantised[std::size_t(kd)];
                } else {
                    const double k = double(std::int64_t(kd));
                    z = 1.0 / (k * m.disparity_step);
                }
            }
            valid = valid && z >= m.min_depth && z <= m.max_depth;
            if (valid && z * 1000.0 < 65535.5) out.depth_mm[i] = static_cast<std::uint16_t>(z * 1000.0 + 0.5);
            if (valid && m.millimetre_depth) {
                valid = out.depth_mm[i] != 0;
                z = out.depth_mm[i] * 1e-3;
            }
            if (!valid) {
                out.pixels.row(Eigen::Index(i)).setConstant(nan);
                out.pixel_labels[i] = kNoLabel;
                out.depth_mm[i] = 0;
                continue;
            }
            out.pixels(Eigen::Index(i), 0) = float(ray_x[std::size_t(u)] * z);
            out.pixels(Eigen::Index(i), 1) = float(ray_y * z);
            out.pixels(Eigen::Index(i), 2) = float(z);
        }
    }
}

}  // namespace detail

/// Renders `scene` seen from `world_from_camera` into `out` (buffers reused).
/// `rng` drives noise and dropouts; the ideal model draws nothing from it.
inline void render(const DepthCameraModel& m, const Scene& scene, const Eigen::Isometry3d& world_from_camera, Random& rng,
                   CameraFrame& out) {
    m.validate();
    const std::size_t n = std::size_t(m.width) * std::size_t(m.height);
    out.width = m.width;
    out.height = m.height;
    out.true_depth.assign(n, detail::kInf);
    out.pixel_labels.assign(n, kNoLabel);
    std::vector<double> ray_x(std::size_t(m.width));
    for (int u = 0; u < m.width; ++u) ray_x[std::size_t(u)] = (u - m.cx) / m.fx;
    const auto prepared = detail::prepare(scene, world_from_camera);
    detail::raster_scene(m, prepared, ray_x, out.true_depth, out.pixel_labels);

    out.pixels.resize(Eigen::Index(n), 3);
    out.depth_mm.assign(n, 0);
    detail::apply_sensor_effects(m, prepared, detail::sensor_effects(m, prepared), ray_x, rng, out);
    out.cloud = PointCloud::organized(m.width, m.height, out.pixels);
    out.point_labels.resize(out.cloud.size());
    for (Index k = 0; k < out.cloud.size(); ++k) out.point_labels[k] = out.pixel_labels[std::size_t(out.cloud.source_index(k))];
}

inline CameraFrame render(const DepthCameraModel& m, const Scene& scene, const Eigen::Isometry3d& world_from_camera, Random& rng) {
    CameraFrame f;
    render(m, scene, world_from_camera, rng, f);
    return f;
}

}  // namespace shapesac::sim
