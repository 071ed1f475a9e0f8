"""Constraints composed with &, | and ~ steer the engine between two planes."""
import numpy as np
import pytest

import shapesac
from conftest import floor_and_wall

UP = (0, 0, 1)
SIDE = (1, 0, 0)


def dominant_axis(r):
    return int(np.argmax(np.abs(r.normal)))


@pytest.fixture(scope="module")
def scene():
    return floor_and_wall()


def test_without_constraint_the_larger_plane_wins(scene):
    assert dominant_axis(shapesac.fit(scene, threshold=0.01)) == 2


def test_and_or_not(scene):
    within_up = shapesac.normal_within_deg(UP, 10)
    within_side = shapesac.normal_within_deg(SIDE, 10)
    assert dominant_axis(shapesac.fit(scene, threshold=0.01, constraint=within_side)) == 0
    assert dominant_axis(shapesac.fit(scene, threshold=0.01, constraint=~within_up)) == 0
    assert dominant_axis(shapesac.fit(scene, threshold=0.01, constraint=within_side | shapesac.normal_within_deg((0, 1, 0), 10))) == 0
    # The floor is 0 m along +z from the sensor: a height window that excludes it leaves the wall.
    wall_only = within_side & shapesac.plane_distance_range(0.9, 1.1)
    r = shapesac.fit(scene, threshold=0.01, constraint=wall_only)
    assert dominant_axis(r) == 0 and abs(abs(r.offset) - 1) < 0.01
    none = within_up & shapesac.plane_height_range(UP, 0.5, 0.8)
    r = shapesac.fit(scene, threshold=0.01, constraint=none)
    assert not r.found and r.stop_reason == "no_valid_model" and r.message
    # Consensus-stage constraints: more inliers than the cloud has points (every
    # hypothesis is scored and refused, so a small cap keeps it quick).
    r = shapesac.fit(scene, threshold=0.01, max_iterations=100, constraint=shapesac.min_inliers(len(scene) + 1))
    assert not r.found
    r = shapesac.fit(scene, threshold=0.01, constraint=shapesac.min_inlier_share(0.5) & within_up)
    assert r.found and dominant_axis(r) == 2
    # A wall holds 40 % of the points: "at least half" leaves only the floor, negated only the wall.
    r = shapesac.fit(scene, threshold=0.01, constraint=~shapesac.min_inlier_share(0.5))
    assert r.found and dominant_axis(r) == 0


def test_repr_and_bad_constraints():
    c = shapesac.normal_within_deg(UP, 15) & shapesac.plane_height_range((0, 1, 0), 0.4, 1.2) | ~shapesac.min_inliers(10)
    assert repr(c) == ("((normal_within_deg((0.000, 0.000, 1.000), 15.00) & plane_height_range((0.000, 1.000, 0.000), 0.400, 1.200))"
                       " | ~min_inliers(10))")
    with pytest.raises(ValueError, match="max angle must be in"):
        shapesac.normal_within_deg(UP, 120)
    with pytest.raises(ValueError, match="axis must be finite and non-zero"):
        shapesac.normal_within_deg((0, 0, 0), 10)
    with pytest.raises(ValueError, match="RadiusRange"):
        shapesac.radius_range(0.2, 0.1)
    with pytest.raises(ValueError, match="applies to model cylinder, not plane"):
        shapesac.fit(floor_and_wall(2000), constraint=shapesac.radius_range(0.01, 0.1))
    with pytest.raises(TypeError):
        shapesac.normal_within_deg(UP, 10) & 3
