#!/usr/bin/env python3
"""Tables of experiments/varied_town/results: each model's mask by SemanticKITTI class on two
fresh simulated towns (`town` and `town-varied`, seed 7, test sequence 09) and on the seven
labelled real KITTI 00 frames under experiments/real_mask's protocol (the model chosen on six
frames, reported on the seventh), and the shipped recipe's Table 1 on the fresh town from
experiments/topology/results/ship/. Differences are paired bootstraps: over the 300 test scans
(simulated) or the seven frames (real).

    python3 experiments/varied_town/tables.py > experiments/varied_town/TABLES.md"""
import functools
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import BUILDING, MOVABLE, SEMANTIC_NAMES as NAMES, cell_rng, load_tables  # noqa: E402

real_mask, topology = load_tables("real_mask"), load_tables("topology")
counts, scores, leave_one_out = real_mask.counts, real_mask.scores, real_mask.leave_one_out
SHIP = HERE.parent / "topology" / "results" / "ship"

# name: (what it is, its Table 1 run under experiments/topology/results/ship/; None: its results/NAME/fresh.json)
MODELS = {
    "shipped": ("the shipped default (`models/glidr-sparse-town`: the recipe on `town`, train seed 0)", "authors-code-3200x8"),
    "varied-seed0": ("the same recipe on `town-varied` (seed 1), train seed 0", "authors-code-3200x8-town-varied"),
    "people-seed0": ("the same recipe on `town-people` (seed 1), train seed 0", "authors-code-3200x8-town-people"),
    "people-seed1": ("the same recipe on `town-people` (seed 1), train seed 1", "authors-code-3200x8-town-people-seed1"),
    "people-seed2": ("the same recipe on `town-people` (seed 1), train seed 2", "authors-code-3200x8-town-people-seed2"),
    "flush-seed0": ("the same recipe on `town-flush` (seed 1), train seed 0", "authors-code-3200x8-town-flush"),
    "flush-seed1": ("the same recipe on `town-flush` (seed 1), train seed 1", "authors-code-3200x8-town-flush-seed1"),
    "flush-seed2": ("the same recipe on `town-flush` (seed 1), train seed 2", "authors-code-3200x8-town-flush-seed2"),
    "people-ensemble": ("the three `town-people` seeds' ensemble (`results/people-ensemble/ensemble.json`: node by node the "
                        "median member's output, src/augment/ensemble.hpp)", None),
}
# The shipped recipe's own seeds on `town` (their Table 1 only: their checkpoints are not kept).
TOWN_SEEDS = {"seed 0": "authors-code-3200x8", "seed 1": "authors-code-3200x8-seed1", "seed 2": "authors-code-3200x8-seed2"}
RECALL_CLASSES = [10, 20, 18, 13, 30, 252, 259, 258, 257, 253, 254]
RESAMPLES = 2000  # the simulated cells pool 300 scans a resample
# The real frames whose close walls walls.py found removed, which town-flush was designed from: a
# town-flush model's figure on them is not held out.
WALLS_DIAGNOSED = ("000052", "000088", "004501")


def fresh_path(model):
    """The model's `glidr eval --per-scan` on the fresh town's test split."""
    run = MODELS[model][1]
    return SHIP / run / "fresh.json" if run else HERE / "results" / model / "fresh.json"


@functools.lru_cache(maxsize=None)
def fresh_methods(path):
    """A fresh.json's sparse methods (each file read once)."""
    return json.loads(path.read_text())["sparse"]["methods"]


def load(model, name):
    with open(HERE / "results" / model / f"{name}.json") as f:
        return json.load(f)


def load_text(model, name):
    return (HERE / "results" / model / name).read_text().strip()


def present():
    return [m for m in MODELS if (HERE / "results" / m / "real.json").is_file()]


def pooled_classes(frames):
    """{class: [points, called dynamic]} over frames."""
    total = {}
    for frame in frames.values():
        for c, (n, d) in frame.items():
            t = total.setdefault(int(c), [0, 0])
            t[0] += n
            t[1] += d
    return total


