// shapesac/hough/plane_detector_interface.hpp — the calls every Hough engine
// offers, written once: detect() for up to options().max_planes planes, fit()
// for the first plane as a single Result, so a pipeline swaps
// `Ransac<Plane<float>>(o).fit(cloud, seed, c)` for `RandomizedHough(r).fit(cloud, seed, c)`.
//
// The engine (CRTP Derived) provides
//   template <class Map, class C> HoughResult run(view, seed, constraint, wanted) const;
// and options().max_planes; it befriends this class to keep run() private.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/cloud_view.hpp>
#include <shapesac/core/point_cloud.hpp>
#include <shapesac/hough/hough_result.hpp>

#include <cstdint>

namespace shapesac::hough {

template <class Derived>
class PlaneDetectorInterface {
public:
    /// Up to options().max_planes planes. `seed` fixes every random choice.
    template <class Map, class C = NoConstraint>
    HoughResult detect(const BasicCloudView<Map>& view, std::uint64_t seed = 0, const C& constraint = C{}) const {
        return self().run(view, seed, constraint, self().options().max_planes);
    }
    template <class C = NoConstraint>
    HoughResult detect(const PointCloud& cloud, std::uint64_t seed = 0, const C& constraint = C{}) const {
        return detect(cloud.view(), seed, constraint);
    }

    /// The first (strongest) plane only, as the sample-consensus engine returns it.
    template <class Map, class C = NoConstraint>
    Result<Plane<float>> fit(const BasicCloudView<Map>& view, std::uint64_t seed = 0, const C& constraint = C{}) const {
        return self().run(view, seed, constraint, 1).first();
    }
    template <class C = NoConstraint>
    Result<Plane<float>> fit(const PointCloud& cloud, std::uint64_t seed = 0, const C& constraint = C{}) const {
        return fit(cloud.view(), seed, constraint);
    }

private:
    const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }
};

}  // namespace shapesac::hough
