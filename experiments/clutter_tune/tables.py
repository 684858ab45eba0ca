#!/usr/bin/env python3
"""Tables of experiments/clutter_tune (run.sh): the shipped recipe's three train seeds, each
trained one more epoch plain (the control), with static clutter, with poles alone, plain at the
schedule's floor learning rate (floor) and plain at three times its rate (hot), masked at eight sampling phases by
experiments/mask_phase. Per seed and over the seeds (mean +- std): the
validation L1 (simulated, clean frames) and the mask's IoU on the three real frames and on the
simulated test sequence; each arm against plain and against the seeds' own models as the seeds'
mean, with a paired bootstrap over frames (a frame brings its eight phases and its three seeds);
Table 1 (eval.sh) and the real frames' false alarms by class (false_alarms.sh). Standard library
only.

    python3 experiments/clutter_tune/tables.py > experiments/clutter_tune/TABLES.md
"""
import csv
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import cell_rng, load_tables  # noqa: E402

phase = load_tables("mask_phase")
topology = load_tables("topology")  # Table 1's paired statistics over test scans
SHIP = HERE.parent / "topology" / "results" / "ship"
OWN = {0: "authors-code-3200x8", 1: "authors-code-3200x8-seed1", 2: "authors-code-3200x8-seed2"}  # the seeds' ship runs
TABLE1 = {"town": ("test", "`town` (seed 1), test sequence 09 (300 scans)"),
          "fresh": ("fresh", "the test sequence of a town of seed 7, never trained on (300 scans)")}
pooled = load_tables("mask_support").pooled
RESAMPLES = 10000
SEEDS = [0, 1, 2]
START = {0: "shipped", 1: "town-seed1", 2: "town-seed2"}  # mask_phase's names of the seeds' own models
ARMS = ["plain", "clutter", "poles", "floor", "hot"]  # poles, floor and hot: optional (added later)
OWN_LABEL = "the seed's model"


def masked(name):
    return all((phase.HERE / "results" / f"mask-{name}-{s}-{k}.json").exists() for s in phase.SETS for k in phase.PHASES)


def done(arm, seed):
    return (HERE / "results" / f"{arm}-seed{seed}" / "losses.csv").exists() and masked(f"tune-{arm}-seed{seed}")


def mean_std(values, digits):
    return f"{statistics.mean(values):.{digits}f} +- {statistics.stdev(values) if len(values) > 1 else 0:.{digits}f}"


def val_l1(arm, seed):
    """The run's last validation L1; the seed's own model's from its ship run."""
    folder = SHIP / OWN[seed] if arm == OWN_LABEL else HERE / "results" / f"{arm}-seed{seed}"
    with open(folder / "losses.csv") as f:
        return float(list(csv.DictReader(f))[-1]["val_l1"])


def all_views(name, set_name):
    """Each frame's counts summed over its eight phases."""
    return phase.per_frame_sums(phase.views(name, set_name))


def mean_iou(models, frames, idx):
    """The models' mean IoU over the frames idx (each model's counts pooled over them)."""
    return statistics.mean(pooled([frames[m][i] for i in idx])[2] for m in models)


def difference(a_models, b_models, set_name, key):
    """Mean IoU of b_models - a_models over all views, and its 95 % interval (frames resampled)."""
    frames = {m: all_views(m, set_name) for m in a_models + b_models}
    n = len(frames[a_models[0]])
    every = list(range(n))
    rng = cell_rng("clutter_tune", set_name, *key)
    diffs = sorted(mean_iou(b_models, frames, idx) - mean_iou(a_models, frames, idx)
                   for idx in ([rng.randrange(n) for _ in range(n)] for _ in range(RESAMPLES)))
    return (mean_iou(b_models, frames, every) - mean_iou(a_models, frames, every), diffs[int(0.025 * RESAMPLES)],
            diffs[int(0.975 * RESAMPLES) - 1])


CLASSES = ["vegetation", "trunk", "pole", "traffic-sign", "other-object", "building"]


def false_alarms(name):
    """Each class's false alarms on the three real frames, a phase's mean over the eight phases
    (false_alarms.sh); None when a phase is missing."""
    files = [HERE / "results" / f"classes-{name}-{k}.json" for k in phase.PHASES]
    if not all(f.exists() for f in files):
        return None
    sums = {}
    for f in files:
        for c, (alarms, _) in json.loads(f.read_text()).items():
            sums[c] = sums.get(c, 0) + alarms
    return {c: v / len(files) for c, v in sums.items()}


