#!/usr/bin/env python3
"""Tables of experiments/leafy_town (run.sh): the shipped default model against the same recipe
trained on the town-leafy preset and on town-leafy-parked (train seeds 0, 1 and 2), on both towns'
test splits (Table 1's metrics, the models' differences paired over the scans), the mask on the
simulated raw 64-beam test sequences and on the three labelled real frames (paired bootstrap over
frames), leafy-parked's train seeds' spread and mean, the SLAM inputs, and the class shares the
presets were set by. Standard library only.

    python3 experiments/leafy_town/tables.py > experiments/leafy_town/TABLES.md
"""
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import cell_rng, load_tables  # noqa: E402

topology = load_tables("topology")  # paired statistics over test scans
mask_support = load_tables("mask_support")  # pooled masks, bootstrap over frames
METRICS, mean_difference, relative_change, sig = topology.METRICS, topology.mean_difference, topology.relative_change, topology.sig

MODELS = {"shipped": "shipped default (`models/glidr-sparse-town`, trained on `town`)",
          "leafy": "the same recipe trained on `town-leafy`",
          "leafy-seed1": "leafy's recipe and data, train seed 1",
          "leafy-parked": "the same recipe trained on `town-leafy-parked`",
          "leafy-parked-seed1": "leafy-parked's recipe and data, train seed 1 (the others: seed 0)",
          "leafy-parked-seed2": "leafy-parked's recipe and data, train seed 2"}
SEEDS = ["leafy-parked", "leafy-parked-seed1", "leafy-parked-seed2"]  # one recipe, train seeds 0, 1 and 2
# Paired differences: each retrained model against the shipped one, the parked vehicles' own effect,
# and one seed against another (how far a seed alone moves the figures).
PAIRS = [("leafy", "shipped"), ("leafy-parked", "shipped"), ("leafy-parked", "leafy"), ("leafy-parked-seed1", "leafy-parked"),
         ("leafy-parked-seed1", "shipped"), ("leafy-parked-seed2", "leafy-parked"), ("leafy-parked-seed2", "shipped"),
         ("leafy-seed1", "leafy"), ("leafy-seed1", "shipped")]
SETS = {"town": "`town` (seed 1), test sequence 09", "town-leafy": "`town-leafy` (seed 1), test sequence 09"}
MASK_SETS = {"kitti": "real KITTI 00, the three labelled frames",  # the mask's data: the real frames and the raw test sequences
             **{s: f"{t}, 300 raw 64-beam frames" for s, t in SETS.items()}}
CLASSES = ["road", "sidewalk", "parking", "terrain", "vegetation", "trunk", "building", "fence", "pole",
           "other-object", "car", "other-vehicle", "moving-car"]
ALARM_CLASSES = ["vegetation", "trunk", "pole", "traffic-sign", "other-object", "building", "fence", "terrain"]


def load(name):
    with open(HERE / "results" / f"{name}.json") as f:
        return json.load(f)


def class_table():
    shares = {name: load(f"classes-{name}") for name in ("kitti", "town", "town-leafy", "town-leafy-parked")}
    print("## Class shares\n")
    print("Share of each class among all points (ground included): the real frames (3), each town's")
    print("eight training sequences (every 20th frame; `class_shares.py`).\n")
    print("| class | real KITTI 00, 3 labelled frames | `town` | `town-leafy` | `town-leafy-parked` |")
    print("|---|---|---|---|---|")
    for c in CLASSES:
        print(f"| {c} | " + " | ".join(f"{100 * shares[s]['shares'].get(c, 0):.1f} %" for s in shares) + " |")
    print("| points a frame | " + " | ".join(f"{shares[s]['points_per_frame']:,.0f}" for s in shares) + " |\n")


