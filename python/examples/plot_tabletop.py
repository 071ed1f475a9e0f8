#!/usr/bin/env python3
"""The table and the objects found on it, drawn over the depth image.

    PYTHONPATH=build/ci/python python3 python/examples/plot_tabletop.py [--frame learn33.pcd] [--out docs/images/python_tabletop.png]

Left: a simulated Kinect frame (shapesac.simulate). Right, when the shared
real frames are there (SHAPESAC_DATA or --frame): an mOSD Kinect frame, its
depth image rebuilt from the organized cloud. Table inliers red, cups and
other cylinders green, boxes blue. Needs Debian python3-matplotlib.
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shapesac  # noqa: E402

COLOURS = {"table": (0.85, 0.15, 0.1), "cup": (0.1, 0.7, 0.2), "cylinder": (0.1, 0.7, 0.2), "box": (0.15, 0.35, 0.9)}


def depth_image(cloud):
    """Metres per pixel (NaN where the sensor saw nothing) from an organized cloud."""
    z = np.full(cloud.width * cloud.height, np.nan, np.float32)
    z[cloud.pixels] = cloud.points[:, 2]
    return z.reshape(cloud.height, cloud.width)


def draw(ax, cloud, title):
    result = shapesac.tabletop_objects(cloud)
    doc = result.to_dict()
    ax.imshow(depth_image(cloud), cmap="gray_r")
    overlay = np.zeros((cloud.height * cloud.width, 4), np.float32)
    overlay[cloud.pixels[result.inliers]] = (*COLOURS["table"], 0.45)
    for obj, points in zip(doc["objects"], result.object_points):
        overlay[cloud.pixels[points]] = (*COLOURS[obj["label"]], 0.85)
        rows, cols = np.divmod(cloud.pixels[points], cloud.width)
        size = f'r {obj["radius"] * 100:.1f} cm' if obj["shape"] == "cylinder" else " x ".join(f"{s * 100:.0f}" for s in obj["size"]) + " cm"
        ax.annotate(f'{obj["label"]}\n{size}', (cols.mean(), rows.min()), color="white", fontsize=7, ha="center", va="bottom",
                    bbox=dict(facecolor=COLOURS[obj["label"]], alpha=0.8, pad=1.5, edgecolor="none"))
    ax.imshow(overlay.reshape(cloud.height, cloud.width, 4))
    n = doc["table"]["normal"] if doc["table"] else None
    table = f"table n = ({n[0]:+.2f}, {n[1]:+.2f}, {n[2]:+.2f}), {doc['table']['inliers']:,} points" if n else "no table"
    ax.set_title(f"{title}\n{table}; {len(doc['objects'])} objects, {doc['time_ms']:.0f} ms", fontsize=8)
    ax.axis("off")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frame", help="an organized PCD (default: mosd-learn/learn33.pcd under SHAPESAC_DATA)")
    ap.add_argument("--out", default="docs/images/python_tabletop.png")
    args = ap.parse_args()
    frame = args.frame
    if frame is None and os.environ.get("SHAPESAC_DATA"):
        frame = str(pathlib.Path(os.environ["SHAPESAC_DATA"]) / "mosd-learn" / "learn33.pcd")
    frames = [(shapesac.simulate(kind="tabletop", seed=1), "simulated Kinect frame (seed 1)")]
    if frame and pathlib.Path(frame).is_file():
        frames.append((shapesac.read(frame), f"mOSD {pathlib.Path(frame).name}"))
    fig, axes = plt.subplots(1, len(frames), figsize=(5 * len(frames), 4.3), squeeze=False)
    for ax, (cloud, title) in zip(axes[0], frames):
        draw(ax, cloud, title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
