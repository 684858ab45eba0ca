#!/usr/bin/env python3
"""Share of each SemanticKITTI class among the points of labelled sequences, as JSON on stdout:
{"frames": N, "points_per_frame": P, "shares": {CLASS: fraction}}, every STEP-th frame (20 unless
--step) of each SEQUENCE folder's labels/*.label, or every frame of a folder of fewer than STEP.

    class_shares.py [--step STEP] SEQUENCE...
"""
import argparse
import array
import json
from collections import Counter
from pathlib import Path

NAMES = {0: "unlabeled", 1: "outlier", 10: "car", 11: "bicycle", 13: "bus", 15: "motorcycle", 16: "on-rails",
         18: "truck", 20: "other-vehicle", 30: "person", 31: "bicyclist", 32: "motorcyclist", 40: "road",
         44: "parking", 48: "sidewalk", 49: "other-ground", 50: "building", 51: "fence", 52: "other-structure",
         60: "lane-marking", 70: "vegetation", 71: "trunk", 72: "terrain", 80: "pole", 81: "traffic-sign",
         99: "other-object", 252: "moving-car", 253: "moving-bicyclist", 254: "moving-person",
         255: "moving-motorcyclist", 256: "moving-on-rails", 257: "moving-bus", 258: "moving-truck",
         259: "moving-other-vehicle"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--step", type=int, default=20)
    parser.add_argument("sequences", nargs="+", type=Path)
    args = parser.parse_args()
    counts, frames = Counter(), 0
    for sequence in args.sequences:
        files = sorted((sequence / "labels").glob("*.label"))
        if not files:
            raise SystemExit(f"class_shares.py: {sequence}: no labels/*.label")
        for file in files[::args.step] if len(files) >= args.step else files:
            labels = array.array("I")
            data = file.read_bytes()
            if len(data) % 4:
                raise SystemExit(f"class_shares.py: {file}: {len(data)} bytes, not a whole number of uint32 labels")
            labels.frombytes(data)
            counts.update(NAMES.get(label & 0xFFFF, str(label & 0xFFFF)) for label in labels)
            frames += 1
    total = sum(counts.values())
    print(json.dumps({"frames": frames, "points_per_frame": total / frames,
                      "shares": {name: n / total for name, n in counts.most_common()}}))


if __name__ == "__main__":
    main()
