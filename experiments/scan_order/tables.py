#!/usr/bin/env python3
"""Tables of experiments/scan_order (run.sh): the real KITTI frames' masks with rows by laser
(`--sensor hdl64-rings`) against rows by elevation (`hdl64`, experiments/mask_phase's results for
the same models and views), at the eight sampling phases; the differences paired over frames
(bootstrap; a frame keeps its eight phases, and every seed where a recipe's seeds are averaged);
and odometry on the 50 real frames by elevation and by laser. Standard library only.

    python3 experiments/scan_order/tables.py > experiments/scan_order/TABLES.md
"""
import functools
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import cell_rng, load_tables  # noqa: E402

mask_support = load_tables("mask_support")
pooled = mask_support.pooled
PHASE = HERE.parent / "mask_phase" / "results"
PHASES = range(8)
RESAMPLES = 10000
MODELS = {"shipped": "shipped default (train seed 0)", "town-seed1": "the shipped recipe, train seed 1",
          "town-seed2": "the shipped recipe, train seed 2", "graph": "Graph", "cnn": "ConvNets",
          "leafy-seed1": "the shipped recipe on `town-leafy`, seed 1"}
for _seed in range(3):
    MODELS[f"tune-plain-seed{_seed}"] = f"seed {_seed} + one plain epoch at lr 1e-4 (clutter_tune)"
    MODELS[f"tune-poles-seed{_seed}"] = f"seed {_seed} + one epoch with static poles (clutter_tune)"
RECIPES = {"the shipped recipe": ["shipped", "town-seed1", "town-seed2"],
           "+ one plain epoch": [f"tune-plain-seed{s}" for s in range(3)],
           "+ one epoch with poles": [f"tune-poles-seed{s}" for s in range(3)]}
SENSORS = {"elevation": "hdl64", "laser": "hdl64-rings"}


@functools.lru_cache(maxsize=None)
def views(name, rows):
    """[phase][frame] = (tp, fp, fn), read once (the bootstrap asks for them in every resample)."""
    folder, stem = (PHASE, f"mask-{name}-kitti") if rows == "elevation" else (HERE / "results", f"mask-{name}")
    return [json.loads((folder / f"{stem}-{k}.json").read_text())["mask"]["per_frame"] for k in PHASES]


def available(name):
    return all((PHASE / f"mask-{name}-kitti-{k}.json").exists() and (HERE / "results" / f"mask-{name}-{k}.json").exists()
               for k in PHASES)


def all_views(phases):
    return [f for p in phases for f in p]


def seeds_mean_iou(models, frames, rows):
    """The seeds' mean IoU over `frames` (indices), each frame with its eight phases."""
    return statistics.mean(pooled([p[f] for p in views(m, rows) for f in frames])[2] for m in models)


def interval(models, key):
    """Laser - elevation in the seeds' mean IoU, paired bootstrap over frames: (difference, low, high)."""
    n = len(views(models[0], "laser")[0])
    diff = lambda frames: seeds_mean_iou(models, frames, "laser") - seeds_mean_iou(models, frames, "elevation")
    rng = cell_rng("scan_order", key)
    draws = sorted(diff([rng.randrange(n) for _ in range(n)]) for _ in range(RESAMPLES))
    return diff(range(n)), draws[int(0.025 * RESAMPLES)], draws[int(0.975 * RESAMPLES) - 1]


def slam_rows():
    scores = {}
    for rows, sensor in SENSORS.items():
        file = HERE / "results" / f"slam-{sensor}.json"
        if file.exists():
            scores[rows] = json.loads(file.read_text())["00"]
    return scores


