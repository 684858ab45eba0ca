#!/usr/bin/env python3
"""Tables of experiments/real_mask/results under the real-data protocol: the setting of the mask
(the object vote's voxel, or none) is chosen on six of the seven labelled real KITTI 00 frames by
their pooled IoU, and reported on the seventh, for each frame in turn (leave one frame out).
Also each setting on all seven (not a held-out figure), per frame, and the false alarms and misses
by SemanticKITTI class; the difference against the previous rule is a paired bootstrap over frames."""
import json
import random
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import MOVABLE, SEMANTIC_NAMES as NAMES, cell_rng, load_tables  # noqa: E402

scores = load_tables("mask_support").pooled  # (precision, recall, IoU) of (TP, FP, FN) rows, pooled

CANDIDATES = ["none", "previous-vote-0.4", "vote-0.15", "vote-0.2", "vote-0.25", "vote-0.3", "vote-0.4"]  # what the protocol chooses among
OTHERS = {"previous-vote-0.4": "the previous rule (commit d273272: a non-vehicle majority keeps its points' labels; 0.4 m), "
          "chosen on frames 0-2",
          "shape-0.2": "no network: every vehicle-shaped object dynamic (a label-free baseline)"}
SETTINGS = CANDIDATES + [name for name in OTHERS if name not in CANDIDATES]
RESAMPLES = 10000


def load(name):
    with open(HERE / "results" / f"{name}.json") as f:
        return json.load(f)


def counts(frame):
    """(TP, FP, FN) of one frame's {class: [points, called dynamic]}."""
    tp = sum(d for c, (n, d) in frame.items() if int(c) in MOVABLE)
    fn = sum(n - d for c, (n, d) in frame.items() if int(c) in MOVABLE)
    fp = sum(d for c, (n, d) in frame.items() if int(c) not in MOVABLE)
    return tp, fp, fn


def bootstrap(a, b, key, resamples=RESAMPLES):
    """95 % interval of IoU(b) - IoU(a), pooled, the frames resampled together."""
    rng, n, diffs = cell_rng(*key), len(a), []
    for _ in range(resamples):
        idx = [rng.randrange(n) for _ in range(n)]
        diffs.append(scores([b[i] for i in idx])[2] - scores([a[i] for i in idx])[2])
    diffs.sort()
    return diffs[int(0.025 * resamples)], diffs[int(0.975 * resamples) - 1]


def leave_one_out(candidates, rows):
    """For each frame k, the candidate with the best pooled IoU on the other frames: [(chosen, its
    (TP, FP, FN) on frame k)]. rows: {candidate: [(TP, FP, FN) per frame]}."""
    chosen = []
    for k in range(len(next(iter(rows.values())))):
        best = max(candidates, key=lambda c: scores([r for j, r in enumerate(rows[c]) if j != k])[2])
        chosen.append((best, rows[best][k]))
    return chosen


def main():
    results = {name: load(name) for name in SETTINGS}
    frames = sorted(results["none"])
    rows = {name: [counts(results[name][f]) for f in frames] for name in results}
    print("# The mask on real frames under the protocol\n")
    print("Built by `python3 experiments/real_mask/tables.py` from `experiments/real_mask/results/`")
    print("(`experiments/real_mask/run.sh`; the shipped default model, `glidr augment`'s defaults but for the")
    print("settings named). Seven labelled real frames of KITTI 00 (0, 1, 2, 52, 88, 850, 4501); the dynamic")
    print("class is every movable SemanticKITTI class, parked or moving. Frame 4501 is 3 m from frame 52 (the")
    print("loop closure), so the seven are not seven independent streets.\n")
    print("## Leave one frame out\n")
    print("For each frame, the setting with the best pooled IoU on the other six (of " + ", ".join(f"`{c}`" for c in CANDIDATES))
    print("), and its figures on the frame left out. The pooled row adds the seven held-out frames' counts.")
    print("The candidates hold out the voxel and the choice between the previous rule and the new one;")
    print("the new rule's majority share (0.5) and leaving out a ground-clearance test were tried on all")
    print("seven frames while it was written (experiments/real_mask/README.md), so those are not held out.\n")
    print("| held-out frame | chosen on the other six | precision | recall | IoU | previous rule's IoU |")
    print("|---|---|---|---|---|---|")
    held_out = []
    for k, (f, (chosen, row)) in enumerate(zip(frames, leave_one_out(CANDIDATES, rows))):
        held_out.append(row)
        p, r, iou = scores([row])
        print(f"| {f} | `{chosen}` | {p:.3f} | {r:.3f} | {iou:.3f} | {scores([rows['previous-vote-0.4'][k]])[2]:.3f} |")
    p, r, iou = scores(held_out)
    low, high = bootstrap(rows["previous-vote-0.4"], held_out, ("loo", "previous"))
    print(f"| pooled | | {p:.3f} | {r:.3f} | {iou:.3f} | {scores(rows['previous-vote-0.4'])[2]:.3f} |\n")
    print(f"Held out minus the previous rule, pooled IoU: {iou - scores(rows['previous-vote-0.4'])[2]:+.3f} "
          f"[{low:+.3f}, {high:+.3f}] (95 %, paired bootstrap over the seven frames, {RESAMPLES:,} resamples).\n")
    print("## Every setting on all seven frames (not held out: for reference)\n")
    print("| setting | precision | recall | IoU | " + " | ".join(f"IoU {f}" for f in frames) + " |")
    print("|---|---|---|---|" + "---|" * len(frames))
    for name in SETTINGS:
        p, r, iou = scores(rows[name])
        per_frame = " | ".join(f"{scores([x])[2]:.3f}" for x in rows[name])
        print(f"| `{name}` | {p:.3f} | {r:.3f} | {iou:.3f} | {per_frame} |")
    print()
    for name, what in OTHERS.items():
        print(f"- `{name}`: {what}.")
    print()
    print("## The same settings on a freshly simulated town\n")
    print("Town of seed 7 (never trained on), test sequence 09, 300 raw 64-beam frames, pooled. The previous rule's")
    print("row re-votes `none`'s per-point labels with commit d273272's object vote, which glidr no longer has.\n")
    print("| setting | precision | recall | IoU |")
    print("|---|---|---|---|")
    for name in SETTINGS:
        m = load(f"town-seed7-{name}")
        print(f"| `{name}` | {m['precision']:.3f} | {m['recall']:.3f} | {m['iou']:.3f} |")
    print()
    print("## False alarms and misses by class, all seven frames\n")
    print("Points of each static class called dynamic (false alarms) and of each movable class called static")
    print("(misses), with the class's points; classes with at least 50 in some column.\n")
    shown = ["previous-vote-0.4", "vote-0.15", "shape-0.2"]
    print("| class | points | " + " | ".join(f"`{s}`" for s in shown) + " |")
    print("|---|---|" + "---|" * len(shown))
    totals = {}
    for name in shown:
        for f in frames:
            for c, (n, d) in results[name][f].items():
                t = totals.setdefault((name, int(c)), [0, 0])
                t[0] += n
                t[1] += d if int(c) not in MOVABLE else n - d
    classes = sorted({c for (_, c), (_, e) in totals.items() if e >= 50}, key=lambda c: (c in MOVABLE, c))
    for c in classes:
        kind = "missed" if c in MOVABLE else "false alarms"
        cells = " | ".join(f"{totals[(s, c)][1]:,}" for s in shown)
        print(f"| {NAMES.get(c, str(c))} ({kind}) | {totals[(shown[0], c)][0]:,} | {cells} |")


if __name__ == "__main__":
    main()