def comparisons(arms):
    """(other, base) of each difference the tables show: every arm after plain against plain and
    against the seeds' own models, then plain against them."""
    return [(a, b) for a in arms[1:] for b in ("plain", OWN_LABEL)] + [("plain", OWN_LABEL)]


def table1(seeds):
    """Table 1 per seed and over the seeds, with clutter - plain paired over the scans."""
    metrics, sig = topology.METRICS, topology.sig
    for set_name, (file, title) in TABLE1.items():
        path = HERE / "results" / f"eval-{set_name}.json"
        if not path.exists():
            continue
        tunes = json.loads(path.read_text())["sparse"]["methods"]
        identity = tunes["identity"]
        poles = HERE / "results" / f"eval-poles-{set_name}.json"  # the arm added later, evaluated on its own
        if poles.exists():
            more = json.loads(poles.read_text())["sparse"]["methods"]
            if more["identity"]["per_scan"] != identity["per_scan"]:
                raise SystemExit(f"tables.py: {poles}: its identity row is not {path.name}'s")
            tunes.update(more)
        arms = [a for a in ARMS if all(f"{a}-seed{s}" in tunes for s in seeds)]  # those evaluated
        rows = {}
        for s in seeds:
            own = json.loads((SHIP / OWN[s] / f"{file}.json").read_text())["sparse"]["methods"]
            if own["identity"]["per_scan"] != identity["per_scan"]:
                raise SystemExit(f"tables.py: {SHIP / OWN[s] / file}.json: its identity row is not the fine-tunes' "
                                 "(other scans, or another binary's metrics)")
            rows[(OWN_LABEL, s)] = own["authors-code"]
            for a in arms:
                rows[(a, s)] = tunes[f"{a}-seed{s}"]
        print(f"\n## Table 1: {title}\n")
        print("Per-scan means (`eval.sh`; the fine-tunes' sha256 and the binary in `results/models.txt`, the seeds'")
        print("own rows from `experiments/topology/results/ship/`); differences paired over the scans, bootstrap 95 %.\n")
        print("| seed | model | " + " | ".join(m.upper() for m in metrics) + " | node mask IoU |")
        print("|---|---|" + "---|" * (len(metrics) + 1))
        print("| | identity | " + " | ".join(sig(identity[k], 4) for k in metrics) + f" | {identity['mask_iou']:.3f} |")
        for (label, s), m in rows.items():
            print(f"| {s} | {label} | " + " | ".join(sig(m[k], 4) for k in metrics) + f" | {m['mask_iou']:.3f} |")
        for label in [OWN_LABEL] + arms:
            group = [rows[(label, s)] for s in seeds]
            iou = [m["mask_iou"] for m in group]
            print(f"| mean +- std | {label} | " + " | ".join(topology.mean_std([m[k] for m in group]) for k in metrics) +
                  f" | {statistics.fmean(iou):.3f} +- {statistics.stdev(iou) if len(iou) > 1 else 0:.3f} |")
        def seeds_mean(label, k):
            return [statistics.fmean(one) for one in zip(*([scan[k] for scan in rows[(label, s)]["per_scan"]] for s in seeds))]
        for other, base in comparisons(arms):
            cells = [topology.mean_difference(seeds_mean(other, k), seeds_mean(base, k), cell_rng("clutter_tune", set_name, other, base, k))
                     for k in metrics]
            print(f"| seeds' mean | {other} - {base} (paired) | " + " | ".join(cells) + " | |")