def test_tables(names, pairs):
    print("## Table 1's metrics on the test splits\n")
    print("Per-scan means; each model's change against the identity (its input) with a bootstrap interval")
    print("over the scans; differences paired over the same scans. Mask IoU: the network's sparse nodes,")
    print("as in Table 1.\n")
    for set_name, title in SETS.items():
        runs = {name: load(f"eval-{name}-{set_name}")["sparse"]["methods"] for name in names}
        identity = runs["shipped"]["identity"]
        for name, methods in runs.items():  # one test split: each file's identity is the same scans'
            if methods["identity"]["per_scan"] != identity["per_scan"]:
                raise SystemExit(f"tables.py: eval-{name}-{set_name}.json: its identity row is not the other files' (other scans?)")
        methods = {"identity": identity, **{name: runs[name][name] for name in names}}
        print(f"### {title}\n")
        print("| model | " + " | ".join(m.upper() for m in METRICS) + " | mask IoU | CD vs identity | RMSE vs identity | EMD vs identity |")
        print("|---|" + "---|" * (len(METRICS) + 4))
        for name, m in methods.items():
            cells = [sig(m[k], 4) for k in METRICS] + [f"{m['mask_iou']:.3f}"]
            cells += ["-"] * 3 if name == "identity" else [relative_change(m, identity, k, cell_rng(set_name, name, k)) for k in ("cd", "rmse", "emd")]
            print(f"| {name} | " + " | ".join(cells) + " |")
        for a, b in pairs:
            cells = [mean_difference([s[k] for s in methods[a]["per_scan"]], [s[k] for s in methods[b]["per_scan"]], cell_rng(set_name, a, b, k))
                     for k in METRICS]
            print(f"| {a} - {b} (paired) | " + " | ".join(cells) +
                  f" | {methods[a]['mask_iou'] - methods[b]['mask_iou']:+.3f} | | | |")
        print()


def mask_tables(names, pairs):
    print("## The mask (`glidr augment`'s default: input support, object voting)\n")
    print("Precision, recall and IoU of the dynamic class pooled over the frames; IoU differences with a")
    print("paired bootstrap over frames (10,000 resamples; three real frames of one street can only say so much).\n")
    frames = {set_name: {name: load(f"mask-{name}-{set_name}")["mask"]["per_frame"] for name in names} for set_name in MASK_SETS}
    print("| data | model | precision | recall | IoU |")
    print("|---|---|---|---|---|")
    for set_name, title in MASK_SETS.items():
        for name in names:
            p, r, iou = mask_support.pooled(frames[set_name][name])
            print(f"| {title} | {name} | {p:.3f} | {r:.3f} | {iou:.3f} |")
    print("\n| data | models | IoU difference [95 %] |")
    print("|---|---|---|")
    for set_name, title in MASK_SETS.items():
        for a, b in pairs:
            low, high = mask_support.bootstrap(frames[set_name][b], frames[set_name][a])
            difference = mask_support.pooled(frames[set_name][a])[2] - mask_support.pooled(frames[set_name][b])[2]
            print(f"| {title} | {a} - {b} | {difference:+.3f} [{low:+.3f}, {high:+.3f}] |")
    print("\nFalse alarms on the real frames: points of each static class that the mask calls dynamic, of")
    print("all that class's points (`experiments/mask_support/false_alarms.py`).\n")
    print("| model | " + " | ".join(ALARM_CLASSES) + " | all |")
    print("|---|" + "---|" * (len(ALARM_CLASSES) + 1))
    for name in names:
        c = load(f"mask-{name}-kitti-classes")
        cells = [f"{c[k][0]} of {c[k][1]}" if k in c else "-" for k in ALARM_CLASSES]
        print(f"| {name} | " + " | ".join(cells) + f" | {sum(v[0] for v in c.values())} |")
    print()


