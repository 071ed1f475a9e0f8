// shapesac/eval/ground_normal_metrics.hpp — paper 002's accuracy and robustness measures.
//
// Paper 002 Sec. VI: the inclination alpha = acos(n . g) of a ground normal n
// in the world frame against gravity g = (0, 0, -1) (Eq. 6); the accuracy of an
// estimator is the mean (MAE) and median (MedAE) absolute difference between
// the inclinations of the measured and the ground-truth normal, its robustness
// the fail rate (share of frames where no ground plane was found).
// A plane's normal has no preferred sign, so alpha here is acos(|n . g|) in
// [0, pi/2]: an upward and a downward normal of level ground both give 0.
#pragma once

#include <shapesac/eval/plane_metrics.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace shapesac::eval {

/// Paper 002, Eq. 6 (sign-agnostic): the inclination of a world-frame normal.
inline double inclination(const Eigen::Vector3d& n_world, const Eigen::Vector3d& gravity = -Eigen::Vector3d::UnitZ()) {
    const Eigen::Vector3d n = detail::unit(n_world, "normal"), g = detail::unit(gravity, "gravity");
    return std::atan2(n.cross(g).norm(), std::abs(n.dot(g)));
}

/// A sensor-frame normal in the world frame (paper 002 step 4, by the IMU orientation).
inline Eigen::Vector3d to_world(const Eigen::Vector3d& n_sensor, const Eigen::Isometry3d& world_from_sensor) {
    return world_from_sensor.linear() * n_sensor;
}

/// |alpha(est) - alpha(true)|: the paper's per-frame angle error. It sees the
/// tilt only, not its direction; angle_between_normals gives the full error.
inline double inclination_error(const Eigen::Vector3d& n_est_world, const Eigen::Vector3d& n_true_world,
                                const Eigen::Vector3d& gravity = -Eigen::Vector3d::UnitZ()) {
    return std::abs(inclination(n_est_world, gravity) - inclination(n_true_world, gravity));
}

struct AngleErrorSummary {
    std::size_t frames = 0;    // all frames, failed ones included
    std::size_t failures = 0;  // frames where the estimator found no plane
    double mae = std::numeric_limits<double>::quiet_NaN();    // radians, over the successful frames
    double medae = std::numeric_limits<double>::quiet_NaN();  // radians
    double max = std::numeric_limits<double>::quiet_NaN();
    double fail_rate() const noexcept {
        return frames == 0 ? std::numeric_limits<double>::quiet_NaN() : double(failures) / double(frames);
    }
    double mae_deg() const noexcept { return deg(mae); }
    double medae_deg() const noexcept { return deg(medae); }
};

/// Collects per-frame angle errors (radians) and failures.
class AngleErrorAccumulator {
public:
    void add(double error) {
        if (!std::isfinite(error) || error < 0)
            shapesac::detail::throw_invalid("angle error must be finite and >= 0 (got " + std::to_string(error) + ")");
        errors_.push_back(error);
    }
    void add_failure() { ++failures_; }
    const std::vector<double>& errors() const noexcept { return errors_; }

    AngleErrorSummary summary() const {
        AngleErrorSummary s;
        s.frames = errors_.size() + failures_;
        s.failures = failures_;
        if (errors_.empty()) return s;
        double sum = 0;
        for (double e : errors_) sum += e;
        s.mae = sum / double(errors_.size());
        std::vector<double> v = errors_;
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        s.medae = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
        s.max = v.back();
        return s;
    }

private:
    std::vector<double> errors_;
    std::size_t failures_ = 0;
};

}  // namespace shapesac::eval