def simulated(models):
    print("## The mask on fresh simulated towns, by class\n")
    print("`glidr augment --sensor sim-hdl64` with its defaults (input support, the object vote at 0.15 m) on")
    print("the test sequence 09 of a town of seed 7 of each preset (300 raw 64-beam frames, pooled): precision,")
    print("recall and IoU of the dynamic class, then the share of each movable class's points called dynamic")
    print("(its recall; `-`: the town has none).\n")
    head = " | ".join(NAMES[c] for c in RECALL_CLASSES)
    for town in ("town-seed7", "town-varied-seed7"):
        print(f"### `{town.rsplit('-', 1)[0]}`, seed 7\n")
        print(f"| model | precision | recall | IoU | IoU minus shipped's [95 %] | {head} |")
        print("|---|---|---|---|---|" + "---|" * len(RECALL_CLASSES))
        base = load("shipped", town)["frames"]
        frames = sorted(base)
        base_rows = [counts(base[f]) for f in frames]
        for m in models:
            result = load(m, town)
            rows = [counts(result["frames"][f]) for f in frames]
            p, r, iou = scores(rows)
            diff = ""
            if m != "shipped":
                low, high = real_mask.bootstrap(base_rows, rows, (town, m), RESAMPLES)
                diff = f"{iou - scores(base_rows)[2]:+.3f} [{low:+.3f}, {high:+.3f}]"
            classes = pooled_classes(result["frames"])
            cells = " | ".join(f"{classes[c][1] / classes[c][0]:.3f}" if classes.get(c, [0])[0] else "-" for c in RECALL_CLASSES)
            print(f"| `{m}` | {p:.3f} | {r:.3f} | {iou:.3f} | {diff} | {cells} |")
        points = pooled_classes(base)
        print("| points (shipped's run) | | | | | " + " | ".join(f"{points.get(c, [0])[0]:,}" for c in RECALL_CLASSES) + " |\n")


def nodes(models):
    print("## What the network does at the movable objects' nodes\n")
    print("`nodes.py`, every 5th frame of the same test sequences: of each class's sparse input nodes (16 x 128),")
    print("the share the network removes (its static output more than 1 m behind the input's point, or empty), beside")
    print("the share its static target says should go. The mask can find only what the network removed.\n")
    shown = [10, 18, 13, 30, 252, 254, 253]
    print("| town | model | " + " | ".join(f"{NAMES[c]} removed (should go)" for c in shown) + " |")
    print("|---|---|" + "---|" * len(shown))
    for town in ("town-seed7", "town-varied-seed7"):
        for m in models:
            path = HERE / "results" / m / f"nodes-{town}.json"
            if not path.is_file():
                continue
            stats = json.loads(path.read_text())
            cells = []
            for c in shown:
                s = stats.get(str(c))
                cells.append(f"{s['removed'] / s['nodes']:.2f} ({s['should_go'] / s['nodes']:.2f}) of {s['nodes']:,}" if s else "-")
            print(f"| `{town.rsplit('-', 1)[0]}` | `{m}` | " + " | ".join(cells) + " |")
    print()


