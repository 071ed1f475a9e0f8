"""Hostile arrays and arguments: clear exceptions, never a crash; NaN rows dropped and counted."""
import numpy as np
import pytest

import shapesac
from conftest import plane_scene


def test_nan_and_inf_rows_are_dropped_counted_and_indices_stay_the_callers():
    p = plane_scene(5000)
    bad = p.copy()
    bad[::7] = np.nan
    bad[3, 1] = np.inf
    r = shapesac.fit(bad, seed=2)
    dropped = len(range(0, 5000, 7)) + 1
    assert r.found and r.dropped_non_finite == dropped and r.to_dict()["dropped_non_finite"] == dropped
    assert np.all(np.isfinite(bad[r.inliers]))
    # The same fit as on the finite rows alone, its indices mapped back to the caller's rows.
    keep = np.flatnonzero(np.all(np.isfinite(bad), axis=1))
    ref = shapesac.fit(bad[keep], seed=2)
    assert np.array_equal(keep[ref.inliers], r.inliers) and np.array_equal(ref.normal, r.normal)
    only_nan = np.full((10, 3), np.nan, np.float32)
    r = shapesac.fit(only_nan)
    assert not r.found and r.stop_reason == "too_few_points" and r.dropped_non_finite == 10


def test_empty_and_single_point():
    with pytest.raises(ValueError, match="points is empty"):
        shapesac.fit(np.empty((0, 3), np.float32))
    r = shapesac.fit(np.zeros((1, 3), np.float32))
    assert not r.found and r.stop_reason == "too_few_points" and r.message
    for model, sample in (("cylinder", 2), ("cuboid", 6)):  # normals cannot be estimated from one point: the engine says why
        r = shapesac.fit(np.zeros((1, 3), np.float32), model=model)
        assert not r.found and r.stop_reason == "too_few_points" and f"needs {sample}" in r.message


def test_non_contiguous_views_are_seen_in_place_with_the_same_result():
    p = plane_scene(6000)
    ref = shapesac.fit(p, seed=4)
    wide = np.zeros((6000, 5), np.float32)
    wide[:, 1:4] = p
    twice = np.repeat(p, 2, axis=0)
    for view in (wide[:, 1:4], twice[::2], np.asfortranarray(p), p[::-1][::-1]):
        assert not view.flags.c_contiguous or view is not p
        r = shapesac.fit(view, seed=4)
        assert np.array_equal(r.normal, ref.normal) and np.array_equal(r.inliers, ref.inliers)
    # Reversed rows: copied (negative strides), same plane, indices into the reversed view.
    r = shapesac.fit(p[::-1], seed=4)
    assert r.found and len(r.inliers) > 0.6 * 6000


def test_float64_is_converted_once_to_the_same_fit_and_out_of_range_rows_are_dropped():
    p = plane_scene(6000)
    ref = shapesac.fit(p, seed=4)  # float32, C order: read in place through strides
    p64 = p.astype(np.float64)
    for view in (p64, np.asfortranarray(p64), p64[::-1][::-1], np.repeat(p64, 2, axis=0)[::2]):
        r = shapesac.fit(view, seed=4)
        assert np.array_equal(r.normal, ref.normal) and np.array_equal(r.inliers, ref.inliers)
        # Columns (moments) and strided rows (the inlier list) give the same covariance.
        assert np.allclose(r.covariance, ref.covariance, rtol=1e-3, atol=1e-3 * np.abs(ref.covariance).max())
    far = p64.copy()
    far[5] = (1e300, 0.0, 0.0)  # beyond float32's range: +inf, dropped as non-finite
    far[9, 2] = -1e39
    r = shapesac.fit(far, seed=4)
    assert r.found and r.dropped_non_finite == 2 and 5 not in r.inliers and 9 not in r.inliers


def test_organized_image_input():
    p = plane_scene(4800).reshape(60, 80, 3)
    p[0, :] = np.nan
    r = shapesac.fit(p, seed=1)
    assert r.found and r.dropped_non_finite == 80 and r.inliers.min() >= 80  # flat pixel indices
    transposed = np.transpose(p, (1, 0, 2))  # pixel axes that do not collapse into one stride: copied once
    assert shapesac.fit(transposed, seed=1).found


def test_ten_million_points_in_place():
    # A 1000-point floor repeated: 120 MB seen in place (no copy: the rows are
    # finite). The constraint refuses every hypothesis before scoring, so the
    # test costs the finiteness pass and the samples, not 10^7-point scoring.
    tile = np.column_stack([np.linspace(-1, 1, 1000), np.linspace(1, -1, 1000) ** 3, np.full(1000, 0.25)]).astype(np.float32)
    p = np.tile(tile, (10_000, 1))
    assert p.shape == (10_000_000, 3)
    r = shapesac.fit(p, max_iterations=50, constraint=shapesac.normal_within_deg((1, 0, 0), 1))
    assert not r.found and r.stop_reason == "no_valid_model" and r.dropped_non_finite == 0 and r.iterations == 50
    p[-1] = np.nan  # the last row is read too: dropped and counted
    r = shapesac.fit(p[-1000:], max_iterations=50)
    assert r.dropped_non_finite == 1


@pytest.mark.parametrize(
    "array, message",
    [
        (np.zeros((10, 3), np.int64), "float32 or float64 \\(got int64\\)"),
        (np.zeros((10, 3), np.complex64), "float32 or float64"),
        (np.zeros((10, 3), bool), "float32 or float64"),
        (np.zeros((10, 2), np.float32), "N x 3 or H x W x 3 array \\(got shape \\(10, 2\\)\\)"),
        (np.zeros(30, np.float32), "got shape \\(30,\\)"),
        (np.zeros((2, 3, 4, 3), np.float32), "N x 3 or H x W x 3"),
        ([[0.0, 0.0, 0.0]] * 5, "must be a NumPy array"),
    ],
)
def test_wrong_dtypes_and_shapes(array, message):
    with pytest.raises(ValueError, match=message):
        shapesac.fit(array)


def test_bad_arguments_carry_the_library_message():
    p = plane_scene(1000)
    with pytest.raises(ValueError, match="threshold must be a finite distance > 0"):
        shapesac.fit(p, threshold=-0.01)
    with pytest.raises(ValueError, match="confidence must be in \\(0, 1\\)"):
        shapesac.fit(p, confidence=1.5)
    with pytest.raises(ValueError, match="unknown estimator 'foo'"):
        shapesac.fit(p, engine="foo")
    with pytest.raises(ValueError, match="unknown model 'sphere'"):
        shapesac.fit(p, model="sphere")
    with pytest.raises(ValueError, match="threads must be >= 1"):
        shapesac.fit(p, threads=0)
    with pytest.raises(ValueError, match="normals have 5 rows but points have 1000"):
        shapesac.fit(p, model="cylinder", normals=np.zeros((5, 3), np.float32))
    with pytest.raises(TypeError):
        shapesac.fit(p, 0.02)  # the second argument is the model's name
    with pytest.raises(TypeError):
        shapesac.fit(p, radius=0.1)


def test_read_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        shapesac.read(str(tmp_path / "missing.pcd"))
    with pytest.raises(ValueError, match="unknown input format '.txt'"):
        shapesac.read(str(tmp_path / "notes.txt"))
    junk = tmp_path / "junk.pcd"
    junk.write_text("this is not a point cloud\n")
    with pytest.raises(OSError, match="junk.pcd"):
        shapesac.read(str(junk))
    with pytest.raises(ValueError, match="unknown dataset kind"):
        shapesac.simulate(kind="moon")
