#!/usr/bin/env python3
"""Per frame and per SemanticKITTI class, how many points an augmented sequence's mask calls
dynamic, as JSON on stdout: {frame: {class: [points, called dynamic]}}.

    counts.py LABELLED_SEQUENCE AUGMENTED_FOLDER

LABELLED_SEQUENCE holds labels/*.label (SemanticKITTI: class in the low 16 bits); AUGMENTED_FOLDER
is `glidr augment --out`'s folder, whose labels/*.label are the mask (251 dynamic). A movable
class's points called static are its misses, a static class's points called dynamic its false
alarms (tables.py)."""
import array
import json
import sys
from collections import Counter
from pathlib import Path

DYNAMIC = 251


def read(path):
    values = array.array("I")
    values.frombytes(path.read_bytes())
    return values


def main(sequence, augmented):
    frames = {}
    for truth_path in sorted((Path(sequence) / "labels").glob("*.label")):
        truth = read(truth_path)
        mask = read(Path(augmented) / "labels" / truth_path.name)
        if len(truth) != len(mask):
            sys.exit(f"counts.py: {truth_path.name}: {len(mask)} mask labels for {len(truth)} points")
        points, dynamic = Counter(), Counter()
        for t, m in zip(truth, mask):
            points[t & 0xFFFF] += 1
            dynamic[t & 0xFFFF] += m == DYNAMIC
        frames[truth_path.stem] = {str(c): [points[c], dynamic[c]] for c in sorted(points)}
    print(json.dumps(frames, sort_keys=True))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
