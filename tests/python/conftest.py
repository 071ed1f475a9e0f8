"""Shared fixtures of the Python module's tests.

Run by CTest (test "python/pytest"), which sets PYTHONPATH to the built
module, SHAPESAC_DATA to the real frames (tests that need them skip when the
folder is absent) and SHAPESAC_CLI to the `shapesac` tool (the equality tests
compare with its JSON and skip without it).
"""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import shapesac


@pytest.fixture(scope="session")
def data_dir():
    d = os.environ.get("SHAPESAC_DATA", "")
    if not d or not pathlib.Path(d).is_dir():
        pytest.skip(f"real frames not found (SHAPESAC_DATA={d!r}); see the data folder's MANIFEST.md")
    return pathlib.Path(d)


def real_file(data_dir, relative):
    p = data_dir / relative
    if not p.is_file():
        pytest.skip(f"{p} is absent")
    return p


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("SHAPESAC_CLI", "")
    if not exe or not os.access(exe, os.X_OK):
        pytest.skip("the shapesac tool is not built (SHAPESAC_CLI unset)")

    def run(*args):
        out = subprocess.run([exe, *map(str, args), "--json"], check=True, capture_output=True, text=True)
        return json.loads(out.stdout.splitlines()[0])

    return run


def plane_scene(n=20000, outliers=0.3, seed=0, noise=0.003):
    """A 2 x 2 m floor (z = 0.5, normal +z) with a share of uniform outliers, float32 N x 3."""
    rng = np.random.default_rng(seed)
    p = np.empty((n, 3), np.float32)
    p[:, :2] = rng.uniform(-1, 1, (n, 2))
    p[:, 2] = 0.5 + rng.normal(0, noise, n)
    k = int(n * outliers)
    p[:k] = rng.uniform(-1, 1, (k, 3))
    return p


def floor_and_wall(n=20000, seed=1):
    """Floor z = 0 (60 % of the points) and a wall x = 1 (40 %): two planes to choose between."""
    rng = np.random.default_rng(seed)
    nf = int(n * 0.6)
    floor = np.column_stack([rng.uniform(-1, 1, nf), rng.uniform(-1, 1, nf), rng.normal(0, 0.002, nf)])
    nw = n - nf
    wall = np.column_stack([1 + rng.normal(0, 0.002, nw), rng.uniform(-1, 1, nw), rng.uniform(0.05, 1, nw)])
    return np.vstack([floor, wall]).astype(np.float32)


def write_ply(path, points, normals=None):
    """Binary little-endian PLY of float32 x y z (and nx ny nz): the bytes the arrays hold."""
    points = np.ascontiguousarray(points, dtype="<f4")
    cols = [points]
    props = "property float x\nproperty float y\nproperty float z\n"
    if normals is not None:
        cols.append(np.ascontiguousarray(normals, dtype="<f4"))
        props += "property float nx\nproperty float ny\nproperty float nz\n"
    body = np.hstack(cols).astype("<f4").tobytes()
    header = f"ply\nformat binary_little_endian 1.0\nelement vertex {len(points)}\n{props}end_header\n"
    pathlib.Path(path).write_bytes(header.encode() + body)


def same_document(a, b, ignore=("input", "time_ms", "total_ms")):
    """Two JSON documents equal except for timings and the input's name."""
    strip = lambda d: {k: v for k, v in d.items() if k not in ignore}
    assert strip(a) == strip(b)
