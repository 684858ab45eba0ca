#!/usr/bin/env python3
"""Pools the full-length simulated SLAM runs of several towns (experiments/slam/realisations.sh).

    python3 experiments/slam/realisations_tables.py [REALISATIONS_DIR [SETTING]] > experiments/slam/realisations/TABLES.md

REALISATIONS_DIR (default: realisations/ beside this script) holds seed-S/sim.json, as
`glidr slam-eval --json` writes it: {SEQUENCE: {INPUT: {ate_m, kitti_t_err_pct, rigidity, ...}}}.
Each input's ATE is averaged over the four sequences of each town (the issue's "mean ATE over the
four sequences"), then mean +- sample std over the towns; differences are paired over the
(town, sequence) units, with a bootstrap over those units (95 % percentile interval). SETTING
names the scans' image in the header (default "sparse 16 x 128"). Standard library only.
"""
import json
import os
import random
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "topology"))
from tables import bootstrap, mean_difference, mean_std, sig  # noqa: E402

BASELINES = ["dense-static", "dynamic", "segmented-out", "moving-out"]  # moving-out: slam-eval since 8323849+
FIGURES = [("ate_m", "mean ATE (m)"), ("rpe_trans_m", "mean RPE translation (m a frame)"), ("kitti_t_err_pct", "mean KITTI drift (%)"),
           ("rigidity", "mean rigidity (m)")]


def load(folder):
    """{seed: {sequence: {input: figures}}} of every finished realisation."""
    runs = {}
    for path in sorted(folder.glob("seed-*/sim.json"), key=lambda p: int(p.parent.name.split("-")[1])):
        runs[int(path.parent.name.split("-")[1])] = json.loads(path.read_text())
    return runs


def units(runs, name, figure):
    """The figure of input `name` on every (seed, sequence), in one fixed order."""
    return [runs[s][q][name][figure] for s in sorted(runs) for q in sorted(runs[s])]


def main():
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "realisations"
    setting = sys.argv[2] if len(sys.argv) > 2 else "sparse 16 x 128"
    runs = load(folder)
    if not runs:
        print("(no finished realisation yet)")
        return
    sequences = {s: sorted(runs[s]) for s in runs}
    # The inputs every unit has (a reference row that slam-eval gained later is left out until every
    # seed is rerun); those only some have are named below the tables.
    every = set.intersection(*(set(runs[s][q]) for s in runs for q in runs[s]))
    some = set.union(*(set(runs[s][q]) for s in runs for q in runs[s])) - every
    inputs = [b for b in BASELINES if b in every] + sorted(n for n in every if n not in BASELINES)
    print("# Simulated SLAM at full length, several towns\n")
    shown = os.path.relpath(folder.resolve(), HERE.parent.parent)
    argument = f' "{sys.argv[2]}"' if len(sys.argv) > 2 else ""
    print(f"Built by `experiments/slam/realisations_tables.py {shown}{argument}` from `{shown}/` "
          "(`experiments/slam/realisations.sh`). Towns (simulator seeds): " + ", ".join(map(str, sorted(runs))) +
          f"; sequences {', '.join(sequences[min(runs)])}, every frame, {setting}, ground removed.\n")
    for figure, label in FIGURES:
        print(f"## {label}: each town's mean over its sequences\n")
        print("| input | " + " | ".join(f"seed {s}" for s in sorted(runs)) + " | mean +- std over towns | median over the units |")
        print("|---|" + "---|" * (len(runs) + 2))
        for name in inputs:
            per_town = [statistics.fmean(runs[s][q][name][figure] for q in runs[s]) for s in sorted(runs)]
            print(f"| {name} | " + " | ".join(f"{v:.3f}" for v in per_town) +
                  f" | {mean_std(per_town)} | {statistics.median(units(runs, name, figure)):.3f} |")
        print()
    rng = random.Random(3)  # one sequence of draws, ATE's cells first (as before RPE's were added)
    n = len(units(runs, "dynamic", "ate_m"))
    for figure, label, note in [("ate_m", "ATE (m)", "The mean difference with its bootstrap interval (one lost sequence, tens of metres, moves it a "
                                 "lot), and in how many units the input's ATE is the lower (robust to such a loss)."),
                                ("rpe_trans_m", "RPE translation (m a frame)", "The frame-to-frame error, which no lost sequence "
                                 "dominates: the mean difference with its bootstrap interval, and in how many units it is the lower.")]:
        print(f"## Differences in {label}, paired over the {n} (town, sequence) units\n")
        print(note + "\n")
        print("| input | - dynamic | lower than dynamic | - segmented-out | lower than segmented-out |")
        print("|---|---|---|---|---|")
        for name in inputs[1:]:
            a = units(runs, name, figure)
            cells = []
            for base in ("dynamic", "segmented-out"):
                b = units(runs, base, figure)
                cells += ["-", "-"] if base == name else [mean_difference(a, b, rng), f"{sum(x < y for x, y in zip(a, b))} of {n}"]
            print(f"| {name} | " + " | ".join(cells) + " |")
        print()
    # The ratio of mean ATEs to the dynamic scans' (the busy town's bar: at most 0.8), with its
    # bootstrap interval over the units; its own draws, after every table above.
    ratio_rng = random.Random(5)
    dynamic = units(runs, "dynamic", "ate_m")
    print(f"## Mean ATE against the dynamic scans', over the {n} (town, sequence) units\n")
    print("| input | mean ATE / dynamic's | 95 % bootstrap interval |")
    print("|---|---|---|")
    for name in inputs:
        if name == "dynamic":
            continue
        a = units(runs, name, "ate_m")
        ratio = lambda idx: statistics.fmean(a[i] for i in idx) / statistics.fmean(dynamic[i] for i in idx)
        lo, hi = bootstrap(ratio, n, ratio_rng)
        print(f"| {name} | {sig(ratio(range(n)), 3)} | [{sig(lo, 3)}, {sig(hi, 3)}] |")
    print()
    if some:
        print(f"Left out, not measured in every unit: {', '.join(sorted(some))}.")


if __name__ == "__main__":
    main()
