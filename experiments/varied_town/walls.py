#!/usr/bin/env python3
"""Why some models call real walls dynamic: on the seven labelled real KITTI 00 frames,
- for each model, the building nodes of the sparse 16 x 128 input that the network removes
  (nodes.py's test: its static output more than a metre behind, or empty), all of them and those
  within NEAR metres of the sensor;
- how far the walls beside the street stand from the sensor: the 5th percentile of |y| (metres
  across the car) of the building points within 15 m ahead or behind and above the road, left
  (y > 0) and right;
and the same distances on simulated sequences (the labels' building class), for the simulator's
streets. JSON on stdout: {"models": {name: {frame: {nodes, removed, near_nodes, near_removed}}},
"real_walls": {frame: {left, right}}, "simulated_walls": {sequence: [p5 of each side of every
5th frame]}}.

    /usr/bin/python3 experiments/varied_town/walls.py --model NAME=MODEL ... [--simulated SEQUENCE ...]"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "build" / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import glidr  # noqa: E402
from experiment_tables import BUILDING  # noqa: E402
from nodes import removed  # noqa: E402

NEAR = 12.0  # metres from the sensor
REAL = [ROOT.parent / "shared" / "data" / s / "sequences" / "00" for s in ("kitti-00-sample", "kitti-00-labelled-more")]


def labelled_frames():
    return [(seq, path.stem) for seq in REAL for path in sorted((seq / "labels").glob("*.label"))]


def read(seq, stem):
    points = np.asarray(glidr.read_bin(str(seq / "velodyne" / f"{stem}.bin")))
    labels = np.asarray(glidr.read_label(str(seq / "labels" / f"{stem}.label")))
    return points, labels


def wall_distances(points, labels):
    """5th percentile of |y| of the building points beside the street (None where too few)."""
    beside = points[((labels & 0xFFFF) == BUILDING) & (np.abs(points[:, 0]) < 15) & (points[:, 2] > -1)]
    out = {}
    for side, at in (("left", beside[:, 1] > 0), ("right", beside[:, 1] < 0)):
        y = np.abs(beside[at, 1])
        out[side] = round(float(np.percentile(y, 5)), 2) if len(y) > 50 else None
    return out


def removed_walls(model):
    augmenter = glidr.Augmenter(model=model, threads=1)
    frames = {}
    for seq, stem in labelled_frames():
        points, labels = read(seq, stem)
        result = augmenter.augment(points)
        image = glidr.sparsify(glidr.project(points, "hdl64-rings", labels=labels))
        gone, source = removed(result)
        at = ((image.label & 0xFFFF) == BUILDING) & (source > 0)
        near = at & (source < NEAR)
        frames[stem] = {"nodes": int(at.sum()), "removed": int((at & gone).sum()), "near_nodes": int(near.sum()),
                        "near_removed": int((gone & near).sum())}
        print(f"walls.py: {model}: {stem}", file=sys.stderr)
    return frames


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", action="append", default=[], help="NAME=MODEL")
    parser.add_argument("--simulated", action="append", default=[], help="a simulated sequence folder")
    args = parser.parse_args()
    result = {"models": {}, "real_walls": {}, "simulated_walls": {}}
    for spec in args.model:
        name, _, model = spec.partition("=")
        if not model:
            sys.exit(f"walls.py: --model {spec}: expected NAME=MODEL")
        result["models"][name] = removed_walls(model)
    for seq, stem in labelled_frames():
        result["real_walls"][stem] = wall_distances(*read(seq, stem))
    for folder in args.simulated:
        seq, sides = Path(folder), []
        for path in sorted((seq / "velodyne").glob("*.bin"))[::5]:
            walls = wall_distances(*read(seq, path.stem))
            sides += [d for d in walls.values() if d is not None]
        result["simulated_walls"][f"{seq.parents[1].name}/{seq.name}"] = sorted(sides)
    print(json.dumps(result, sort_keys=True))


if __name__ == "__main__":
    main()
