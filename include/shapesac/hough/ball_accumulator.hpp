// shapesac/hough/ball_accumulator.hpp — the ball accumulator of Borrmann et al.
// 2011 ("The 3D Hough Transform for plane detection in point clouds: a review
// and a new accumulator design"), used by paper 002's RHT.
//
// A plane (rho, theta, phi) (plane_parameters.hpp) falls into one cell:
//   rho:   uniform in [0, rho_max), rho_num cells;
//   phi:   phi_num rings of equal height pi / phi_num;
//   theta: per ring, a number of cells that shrinks toward the poles so that
//          every direction cell covers about the same solid angle. A cube or
//          (theta x phi) array accumulator instead gives polar cells a tiny
//          area, so planes with near-vertical normals collect fewer votes per
//          cell and are found late or never (Borrmann et al., Sec. 3).
// theta_num is the count of the equatorial ring, so a cell there is about
// (2 pi / theta_num) x (pi / phi_num): with paper 002's Table I values (90,
// 180) every direction cell is about 2 x 2 degrees, 10,314 of them in all.
//
// Memory is compact: the rings' cells are stored back to back (prefix offsets
// per ring) and a cell holds only a 32-bit slot number; the counts (and any
// payload, e.g. running sums of the votes) live in a list of the cells touched
// since the last reset, so reset() costs the touched cells, not the whole
// accumulator.
#pragma once

#include <shapesac/core/error.hpp>
#include <shapesac/core/types.hpp>
#include <shapesac/hough/plane_parameters.hpp>
#include <shapesac/models/plane.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shapesac::hough {

/// How many theta cells each phi ring gets.
enum class RingLayout {
    /// round(ring area / equatorial cell area): cells of (about) equal area, the default.
    EqualArea,
    /// round(theta_num * sin(ring centre)): proportional to the ring's
    /// circumference at its centre, as Borrmann et al. describe it.
    Circumference,
    /// theta_num in every ring: the plain (theta x phi) array, polar cells shrink.
    Uniform,
};

inline const char* to_string(RingLayout layout) noexcept {
    switch (layout) {
        case RingLayout::EqualArea: return "equal_area";
        case RingLayout::Circumference: return "circumference";
        case RingLayout::Uniform: return "uniform";
    }
    return "unknown";
}

/// The accumulator's resolution. Defaults: paper 002, Table I.
struct BallOptions {
    std::size_t rho_num = 7;     ///< rhoNum
    std::size_t phi_num = 90;    ///< phiNum: rings from the +z pole to the -z pole
    std::size_t theta_num = 180; ///< thetaNum: cells of the equatorial ring
    double rho_max = 5.0;        ///< rhoMax, metres; planes farther from the origin are not counted
    RingLayout layout = RingLayout::EqualArea;

    /// More cells than this is refused (the slot array alone would exceed 256 MiB).
    static constexpr std::size_t kMaxCells = std::size_t(1) << 26;

    void validate() const {
        if (rho_num == 0) shapesac::detail::throw_invalid("rho_num must be >= 1 (got 0)");
        if (phi_num == 0) shapesac::detail::throw_invalid("phi_num must be >= 1 (got 0)");
        if (theta_num == 0) shapesac::detail::throw_invalid("theta_num must be >= 1 (got 0)");
        if (!(rho_max > 0.0) || !std::isfinite(rho_max))
            shapesac::detail::throw_invalid("rho_max must be a finite distance > 0 (got " + std::to_string(rho_max) + ")");
        // Bound before allocating: every ring holds at most theta_num + 1 cells.
        const double bound = double(rho_num) * double(phi_num) * (double(theta_num) + 1.0);
        if (bound > double(kMaxCells))
            shapesac::detail::throw_invalid("rho_num * phi_num * theta_num is too large (" + std::to_string(rho_num) + " x " +
                                  std::to_string(phi_num) + " x " + std::to_string(theta_num) + "; at most " +
                                  std::to_string(kMaxCells) + " cells)");
    }
};

/// The geometry of the cells: direction rings, rho bins, cell <-> parameters.
/// A direction index is ring_offset(ring) + j; a cell index is
/// direction * rho_cells() + rho bin.
class BallLayout {
public:
    struct Bounds {
        std::size_t ring = 0, column = 0, rho_bin = 0;
        double phi_lo = 0, phi_hi = 0, theta_lo = 0, theta_hi = 0, rho_lo = 0, rho_hi = 0;
    };

