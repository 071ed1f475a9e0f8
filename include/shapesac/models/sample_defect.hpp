// shapesac/models/sample_defect.hpp — why a minimal solver refused a sample.
//
// The engine only needs "no hypothesis" from a solver; a user testing a
// sample by hand (or a test) wants to know which defect it had. The sphere,
// cone, 3-D line and 3-D circle solvers report one of these through an
// optional out-parameter of their from_* functions.
#pragma once

namespace shapesac {

enum class SampleDefect {
    None,             ///< the sample defines a model
    NonFinite,        ///< a coordinate or normal is NaN or infinite, or the solution leaves the scalar's range
    Coincident,       ///< two points closer than the coordinates' float resolution
    Collinear,        ///< the points lie (nearly) on one line
    Coplanar,         ///< four points on one plane (a circle, not a sphere)
    ParallelNormals,  ///< the normals' directions do not fix the model (parallel normals, parallel tangent planes)
    Inconsistent,     ///< the sample's parts disagree (two radii, an angle out of its range)
};

inline const char* to_string(SampleDefect d) noexcept {
    switch (d) {
        case SampleDefect::None: return "none";
        case SampleDefect::NonFinite: return "non-finite coordinates or solution";
        case SampleDefect::Coincident: return "coincident points";
        case SampleDefect::Collinear: return "collinear points";
        case SampleDefect::Coplanar: return "coplanar points";
        case SampleDefect::ParallelNormals: return "parallel normals";
        case SampleDefect::Inconsistent: return "inconsistent sample";
    }
    return "unknown";
}

namespace detail {
/// Sets *why (when given) and returns an empty optional of the caller's type.
struct Refuse {
    template <class Opt>
    static Opt with(SampleDefect d, SampleDefect* why) {
        if (why) *why = d;
        return Opt{};
    }
};
}  // namespace detail

}  // namespace shapesac