def real(models):
    print("## The seven labelled real frames\n")
    print("experiments/real_mask's protocol: `glidr augment`'s defaults with each model, the seven labelled KITTI 00")
    print("frames (0, 1, 2, 52, 88, 850, 4501), every movable class dynamic.\n")
    results = {m: load(m, "real") for m in models}
    frames = sorted(results["shipped"])
    rows = {m: [counts(results[m][f]) for f in frames] for m in models}
    print("| model | precision | recall | IoU | IoU minus shipped's [95 %] | " + " | ".join(f"IoU {f}" for f in frames) + " |")
    print("|---|---|---|---|---|" + "---|" * len(frames))
    for m in models:
        p, r, iou = scores(rows[m])
        diff = ""
        if m != "shipped":
            low, high = real_mask.bootstrap(rows["shipped"], rows[m], ("real", m), RESAMPLES)
            diff = f"{iou - scores(rows['shipped'])[2]:+.3f} [{low:+.3f}, {high:+.3f}]"
        print(f"| `{m}` | {p:.3f} | {r:.3f} | {iou:.3f} | {diff} | " + " | ".join(f"{scores([x])[2]:.3f}" for x in rows[m]) + " |")
    print()
    if len(models) > 1:
        print("**Leave one frame out**: the model with the best pooled IoU on six frames, scored on the seventh.\n")
        print("| held-out frame | chosen on the other six | precision | recall | IoU |")
        print("|---|---|---|---|---|")
        held_out = leave_one_out(models, rows)
        for f, (chosen, row) in zip(frames, held_out):
            p, r, iou = scores([row])
            print(f"| {f} | `{chosen}` | {p:.3f} | {r:.3f} | {iou:.3f} |")
        p, r, iou = scores([row for _, row in held_out])
        print(f"| pooled | | {p:.3f} | {r:.3f} | {iou:.3f} |\n")
    print("False alarms (static classes called dynamic) and misses (movable classes called static), points,")
    print("all seven frames; classes with at least 50 in some column.\n")
    print("| class | points | " + " | ".join(f"`{m}`" for m in models) + " |")
    print("|---|---|" + "---|" * len(models))
    totals = {m: pooled_classes(results[m]) for m in models}
    errors = {m: {c: (d if c not in MOVABLE else n - d) for c, (n, d) in totals[m].items()} for m in models}
    classes = sorted({c for m in models for c, e in errors[m].items() if e >= 50}, key=lambda c: (c in MOVABLE, c))
    for c in classes:
        kind = "missed" if c in MOVABLE else "false alarms"
        cells = " | ".join(f"{errors[m].get(c, 0):,}" for m in models)
        print(f"| {NAMES.get(c, str(c))} ({kind}) | {totals['shipped'][c][0]:,} | {cells} |")
    print()


def screen_share(model):
    """unlabelled.sh's share of the input points called dynamic on frames 3-49, or None."""
    if not (HERE / "results" / model / "unlabelled.json").is_file():
        return None
    summary = load(model, "unlabelled")
    return summary["dynamic_points"] / summary["points_in"], summary["points_in"]


def unlabelled(models):
    shares = {m: share for m in models if (share := screen_share(m))}
    if not shares:
        return
    print("## A screen without labels: the real KITTI 00 frames 3-49\n")
    print("`unlabelled.sh`: `glidr augment`'s defaults on the 47 real frames of `kitti-00-frames-0-49` that are")
    print("not among the labelled seven; the share of their input points the mask calls dynamic.\n")
    print("| model | called dynamic | of the points |")
    print("|---|---|---|")
    for m, (share, points) in shares.items():
        print(f"| `{m}` | {share:.3f} | {points:,} |")
    print()


def walls():
    """walls.py's results: which real walls the networks remove, and how far walls stand."""
    path = HERE / "results" / "walls.json"
    if not path.is_file():
        return
    result = json.loads(path.read_text())
    frames = sorted(result["real_walls"])
    print("## Real walls near the sensor: removed by the network, and how far they stand\n")
    print("`walls.py`: of the sparse input's building nodes within 12 m of the sensor, those the network")
    print("removes (its static output more than 1 m behind the input, or empty), frame by frame; then the")
    print("walls' distance across the car (5th percentile of |y| of the building points within 15 m ahead")
    print("or behind), on the real frames and on simulated validation sequences (every 5th frame, both sides).\n")
    print("| model | " + " | ".join(frames) + " |")
    print("|---|" + "---|" * len(frames))
    for name, per_frame in result["models"].items():
        print(f"| `{name}` | " + " | ".join(f"{per_frame[f]['near_removed']} of {per_frame[f]['near_nodes']}"
                                         for f in frames) + " |")
    print("| real walls left / right (m) | " + " | ".join(
        "{} / {}".format(*(result["real_walls"][f][side] or "-" for side in ("left", "right"))) for f in frames) + " |")
    print()
    print("| walls beside the street | sides | nearest (m) | 5th percentile (m) | share under 8.3 m |")
    print("|---|---|---|---|---|")
    real = sorted(d for f in frames for d in result["real_walls"][f].values() if d is not None)
    for name, sides in [*result["simulated_walls"].items(), ("the seven real frames", real)]:
        p5 = sides[max(0, round(0.05 * len(sides)) - 1)]
        print(f"| `{name}` | {len(sides)} | {sides[0]:.2f} | {p5:.2f} | {sum(d < 8.3 for d in sides) / len(sides):.2f} |")
    print()


