// shapesac/sim/lidar.hpp — a spinning multi-beam LiDAR inside a rolling sphere.
//
// Modelled on paper 002's Hesai Pandar XT32 (Sec. III): 32 channels 1 deg
// apart over a 31 deg vertical field of view (+15 .. -16 deg), 360 deg at
// 0.36 deg (1000 columns), 20 Hz, 0.05 .. 120 m, 0.5 cm range precision (our
// Gaussian sigma). LiDAR frame: x forward, y left, z up; column c looks at
// azimuth c * 360 / columns (counter-clockwise from x), row r is channel r from
// the highest elevation down, so the organized cloud reads like an image.
//
// The sensor sits in a transparent perspex shell of radius 0.145 m (paper 002
// Table I, r_s). Paper 002 Fig. 2 shows spurious returns near the origin: the
// shell itself (a fraction of beams reflect off it; label kShellLabel) and the
// operator's hands (scene primitives of class `hand`, placed by the scene
// builder), all within r_fil = 0.35 m. A frame is rendered instantaneously
// (no motion distortion: paper 002 corrects it before the ground estimation).
#pragma once

#include <shapesac/core/point_cloud.hpp>
#include <shapesac/core/random.hpp>
#include <shapesac/sim/fast_normal.hpp>
#include <shapesac/sim/scene.hpp>

#include <cstdint>
#include <vector>

namespace shapesac::sim {

struct LidarModel {
    int columns = 1000;
    std::vector<double> elevations_deg;  // one per channel, row order (top first)
    double min_range = 0.05;
    double max_range = 120.0;
    double range_sigma = 0.005;
    double dropout_probability = 0.0;
    // The rolling sphere (paper 002): shell radius and where the sensor sits in it (sensor frame).
    bool shell = true;
    double shell_radius = 0.145;
    Eigen::Vector3d sphere_centre = Eigen::Vector3d::Zero();
    double shell_return_probability = 0.02;
    double shell_sigma = 0.003;

    /// Hesai Pandar XT32 as used in paper 002.
    static LidarModel hesai_xt32() {
        LidarModel m;
        for (int k = 0; k < 32; ++k) m.elevations_deg.push_back(15.0 - k);
        return m;
    }

    LidarModel ideal() const {
        LidarModel m = *this;
        m.range_sigma = 0.0;
        m.dropout_probability = 0.0;
        m.shell = false;
        return m;
    }

    int channels() const noexcept { return int(elevations_deg.size()); }

    void validate() const {
        shapesac::detail::require(columns > 0 && columns <= 100000, "lidar columns", "in [1, 100000]", columns);
        shapesac::detail::require(!elevations_deg.empty() && elevations_deg.size() <= 1024, "lidar channel count", "in [1, 1024]",
                        elevations_deg.size());
        for (double e : elevations_deg) shapesac::detail::require(std::abs(e) < 90.0, "lidar elevation_deg", "in (-90, 90)", e);
        shapesac::detail::require(min_range >= 0 && std::isfinite(min_range), "lidar min_range", "finite and >= 0", min_range);
        shapesac::detail::require(max_range > min_range && std::isfinite(max_range), "lidar max_range", "finite and > min_range", max_range);
        shapesac::detail::require(range_sigma >= 0 && std::isfinite(range_sigma), "lidar range_sigma", "finite and >= 0", range_sigma);
        shapesac::detail::require(dropout_probability >= 0 && dropout_probability <= 1, "lidar dropout_probability", "in [0, 1]",
                        dropout_probability);
        shapesac::detail::require(shell_return_probability >= 0 && shell_return_probability <= 1, "lidar shell_return_probability",
                        "in [0, 1]", shell_return_probability);
        shapesac::detail::require(shell_radius > 0 && std::isfinite(shell_radius), "lidar shell_radius", "finite and > 0", shell_radius);
        if (shell)
            shapesac::detail::require(sphere_centre.norm() < shell_radius, "lidar sphere_centre distance", "< shell_radius",
                            sphere_centre.norm());
    }

