"""fit(): models, determinism, equality with the shapesac tool on the same points and seed."""
import numpy as np
import pytest

import shapesac
from conftest import floor_and_wall, plane_scene, same_document, write_ply


def test_plane_found_with_its_parameters():
    p = plane_scene()
    r = shapesac.fit(p, threshold=0.02, seed=3)
    assert r.found and bool(r)
    assert r.model == "plane" and r.stop_reason == "converged" and r.message == ""
    assert abs(abs(r.normal[2]) - 1) < 1e-3 and abs(abs(r.offset) - 0.5) < 2e-3
    assert r.inliers.dtype == np.int64 and np.all(np.diff(r.inliers) > 0)
    # The inliers are the rows within the threshold of the plane.
    d = np.abs(p.astype(np.float64) @ r.normal + r.offset)
    assert len(r.inliers) == np.count_nonzero(d < 0.02)
    assert r.covariance.shape == (4, 4) and np.all(np.isfinite(r.covariance))
    assert r.axis is None and r.center is None
    assert "plane" in repr(r) and "inliers=" in repr(r)


def test_same_seed_same_result_any_order_dtype_and_threads():
    p = plane_scene(seed=5)
    ref = shapesac.fit(p, seed=11)
    for q, threads in ((np.asfortranarray(p), 1), (p.astype(np.float64), 1), (p, 4)):
        r = shapesac.fit(q, seed=11, threads=threads)
        assert np.array_equal(r.normal, ref.normal) and r.offset == ref.offset
        assert np.array_equal(r.inliers, ref.inliers) and r.iterations == ref.iterations
    other = shapesac.fit(p, seed=12)
    assert other.found  # another seed may take another path, but it finds the plane too


def test_to_dict_has_the_tools_keys():
    d = shapesac.fit(plane_scene()).to_dict()
    assert set(d) == {"model", "inliers", "iterations", "stop_reason", "engine", "refiner", "threshold", "time_ms"}
    assert d["threshold"] == 0.02
    assert set(d["model"]) == {"type", "normal", "offset"}


def test_engines_and_deadline():
    p = plane_scene()
    for engine in ("ransac", "msac", "mlesac", "lmeds", "prosac"):
        r = shapesac.fit(p, engine=engine, seed=2)
        assert r.found and r.engine == engine, engine
    r = shapesac.fit(p, time_budget_ms=0.0, max_iterations=10**6)
    assert r.stop_reason in ("deadline", "converged")


def test_cylinder_and_cuboid():
    rng = np.random.default_rng(4)
    t = rng.uniform(0, 2 * np.pi, 6000)
    z = rng.uniform(0, 0.2, 6000)
    cyl = np.column_stack([0.3 + 0.05 * np.cos(t), 0.05 * np.sin(t), z]).astype(np.float32)
    normals = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)]).astype(np.float32)
    for n in (normals, None):  # given, or estimated from 16 neighbours
        r = shapesac.fit(cyl, model="cylinder", threshold=0.005, normals=n, seed=1)
        assert r.found and abs(r.radius - 0.05) < 2e-3, r
        assert abs(abs(r.axis[2]) - 1) < 1e-2 and r.covariance.shape == (5, 5)
    # Three faces of a 0.2 x 0.3 x 0.1 box.
    a = rng.uniform(0, 1, (3, 4000))
    box = np.vstack([
        np.column_stack([a[0] * 0.2, a[1] * 0.3, np.full(4000, 0.1)]),
        np.column_stack([a[0] * 0.2, np.zeros(4000), a[2] * 0.1]),
        np.column_stack([np.full(4000, 0.2), a[1] * 0.3, a[2] * 0.1]),
    ]).astype(np.float32)
    r = shapesac.fit(box, model="cuboid", threshold=0.005, seed=1)
    assert r.found and r.rotation.shape == (3, 3) and r.covariance is None
    assert r.to_dict()["model"]["type"] == "cuboid"