def table1(models):
    print("## Table 1 on the fresh `town` (seed 7, test split)\n")
    print("`glidr eval --per-scan` of each model's run beside the identity (experiments/topology/ship.sh's")
    print("`fresh.json`): per-scan means, and the change against returning the input. The shipped recipe's")
    print("three train seeds on `town` give the seed spread.\n")
    print("| model | CD | EMD | RMSE | node mask IoU | CD vs identity | EMD vs identity | RMSE vs identity |")
    print("|---|---|---|---|---|---|---|---|")

    def row(label, path):
        if not path.is_file():
            return None
        methods = fresh_methods(path)
        a, i = methods["authors-code"], methods["identity"]
        gains = [100 * (a[k] / i[k] - 1) for k in ("cd", "emd", "rmse")]
        print(f"| {label} | {a['cd']:.0f} | {a['emd']:.0f} | {a['rmse']:.3f} | {a['mask_iou']:.3f} | "
              + " | ".join(f"{g:+.1f} %" for g in gains) + " |")
        return gains

    seeds = [g for g in (row(f"`town`, {label}", SHIP / run / "fresh.json") for label, run in TOWN_SEEDS.items()) if g]
    if len(seeds) > 1:
        cells = " | ".join(f"{statistics.mean(g):+.1f} +- {statistics.stdev(g):.1f} %" for g in zip(*seeds))
        print(f"| `town`, the {len(seeds)} seeds | | | | | {cells} |")
    for m in models:
        if m != "shipped":
            row(f"`{m}`", fresh_path(m))
    print()


def fresh_flush():
    """The shipped model beside town-flush's seed 2 on the test split of a fresh town-flush (seed 7):
    results/town-flush-seed7.json, one `glidr eval --per-scan` of both."""
    path = HERE / "results" / "town-flush-seed7.json"
    if not path.is_file():
        return
    methods = fresh_methods(path)
    print("## Table 1 on a fresh `town-flush` (seed 7, test split): one `town-flush` seed\n")
    print("`glidr eval --per-scan --models shipped=...,flush-seed2=...` on a `town-flush` of seed 7 (never trained")
    print("or chosen on); the change against the identity, and the CD gain's difference from the shipped model's")
    print("(points; + = less gain), its 95 % interval from the test scans resampled together. One train seed.\n")
    print("| model | CD | EMD | RMSE | node mask IoU | CD vs identity | EMD vs identity | RMSE vs identity |")
    print("|---|---|---|---|---|---|---|---|")
    i = methods["identity"]
    for name in ("shipped", "flush-seed2"):
        a = methods[name]
        gains = " | ".join(f"{100 * (a[k] / i[k] - 1):+.1f} %" for k in ("cd", "emd", "rmse"))
        print(f"| `{name}` | {a['cd']:.0f} | {a['emd']:.0f} | {a['rmse']:.3f} | {a['mask_iou']:.3f} | {gains} |")
    base, cd, identity = ([x["cd"] for x in methods[m]["per_scan"]] for m in ("shipped", "flush-seed2", "identity"))
    difference = gain_difference(base, cd, identity, cell_rng("cd gain town-flush", "flush-seed2"))
    print("\n`flush-seed2`'s CD gain minus the shipped model's: {:+.2f} points [{:+.2f}, {:+.2f}].\n".format(*difference))


def per_scan_cd(model):
    """The fresh town's per-scan CD of a model's run and of the identity."""
    methods = fresh_methods(fresh_path(model))
    return [x["cd"] for x in methods["authors-code"]["per_scan"]], [x["cd"] for x in methods["identity"]["per_scan"]]


def gain_difference(base, cd, identity, rng):
    """CD gain against the identity of per-scan CDs `cd` minus that of `base` (percentage points),
    and its 95 % interval, the scans resampled together."""
    gain = lambda idx: 100 * (sum(cd[i] for i in idx) - sum(base[i] for i in idx)) / sum(identity[i] for i in idx)  # noqa: E731
    return (gain(range(len(cd))), *topology.bootstrap(gain, len(cd), rng))


def cd_gain_difference(model):
    """A model's CD gain on the fresh town minus the shipped model's, with its interval."""
    (base, identity), (cd, own_identity) = per_scan_cd("shipped"), per_scan_cd(model)
    if own_identity != identity:  # the scans are paired by their order in fresh.json
        raise SystemExit(f"{model}: its fresh town's identity rows are not the shipped model's")
    return gain_difference(base, cd, identity, cell_rng("cd gain", model))