def main():
    seeds = [s for s in SEEDS if masked(START[s]) and all(done(a, s) for a in ARMS[:2])]
    arms = [a for a in ARMS if seeds and all(done(a, s) for s in seeds)]  # an arm that all those seeds have
    print("# Static clutter as a fine-tune (issue 16, part 4)\n")
    print("Built by `python3 experiments/clutter_tune/tables.py` from `experiments/clutter_tune/results/` and")
    print("`experiments/mask_phase/results/` (`experiments/clutter_tune/run.sh`). Each of the shipped recipe's")
    print("train seeds trained one more epoch on `town`'s 3,200 training frames at lr 1e-4: `plain` (the")
    print("control: the same epoch and data order), `clutter` (`--static-clutter 8`: poles and porous bushes),")
    print("`poles` (`--static-clutter 8 --clutter-poles 1`: poles alone, added after the first two were")
    print("measured), `floor` (plain at lr 1e-5, the schedule's floor) and `hot` (plain at lr 3e-4, added last).")
    print("Val L1: the run's 150")
    print("clean validation frames after the epoch. Masks: `glidr augment`'s")
    print("default, IoU of the dynamic class with all eight sampling phases' views pooled (phase 0 beside it).\n")
    print("## Each seed\n")
    print("| seed | model | val L1 | real P / R / IoU, all views | real IoU, phase 0 | simulated IoU, all views |")
    print("|---|---|---|---|---|---|")
    for s in seeds:
        for label, name in [(OWN_LABEL, START[s])] + [(a, f"tune-{a}-seed{s}") for a in arms]:
            p, r, i = pooled([f for v in phase.views(name, "kitti") for f in v])
            i0 = pooled(phase.views(name, "kitti")[0])[2]
            sim = pooled([f for v in phase.views(name, "town") for f in v])[2]
            l1 = f"{val_l1(label, s):.2f}"
            print(f"| {s} | {label} | {l1} | {p:.3f} / {r:.3f} / {i:.3f} | {i0:.3f} | {sim:.3f} |")
    if not seeds:
        return
    groups = {OWN_LABEL: [START[s] for s in seeds], **{a: [f"tune-{a}-seed{s}" for s in seeds] for a in arms}}
    print("\n## Over the seeds\n")
    print(f"Mean +- std over train seeds {', '.join(map(str, seeds))}.\n")
    print("| model | val L1 | real P / R, all views | real IoU, all views | simulated IoU, all views |")
    print("|---|---|---|---|---|")
    for label, models in groups.items():
        l1 = mean_std([val_l1(label, s) for s in seeds], 2)
        real = [pooled([f for p in phase.views(m, "kitti") for f in p]) for m in models]
        sim = [pooled([f for p in phase.views(m, "town") for f in p])[2] for m in models]
        print(f"| {label} | {l1} | {statistics.mean(x[0] for x in real):.3f} / {statistics.mean(x[1] for x in real):.3f} | "
              f"{mean_std([x[2] for x in real], 3)} | {mean_std(sim, 3)} |")
    print(f"\nDifferences of the seeds' mean IoU, with a paired bootstrap over frames ({RESAMPLES:,} resamples; a frame")
    print("brings its eight phases and every seed); val L1 as the seeds' mean difference.\n")
    print("| models | val L1 | real IoU, all views [95 %] | simulated IoU, all views [95 %] |")
    print("|---|---|---|---|")
    for other, base in comparisons(arms):
        l1 = f"{statistics.mean(val_l1(other, s) - val_l1(base, s) for s in seeds):+.2f}"
        cells = [difference(groups[base], groups[other], set_name, (base, other)) for set_name in ("kitti", "town")]
        print(f"| {other} - {base} | {l1} | " + " | ".join(f"{x:+.3f} [{lo:+.3f}, {hi:+.3f}]" for x, lo, hi in cells) + " |")
    table1(seeds)
    alarms = {g: [false_alarms(m) for m in ms] for g, ms in groups.items()}
    if all(a is not None for g in alarms.values() for a in g):
        print("\n## False alarms on the real frames, by class\n")
        print("Static points the mask calls dynamic on the three real frames (`false_alarms.sh`): a phase's mean over")
        print("the eight phases, then the seeds' mean; dynamic points found (true positives) alike.\n")
        print("| models | " + " | ".join(CLASSES) + " | other | all | dynamic found |")
        print("|---|" + "---|" * (len(CLASSES) + 3))
        for g, ms in groups.items():
            per_class = [statistics.mean(a.get(c, 0) for a in alarms[g]) for c in CLASSES]
            every = statistics.mean(sum(a.values()) for a in alarms[g])
            found = statistics.mean(sum(f[0] for p in phase.views(m, "kitti") for f in p) / len(phase.PHASES) for m in ms)
            print(f"| {g} | " + " | ".join(f"{v:,.0f}" for v in per_class) + f" | {every - sum(per_class):,.0f} | {every:,.0f} | {found:,.0f} |")
    print()


if __name__ == "__main__":
    main()
