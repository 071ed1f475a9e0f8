"""Fits from several Python threads at once (the GIL is released while each runs) equal the same fits in turn."""
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import shapesac
from conftest import floor_and_wall, plane_scene


def test_concurrent_fits_equal_sequential_ones():
    clouds = [plane_scene(30000, seed=s) for s in range(4)] + [floor_and_wall(30000, seed=s) for s in range(4)]
    jobs = [(c, seed) for c in clouds for seed in (1, 2)]

    def run(job):
        c, seed = job
        r = shapesac.fit(c, seed=seed, threshold=0.01, constraint=shapesac.min_inlier_share(0.1))
        return r.normal.copy(), r.offset, r.inliers.copy()

    sequential = [run(j) for j in jobs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        concurrent = list(pool.map(run, jobs))
    for (n1, d1, i1), (n2, d2, i2) in zip(sequential, concurrent):
        assert np.array_equal(n1, n2) and d1 == d2 and np.array_equal(i1, i2)


def test_concurrent_pipelines_on_one_cloud():
    scene = shapesac.simulate(kind="tabletop", seed=3)
    ref = shapesac.tabletop_objects(scene).to_dict()
    with ThreadPoolExecutor(max_workers=3) as pool:
        docs = list(pool.map(lambda _: shapesac.tabletop_objects(scene).to_dict(), range(3)))
    for d in docs:
        d.pop("time_ms")
        assert d == {k: v for k, v in ref.items() if k != "time_ms"}
