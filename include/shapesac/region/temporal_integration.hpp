// shapesac/region/temporal_integration.hpp — the estimation-accuracy parameter W, paper 001 Eq. 9.
//
// Sensor noise makes the per-frame detection flicker; each pixel keeps a
// steady plane and its accuracy W:
//     new plane        W = 0.5                 (the pixel had no steady plane)
//     same plane       W = gamma W + k
//     different plane  W = gamma W - r
//     no plane         W = gamma W
// The steady plane is switched to the detected one (W restarts at 0.5) or
// eliminated (W = 0) when W falls below `threshold`.
//
// "Same plane" needs an identity across frames: detected planes are matched
// to tracked planes by their parameters (normal angle and rho), so a plane
// keeps its track id while it moves a little. The paper gives no values for
// gamma, k, r and the threshold; ours make a plane steady after one frame,
// let a steady pixel (W -> k / (1 - gamma) = 1) survive a few contradicting
// frames, and forget an unseen plane after about a dozen.
#pragma once

#include <shapesac/core/error.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace shapesac::region {

struct TemporalOptions {
    double gamma = 0.9;       ///< decrease rate
    double k = 0.1;           ///< increment for the same plane
    double r = 0.2;           ///< decrement for a different plane
    double threshold = 0.3;   ///< below this the steady plane is switched or eliminated
    double initial = 0.5;     ///< W of a new plane (paper: 0.5)
    double match_angle_deg = 8.0;  ///< tracked-plane identity: normal angle
    double match_rho = 0.04;       ///< tracked-plane identity: rho difference, metres
    std::uint32_t max_track_age = 30;  ///< tracks unseen for longer are not matched again

    void validate() const {
        using shapesac::detail::require;
        if (!(gamma > 0.0 && gamma <= 1.0)) require(false, "TemporalOptions::gamma", "in (0, 1]", gamma);
        if (!(k >= 0.0) || !std::isfinite(k)) require(false, "TemporalOptions::k", "finite and >= 0", k);
        if (!(r >= 0.0) || !std::isfinite(r)) require(false, "TemporalOptions::r", "finite and >= 0", r);
        if (!(threshold >= 0.0) || !std::isfinite(threshold)) require(false, "TemporalOptions::threshold", "finite and >= 0", threshold);
        if (!(initial > threshold) || !std::isfinite(initial)) require(false, "TemporalOptions::initial", "finite and > threshold", initial);
        if (!(match_angle_deg > 0.0 && match_angle_deg < 90.0)) require(false, "TemporalOptions::match_angle_deg", "in (0, 90)", match_angle_deg);
        if (!(match_rho > 0.0) || !std::isfinite(match_rho)) require(false, "TemporalOptions::match_rho", "finite and > 0", match_rho);
    }
};

enum class AccuracyCase { NewPlane, SamePlane, DifferentPlane, NoPlane };

/// Eq. 9, one pixel, one case (before the threshold's switch or elimination).
inline double accuracy_update(AccuracyCase c, double previous, const TemporalOptions& o) noexcept {
    switch (c) {
        case AccuracyCase::NewPlane: return o.initial;
        case AccuracyCase::SamePlane: return o.gamma * previous + o.k;
        case AccuracyCase::DifferentPlane: return o.gamma * previous - o.r;
        case AccuracyCase::NoPlane: return o.gamma * previous;
    }
    return previous;
}

/// A plane as the integrator sees it: n . x = rho (any orientation).
struct TrackedPlane {
    Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
    float rho = 0.f;
    std::uint32_t last_seen = 0;  ///< frame of the latest matched detection
};

struct IntegrationStats {
    std::size_t new_plane = 0, same_plane = 0, different_plane = 0, no_plane = 0;
    std::size_t switched = 0;    ///< pixels whose steady plane changed to another plane
    std::size_t eliminated = 0;  ///< pixels whose steady plane was dropped
};

class TemporalIntegration {
public:
    TemporalIntegration(int width, int height, const TemporalOptions& options = {}) : options_(options), width_(width), height_(height) {
        options_.validate();
        if (width <= 0 || height <= 0)
            shapesac::detail::throw_invalid("TemporalIntegration: the image must be at least 1 x 1 (got " + std::to_string(width) + " x " +
                                            std::to_string(height) + ")");
        const std::size_t n = std::size_t(width) * std::size_t(height);
        accuracy_.assign(n, 0.0);
        steady_.assign(n, -1);
    }

