// shapesac/constraints/region_of_interest.hpp — a model must come from a region.
//
// The sample stage rejects samples with a point outside the region (cheap,
// before solving); the consensus stage requires the inliers' centroid inside.
#pragma once

#include <shapesac/constraints/axis_angle.hpp>
#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <utility>

namespace shapesac {

/// Axis-aligned box.
struct BoxRegion {
    Eigen::AlignedBox3d box;
    BoxRegion(const Eigen::Vector3d& min, const Eigen::Vector3d& max) : box(min, max) {
        if (!(min.array() <= max.array()).all()) detail::throw_invalid("BoxRegion: min must be <= max on every axis");
    }
    bool contains(const Eigen::Vector3d& p) const { return box.contains(p); }
};

/// Paper 002, Eq. 2 and Fig. 4: the sphere of radius r around `center`, cut to
/// a slab of height h along `direction`: |p - c|^2 <= r^2 and |(p - c)·d| <= h/2.
struct HeightLimitedSphere {
    Eigen::Vector3d center;
    Eigen::Vector3d direction;
    double radius;
    double height;
    HeightLimitedSphere(const Eigen::Vector3d& center_, const Eigen::Vector3d& direction_, double radius_, double height_)
        : center(center_), direction(detail::unit_axis(direction_, "HeightLimitedSphere")), radius(radius_), height(height_) {
        if (!(radius_ > 0) || !std::isfinite(radius_)) detail::throw_invalid("HeightLimitedSphere: radius must be > 0 (got " + std::to_string(radius_) + ")");
        if (!(height_ > 0) || !std::isfinite(height_)) detail::throw_invalid("HeightLimitedSphere: height must be > 0 (got " + std::to_string(height_) + ")");
    }
    bool contains(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d q = p - center;
        return q.squaredNorm() <= radius * radius && std::abs(q.dot(direction)) <= 0.5 * height;
    }
};

template <class Region>
struct InRegion : Constraint<InRegion<Region>> {
    Region region;
    explicit InRegion(Region r) : region(std::move(r)) {}
    template <class View>
    bool accept_sample(const View& v, const Index* s, std::size_t m) const {
        for (std::size_t k = 0; k < m; ++k)
            if (!region.contains(v.point(s[k]).template cast<double>())) return false;
        return true;
    }
    template <class M, class View>
    bool accept_consensus(const M&, const Consensus<View>& c) const {
        return !c.inliers.empty() && region.contains(c.centroid());
    }
};

template <class Region>
InRegion<Region> within(Region r) { return InRegion<Region>(std::move(r)); }

/// Pairwise distances of a sample's points in [min, max] (paper 002 / RHT's
/// minDist and maxDist; also rejects near-duplicate samples cheaply).
struct SampleSpread : Constraint<SampleSpread> {
    double min_distance;
    double max_distance;
    SampleSpread(double min_d, double max_d) : min_distance(min_d), max_distance(max_d) {
        if (!(min_d >= 0) || !(max_d >= min_d))
            detail::throw_invalid("SampleSpread: need 0 <= min_distance <= max_distance (got " + std::to_string(min_d) + ", " +
                                  std::to_string(max_d) + ")");
    }
    template <class View>
    bool accept_sample(const View& v, const Index* s, std::size_t m) const {
        const double lo = min_distance * min_distance, hi = max_distance * max_distance;
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t b = a + 1; b < m; ++b) {
                const double d2 = (v.point(s[a]) - v.point(s[b])).template cast<double>().squaredNorm();
                if (d2 < lo || d2 > hi) return false;
            }
        return true;
    }
};

}  // namespace shapesac
