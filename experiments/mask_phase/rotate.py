#!/usr/bin/env python3
"""A KITTI-layout sequence turned about the sensor's vertical axis, for the mask's sampling-phase
check (run.sh): every STEP-th frame's velodyne/*.bin with each point (x, y) turned by DEG degrees
(z, reflectance and the point order kept), and its labels/*.label copied as they are.

    rotate.py SEQUENCE OUT DEG [STEP]

A turn of a fraction of the sparse image's column (360 / 128 deg) moves every object against the
columns that the network samples, and nothing else: the labels stay the points' own."""
import array
import math
import shutil
import sys
from pathlib import Path


def main(sequence, out, degrees, step):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    frames = sorted((sequence / "velodyne").glob("*.bin"))[::step]
    if not frames:
        sys.exit(f"rotate.py: {sequence}: no velodyne/*.bin")
    (out / "velodyne").mkdir(parents=True)
    (out / "labels").mkdir()
    for frame in frames:
        points = array.array("f")
        points.frombytes(frame.read_bytes())
        if len(points) % 4:
            sys.exit(f"rotate.py: {frame}: {len(points) * 4} bytes, not whole points of 16")
        x, y = points[0::4], points[1::4]
        points[0::4] = array.array("f", [c * a - s * b for a, b in zip(x, y)])
        points[1::4] = array.array("f", [s * a + c * b for a, b in zip(x, y)])
        (out / "velodyne" / frame.name).write_bytes(points.tobytes())
        shutil.copy(sequence / "labels" / (frame.stem + ".label"), out / "labels")


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    main(Path(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]) if len(sys.argv) == 5 else 1)
