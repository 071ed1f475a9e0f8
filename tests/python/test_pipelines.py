"""The three pipelines on the shared real frames (skipped without them) and on simulated
frames; their documents equal the shapesac tool's JSON for the same file."""
import numpy as np
import pytest

import shapesac
from conftest import real_file, same_document

TUM_INTRINSICS = (525.0, 525.0, 319.5, 239.5)
TUM_SCALE = 1 / 5000


def test_table_plane_on_a_simulated_frame_matches_its_truth():
    scene = shapesac.simulate(kind="tabletop", seed=1)
    up = -np.array(scene.truth["gravity"])  # the table is level: its normal is -gravity
    r = shapesac.table_plane(scene)
    assert r.table is not None and r.kind == "TablePlane"
    n = np.array(r.table["normal"])
    assert np.degrees(np.arccos(min(1.0, abs(n @ up)))) < 2.0
    assert len(r.inliers) == r.table["inliers"] and "TablePlane(" in repr(r)
    # The depth image gives the same table as the cloud rendered from it.
    by_depth = shapesac.table_plane(scene.depth, intrinsics=scene.intrinsics)
    assert by_depth.table["inliers"] > 0.9 * r.table["inliers"]


def test_tabletop_objects_on_a_simulated_frame():
    scene = shapesac.simulate(kind="tabletop", seed=1)
    r = shapesac.tabletop_objects(scene)
    d = r.to_dict()
    assert set(d) >= {"table", "objects", "regions", "time_ms"}
    assert len(r.object_points) == len(d["objects"]) >= 1
    for o, pts in zip(d["objects"], r.object_points):
        assert o["label"] in ("cup", "box", "cylinder") and o["points"] == len(pts)
        assert set(o) >= {"label", "shape", "center", "height", "support", "cut_at_crop", "points", "inlier_share"}
        assert isinstance(o["cut_at_crop"], bool)


def test_ground_normal_on_a_simulated_lidar_frame():
    scene = shapesac.simulate(kind="lidar", seed=1)
    r = shapesac.ground_normal(scene)
    assert not r.failed and r.reference == "sensor_z" and r.method == "ransac"
    assert r.to_dict()["inliers"] == r.inliers > 0
    tracked = shapesac.ground_normal(scene, prev_normal=r.normal)
    assert tracked.reference == "previous_normal"
    assert shapesac.ground_normal(scene, gravity=(0, 0, -1)).reference == "gravity"
    with pytest.raises(ValueError, match="prev_normal must be"):
        shapesac.ground_normal(scene, prev_normal=(0, 1))


def test_table_on_real_frames_equals_the_tool(data_dir, cli):
    learn = real_file(data_dir, "mosd-learn/learn0.pcd")
    cloud = shapesac.read(str(learn))
    r = shapesac.table_plane(cloud)
    assert r.table is not None and len(r.inliers) == r.table["inliers"]
    same_document(r.to_dict(), cli("table", learn))
    tum = real_file(data_dir, "tum/TUM_depth.png")
    doc = cli("table", tum, "--intrinsics", ",".join(map(str, TUM_INTRINSICS)), "--depth-scale", TUM_SCALE)
    frame = shapesac.read(str(tum), intrinsics=TUM_INTRINSICS, depth_scale=TUM_SCALE)
    same_document(shapesac.table_plane(frame).to_dict(), doc)
    # The depth image as an array gives the same table as the file.
    same_document(shapesac.table_plane(frame.depth, intrinsics=TUM_INTRINSICS, depth_scale=TUM_SCALE).to_dict(), doc)


@pytest.mark.parametrize("scene", ["learn5.pcd", "learn36.pcd"])
def test_objects_on_real_frames_equal_the_tool(data_dir, cli, scene):
    f = real_file(data_dir, f"mosd-learn/{scene}")
    r = shapesac.tabletop_objects(shapesac.read(str(f)))
    same_document(r.to_dict(), cli("objects", f))
    assert len(r.to_dict()["objects"]) >= 1
    # Each unidentified object (learn36's bowl) comes with its points, none of them an object's.
    d = r.to_dict()
    assert len(r.unidentified_points) == len(d["unidentified"])
    taken = set(np.concatenate(r.object_points).tolist())
    for u, pts in zip(d["unidentified"], r.unidentified_points):
        assert u["label"] == "unidentified" and u["support"] == "table"
        assert len(pts) == u["points"] > 0 and not taken.intersection(pts.tolist())
    if scene == "learn36.pcd":
        assert len(d["unidentified"]) == 1


def test_ground_on_kitti_equals_the_tool(data_dir, cli):
    # A car's roof-mounted Velodyne, 1.75 m up: it sees no road within ~5 m (docs/cli.md).
    f = real_file(data_dir, "kitti/velodyne/000000.bin")
    r = shapesac.ground_normal(shapesac.read(str(f)), sphere_radius=1.75, subcloud_radius=12, subcloud_height=0.3)
    same_document(r.to_dict(), cli("ground", f, "--sphere-radius", 1.75, "--subcloud-radius", 12, "--subcloud-height", 0.3))
    # AVOD's road plane for this frame: n = (-0.0145, -0.0058, 0.9999).
    road = np.array([-0.0145, -0.0058, 0.9999]) / np.linalg.norm([-0.0145, -0.0058, 0.9999])
    assert not r.failed and np.degrees(np.arccos(min(1.0, abs(np.dot(r.normal, road))))) < 3.0


def test_pipelines_on_arrays_equal_those_on_clouds(data_dir):
    f = real_file(data_dir, "mosd-learn/learn0.pcd")
    cloud = shapesac.read(str(f))
    image = np.full((cloud.height * cloud.width, 3), np.nan, np.float32)
    image[cloud.pixels] = cloud.points
    by_array = shapesac.table_plane(image.reshape(cloud.height, cloud.width, 3))
    by_cloud = shapesac.table_plane(cloud)
    same_document(by_array.to_dict(), by_cloud.to_dict())
    assert np.array_equal(by_array.inliers, cloud.pixels[by_cloud.inliers])  # array input: pixel indices
