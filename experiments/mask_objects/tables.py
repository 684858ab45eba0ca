#!/usr/bin/env python3
"""Tables of experiments/mask_objects/results: the shipped model's mask without and with the object
voting, on the real KITTI frames and the simulated test sequence, with the paired bootstrap over
frames of the IoU difference (vote - none) of experiments/mask_support/tables.py."""
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "mask_support"))
from tables import SETS, bootstrap, pooled  # noqa: E402


def load(name):
    with open(HERE / "results" / f"{name}.json") as f:
        return json.load(f)


def main():
    model = (HERE / "results" / "model.txt").read_text().strip()
    print("# The mask's object voting (issue 16, part 4)\n")
    print("Built by `python3 experiments/mask_objects/tables.py` from `experiments/mask_objects/results/`")
    print(f"(`experiments/mask_objects/run.sh`), the shipped models/glidr-sparse-town (sha256 {model}...).")
    print("Precision, recall and IoU of the dynamic class, pooled over the frames; the difference's 95 %")
    print("interval is a paired bootstrap over frames (10,000 resamples; three real frames of one street")
    print("can only say so much).\n")
    print("| data | objects | precision | recall | IoU | IoU difference [95 %] |")
    print("|---|---|---|---|---|---|")
    for data_set, title in SETS.items():
        none, vote = load(f"none-{data_set}")["mask"]["per_frame"], load(f"vote-{data_set}")["mask"]["per_frame"]
        low, high = bootstrap(none, vote)
        for name, frames in (("none", none), ("vote", vote)):
            p, r, iou = pooled(frames)
            diff = f"{pooled(vote)[2] - pooled(none)[2]:+.3f} [{low:+.3f}, {high:+.3f}]" if name == "vote" else ""
            print(f"| {title} | {name} | {p:.3f} | {r:.3f} | {iou:.3f} | {diff} |")
    print("\n## False alarms on the real frames by class\n")
    print("Points of each static class that the mask calls dynamic, of all the class's points in the three")
    print("frames; the classes with at least 50 false alarms in either row.\n")
    classes = {name: load(f"{name}-kitti-classes") for name in ("none", "vote")}
    names = sorted({c for t in classes.values() for c, (alarms, _) in t.items() if alarms >= 50}, key=lambda c: -classes["none"][c][0])
    print("| objects | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for name, table in classes.items():
        print(f"| {name} | " + " | ".join(f"{table[c][0]} of {table[c][1]}" for c in names) + " |")


if __name__ == "__main__":
    main()
