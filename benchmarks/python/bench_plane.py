#!/usr/bin/env python3
"""One plane in a 300,000-point cloud: shapesac beside Open3D and python-pcl.

    PYTHONPATH=build/ci/python OMP_NUM_THREADS=1 python3 benchmarks/python/bench_plane.py [--runs 20] [--markdown]

Every library gets the same float64 N x 3 NumPy array (NumPy's default
dtype), the same inlier threshold, confidence and iteration cap, and its
conversion from that array is inside the timed call: Open3D's Vector3dVector,
python-pcl's float32 PointCloud, shapesac's one float64 -> float32 conversion.
Reported: the median wall and CPU time per call (CPU: the whole process,
all threads, so that a machine shared with other jobs and Open3D's OpenMP
threads are both counted fairly) and the inliers the library returned. Open3D and python-pcl are optional, not project
dependencies; on Debian 12:

    sudo apt-get install python3-open3d python3-pcl

A library that is not installed is reported as such.
"""
import argparse
import os
import platform
import statistics
import time

import numpy as np

import shapesac

THRESHOLD = 0.02      # metres: ~3 sigma of a Kinect's depth noise at 1.5 m (as docs/performance.md)
CONFIDENCE = 0.99     # the stopping confidence every library is given
MAX_ITERATIONS = 1000  # the same hypothesis cap for all


def scene(kind, n=300_000):
    """The benchmark's float64 N x 3 array (C order, NumPy's default).

    camera: a simulated Kinect v1 tabletop frame (shapesac.simulate, seed 1),
    its first 300,000 valid points in pixel order: table, objects, floor and
    walls, as a depth camera sees them. synthetic: a tilted 2 x 2 m plane with
    3 mm noise holding 60 % of the points, uniform outliers in a 2 m cube."""
    if kind == "camera":
        return np.ascontiguousarray(shapesac.simulate(kind="tabletop", seed=1).points[:n], dtype=np.float64)
    rng = np.random.default_rng(0)
    k = int(n * 0.6)
    uv = rng.uniform(-1, 1, (k, 2))
    normal = np.array([0.1, -0.8, -0.55])
    normal /= np.linalg.norm(normal)
    u = np.cross(normal, [1.0, 0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    plane = np.array([0, 0.4, 1.2]) + uv[:, :1] * u + uv[:, 1:] * v + rng.normal(0, 0.003, (k, 1)) * normal
    outliers = rng.uniform([-1, -0.6, 0.2], [1, 1.4, 2.2], (n - k, 3))
    points = np.vstack([plane, outliers])
    rng.shuffle(points)
    return points


def measure(fn):
    """(wall ms, CPU ms of the whole process, all threads, result) of one call."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return (time.perf_counter() - w) * 1e3, (time.process_time() - c) * 1e3, out


def run_shapesac(points, engine="msac"):
    return len(shapesac.fit(points, engine=engine, threshold=THRESHOLD, confidence=CONFIDENCE, max_iterations=MAX_ITERATIONS, seed=1).inliers)


def open3d_runner():
    try:
        import open3d as o3d
    except ImportError:
        return None, "not installed (sudo apt-get install python3-open3d)"
    # Open3D 0.16 stops early at `probability`; older releases run the cap.
    has_probability = "probability" in (o3d.geometry.PointCloud.segment_plane.__doc__ or "")

    def run(points):
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        kwargs = dict(distance_threshold=THRESHOLD, ransac_n=3, num_iterations=MAX_ITERATIONS)
        if has_probability:
            kwargs["probability"] = CONFIDENCE
        _, inliers = cloud.segment_plane(**kwargs)
        return len(inliers)

    return run, f"Open3D {o3d.__version__} segment_plane" + ("" if has_probability else " (no confidence parameter: runs the cap)")


def pcl_runner():
    try:
        import pcl
    except ImportError:
        return None, "not installed (sudo apt-get install python3-pcl)"

    def run(points):
        cloud = pcl.PointCloud(points.astype(np.float32))
        seg = cloud.make_segmenter()
        seg.set_model_type(pcl.SACMODEL_PLANE)
        seg.set_method_type(pcl.SAC_RANSAC)
        seg.set_distance_threshold(THRESHOLD)
        if hasattr(seg, "set_MaxIterations"):
            seg.set_MaxIterations(MAX_ITERATIONS)
        elif hasattr(seg, "set_max_iterations"):
            seg.set_max_iterations(MAX_ITERATIONS)
        inliers, _ = seg.segment()
        return len(inliers)

    return run, "python-pcl SACSegmentation (RANSAC, PCL's probability 0.99)"


def machine():
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, Python {platform.python_version()}, NumPy {np.__version__}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=20, help="rounds (median reported); the peers run every 4th round; default 20")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    ap.add_argument("--scene", choices=("camera", "synthetic"), default="camera", help="the 300k-point array (default camera)")
    args = ap.parse_args()
    points = scene(args.scene)
    f32 = points.astype(np.float32)
    f32_columns = np.asfortranarray(f32)
    rows = [
        ("shapesac `fit` MSAC, float64 array (converted once)", lambda: run_shapesac(points), 1),
        ("shapesac `fit` MSAC, float32 array in place (C order)", lambda: run_shapesac(f32), 1),
        ("shapesac `fit` MSAC, float32 array in place (Fortran order)", lambda: run_shapesac(f32_columns), 1),
        ("shapesac `fit` RANSAC, float64 array (converted once)", lambda: run_shapesac(points, "ransac"), 1),
    ]
    missing = []
    for make in (open3d_runner, pcl_runner):
        run, name = make()
        if run is None:
            missing.append(name)
        else:
            rows.append((name, (lambda r: lambda: r(points))(run), 4))
    # Rounds interleave the libraries, so that a machine shared with other
    # jobs slows them alike.
    samples = {name: [] for name, _, _ in rows}
    for k in range(args.runs):
        for name, fn, every in rows:
            if k % every == 0:
                samples[name].append(measure(fn))
    print(f"plane in {len(points):,} points ({args.scene} scene), threshold {THRESHOLD} m, confidence {CONFIDENCE}, "
          f"at most {MAX_ITERATIONS} iterations; median over the calls, conversion from the NumPy array included; "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")
    print(f"machine: {machine()}")
    ours = statistics.median(c for _, c, _ in samples[rows[0][0]])
    if args.markdown:
        print("\n| library and call | wall ms per call | CPU ms per call | inliers | CPU time vs the first row |\n|---|---:|---:|---:|---:|")
    for name, _, _ in rows:
        wall = statistics.median(w for w, _, _ in samples[name])
        cpu = statistics.median(c for _, c, _ in samples[name])
        n = samples[name][-1][2]
        ratio = f"{cpu / ours:.1f}x"
        if args.markdown:
            print(f"| {name} | {wall:.1f} | {cpu:.1f} | {n:,} | {ratio} |")
        else:
            print(f"{name:64s} {wall:9.1f} ms wall {cpu:9.1f} ms CPU {n:9,d} inliers  {ratio}")
    for name in missing:
        print(name)


if __name__ == "__main__":
    main()
