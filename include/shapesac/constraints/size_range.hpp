// shapesac/constraints/size_range.hpp — "the box is 10–40 cm wide, at most
// 30 cm high": ranges for a cuboid's three extents (paper 003's size(bw, bh)
// tests and its 20 cm maximum box width).
//
// Extents are compared in one of three orders:
//   Sorted    largest, middle, smallest (orientation-free, for Cuboid)
//   AxisOrder the box's own axes 0, 1, 2
//   Resting   width = larger horizontal, depth = smaller horizontal,
//             height = along z (RestingCuboid in the table frame)
// A bounded model is judged on its extents, before scoring and again after
// the refit (the engine re-checks refined models); an unbounded hypothesis
// (three planes) is judged after scoring on the extents of its inliers
// projected onto its axes.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace shapesac {

struct SizeRange : Constraint<SizeRange> {
    struct Interval {
        double min = 0.0;
        double max = std::numeric_limits<double>::infinity();
        bool contains(double x) const noexcept { return x >= min && x <= max; }
    };
    enum class Order { Sorted, AxisOrder, Resting };

    Interval first, second, third;
    Order order = Order::Sorted;

    SizeRange(Interval a, Interval b, Interval c, Order o) : first(a), second(b), third(c), order(o) {
        for (const Interval* i : {&first, &second, &third})
            if (!(i->min >= 0.0) || !(i->max >= i->min) || std::isnan(i->max))
                detail::throw_invalid("SizeRange: each interval needs 0 <= min <= max metres (got " + std::to_string(i->min) + ", " +
                                      std::to_string(i->max) + ")");
    }
    /// Largest, middle and smallest extent.
    static SizeRange sorted(Interval largest, Interval middle, Interval smallest) { return {largest, middle, smallest, Order::Sorted}; }
    /// Along the box's axes 0, 1, 2.
    static SizeRange by_axis(Interval x, Interval y, Interval z) { return {x, y, z, Order::AxisOrder}; }
    /// Width and depth (larger and smaller horizontal extent) and height (z).
    static SizeRange resting(Interval width, Interval depth, Interval height) { return {width, depth, height, Order::Resting}; }

    bool accept_extents(const Eigen::Vector3d& e) const {
        if (!e.allFinite()) return false;
        Eigen::Vector3d v = e;
        if (order == Order::Sorted) std::sort(v.data(), v.data() + 3, std::greater<double>());
        if (order == Order::Resting) v = Eigen::Vector3d(std::max(e.x(), e.y()), std::min(e.x(), e.y()), e.z());
        return first.contains(v.x()) && second.contains(v.y()) && third.contains(v.z());
    }
    template <class M>
    bool accept_hypothesis(const M& m) const {
        if (!m.bounded()) return true;  // unknown yet: judged on the consensus
        return accept_extents(m.extents().template cast<double>());
    }
    template <class M, class View>
    bool accept_consensus(const M& m, const Consensus<View>& c) const {
        if (m.bounded()) return accept_extents(m.extents().template cast<double>());
        return accept_extents(m.extents_of(c.view, c.inliers));
    }
};

}  // namespace shapesac