def seed_table():
    """leafy-parked over its train seeds: each seed's figure, mean +- std over the seeds, and the
    seeds' mean against the shipped model, paired over the same scans (or frames)."""
    print("## leafy-parked over its three train seeds\n")
    print("Each seed's figure, their mean +- std (over the seeds), the shipped model's, and the seeds' mean")
    print("minus the shipped model's with a paired bootstrap 95 % interval: over the test scans (the seeds'")
    print("per-scan mean against the shipped model's scan) or over the frames (the mask, pooled per model).\n")
    print("| data | figure | seed 0 | seed 1 | seed 2 | mean +- std | shipped | seeds' mean - shipped [95 %] |")
    print("|---|---|---|---|---|---|---|---|")
    for set_name, title in SETS.items():
        runs = {name: load(f"eval-{name}-{set_name}")["sparse"]["methods"][name] for name in SEEDS + ["shipped"]}
        for k in ("cd", "rmse", "emd"):
            values = [runs[name][k] for name in SEEDS]
            per_scan = [[scan[k] for scan in runs[name]["per_scan"]] for name in SEEDS]
            seed_mean = [statistics.fmean(scan) for scan in zip(*per_scan)]
            shipped = [scan[k] for scan in runs["shipped"]["per_scan"]]
            print(f"| {title} | {k.upper()} | " + " | ".join(sig(v, 4) for v in values) +
                  f" | {sig(statistics.fmean(values), 4)} +- {sig(statistics.stdev(values), 2)} | {sig(runs['shipped'][k], 4)} | " +
                  mean_difference(seed_mean, shipped, cell_rng(set_name, "seeds", k)) + " |")
    for set_name, title in MASK_SETS.items():
        frames = {name: load(f"mask-{name}-{set_name}")["mask"]["per_frame"] for name in SEEDS + ["shipped"]}
        ious = [mask_support.pooled(frames[name])[2] for name in SEEDS]
        shipped = mask_support.pooled(frames["shipped"])[2]

        def seed_mean_minus_shipped(idx):
            pick = lambda name: [frames[name][i] for i in idx]
            return statistics.fmean(mask_support.pooled(pick(name))[2] for name in SEEDS) - mask_support.pooled(pick("shipped"))[2]

        n = len(frames["shipped"])
        low, high = topology.bootstrap(seed_mean_minus_shipped, n, cell_rng(set_name, "seeds", "mask"))
        print(f"| {title} | mask IoU | " + " | ".join(f"{v:.3f}" for v in ious) +
              f" | {statistics.fmean(ious):.3f} +- {statistics.stdev(ious):.3f} | {shipped:.3f} | "
              f"{statistics.fmean(ious) - shipped:+.3f} [{low:+.3f}, {high:+.3f}] |")
    print()


def slam_tables():
    print("## SLAM inputs (`experiments/slam/run.sh` into `slam/`)\n")
    sim, kitti = (json.loads((HERE / "slam" / f"{n}.json").read_text()) for n in ("sim", "kitti"))
    sequences = sorted(sim)
    print("ATE (m) on the realistic town's SLAM sequences (first 300 frames, sparse 16 x 128, ground removed)")
    print("and on the real KITTI 00 frames 0-49 (sparse, judged on frames 20-49, deskewing off / on).\n")
    slam_models = [line.split()[0] for line in (HERE / "slam" / "models.txt").read_text().splitlines()]
    rows = ["dense-static", "dynamic", "segmented-out"] + [f"{m}/{i}" for m in slam_models for i in ("masked", "hybrid", "output")]
    real = {"dense-static": "dense", "dynamic": "raw"}
    print("| input | " + " | ".join(f"sim {s}" for s in sequences) + " | sim mean | real, deskew off | real, deskew on |")
    print("|---|" + "---|" * (len(sequences) + 3))
    for row in rows:
        ates = [sim[s][row]["ate_m"] for s in sequences]
        name = real.get(row, row)
        cells = [f"{a:.3f}" for a in ates] + [f"{sum(ates) / len(ates):.3f}"]
        cells += [f"{kitti['00'][key]['ate_m']:.3f}" if key in kitti["00"] else "-" for key in (name, name + "+deskew")]
        print(f"| {row} | " + " | ".join(cells) + " |")
    print("\n(the real frames' `dense-static` and `dynamic` cells are the raw dense and raw sparse scans.)\n")


def main():
    models = dict((line.split()[0], line.split()[1:]) for line in (HERE / "results" / "models.txt").read_text().splitlines())
    names = [n for n in MODELS if n in models]  # a model not evaluated (yet) is left out of every table
    pairs = [(a, b) for a, b in PAIRS if a in models and b in models]
    print("# Training on a town with real streets' vegetation (issue 16, part 4)\n")
    print("Built by `python3 experiments/leafy_town/tables.py` from `experiments/leafy_town/results/` and `slam/`")
    print("(`experiments/leafy_town/run.sh`). Models (sha256, and the binary that evaluated each):\n")
    for name in names:
        digest, binary = models[name]
        print(f"- `{name}`: {MODELS[name]}, {digest[:16]}..., {binary}")
    print()
    class_table()
    test_tables(names, pairs)
    mask_tables(names, pairs)
    if all(name in models for name in SEEDS):
        seed_table()
    slam_tables()


if __name__ == "__main__":
    main()