@pytest.mark.parametrize("refiner", ["local_optimization", "none"])
@pytest.mark.parametrize("engine", ["msac", "ransac", "lmeds"])
def test_plane_refiners_equal_the_tools(tmp_path, cli, refiner, engine):
    p = floor_and_wall(seed=3)
    f = tmp_path / "scene.ply"
    write_ply(f, p)
    doc = cli("fit", "--model", "plane", "--refiner", refiner, "--threshold", "0.01", "--seed", 3, "--engine", engine, f)
    for view in (p, np.asfortranarray(p)):  # strided rows and contiguous columns
        r = shapesac.fit(view, threshold=0.01, seed=3, engine=engine, refiner=refiner)
        assert r.refiner == refiner
        same_document(r.to_dict(), doc)


def test_refiner_is_checked():
    p = plane_scene()
    with pytest.raises(ValueError, match="unknown refiner 'lo'"):
        shapesac.fit(p, refiner="lo")
    with pytest.raises(ValueError, match="applies to planes"):
        shapesac.fit(p, model="cuboid", refiner="local_optimization")
    assert shapesac.fit(p, refiner="least_squares").to_dict() | {"time_ms": 0} == shapesac.fit(p).to_dict() | {"time_ms": 0}


@pytest.mark.parametrize("seed", [1, 9])
@pytest.mark.parametrize("engine", ["msac", "ransac", "prosac"])
def test_plane_equals_the_tool(tmp_path, cli, seed, engine):
    p = floor_and_wall(seed=seed)
    f = tmp_path / "scene.ply"
    write_ply(f, p)
    # The library's refiner (one least-squares refit), which the tool takes with --refiner.
    doc = cli("fit", "--model", "plane", "--refiner", "least_squares", "--threshold", "0.01", "--seed", seed, "--engine", engine, f)
    same_document(shapesac.fit(p, threshold=0.01, seed=seed, engine=engine).to_dict(), doc)
    # The file read back, as a Cloud, gives the same document again.
    same_document(shapesac.fit(shapesac.read(str(f)), threshold=0.01, seed=seed, engine=engine).to_dict(), doc)
    same_document(shapesac.fit(np.asfortranarray(p), threshold=0.01, seed=seed, engine=engine).to_dict(), doc)
    # With the tool's --axis constraint, by the operator-built constraint.
    doc = cli("fit", "--model", "plane", "--refiner", "least_squares", "--seed", seed, "--axis", "1,0,0", "--max-angle-deg", "10", "--engine", engine, f)
    r = shapesac.fit(p, seed=seed, engine=engine, constraint=shapesac.normal_within_deg((1, 0, 0), 10))
    same_document(r.to_dict(), doc)
    if engine != "prosac":  # PROSAC's nearest-first order may stop elsewhere on this scene; the tool agrees either way
        assert abs(abs(r.normal[0]) - 1) < 1e-2


def test_cylinder_and_cuboid_equal_the_tool(tmp_path, cli):
    rng = np.random.default_rng(8)
    t = rng.uniform(0, 2 * np.pi, 3000)
    p = np.column_stack([0.04 * np.cos(t), 0.04 * np.sin(t), rng.uniform(0, 0.1, 3000)]).astype(np.float32)
    p += rng.normal(0, 0.0005, p.shape).astype(np.float32)
    f = tmp_path / "mug.ply"
    write_ply(f, p)
    ignore = ("input", "time_ms", "total_ms", "normals", "normals_ms")
    doc = cli("fit", "--model", "cylinder", "--threshold", "0.005", "--radius-min", "0.02", "--radius-max", "0.08", f)
    r = shapesac.fit(p, model="cylinder", threshold=0.005, constraint=shapesac.radius_range(0.02, 0.08))
    same_document(r.to_dict(), doc, ignore)
    doc = cli("fit", "--model", "cuboid", "--threshold", "0.005", "--seed", 4, f)
    same_document(shapesac.fit(p, model="cuboid", threshold=0.005, seed=4).to_dict(), doc, ignore)