def main():
    models = [m for m in MODELS if available(m)]
    shas = dict(line.split(" ", 1) for line in (HERE / "results" / "models.txt").read_text().splitlines())
    print("# Rows by laser: the real frames' masks and odometry (issue 16, part 4)\n")
    print("Built by `python3 experiments/scan_order/tables.py` from `experiments/scan_order/results/` and, for")
    print("rows by elevation, `experiments/mask_phase/results/` (`experiments/scan_order/run.sh`). The three")
    print("labelled real KITTI frames at the eight sampling phases of experiments/mask_phase, masked by")
    print("`glidr augment`'s default (input support, object voting) with the raw scans' rows by elevation")
    print("(`--sensor hdl64`) or by laser (`--sensor hdl64-rings`, the rows from the points' stored order).")
    print("The simulated scans are not affected (`sim-hdl64`). Models (sha256, and the binary of the rows by")
    print("laser):\n")
    for m in models:
        sha, binary = shas[m].split()
        print(f"- `{m}`: {MODELS[m]}, {sha[:16]}..., {binary}")
    holes = HERE / "results" / "holes.json"
    if holes.exists():
        h = json.loads(holes.read_text())
        print("\n## The input's holes\n")
        print("`holes.py`: the share of empty pixels of the sparse 16 x 128 image, all rows and the seven lowest")
        print("(rows 9-15: min - max), and by laser the elevation spread of each laser's pixels on the full 64-row")
        print("image (5th to 95th percentile; min / median / max over the 64 lasers).\n")
        print("| frame | by elevation: all / lowest rows | by laser: all / lowest rows | laser spread (deg) |")
        print("|---|---|---|---|")
        def cells(rows):
            low = rows[9:]
            return f"{statistics.mean(rows):.3f} / {min(low):.2f} - {max(low):.2f}"
        for frame, v in h["real"].items():
            spread = sorted(x for x in v["laser_spread_deg"] if x is not None)
            print(f"| real {frame} | {cells(v['hdl64'])} | {cells(v['hdl64-rings'])} | "
                  f"{spread[0]:.2f} / {statistics.median(spread):.2f} / {spread[-1]:.2f} |")
        for frame, v in h["simulated"].items():
            print(f"| simulated 09/{frame} (`sim-hdl64`) | {cells(v['sim-hdl64'])} | | |")
    print("\n## Each model\n")
    print("Precision, recall and IoU of the dynamic class: phase 0, the IoU's mean +- std over the eight")
    print("phases, and all 8 x 3 views pooled; the difference of the pooled IoU (laser - elevation) with a")
    print("paired bootstrap over frames (10,000 resamples).\n")
    print("| model | rows | phase 0: P / R / IoU | IoU over phases | all views: P / R / IoU | laser - elevation [95 %] |")
    print("|---|---|---|---|---|---|")
    for m in models:
        for rows in SENSORS:
            phases = views(m, rows)
            ious = [pooled(p)[2] for p in phases]
            p0, r0, i0 = pooled(phases[0])
            pa, ra, ia = pooled(all_views(phases))
            cell = ""
            if rows == "laser":
                d, low, high = interval([m], m)
                cell = f"{d:+.3f} [{low:+.3f}, {high:+.3f}]"
            print(f"| {m} | {rows} | {p0:.3f} / {r0:.3f} / {i0:.3f} | {statistics.mean(ious):.3f} +- {statistics.stdev(ious):.3f} "
                  f"| {pa:.3f} / {ra:.3f} / {ia:.3f} | {cell} |")
    print("\n## Each recipe over its three train seeds\n")
    print("All views pooled per seed; mean +- std over the seeds; the seeds' mean difference with a paired")
    print("bootstrap over frames (a resampled frame brings its eight phases and every seed; the interval does")
    print("not hold the seeds' own spread).\n")
    print("| recipe | elevation: seeds 0 / 1 / 2 | mean +- std | laser: seeds 0 / 1 / 2 | mean +- std | laser - elevation [95 %] |")
    print("|---|---|---|---|---|---|")
    for recipe, seeds in RECIPES.items():
        if not all(m in models for m in seeds):
            continue
        cells = []
        for rows in SENSORS:
            ious = [pooled(all_views(views(m, rows)))[2] for m in seeds]
            cells.append(" / ".join(f"{v:.3f}" for v in ious) + f" | {statistics.mean(ious):.3f} +- {statistics.stdev(ious):.3f}")
        d, low, high = interval(seeds, recipe)
        print(f"| {recipe} | {cells[0]} | {cells[1]} | {d:+.3f} [{low:+.3f}, {high:+.3f}] |")
    scores = slam_rows()
    if len(scores) == len(SENSORS):
        print("\n## Odometry on the 50 real frames\n")
        print("`glidr slam-eval --kitti` on KITTI 00 frames 0-49 (all registered, frames 20-49 judged), sparse")
        print("16 x 128, ground kept, the shipped model; `dense` is the raw 64-beam scans (no projection, the same")
        print("in both runs). ATE (m) with deskewing off / on, RPE (m a frame, deskewing off) and rigidity (m).\n")
        print("| input | elevation: ATE off / on | RPE | rigidity | laser: ATE off / on | RPE | rigidity |")
        print("|---|---|---|---|---|---|---|")
        for method in ["dense", "raw", "glidr/masked", "glidr/output", "glidr/hybrid"]:
            cells = []
            for rows in SENSORS:
                s, d = scores[rows][method], scores[rows][method + "+deskew"]
                cells.append(f"{s['ate_m']:.3f} / {d['ate_m']:.3f} | {s['rpe_trans_m']:.3f} | {s['rigidity']:.3f}")
            print(f"| {method} | {cells[0]} | {cells[1]} |")
    print()


if __name__ == "__main__":
    main()
