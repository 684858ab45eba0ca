#!/usr/bin/env python3
"""The share of a simulated town's SLAM-sequence points that are moving objects (SemanticKITTI
moving-* labels, 252-259) and that are of any movable class (parked cars too), per sequence, from
every STRIDE-th frame's raw labels: how much a perfect moving-object mask could remove; and the
moving objects' share of the points above the ground (the ground classes and unlabelled left out),
the figure `town-busy` is built to raise to a fifth.

    python3 experiments/slam/moving_share.py TOWN [STRIDE [SEQUENCES]] > experiments/slam/kernel-1000/moving-share.md

TOWN is `glidr simulate --preset town --out TOWN`'s folder (sequences/10-13/labels/*.label).
STRIDE defaults to 20, SEQUENCES (comma-separated) to 10,11,12,13. Standard library only.
"""
import array
import sys
from pathlib import Path

MOVABLE = {10, 11, 13, 15, 16, 18, 20, 30, 31, 32}  # data/semantic_kitti.cpp, besides moving-*
MOVING = set(range(252, 260))
GROUND = {0, 40, 44, 48, 49, 60, 72}  # unlabelled, road, parking, sidewalk, other-ground, lane-marking, terrain


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    town = Path(sys.argv[1])
    stride = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    print(f"Points of `{town}`'s SLAM sequences, every {stride}th frame (raw 64-beam scans, ground included).\n")
    print("| sequence | frames | points | moving-* | any movable class | moving-* of the non-ground points |")
    print("|---|---|---|---|---|---|")
    for sequence in (sys.argv[3] if len(sys.argv) > 3 else "10,11,12,13").split(","):
        files = sorted((town / "sequences" / sequence / "labels").glob("*.label"))[::stride]
        if not files:
            sys.exit(f"moving_share.py: {town}/sequences/{sequence}/labels: no label files")
        points = moving = movable = above = 0
        for file in files:
            labels = array.array("I")
            labels.frombytes(file.read_bytes())
            for label in labels:
                semantic = label & 0xFFFF
                points += 1
                moving += semantic in MOVING
                movable += semantic in MOVING or semantic in MOVABLE
                above += semantic not in GROUND
        print(f"| {sequence} | {len(files)} | {points} | {100 * moving / points:.2f} % | {100 * movable / points:.2f} % "
              f"| {100 * moving / max(above, 1):.2f} % |")


if __name__ == "__main__":
    main()