def recipe_seeds(models, preset, with_ensemble=None):
    """A preset's train seeds (MODELS named PRESET-seedN), mean +- std, beside the shipped default."""
    seeds = [m for m in models if m.startswith(f"{preset}-seed")]
    ensemble = with_ensemble if with_ensemble in models else None
    if not seeds:
        return
    print(f"## `town-{preset}` over its {len(seeds)} train seed{'s' if len(seeds) > 1 else ''}\n")
    print("Each seed's figures from the tables above, mean +- std over the seeds, beside the shipped default")
    print("(one model; its recipe's CD spread over three seeds on `town` in Table 1). Buildings called")
    print("dynamic: points of the seven real frames; the screen: the share called dynamic on frames 3-49.\n")

    def figures(m):
        town = load(m, "town-seed7")["frames"]
        real_frames = load(m, "real")
        walking = pooled_classes(town)[254]
        fresh = fresh_methods(fresh_path(m))
        screen = screen_share(m)
        return [walking[1] / walking[0], scores([counts(town[f]) for f in sorted(town)])[2],
                scores([counts(real_frames[f]) for f in sorted(real_frames)])[2],
                scores([counts(real_frames[f]) for f in sorted(real_frames) if f not in WALLS_DIAGNOSED])[2],
                100 * (fresh["authors-code"]["cd"] / fresh["identity"]["cd"] - 1),
                pooled_classes(real_frames)[BUILDING][1], screen[0] if screen else float("nan")]

    names = ["fresh `town`: walking people found", "fresh `town`: mask IoU", "seven real frames: IoU",
             "real frames 0, 1, 2, 850 (not the walls' diagnosis frames): IoU",
             "fresh `town`: CD vs identity (%)", "seven real frames: buildings called dynamic",
             "frames 3-49: share called dynamic (the screen)"]
    formats = ["{:.3f}", "{:.3f}", "{:.3f}", "{:.3f}", "{:.1f}", "{:,.0f}", "{:.3f}"]
    base = figures("shipped")
    per_seed = [figures(m) for m in seeds]
    together = figures(ensemble) if ensemble else None
    print("| figure | shipped | " + " | ".join(f"`{m}`" for m in seeds) + " | mean +- std |"
          + (f" `{ensemble}` |" if ensemble else ""))
    print("|---|---|" + "---|" * len(seeds) + "---|" + ("---|" if ensemble else ""))
    for i, (name, form) in enumerate(zip(names, formats)):
        values = [f[i] for f in per_seed]
        spread = (form.format(statistics.mean(values)) + " +- " + form.format(statistics.stdev(values))
                  if len(values) > 1 else "-")
        print(f"| {name} | {form.format(base[i])} | " + " | ".join(form.format(v) for v in values)
              + f" | {spread} |" + (f" {form.format(together[i])} |" if ensemble else ""))
    cells = " | ".join("{:+.2f} [{:+.2f}, {:+.2f}]".format(*cd_gain_difference(m)) for m in seeds)
    last = " {:+.2f} [{:+.2f}, {:+.2f}] |".format(*cd_gain_difference(ensemble)) if ensemble else ""
    print(f"| fresh `town`: CD change vs identity minus shipped's (points; + = less gain) [95 %] | | {cells} | |{last}")
    print()


def main():
    models = present()
    print("# The mask by class, with and without real streets' movable objects in training\n")
    print("Built by `python3 experiments/varied_town/tables.py` from `experiments/varied_town/results/`")
    print("(`experiments/varied_town/run.sh NAME MODEL`). Models:\n")
    for m in models:
        print(f"- `{m}`: {MODELS[m][0]}; model {load_text(m, 'model.txt')}, binary {load_text(m, 'binary.txt')}.")
    print()
    simulated(models)
    nodes(models)
    real(models)
    unlabelled(models)
    walls()
    table1(models)
    fresh_flush()
    recipe_seeds(models, "people", with_ensemble="people-ensemble")
    recipe_seeds(models, "flush")


if __name__ == "__main__":
    main()
