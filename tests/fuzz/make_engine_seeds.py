#!/usr/bin/env python3
"""Writes the seed corpora of the engine fuzzers (fuzz_consensus,
fuzz_hough_region, fuzz_spatial) into tests/fuzz/corpus/<name>/.

Each seed is a header the fuzzer reads first (engine, options; see the
target's LLVMFuzzerTestOneInput), then a point shape of fuzz_input.hpp's
read_points (shape, count, scale index, offset), then a deterministic
pseudo-random tail the fuzzer reads as coordinates and further options.
One seed per shape and engine, so the short CI run starts from every case
issue 12 names (raw floats, all equal, collinear, duplicates, planes,
cylinders, boxes). Deterministic: rerunning rewrites the same bytes.

    python3 tests/fuzz/make_engine_seeds.py
"""
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))
SHAPES = ["raw", "bytes", "equal", "collinear", "duplicates", "plane", "cylinder", "box"]
SCALE_ONE = 6  # index of 1.0 in fuzz::Input::scale()


def points_header(shape, count, scale=SCALE_ONE):
    # shape, count (low byte, then the 256 flag), scale, offset x y z (0 = none)
    return [shape, count % 256, count // 256, scale, 0, 0, 0]


def tail(rng, length):
    return [rng.randrange(256) for _ in range(length)]


def write(name, seeds):
    folder = os.path.join(HERE, "corpus", name)
    os.makedirs(folder, exist_ok=True)
    for label, data in seeds:
        with open(os.path.join(folder, label + ".bin"), "wb") as f:
            f.write(bytes(data))


def consensus(rng):
    seeds = []
    for shape, shape_name in enumerate(SHAPES):
        for model in range(5):
            if (shape + model) % 2:  # half the grid keeps the corpus small
                continue
            # threshold 0.05, confidence 0.99, 64 iterations, 1 thread, no budget, checked cloud, good quality
            header = [4, 0, 63, 0, 0, 0, 0]
            # model, estimator (shape mod 5), seed, LO on odd shapes, no constraint, min inliers, axis z, 20 degrees
            header += [model, shape % 5, shape, shape % 2, 0, 3, 0, 0, 127, 20]
            count = 40 if model >= 3 else 24
            body = points_header(shape, count) + tail(rng, 12 * count + 16)
            seeds.append((f"{shape_name}-model{model}", header + body))
    # threads and a deadline; a raw view with NaN
    plane_lo = [0, 1, 7, 1, 2, 3, 0, 0, 127, 20]  # MSAC plane, LO, normal within 20 degrees of z
    seeds.append(("threads", [4, 0, 200, 2, 0, 0, 0] + plane_lo + points_header(5, 120) + tail(rng, 900)))
    seeds.append(("deadline", [4, 0, 200, 0, 2, 0, 0] + plane_lo + points_header(5, 120) + tail(rng, 900)))
    seeds.append(("unchecked-nan", [4, 0, 63, 0, 0, 1, 0] + plane_lo + points_header(0, 16) + tail(rng, 260)))
    seeds.append(("prosac-cylinder", [4, 0, 63, 0, 0, 0, 0] + [1, 4, 1, 0, 0, 0, 0, 0, 0, 0] + points_header(6, 80) + tail(rng, 400)))
    return seeds


def hough_region(rng):
    seeds = []
    for engine in range(5):
        for shape, shape_name in enumerate(SHAPES):
            if (engine + shape) % 2:
                continue
            count = 64 if engine >= 3 else 96
            body = points_header(shape, count) + tail(rng, 12 * count + 40)
            seeds.append((f"engine{engine}-{shape_name}", [engine, 0] + body))
    return seeds


def spatial(rng):
    seeds = []
    for tool in range(5):
        for shape, shape_name in enumerate(SHAPES):
            if (tool + shape) % 2:
                continue
            count = 64
            body = points_header(shape, count) + tail(rng, 12 * count + 40)
            seeds.append((f"tool{tool}-{shape_name}", [tool, tool % 2] + body))
    return seeds


def main():
    rng = random.Random(20261213)
    write("consensus", consensus(rng))
    write("hough_region", hough_region(rng))
    write("spatial", spatial(rng))


if __name__ == "__main__":
    main()
