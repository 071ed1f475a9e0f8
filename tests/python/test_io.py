"""read() and simulate(): arrays, fields and ground truth."""
import numpy as np

import shapesac
from conftest import real_file, write_ply


def test_read_ply_written_from_numpy(tmp_path):
    p = np.random.default_rng(0).normal(size=(100, 3)).astype(np.float32)
    n = np.tile(np.float32([0, 0, 1]), (100, 1))
    write_ply(tmp_path / "a.ply", p, n)
    c = shapesac.read(str(tmp_path / "a.ply"))
    assert len(c) == 100 and c.format == "ply" and c.width == 0 and c.pixels is None
    assert np.array_equal(c.points, p) and np.array_equal(c.normals, n)
    assert c.points.dtype == np.float32 and not c.points.flags.writeable  # a view of the cloud, which the engines trust
    assert c.rgb is None and c.label is None and c.depth is None and c.truth is None


def test_real_files_and_their_fields(data_dir):
    mosd = shapesac.read(str(real_file(data_dir, "mosd-learn/learn0.pcd")))
    assert mosd.width == 640 and mosd.height == 480 and mosd.dropped_non_finite > 0
    assert len(mosd) + mosd.dropped_non_finite == 640 * 480
    assert mosd.label.shape == (len(mosd),) and mosd.rgb.shape == (len(mosd), 3) and mosd.rgb.dtype == np.uint8
    assert np.all(np.isfinite(mosd.points)) and mosd.pixels.max() < 640 * 480
    # A Cloud's fit indexes Cloud.points (its pixels through Cloud.pixels).
    r = shapesac.fit(mosd, threshold=0.02)
    assert r.found and r.inliers.max() < len(mosd) and r.dropped_non_finite == mosd.dropped_non_finite
    cyl = shapesac.fit(mosd, model="cylinder", max_iterations=50)
    assert cyl.inliers.size == 0 or cyl.inliers.max() < len(mosd)
    box = shapesac.read(str(real_file(data_dir, "pyransac3d/caixa.ply")))
    assert len(box) == 46370 and box.rgb is not None
    tum = shapesac.read(str(real_file(data_dir, "tum/TUM_depth.png")), depth_scale=1 / 5000)
    assert tum.depth.shape == (480, 640) and tum.depth.dtype == np.uint16 and tum.format == "png"
    kitti = shapesac.read(str(real_file(data_dir, "kitti/velodyne/000000.bin")))
    assert len(kitti) == 115384 and kitti.intensity is not None
    planes = shapesac.read(str(real_file(data_dir, "pcl/sac_plane_test.pcd")))
    assert planes.normals is not None and len(planes) == 3283
    # PCL's unit test: more than 2000 inliers at 3 cm.
    assert len(shapesac.fit(planes, threshold=0.03).inliers) > 2000


def test_simulate_is_deterministic_and_carries_its_truth():
    a = shapesac.simulate(kind="tabletop", seed=7)
    b = shapesac.simulate(kind="tabletop", seed=7)
    assert np.array_equal(a.points, b.points) and a.truth == b.truth
    assert a.width == 640 and a.height == 480 and a.depth.shape == (480, 640)
    assert a.label.shape == (len(a),) and a.truth["kind"] == "tabletop" and "table" in a.truth
    k = a.truth["intrinsics"]
    assert a.intrinsics == (k["fx"], k["fy"], k["cx"], k["cy"])
    lidar = shapesac.simulate(kind="lidar", seed=1)
    assert lidar.depth is None and len(lidar) > 1000
