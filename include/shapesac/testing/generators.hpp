// shapesac/testing/generators.hpp — RapidCheck generators for property tests
// of estimators (ours and yours): planes, rigid motions, noisy inlier/outlier
// point sets with ground truth. Needs Debian's librapidcheck-dev.
//
//   rc::check("RANSAC finds the plane", [](const shapesac::testing::PlaneScene& s) { ... });
//   RC_ASSERT(...) inside; or draw explicitly with *shapesac::testing::gen::plane_scene(spec).
#pragma once

#include <shapesac/testing/plane_scene.hpp>

#include <rapidcheck.h>

#include <cstdint>

namespace shapesac::testing::gen {

/// A seed for shapesac::Random drawn by RapidCheck (so shrinking works on it).
inline rc::Gen<std::uint64_t> seed() { return rc::gen::arbitrary<std::uint64_t>(); }

/// A uniformly random unit vector.
inline rc::Gen<Eigen::Vector3d> unit_vector() {
    return rc::gen::map(seed(), [](std::uint64_t s) {
        Random rng(s);
        return random_unit_vector(rng);
    });
}

/// A random plane through a point of the cube [-range, range]^3.
inline rc::Gen<Plane<double>> plane(double range = 10.0) {
    return rc::gen::map(seed(), [range](std::uint64_t s) {
        Random rng(s);
        const Eigen::Vector3d p = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * range;
        return Plane<double>::through(p, random_unit_vector(rng));
    });
}

/// A random rigid motion with translations up to `max_translation`.
inline rc::Gen<Eigen::Isometry3d> rigid_motion(double max_translation = 10.0) {
    return rc::gen::map(seed(), [max_translation](std::uint64_t s) {
        Random rng(s);
        return random_rigid_motion(rng, max_translation);
    });
}

/// A noisy plane scene: inlier share and noise drawn from the given ranges.
inline rc::Gen<PlaneScene> plane_scene(std::size_t points = 2000, double min_share = 0.3, double max_share = 0.9,
                                       double max_noise = 0.01) {
    return rc::gen::map(seed(), [=](std::uint64_t s) {
        Random rng(s);
        PlaneSceneSpec spec;
        spec.points = points;
        spec.inlier_share = rng.uniform(min_share, max_share);
        spec.noise_sigma = rng.uniform(0.0, max_noise);
        return make_random_plane_scene(rng, spec);
    });
}

}  // namespace shapesac::testing::gen