    explicit BallLayout(const BallOptions& options = {}) : options_(options) {
        options_.validate();
        const std::size_t rings = options_.phi_num;
        phi_step_ = kPi / double(rings);
        rho_step_ = options_.rho_max / double(options_.rho_num);
        offsets_.resize(rings + 1);
        theta_step_.resize(rings);
        counts_.resize(rings);
        offsets_[0] = 0;
        for (std::size_t i = 0; i < rings; ++i) {
            const double lo = phi_lo(i), hi = phi_hi(i);
            double x = double(options_.theta_num);
            switch (options_.layout) {
                case RingLayout::EqualArea:
                    // Ring area 2 pi (cos lo - cos hi) over the equatorial cell's (2 pi / theta_num)(pi / phi_num).
                    x = double(options_.theta_num) * (std::cos(lo) - std::cos(hi)) / phi_step_;
                    break;
                case RingLayout::Circumference: x = double(options_.theta_num) * std::sin(0.5 * (lo + hi)); break;
                case RingLayout::Uniform: break;
            }
            const auto n = std::max<std::size_t>(1, std::size_t(std::llround(x)));
            counts_[i] = n;
            theta_step_[i] = kTwoPi / double(n);
            offsets_[i + 1] = offsets_[i] + n;
        }
    }

    const BallOptions& options() const noexcept { return options_; }
    std::size_t rings() const noexcept { return counts_.size(); }
    std::size_t ring_size(std::size_t ring) const { return counts_.at(ring); }
    std::size_t ring_offset(std::size_t ring) const { return offsets_.at(ring); }
    /// Direction cells (theta x phi) over the whole sphere.
    std::size_t directions() const noexcept { return offsets_.back(); }
    std::size_t rho_cells() const noexcept { return options_.rho_num; }
    std::size_t cells() const noexcept { return directions() * rho_cells(); }
    double phi_step() const noexcept { return phi_step_; }
    double rho_step() const noexcept { return rho_step_; }
    double theta_step(std::size_t ring) const { return theta_step_.at(ring); }
    double phi_lo(std::size_t ring) const noexcept { return double(ring) * phi_step_; }
    double phi_hi(std::size_t ring) const noexcept { return ring + 1 == rings() ? kPi : double(ring + 1) * phi_step_; }

    /// The solid angle of one direction cell of `ring` (steradians).
    double direction_area(std::size_t ring) const {
        return kTwoPi * (std::cos(phi_lo(ring)) - std::cos(phi_hi(ring))) / double(ring_size(ring));
    }
    /// The design's cell area: the equatorial cell (2 pi / theta_num) (pi / phi_num).
    double target_area() const noexcept { return (kTwoPi / double(options_.theta_num)) * phi_step_; }

    /// An upper bound on the angle between any direction of a cell of `ring`
    /// and the cell's centre: half the ring's height along the meridian plus
    /// half the cell's widest arc along a parallel (a path at least as long as
    /// the great circle).
    double direction_radius(std::size_t ring) const {
        const double lo = phi_lo(ring), hi = phi_hi(ring);
        const double widest = (lo <= 0.5 * kPi && hi >= 0.5 * kPi) ? 1.0 : std::max(std::sin(lo), std::sin(hi));
        return std::min(kPi, 0.5 * phi_step_ + widest * 0.5 * theta_step(ring));
    }

    std::size_t ring_of_phi(double phi) const noexcept {
        if (!(phi > 0.0)) return 0;
        const auto i = std::size_t(phi / phi_step_);
        return std::min(i, rings() - 1);
    }

    /// Direction cell of (theta, phi); theta is wrapped, phi clamped to [0, pi].
    Index direction_of(double theta, double phi) const noexcept {
        const std::size_t ring = ring_of_phi(phi);
        const double t = wrap_azimuth(theta);
        const std::size_t j = std::min(counts_[ring] - 1, std::size_t(t / theta_step_[ring]));
        return Index(offsets_[ring] + j);
    }
    /// Direction cell of a non-zero vector.
    Index direction_of(const Eigen::Vector3d& n) const noexcept {
        const auto [theta, phi] = angles_from_normal(n);
        return direction_of(theta, phi);
    }

    /// The cell of (rho, theta, phi), or nothing when rho lies outside [0, rho_max).
    std::optional<Index> cell_of(const SphericalPlane& s) const noexcept {
        if (!(s.rho >= 0.0) || !(s.rho < options_.rho_max)) return std::nullopt;
        const std::size_t k = std::min(options_.rho_num - 1, std::size_t(s.rho / rho_step_));
        return Index(std::size_t(direction_of(s.theta, s.phi)) * options_.rho_num + k);
    }
    template <class T>
    std::optional<Index> cell_of(const Plane<T>& plane) const noexcept {
        return cell_of(to_spherical(plane));
    }

    std::size_t ring_of_direction(Index direction) const {
        if (std::size_t(direction) >= directions())
            shapesac::detail::throw_invalid("direction " + std::to_string(direction) + " out of range " + std::to_string(directions()));
        return std::size_t(std::upper_bound(offsets_.begin(), offsets_.end(), std::size_t(direction)) - offsets_.begin()) - 1;
    }

