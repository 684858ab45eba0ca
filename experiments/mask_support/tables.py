#!/usr/bin/env python3
"""Tables of experiments/mask_support/results: each model's mask with and without the input's
support, on the real KITTI frames and the simulated test sequence, and a paired bootstrap over
frames of the IoU difference (input - none): the frames are resampled together for both."""
import json
import random
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODELS = ["graph-sparse-town", "glidr-paper-sparse-town", "cnn-sparse-town"]
SETS = {"kitti": "real KITTI 00, the three labelled frames", "town": "simulated test sequence 09, 300 raw 64-beam frames"}
RESAMPLES = 10000


def load(model, support, data_set):
    with open(HERE / "results" / f"{model}-{support}-{data_set}.json") as f:
        return json.load(f)["mask"]


def pooled(frames):
    tp = sum(f[0] for f in frames)
    fp = sum(f[1] for f in frames)
    fn = sum(f[2] for f in frames)
    return (tp / (tp + fp) if tp + fp else 0.0, tp / (tp + fn) if tp + fn else 0.0, tp / (tp + fp + fn) if tp + fp + fn else 0.0)


def bootstrap(a, b):
    rng = random.Random(0)
    n = len(a)
    diffs = []
    for _ in range(RESAMPLES):
        idx = [rng.randrange(n) for _ in range(n)]
        diffs.append(pooled([b[i] for i in idx])[2] - pooled([a[i] for i in idx])[2])
    diffs.sort()
    return diffs[int(0.025 * RESAMPLES)], diffs[int(0.975 * RESAMPLES) - 1]


def main():
    print("# The mask's input support (issue 16, part 4)\n")
    print("Built by `python3 experiments/mask_support/tables.py` from `experiments/mask_support/results/`")
    print("(`experiments/mask_support/run.sh`). Precision, recall and IoU of the dynamic class, pooled over")
    print("the frames; the difference's 95 % interval is a paired bootstrap over frames (10,000 resamples;")
    print("with three real frames it can only say so much).\n")
    for data_set, title in SETS.items():
        print(f"## {title}\n")
        print("| model | support | precision | recall | IoU | IoU difference [95 %] |")
        print("|---|---|---|---|---|---|")
        for model in MODELS:
            none, support = load(model, "none", data_set)["per_frame"], load(model, "input", data_set)["per_frame"]
            low, high = bootstrap(none, support)
            for name, frames in (("none", none), ("input", support)):
                p, r, iou = pooled(frames)
                diff = f"{pooled(support)[2] - pooled(none)[2]:+.3f} [{low:+.3f}, {high:+.3f}]" if name == "input" else ""
                print(f"| {model} | {name} | {p:.3f} | {r:.3f} | {iou:.3f} | {diff} |")
        print()
    print("## False alarms on the real frames by class\n")
    print("Points of each static class that the mask calls dynamic (`false_alarms.py`), of all the class's")
    print("points in the three frames; the classes with at least 50 false alarms in some row.\n")
    classes = {(m, s): json.load(open(HERE / "results" / f"{m}-{s}-kitti-classes.json")) for m in MODELS for s in ("none", "input")}
    names = sorted({c for table in classes.values() for c, (alarms, _) in table.items() if alarms >= 50},
                   key=lambda c: -classes[(MODELS[0], "none")].get(c, [0, 0])[0])
    print("| model | support | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for (model, support), table in classes.items():
        cells = [f"{table[c][0]} of {table[c][1]}" if c in table else "-" for c in names]
        print(f"| {model} | {support} | " + " | ".join(cells) + " |")
    print()


if __name__ == "__main__":
    main()
