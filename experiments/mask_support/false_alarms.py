#!/usr/bin/env python3
"""The false alarms of an augmented KITTI sequence's mask, by SemanticKITTI class: for each
static class, how many of its points the mask calls dynamic, as JSON on stdout.

    false_alarms.py LABELLED_SEQUENCE AUGMENTED_FOLDER

LABELLED_SEQUENCE holds velodyne/*.bin and labels/*.label (SemanticKITTI); AUGMENTED_FOLDER is
`glidr augment --out`'s folder, whose labels/*.label are the mask (251 dynamic)."""
import array
import json
import sys
from collections import Counter
from pathlib import Path

NAMES = {0: "unlabeled", 1: "outlier", 40: "road", 44: "parking", 48: "sidewalk", 49: "other-ground",
         50: "building", 51: "fence", 52: "other-structure", 60: "lane-marking", 70: "vegetation", 71: "trunk",
         72: "terrain", 80: "pole", 81: "traffic-sign", 99: "other-object"}
MOVABLE = {10, 11, 13, 15, 16, 18, 20, 30, 31, 32, *range(252, 260)}  # data/semantic_kitti.cpp
DYNAMIC = 251


def read(path, code):
    values = array.array(code)
    values.frombytes(path.read_bytes())
    return values


def main(sequence, augmented):
    alarms, points = Counter(), Counter()
    for truth_path in sorted((Path(sequence) / "labels").glob("*.label")):
        truth = read(truth_path, "I")
        mask = read(Path(augmented) / "labels" / truth_path.name, "I")
        if len(truth) != len(mask):
            sys.exit(f"false_alarms.py: {truth_path.name}: {len(mask)} mask labels for {len(truth)} points")
        for t, m in zip(truth, mask):
            semantic = t & 0xFFFF
            if semantic in MOVABLE:
                continue
            points[semantic] += 1
            alarms[semantic] += m == DYNAMIC
    print(json.dumps({NAMES.get(c, str(c)): [alarms[c], points[c]] for c in sorted(points)}))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
