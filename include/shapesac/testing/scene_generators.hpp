// shapesac/testing/scene_generators.hpp — RapidCheck generators for simulated scenes.
//
// For property tests of estimators: "for any tabletop scene, the table is
// found". A scene is drawn from a seed RapidCheck picks (so a failure prints
// the seed and shrinks towards small seeds); scenes are built by
// shapesac::sim's seeded builders, so a reported seed reproduces the scene.
// Needs RapidCheck (test code only; nothing in include/ outside testing/ uses it).
#pragma once

#include <shapesac/sim/lidar_scene.hpp>
#include <shapesac/sim/tabletop_scene.hpp>

#include <rapidcheck.h>

#include <cstdint>

namespace shapesac::testing {

/// A tabletop room (papers 000 / 003) with `params`.
inline rc::Gen<sim::TabletopScene> gen_tabletop_scene(const sim::TabletopParams& params = {}) {
    params.validate();
    return rc::gen::map(rc::gen::arbitrary<std::uint64_t>(), [params](std::uint64_t seed) {
        Random rng(seed);
        return sim::make_tabletop_scene(rng, params);
    });
}

/// One of paper 002's environments A - H (any of them) with a rolling sequence.
inline rc::Gen<sim::LidarSequence> gen_lidar_sequence(const sim::LidarSequenceParams& params = {}) {
    params.validate();
    return rc::gen::map(rc::gen::pair(rc::gen::inRange(0, sim::kLidarEnvironmentCount), rc::gen::arbitrary<std::uint64_t>()),
                        [params](const std::pair<int, std::uint64_t>& p) {
                            Random rng(p.second);
                            return sim::make_lidar_sequence(sim::LidarEnvironment(p.first), rng, params);
                        });
}

/// A sequence in one given environment.
inline rc::Gen<sim::LidarSequence> gen_lidar_sequence(sim::LidarEnvironment env, const sim::LidarSequenceParams& params = {}) {
    params.validate();
    return rc::gen::map(rc::gen::arbitrary<std::uint64_t>(), [env, params](std::uint64_t seed) {
        Random rng(seed);
        return sim::make_lidar_sequence(env, rng, params);
    });
}

}  // namespace shapesac::testing

namespace rc {

template <>
struct Arbitrary<shapesac::sim::TabletopScene> {
    static Gen<shapesac::sim::TabletopScene> arbitrary() { return shapesac::testing::gen_tabletop_scene(); }
};

template <>
struct Arbitrary<shapesac::sim::LidarSequence> {
    static Gen<shapesac::sim::LidarSequence> arbitrary() {
        shapesac::sim::LidarSequenceParams p;
        p.frames = 20;
        return shapesac::testing::gen_lidar_sequence(p);
    }
};

}  // namespace rc
