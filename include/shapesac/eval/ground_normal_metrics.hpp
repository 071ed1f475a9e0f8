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

#include <shapesac/core/random.hpp>
#include <shapesac/eval/plane_metrics.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

/// The attitude error of a real IMU's orientation filter, for evaluations
/// that must not feed the exact pose as the IMU. Only the tilt matters here:
/// it moves gravity in the sensor frame (the alpha_max check) and the world
/// frame the normal is carried and reported in (paper 002 step 4); an error
/// about the vertical turns neither a level normal nor gravity.
struct ImuErrorModel {
    /// Constant tilt [deg], in a random horizontal direction per run: an
    /// accelerometer bias of ~25 mg (consumer MEMS parts, e.g. the Phidget
    /// IMUs of paper 002 Fig. 1) tilts the filter's gravity by atan(0.025) = 1.4 deg.
    double bias_deg = 1.5;
    /// Random walk of the tilt [deg/sqrt(s)], per horizontal axis: on a sphere
    /// rolling at 2-5 rad/s a gyro scale-factor error of 0.1-0.5 % integrates to
    /// 0.1-1.4 deg/s, which the filter's accelerometer correction keeps pulling
    /// back; 0.3 deg/sqrt(s) gives 0.7 deg after a 5-s run, so the total stays
    /// 1-2 deg off, the range the filters for spherical robots report.
    double drift_deg_per_sqrt_s = 0.3;
    double rate_hz = 20.0;  ///< frames per second (the Hesai XT32's 20 Hz)

    void validate() const {
        using shapesac::detail::require;
        require(bias_deg >= 0 && bias_deg < 90, "bias_deg", "in [0, 90)", bias_deg);
        require(drift_deg_per_sqrt_s >= 0 && std::isfinite(drift_deg_per_sqrt_s), "drift_deg_per_sqrt_s", "finite and >= 0", drift_deg_per_sqrt_s);
        require(rate_hz > 0 && std::isfinite(rate_hz), "rate_hz", "finite and > 0", rate_hz);
    }
};

/// One run of an IMU with ImuErrorModel's error: next() turns the true
/// world_from_sensor rotation into what the IMU reports, E * R, with E a
/// rotation about the horizontal tilt vector (bias + random walk). Seeded:
/// the same seed gives the same errors.
class SimulatedImu {
public:
    explicit SimulatedImu(ImuErrorModel model = {}, std::uint64_t seed = 1) : model_(model) {
        model_.validate();
        reset(seed);
    }

    /// A new run: a new bias direction and the walk back at zero.
    void reset(std::uint64_t seed) {
        rng_ = Random(seed);
        const double a = rng_.uniform(0.0, 2.0 * 3.14159265358979323846);
        bias_ = deg_to_rad(model_.bias_deg) * Eigen::Vector2d(std::cos(a), std::sin(a));
        walk_ = Eigen::Vector2d::Zero();
    }

    /// The reported orientation for the next frame (world z up).
    Eigen::Matrix3d next(const Eigen::Matrix3d& world_from_sensor) {
        const double step = deg_to_rad(model_.drift_deg_per_sqrt_s) / std::sqrt(model_.rate_hz);
        walk_ += step * Eigen::Vector2d(rng_.normal(), rng_.normal());
        const Eigen::Vector2d tilt = bias_ + walk_;
        const double angle = tilt.norm();
        if (!(angle > 0)) return world_from_sensor;
        const Eigen::Vector3d axis(tilt.x() / angle, tilt.y() / angle, 0.0);
        return Eigen::AngleAxisd(angle, axis).toRotationMatrix() * world_from_sensor;
    }

    /// The tilt error of the last next() [rad]: the angle between the true and the reported gravity.
    double tilt() const noexcept { return (bias_ + walk_).norm(); }

private:
    static double deg_to_rad(double d) noexcept { return d * 3.14159265358979323846 / 180.0; }
    ImuErrorModel model_;
    Random rng_;
    Eigen::Vector2d bias_ = Eigen::Vector2d::Zero(), walk_ = Eigen::Vector2d::Zero();
};

}  // namespace shapesac::eval
