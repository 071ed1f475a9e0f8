// shapesac/testing/shape_generators.hpp — RapidCheck generators for cylinder
// and box scenes (see shape_scenes.hpp), in the style of generators.hpp.
//
//   rc::check("MSAC finds the cup", [] { const auto s = *shapesac::testing::gen::cylinder_scene(); ... });
#pragma once

#include <shapesac/testing/generators.hpp>
#include <shapesac/testing/shape_scenes.hpp>

#include <rapidcheck.h>

namespace shapesac::testing::gen {

/// A random cylinder scene: inlier share in [min_share, max_share], noise up
/// to max_noise, the visible arc in [min_arc, max_arc] radians.
inline rc::Gen<CylinderScene> cylinder_scene(std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9,
                                             double max_noise = 0.002, double min_arc = 3.14159265358979323846,
                                             double max_arc = 2.0 * 3.14159265358979323846) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        CylinderSceneSpec spec;
        spec.points = points;
        spec.inlier_share = rng.uniform(min_share, max_share);
        spec.noise_sigma = rng.uniform(0.0, max_noise);
        spec.visible_arc = rng.uniform(min_arc, max_arc);
        return make_random_cylinder_scene(rng, spec);
    });
}

namespace detail {
/// The spec both box generators draw: inlier share and noise from their ranges.
inline BoxSceneSpec random_box_spec(Random& rng, int faces, std::size_t points, double min_share, double max_share, double max_noise) {
    BoxSceneSpec spec;
    spec.points = points;
    spec.faces = faces;
    spec.inlier_share = rng.uniform(min_share, max_share);
    spec.noise_sigma = rng.uniform(0.0, max_noise);
    return spec;
}
}  // namespace detail

/// A random box scene showing `faces` faces (1, 2, 3 or 6).
inline rc::Gen<BoxScene> box_scene(int faces = 3, std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9,
                                   double max_noise = 0.002) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_random_box_scene(rng, detail::random_box_spec(rng, faces, points, min_share, max_share, max_noise));
    });
}

/// A box standing on the table (table frame, z up).
inline rc::Gen<BoxScene> resting_box_scene(int faces = 3, std::size_t points = 2000, double min_share = 0.5, double max_share = 0.9,
                                           double max_noise = 0.002) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        return make_resting_box_scene(rng, detail::random_box_spec(rng, faces, points, min_share, max_share, max_noise));
    });
}

}  // namespace shapesac::testing::gen