    Bounds bounds(Index cell) const {
        if (std::size_t(cell) >= cells()) shapesac::detail::throw_invalid("cell " + std::to_string(cell) + " out of range " + std::to_string(cells()));
        Bounds b;
        const std::size_t direction = std::size_t(cell) / options_.rho_num;
        b.rho_bin = std::size_t(cell) % options_.rho_num;
        b.ring = ring_of_direction(Index(direction));
        b.column = direction - offsets_[b.ring];
        b.phi_lo = phi_lo(b.ring);
        b.phi_hi = phi_hi(b.ring);
        b.theta_lo = double(b.column) * theta_step_[b.ring];
        b.theta_hi = b.column + 1 == counts_[b.ring] ? kTwoPi : double(b.column + 1) * theta_step_[b.ring];
        b.rho_lo = double(b.rho_bin) * rho_step_;
        b.rho_hi = b.rho_bin + 1 == options_.rho_num ? options_.rho_max : double(b.rho_bin + 1) * rho_step_;
        return b;
    }

    /// The cell's representative parameters: the centre of its ranges.
    SphericalPlane centre(Index cell) const {
        const Bounds b = bounds(cell);
        return {0.5 * (b.rho_lo + b.rho_hi), 0.5 * (b.theta_lo + b.theta_hi), 0.5 * (b.phi_lo + b.phi_hi)};
    }
    /// The centre direction of a direction cell (unit vector, Eqs. 3-5).
    Eigen::Vector3d direction_centre(Index direction) const {
        const SphericalPlane s = centre(Index(std::size_t(direction) * options_.rho_num));
        return normal_from_angles(s.theta, s.phi);
    }
    /// The cell's representative plane.
    template <class T = float>
    Plane<T> plane(Index cell) const {
        return to_plane<T>(centre(cell));
    }

private:
    BallOptions options_;
    double phi_step_ = 0.0;
    double rho_step_ = 0.0;
    std::vector<std::size_t> offsets_;  // rings + 1 prefix sums
    std::vector<std::size_t> counts_;   // theta cells per ring
    std::vector<double> theta_step_;    // 2 pi / counts_
};

/// No payload: the accumulator only counts.
struct NoPayload {
    template <class... A>
    void add(const A&...) noexcept {}
};

/// Vote counts over a BallLayout, with an optional per-cell payload (the RHT
/// keeps running sums of the voting planes there). Sparse: only cells voted
/// since the last reset hold a slot.
template <class Payload = NoPayload>
class BallAccumulator {
public:
    struct Slot {
        Index cell = 0;
        std::uint32_t count = 0;
        Payload payload{};
    };

    explicit BallAccumulator(const BallOptions& options = {}) : layout_(options), slot_of_(layout_.cells(), 0) {
        touched_.reserve(std::min<std::size_t>(layout_.cells(), 1024));
    }

    const BallLayout& layout() const noexcept { return layout_; }

    /// One vote for `cell`; returns its slot (valid until the next vote or reset).
    Slot& vote(Index cell) {
        std::uint32_t& s = slot_of_[cell];
        if (s == 0) {
            touched_.push_back(Slot{cell, 0, Payload{}});
            s = std::uint32_t(touched_.size());
        }
        Slot& slot = touched_[s - 1];
        ++slot.count;
        return slot;
    }

    std::uint32_t count(Index cell) const {
        const std::uint32_t s = slot_of_.at(cell);
        return s == 0 ? 0 : touched_[s - 1].count;
    }
    const Slot* find(Index cell) const {
        const std::uint32_t s = slot_of_.at(cell);
        return s == 0 ? nullptr : &touched_[s - 1];
    }

    /// Cells voted since the last reset, in the order of their first vote.
    const std::vector<Slot>& touched() const noexcept { return touched_; }

    /// Empties one cell (its slot is replaced by the last one).
    void erase(Index cell) {
        const std::uint32_t s = slot_of_.at(cell);
        if (s == 0) return;
        if (s != touched_.size()) {
            touched_[s - 1] = touched_.back();
            slot_of_[touched_[s - 1].cell] = s;
        }
        touched_.pop_back();
        slot_of_[cell] = 0;
    }

    /// Empties every touched cell; costs the touched cells only.
    void reset() noexcept {
        for (const Slot& slot : touched_) slot_of_[slot.cell] = 0;
        touched_.clear();
    }

    /// Bytes held (slot array plus touched list capacity).
    std::size_t memory_bytes() const noexcept {
        return slot_of_.capacity() * sizeof(std::uint32_t) + touched_.capacity() * sizeof(Slot);
    }

private:
    BallLayout layout_;
    std::vector<std::uint32_t> slot_of_;  // per cell: 0 = empty, else 1 + index into touched_
    std::vector<Slot> touched_;
};

}  // namespace shapesac::hough
