#!/usr/bin/env python3
"""One plane in a 300,000-point cloud: shapesac beside Open3D and python-pcl.

    PYTHONPATH=build/ci/python OMP_NUM_THREADS=1 python3 benchmarks/python/bench_plane.py [--runs 20] [--markdown]
        [--scene camera|synthetic|mosd] [--cloud PATH]

Every library gets the same float64 N x 3 NumPy array (NumPy's default
dtype), the same inlier threshold, confidence and iteration cap, and its
conversion from that array is inside the timed call: Open3D's Vector3dVector,
python-pcl's float32 PointCloud, shapesac's one float64 -> float32 conversion.
Each library's timed call follows an untimed call of its own (warm caches).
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


def default_real_cloud():
    """mOSD learn0 (a real Kinect v1 tabletop frame) in ../shared/data/real, or SHAPESAC_DATA."""
    here = os.path.dirname(os.path.abspath(__file__))
    data = os.environ.get("SHAPESAC_DATA", os.path.join(here, "..", "..", "..", "shared", "data", "real"))
    return os.path.join(data, "mosd-learn", "learn0.pcd")


def scene(kind, n=300_000, cloud=None):
    """The benchmark's float64 N x 3 array (C order, NumPy's default).

    camera: a simulated Kinect v1 tabletop frame (shapesac.simulate, seed 1),
    its first 300,000 valid points in pixel order: table, objects, floor and
    walls, as a depth camera sees them. synthetic: a tilted 2 x 2 m plane with
    3 mm noise holding 60 % of the points, uniform outliers in a 2 m cube.
    mosd: a real frame read from `cloud` (default mOSD learn0), all its
    finite points in file order."""
    if kind == "mosd":
        path = cloud or default_real_cloud()
        if not os.path.exists(path):
            raise SystemExit(f"bench_plane.py: {path} is missing (give --cloud PATH, or set SHAPESAC_DATA)")
        return np.ascontiguousarray(shapesac.read(path).points, dtype=np.float64)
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
    ap.add_argument("--runs", type=int, default=20, help="rounds (median reported), each calling every library once; default 20")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    ap.add_argument("--scene", choices=("camera", "synthetic", "mosd"), default="camera",
                    help="the array: a simulated 300k-point camera frame, the synthetic plane, or a real frame (default camera)")
    ap.add_argument("--cloud", help="with --scene mosd: the PCD/PLY to read (default ../shared/data/real/mosd-learn/learn0.pcd)")
    args = ap.parse_args()
    points = scene(args.scene, cloud=args.cloud)
    f32 = points.astype(np.float32)
    f32_columns = np.asfortranarray(f32)
    rows = [
        ("shapesac `fit` MSAC, float64 array (converted once)", lambda: run_shapesac(points)),
        ("shapesac `fit` MSAC, float32 array in place (C order)", lambda: run_shapesac(f32)),
        ("shapesac `fit` MSAC, float32 array in place (Fortran order)", lambda: run_shapesac(f32_columns)),
        ("shapesac `fit` RANSAC, float64 array (converted once)", lambda: run_shapesac(points, "ransac")),
    ]
    missing = []
    for make in (open3d_runner, pcl_runner):
        run, name = make()
        if run is None:
            missing.append(name)
        else:
            rows.append((name, (lambda r: lambda: r(points))(run)))
    # Rounds interleave the libraries, so that a machine shared with other
    # jobs slows them alike. In each round every library's timed call follows
    # an untimed one of its own, so that each is measured warm (its array and
    # its allocations in cache, as Google Benchmark measures), not after
    # another library's calls have evicted them.
    samples = {name: [] for name, _ in rows}
    for _ in range(args.runs):
        for name, fn in rows:
            fn()
            samples[name].append(measure(fn))
    where = f"{args.scene} scene" + (f": {os.path.basename(args.cloud or default_real_cloud())}" if args.scene == "mosd" else "")
    print(f"plane in {len(points):,} points ({where}), threshold {THRESHOLD} m, confidence {CONFIDENCE}, "
          f"at most {MAX_ITERATIONS} iterations; median over the calls, conversion from the NumPy array included; "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")
    print(f"machine: {machine()}")
    ours = statistics.median(c for _, c, _ in samples[rows[0][0]])
    if args.markdown:
        print("\n| library and call | wall ms per call | CPU ms per call | inliers | CPU time vs the first row |\n|---|---:|---:|---:|---:|")
    for name, _ in rows:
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
