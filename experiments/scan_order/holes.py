#!/usr/bin/env python3
"""The network's input holes (run.sh): the share of empty pixels in each row of the sparse 16 x 128
image of real KITTI 00 frames 10, 20, 30 and 40 (kitti-00-frames-0-49) by elevation (`hdl64`) and
by laser (`hdl64-rings`), and of the simulated test sequence 09's frames 10, 100 and 200
(`sim-hdl64`); and, by laser on the full 64-row image, the elevation spread of each laser's
pixels (the 5th to the 95th percentile, degrees). Uses `glidr project`; standard library only.

    holes.py GLIDR KITTI_SEQUENCE TOWN_SEQUENCE > results/holes.json
"""
import ast
import json
import math
import struct
import subprocess
import sys
import tempfile
from pathlib import Path


def load_npy(path):
    """A float32 [3, H, W] .npy as (H, W, x, y, z lists)."""
    data = path.read_bytes()
    header_len = struct.unpack("<H", data[8:10])[0]
    header = ast.literal_eval(data[10:10 + header_len].decode())  # numpy's own dict literal
    _, height, width = header["shape"]
    n = 3 * height * width
    values = struct.unpack(f"<{n}f", data[10 + header_len:10 + header_len + 4 * n])
    plane = height * width
    return height, width, values[:plane], values[plane:2 * plane], values[2 * plane:]


def project(glidr, scan, sensor, out, sparse):
    flags = ["--col-stride", "8", "--beam-stride", "4"] if sparse else []
    subprocess.run([glidr, "project", "--in", str(scan), "--sensor", sensor, *flags, "--out", str(out)], check=True,
                   capture_output=True)
    return load_npy(out)


def empty_rows(image):
    height, width, x, y, z = image
    return [sum(1 for c in range(width) if x[r * width + c] == 0 and y[r * width + c] == 0 and z[r * width + c] == 0) / width
            for r in range(height)]


def spreads(image):
    height, width, x, y, z = image
    out = []
    for r in range(height):
        e = sorted(math.degrees(math.atan2(z[p], math.hypot(x[p], y[p])))
                   for p in range(r * width, (r + 1) * width) if x[p] or y[p] or z[p])
        out.append(e[int(0.95 * (len(e) - 1))] - e[int(0.05 * (len(e) - 1))] if len(e) > 20 else None)
    return out


def main(glidr, kitti, town):
    result = {"real": {}, "simulated": {}}
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "image.npy"
        for frame in ("000010", "000020", "000030", "000040"):
            scan = Path(kitti) / "velodyne" / f"{frame}.bin"
            result["real"][frame] = {sensor: empty_rows(project(glidr, scan, sensor, out, True)) for sensor in ("hdl64", "hdl64-rings")}
            result["real"][frame]["laser_spread_deg"] = spreads(project(glidr, scan, "hdl64-rings", out, False))
        for frame in ("000010", "000100", "000200"):
            scan = Path(town) / "velodyne" / f"{frame}.bin"
            result["simulated"][frame] = {"sim-hdl64": empty_rows(project(glidr, scan, "sim-hdl64", out, True))}
    json.dump(result, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
