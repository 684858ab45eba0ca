#!/usr/bin/env python3
"""Share of each SemanticKITTI class among the points of labelled sequences, as JSON on stdout:
{"frames": N, "points_per_frame": P, "shares": {CLASS: fraction}}, every STEP-th frame (20 unless
--step) of each SEQUENCE folder's labels/*.label, or every frame of a folder of fewer than STEP.

    class_shares.py [--step STEP] SEQUENCE...
"""
import argparse
import array
import json
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from experiment_tables import SEMANTIC_NAMES as NAMES  # noqa: E402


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