@pytest.mark.parametrize("engine", ["magsac", "rht", "lsq"])
def test_own_refinement_engines_equal_the_tool(tmp_path, cli, engine):
    # MAGSAC++, the randomized Hough transform and the least-squares plane
    # through the module and through `shapesac fit --engine`: the same document.
    p = floor_and_wall(seed=5)
    if engine == "lsq":
        p = p[np.abs(p[:, 2]) < 0.01]  # the floor alone: one plane, no outliers, as lsq assumes
    f = tmp_path / "scene.ply"
    write_ply(f, p)
    doc = cli("fit", "--model", "plane", "--threshold", "0.02", "--seed", 7, "--engine", engine, f)
    r = shapesac.fit(p, threshold=0.02, seed=7, engine=engine)
    same_document(r.to_dict(), doc)
    assert r.found and r.engine == engine and r.refiner == doc["refiner"]
    assert len(r.inliers) > 0.5 * len(p)
    if engine == "magsac":
        assert r.sigma is not None and 0 < r.sigma < 0.02
    else:
        assert r.sigma is None


def test_own_refinement_engines_are_checked():
    p = plane_scene()
    with pytest.raises(ValueError, match="unknown estimator 'rhtt'"):
        shapesac.fit(p, engine="rhtt")
    with pytest.raises(ValueError, match="fits planes only"):
        shapesac.fit(p, model="cylinder", engine="rht")
    with pytest.raises(ValueError, match="a cuboid needs a sample-consensus engine"):
        shapesac.fit(p, model="cuboid", engine="lsq")
    with pytest.raises(ValueError, match="takes no constraint"):
        shapesac.fit(p, engine="lsq", constraint=shapesac.normal_within_deg((0, 0, 1), 10))
    for engine in ("magsac", "rht", "lsq"):
        with pytest.raises(ValueError, match="brings its own refinement"):
            shapesac.fit(p, engine=engine, refiner="least_squares")
    # RHT takes the constraint tree as the sample-consensus engines do.
    r = shapesac.fit(p, engine="rht", constraint=shapesac.normal_within_deg((0, 0, 1), 10))
    assert not r.found or abs(abs(r.normal[2]) - 1) < 0.02


def test_least_squares_cylinder_equals_the_tool(tmp_path, cli):
    rng = np.random.default_rng(3)
    t = rng.uniform(0, 2 * np.pi, 2000)
    p = np.column_stack([0.05 * np.cos(t), 0.05 * np.sin(t), rng.uniform(0, 0.2, 2000)]).astype(np.float32)
    f = tmp_path / "can.ply"
    write_ply(f, p)
    ignore = ("input", "time_ms", "total_ms", "normals", "normals_ms")
    doc = cli("fit", "--model", "cylinder", "--engine", "lsq", "--threshold", "0.005", f)
    r = shapesac.fit(p, model="cylinder", engine="lsq", threshold=0.005)
    same_document(r.to_dict(), doc, ignore)
    assert r.found and abs(r.radius - 0.05) < 2e-3 and abs(abs(r.axis[2]) - 1) < 1e-2


def test_plane_covariance_is_that_of_the_fit_whatever_happens_to_the_array_later():
    # float64 (converted into a private copy: the covariance is computed when
    # first read) and float32 in place (computed with the fit): the same matrix,
    # and writing into the caller's array after the fit changes neither.
    p32 = np.asfortranarray(plane_scene(30000, seed=4))
    p64 = p32.astype(np.float64)
    r64 = shapesac.fit(p64, threshold=0.01)
    r32 = shapesac.fit(p32, threshold=0.01)
    p64[:] = 0.0
    p32[:] = 0.0
    assert r64.covariance.shape == (4, 4) and np.all(np.isfinite(r64.covariance))
    assert np.array_equal(r64.covariance, r32.covariance)
    assert r64.covariance is r64.covariance  # computed once
    # Its normal block matches the fit's scatter: sigma^2 / lambda along the plane.
    assert 0 < r64.covariance[0, 0] < 1e-6 and 0 < r64.covariance[3, 3] < 1e-6
