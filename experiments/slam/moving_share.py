#!/usr/bin/env python3
"""The share of a simulated town's SLAM-sequence points that are moving objects (SemanticKITTI
moving-* labels, 252-259) and that are of any movable class (parked cars too), per sequence, from
every STRIDE-th frame's raw labels: how much a perfect moving-object mask could remove.

    python3 experiments/slam/moving_share.py TOWN [STRIDE] > experiments/slam/kernel-1000/moving-share.md

TOWN is `glidr simulate --preset town --out TOWN`'s folder (sequences/10-13/labels/*.label).
STRIDE defaults to 20. Standard library only.
"""
import array
import sys
from pathlib import Path

MOVABLE = {10, 11, 13, 15, 16, 18, 20, 30, 31, 32}  # data/semantic_kitti.cpp, besides moving-*
MOVING = set(range(252, 260))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    town = Path(sys.argv[1])
    stride = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    print(f"Points of `{town}`'s SLAM sequences, every {stride}th frame (raw 64-beam scans, ground included).\n")
    print("| sequence | frames | points | moving-* | any movable class |")
    print("|---|---|---|---|---|")
    for sequence in ("10", "11", "12", "13"):
        files = sorted((town / "sequences" / sequence / "labels").glob("*.label"))[::stride]
        if not files:
            sys.exit(f"moving_share.py: {town}/sequences/{sequence}/labels: no label files")
        points = moving = movable = 0
        for file in files:
            labels = array.array("I")
            labels.frombytes(file.read_bytes())
            for label in labels:
                semantic = label & 0xFFFF
                points += 1
                moving += semantic in MOVING
                movable += semantic in MOVING or semantic in MOVABLE
        print(f"| {sequence} | {len(files)} | {points} | {100 * moving / points:.2f} % | {100 * movable / points:.2f} % |")


if __name__ == "__main__":
    main()
