// shapesac/testing/primitive_generators.hpp — RapidCheck generators for
// sphere, cone, 3-D line and 3-D circle scenes (see primitive_scenes.hpp),
// in the style of shape_generators.hpp.
//
//   rc::check("MSAC finds the ball", [] { const auto s = *shapesac::testing::gen::sphere_scene(); ... });
#pragma once

#include <shapesac/testing/generators.hpp>
#include <shapesac/testing/primitive_scenes.hpp>

#include <rapidcheck.h>

namespace shapesac::testing::gen {

namespace detail {
/// The spec every primitive generator draws: inlier share, noise and the visible part from their ranges.
inline PrimitiveSceneSpec random_primitive_spec(Random& rng, std::size_t points, double min_share, double max_share, double max_noise,
                                                double min_visible, double max_visible) {
    PrimitiveSceneSpec spec;
    spec.points = points;
    spec.inlier_share = rng.uniform(min_share, max_share);
    spec.noise_sigma = rng.uniform(0.0, max_noise);
    spec.visible = rng.uniform(min_visible, max_visible);
    return spec;
}
}  // namespace detail

/// A random sphere, its visible cap's half-angle in [min_cap, max_cap] radians.
inline rc::Gen<SphereScene> sphere_scene(std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9,
                                         double max_noise = 0.002, double min_cap = 1.2, double max_cap = 3.14159265358979323846) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_random_sphere_scene(rng, detail::random_primitive_spec(rng, points, min_share, max_share, max_noise, min_cap, max_cap));
    });
}

/// A random bounded cone, its visible arc in [min_arc, max_arc] radians.
inline rc::Gen<ConeScene> cone_scene(std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9, double max_noise = 0.002,
                                     double min_arc = 3.14159265358979323846, double max_arc = 2.0 * 3.14159265358979323846) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_random_cone_scene(rng, detail::random_primitive_spec(rng, points, min_share, max_share, max_noise, min_arc, max_arc));
    });
}

/// A random segment.
inline rc::Gen<LineScene> line_scene(std::size_t points = 2000, double min_share = 0.3, double max_share = 0.9, double max_noise = 0.005) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_random_line_scene(rng, detail::random_primitive_spec(rng, points, min_share, max_share, max_noise, 0.0, 0.0));
    });
}

/// A random circle, its visible arc in [min_arc, max_arc] radians.
inline rc::Gen<Circle3Scene> circle3_scene(std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9,
                                           double max_noise = 0.002, double min_arc = 3.14159265358979323846,
                                           double max_arc = 2.0 * 3.14159265358979323846) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_random_circle3_scene(rng, detail::random_primitive_spec(rng, points, min_share, max_share, max_noise, min_arc, max_arc));
    });
}

}  // namespace shapesac::testing::gen