    /// Unit ray of (row, column) in the sensor frame.
    Eigen::Vector3d ray(int row, int column) const {
        const double el = elevations_deg[std::size_t(row)] * detail::kPi / 180.0;
        const double az = 2.0 * detail::kPi * column / columns;
        return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
    }
};

struct LidarFrame {
    int width = 0;   // columns
    int height = 0;  // channels
    PointCloud cloud;                        // organized
    std::vector<std::int32_t> pixel_labels;  // width * height, kNoLabel / kShellLabel / primitive id
    std::vector<std::int32_t> point_labels;  // aligned with cloud points
    std::vector<double> true_range;          // noise-free range of the scene hit (+inf = miss)
    PointMatrix pixels;
    std::vector<Eigen::Vector3d> rays;  // cached unit rays (row-major), rebuilt when the model changes
    std::vector<double> rays_key;       // elevations + column count the cache was built for
};

inline void render(const LidarModel& m, const Scene& scene, const Eigen::Isometry3d& world_from_sensor, Random& rng,
                   LidarFrame& out) {
    m.validate();
    const int w = m.columns, h = m.channels();
    const std::size_t n = std::size_t(w) * std::size_t(h);
    std::vector<double> key = m.elevations_deg;
    key.push_back(double(w));
    if (out.rays.size() != n || out.rays_key != key) {
        out.rays_key = key;
        out.rays.resize(n);
        for (int r = 0; r < h; ++r)
            for (int c = 0; c < w; ++c) out.rays[std::size_t(r) * std::size_t(w) + std::size_t(c)] = m.ray(r, c);
    }
    out.width = w;
    out.height = h;
    out.true_range.assign(n, detail::kInf);
    out.pixel_labels.assign(n, kNoLabel);
    const auto prepared = detail::prepare(scene, world_from_sensor);
    for (const auto& pp : prepared) {
        const Eigen::Vector3d hx = pp.primitive->half_extents;
        const Shape shape = pp.primitive->shape;
        const bool capped = pp.primitive->capped;
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d d = pp.local_from_sensor * out.rays[i];
            double t;
            switch (shape) {
                case Shape::Plane: t = detail::intersect_plane(hx, pp.origin_local, d, 0.0); break;
                case Shape::Box: t = detail::intersect_box(hx, pp.origin_local, d, 0.0); break;
                case Shape::Sphere: t = detail::intersect_sphere(hx, pp.origin_local, d, 0.0); break;
                case Shape::Cone: t = detail::intersect_cone(hx, pp.primitive->cone_near, capped, pp.origin_local, d, 0.0); break;
                default: t = detail::intersect_cylinder(hx, capped, pp.origin_local, d, 0.0); break;
            }
            if (t < out.true_range[i]) {
                out.true_range[i] = t;
                out.pixel_labels[i] = pp.primitive->id;
            }
        }
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    out.pixels.resize(Eigen::Index(n), 3);
    const Eigen::Vector3d o = -m.sphere_centre;  // sensor origin relative to the sphere centre
    for (std::size_t i = 0; i < n; ++i) {
        double r = out.true_range[i];
        std::int32_t label = out.pixel_labels[i];
        if (m.shell && m.shell_return_probability > 0.0 && rng.uniform01() < m.shell_return_probability) {
            // Exit point of the ray through the shell sphere (the origin is inside it).
            const Eigen::Vector3d& d = out.rays[i];
            const double b = o.dot(d), c = o.squaredNorm() - m.shell_radius * m.shell_radius;
            r = -b + std::sqrt(b * b - c) + m.shell_sigma * detail::fast_normal(rng);
            label = kShellLabel;
        } else if (std::isfinite(r)) {
            if (m.dropout_probability > 0.0 && rng.uniform01() < m.dropout_probability) r = detail::kInf;
            else if (m.range_sigma > 0.0) r += m.range_sigma * detail::fast_normal(rng);
        }
        if (!(r >= m.min_range && r <= m.max_range)) {
            out.pixels.row(Eigen::Index(i)).setConstant(nan);
            out.pixel_labels[i] = kNoLabel;
            continue;
        }
        out.pixel_labels[i] = label;
        const Eigen::Vector3d p = out.rays[i] * r;
        out.pixels.row(Eigen::Index(i)) = p.cast<float>().transpose();
    }
    out.cloud = PointCloud::organized(w, h, out.pixels);
    out.point_labels.resize(out.cloud.size());
    for (Index k = 0; k < out.cloud.size(); ++k) out.point_labels[k] = out.pixel_labels[std::size_t(out.cloud.source_index(k))];
}

inline LidarFrame render(const LidarModel& m, const Scene& scene, const Eigen::Isometry3d& world_from_sensor, Random& rng) {
    LidarFrame f;
    render(m, scene, world_from_sensor, rng, f);
    return f;
}

}  // namespace shapesac::sim
