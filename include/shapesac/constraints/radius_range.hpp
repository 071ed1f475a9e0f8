// shapesac/constraints/radius_range.hpp — "the radius is in [3, 5] cm".
//
// Checked on the hypothesis (before scoring, the cheapest rejection) and,
// because the engine re-checks every refined model, after the refit too: a
// refit that would leave the range is discarded and the unrefined model kept
// (PCL users meet cylinder refits that leave their radius limits). Works for
// every model with radius(): Cylinder, UprightCylinder, Circle2.
#pragma once

#include <shapesac/constraints/constraint.hpp>
#include <shapesac/core/error.hpp>

#include <cmath>
#include <string>

namespace shapesac {

struct RadiusRange : Constraint<RadiusRange> {
    double min_radius;
    double max_radius;
    /// Metres; 0 <= min <= max, max finite.
    RadiusRange(double min_m, double max_m) : min_radius(min_m), max_radius(max_m) {
        if (!(min_m >= 0.0) || !(max_m >= min_m) || !std::isfinite(max_m))
            detail::throw_invalid("RadiusRange: need finite 0 <= min <= max metres (got " + std::to_string(min_m) + ", " +
                                  std::to_string(max_m) + ")");
    }
    template <class M>
    bool accept_hypothesis(const M& m) const {
        const double r = double(m.radius());
        return r >= min_radius && r <= max_radius;
    }
};

}  // namespace shapesac