    /// Matches this frame's planes to tracks; returns the track id of each.
    /// Several detections may share a track: one plane cut into pieces by an
    /// occluder (a floor seen around a table) is still the same plane.
    std::vector<std::int32_t> match(const std::vector<Eigen::Vector3f>& normals, const std::vector<float>& rhos) {
        if (normals.size() != rhos.size()) shapesac::detail::throw_invalid("TemporalIntegration: normals and rhos differ in count");
        const float min_cos = float(std::cos(options_.match_angle_deg * 3.14159265358979323846 / 180.0));
        std::vector<std::int32_t> ids(normals.size(), -1);
        for (std::size_t p = 0; p < normals.size(); ++p) {
            const Eigen::Vector3f n = normals[p].normalized();
            float best = std::numeric_limits<float>::infinity();
            for (std::size_t t = 0; t < tracks_.size(); ++t) {
                if (frame_ - tracks_[t].last_seen > options_.max_track_age) continue;
                float dot = n.dot(tracks_[t].normal), rho = rhos[p];
                if (dot < 0.f) {
                    dot = -dot;
                    rho = -rho;
                }
                const float drho = std::abs(rho - tracks_[t].rho);
                if (dot < min_cos || drho > float(options_.match_rho)) continue;
                const float cost = drho / float(options_.match_rho) + (1.f - dot);
                if (cost < best) {
                    best = cost;
                    ids[p] = std::int32_t(t);
                }
            }
            if (ids[p] < 0) {
                ids[p] = std::int32_t(tracks_.size());
                tracks_.push_back(TrackedPlane{n, rhos[p], frame_});
            } else {
                auto& t = tracks_[std::size_t(ids[p])];
                const bool flip = n.dot(t.normal) < 0.f;
                t.normal = flip ? Eigen::Vector3f(-n) : n;
                t.rho = flip ? -rhos[p] : rhos[p];
                t.last_seen = frame_;
            }
        }
        return ids;
    }

    /// Eq. 9 for every pixel. `detected[pixel]` is the track id seen there
    /// this frame (from match()) or -1.
    IntegrationStats update(const std::vector<std::int32_t>& detected) {
        if (detected.size() != accuracy_.size())
            shapesac::detail::throw_invalid("TemporalIntegration::update: " + std::to_string(detected.size()) + " labels for " +
                                            std::to_string(accuracy_.size()) + " pixels");
        IntegrationStats s;
        for (std::size_t i = 0; i < detected.size(); ++i) {
            const std::int32_t d = detected[i];
            std::int32_t& steady = steady_[i];
            double& w = accuracy_[i];
            if (steady < 0) {
                if (d < 0) continue;  // nothing before, nothing now
                w = accuracy_update(AccuracyCase::NewPlane, w, options_);
                steady = d;
                ++s.new_plane;
            } else if (d == steady) {
                w = accuracy_update(AccuracyCase::SamePlane, w, options_);
                ++s.same_plane;
            } else if (d >= 0) {
                w = accuracy_update(AccuracyCase::DifferentPlane, w, options_);
                ++s.different_plane;
                if (w < options_.threshold) {  // switched to the detected plane, which is new here
                    steady = d;
                    w = options_.initial;
                    ++s.switched;
                }
            } else {
                w = accuracy_update(AccuracyCase::NoPlane, w, options_);
                ++s.no_plane;
                if (w < options_.threshold) {
                    steady = -1;
                    w = 0.0;
                    ++s.eliminated;
                }
            }
        }
        ++frame_;
        return s;
    }

    const std::vector<double>& accuracy() const noexcept { return accuracy_; }
    /// The steady track id per pixel (-1: none).
    const std::vector<std::int32_t>& steady() const noexcept { return steady_; }
    const std::vector<TrackedPlane>& tracks() const noexcept { return tracks_; }
    const TemporalOptions& options() const noexcept { return options_; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    std::uint32_t frames() const noexcept { return frame_; }

private:
    TemporalOptions options_;
    int width_, height_;
    std::vector<double> accuracy_;
    std::vector<std::int32_t> steady_;
    std::vector<TrackedPlane> tracks_;
    std::uint32_t frame_ = 0;
};

}  // namespace shapesac::region
