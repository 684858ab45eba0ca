#!/usr/bin/env python3
"""The ground's roughness in LiDAR scans, real or simulated (issue 16, part 0).

    python3 experiments/sim_realism/ground_stats.py SEQUENCE_FOLDER [--source velodyne|static] [--frames N]

For each scan (velodyne/*.bin with labels/*.label, SemanticKITTI ids), the road points (classes
road 40, parking 44, lane marking 60) between 5 and 30 m are binned into square cells of the
sensor's x-y plane (1, 4 and 10 m); each cell with at least 12 points gets a least-squares plane,
and the figure is the median over cells of the rms distance of its points from that plane, in
cm. At 1 m it is mostly range noise and texture; at 4 and 10 m the undulation and camber of the
road come in. Prints one JSON object. Standard library only.
"""
import argparse
import array
import glob
import json
import math
import os
import statistics

ROAD = {40, 44, 60}


def read_scan(bin_path, label_path):
    xyz = array.array("f")
    with open(bin_path, "rb") as f:
        xyz.frombytes(f.read())
    labels = array.array("I")
    with open(label_path, "rb") as f:
        labels.frombytes(f.read())
    if len(xyz) != 4 * len(labels):
        raise SystemExit(f"{bin_path}: {len(xyz) // 4} points but {len(labels)} labels")
    return [(xyz[4 * i], xyz[4 * i + 1], xyz[4 * i + 2]) for i in range(len(labels)) if labels[i] & 0xFFFF in ROAD]


def plane_rms(points):
    """rms distance from the least-squares plane z = a x + b y + c (3 x 3 normal equations)."""
    n = len(points)
    mx = sum(p[0] for p in points) / n
    my = sum(p[1] for p in points) / n
    mz = sum(p[2] for p in points) / n
    sxx = sum((p[0] - mx) ** 2 for p in points)
    syy = sum((p[1] - my) ** 2 for p in points)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in points)
    sxz = sum((p[0] - mx) * (p[2] - mz) for p in points)
    syz = sum((p[1] - my) * (p[2] - mz) for p in points)
    det = sxx * syy - sxy * sxy
    if abs(det) < 1e-9:
        return None
    a = (sxz * syy - syz * sxy) / det
    b = (syz * sxx - sxz * sxy) / det
    r2 = sum((p[2] - mz - a * (p[0] - mx) - b * (p[1] - my)) ** 2 for p in points) / n
    return math.sqrt(r2 / (1 + a * a + b * b))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("sequence")
    parser.add_argument("--source", default="velodyne", help="velodyne, or static (the simulator's static twin)")
    parser.add_argument("--frames", type=int, default=3)
    args = parser.parse_args()
    root = args.sequence if args.source == "velodyne" else os.path.join(args.sequence, args.source)
    scans = sorted(glob.glob(os.path.join(root, "velodyne", "*.bin")))[: args.frames]
    if not scans:
        raise SystemExit(f"{root}/velodyne: no scans")
    cells = {1.0: [], 4.0: [], 10.0: []}
    for scan in scans:
        label = os.path.join(root, "labels", os.path.basename(scan)[:-4] + ".label")
        road = [p for p in read_scan(scan, label) if 5.0 <= math.hypot(p[0], p[1]) <= 30.0]
        for size, out in cells.items():
            bins = {}
            for p in road:
                bins.setdefault((math.floor(p[0] / size), math.floor(p[1] / size)), []).append(p)
            for members in bins.values():
                if len(members) >= 12:
                    rms = plane_rms(members)
                    if rms is not None:
                        out.append(100 * rms)
    print(json.dumps({"sequence": args.sequence, "frames": len(scans),
                      **{f"road_rms_cm_{int(s)}m": round(statistics.median(v), 2) if v else None for s, v in cells.items()},
                      **{f"cells_{int(s)}m": len(v) for s, v in cells.items()}}))


if __name__ == "__main__":
    main()
