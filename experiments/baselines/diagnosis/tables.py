#!/usr/bin/env python3
"""Issue 39's diagnosis table from the committed runs: every RUN/ folder here holds a run's
config.json, losses.csv and diag.json (glidr diagnose --json of its best.pt, or last.pt for the
runs as committed before). Prints markdown: per run the validation L1 at the end of each stage, the
diagnosis of its checkpoint, and the reference rows (the identity and the mean training scan);
then the test-split metrics of eval/*.json.

    python3 experiments/baselines/diagnosis/tables.py > experiments/baselines/diagnosis/TABLES.md
"""
import csv
import json
import pathlib
import sys

here = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(here.parent.parent / "topology"))
import tables as topology  # noqa: E402  (the shared statistics)


def stage_ends(config, rows):
    """The validation L1 at the last epoch of each training stage (one stage: the last epoch)."""
    ends, total = [], 0
    for epochs in config.get("stage_epochs") or [len(rows)]:
        total += epochs
        ends.append(float(rows[min(total, len(rows)) - 1]["val_l1"]))
    return ends


def main():
    runs = sorted(p for p in here.iterdir() if (p / "diag.json").is_file())
    print("# Issue 39: why the baselines collapse (diagnosis)\n")
    print("Rebuilt by `tables.py` from the run folders here. Training frames of `town-main`")
    print("(the shipped GLiDR's town: `glidr simulate --preset town --seed 1`), 150 validation frames,")
    print("batch 8, seed 0. L1: validation L1 per scan (normalised units, as `losses.csv`). Spread: how")
    print("far a node's output moves from scan to scan (m; `train::node_spread`), against the targets'.")
    print("False returns: the share of input nodes with no static return that the return head calls one.\n")
    print("| run | arch | coordinates | frames | epochs (stages) | val L1 at each stage's end | lowest val L1 (best.pt: the last stage's) | output spread / target spread (m) | false returns | mean-scan L1 | identity L1 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in runs:
        config = json.loads((run / "config.json").read_text())
        rows = list(csv.DictReader((run / "losses.csv").open()))
        diag = json.loads((run / "diag.json").read_text())
        o = diag["outputs"]
        stages = config.get("stage_epochs") or []
        epochs = f"{config['epochs']}" + (f" ({','.join(map(str, stages))})" if stages else "")
        ends = " / ".join(f"{v:.1f}" for v in stage_ends(config, rows))
        best = min(float(r["val_l1"]) for r in rows)
        false = "-" if o["false_returns"] < 0 else f"{o['false_returns']:.2f}"
        frames = config.get("max_train_frames", 3200)  # the shipped GLiDR's note: 3,200
        print(f"| {run.name} | {config['net']['arch']} | {config['net'].get('coordinates', 'xyz')} | {frames} | {epochs} | "
              f"{ends} | {best:.1f} | {o['output_spread']:.2f} / {o['target_spread']:.2f} | {false} | "
              f"{o['mean_scan_l1']:.1f} | {o['identity_l1']:.1f} |")


def eval_table():
    """Test-split metrics of the same checkpoints (eval/*.json, `glidr eval --per-scan`): CD, EMD,
    RMSE and mask IoU, and CD as a multiple of the shipped GLiDR's with a paired bootstrap over the
    300 test scans (2,000 resamples, seed 0; one training seed: the interval covers the scans, not
    the training)."""
    import random
    methods = {}
    for f in sorted((here / "eval").glob("*.json")):
        for name, m in json.loads(f.read_text())["sparse"]["methods"].items():
            methods.setdefault(name, m)
    glidr = [s["cd"] for s in methods["glidr"]["per_scan"]]
    print("\n## On the test split (300 frames of town-main's sequence 09)\n")
    print("| method | CD | x GLiDR's CD [95 % paired bootstrap] | EMD | RMSE | mask IoU |")
    print("|---|---|---|---|---|---|")
    order = ["identity", "glidr"] + sorted(k for k in methods if k not in ("identity", "glidr"))
    for name in order:
        m = methods[name]
        cd = [s["cd"] for s in m["per_scan"]]
        # Every row the same draws (seed 0), so that the rows' intervals are paired with each other too.
        lo, hi = topology.bootstrap(lambda idx: sum(cd[i] for i in idx) / sum(glidr[i] for i in idx), len(glidr), random.Random(0))
        ratio = sum(cd) / sum(glidr)
        iou = m.get("mask_iou", 0)
        print(f"| {name} | {m['cd']:.0f} | {ratio:.2f} [{lo:.2f}, {hi:.2f}] | {m['emd']:.0f} | "
              f"{m['rmse']:.2f} | {iou:.3f} |")


def input_image_table(folder, title, setting):
    """The releases' input (--input-image filled-polar) against ours (xyz), three training seeds each
    (folder/VARIANT-sSEED/: config.json, losses.csv; folder/eval.json: `glidr eval --per-scan` of
    every best.pt on the test split): each seed's lowest validation L1, and the test CD, each
    scan's CD averaged over the three seeds, the difference paired over the 300 test scans (2,000
    resamples, seed 0)."""
    import random
    import statistics
    folder = here / folder
    if not (folder / "eval.json").is_file():
        return
    methods = json.loads((folder / "eval.json").read_text())["sparse"]["methods"]
    variants = ("filled", "xyz")
    seeds = (0, 1, 2)
    print(f"\n## {title}\n")
    print(setting)
    glidr = next(json.loads(f.read_text())["sparse"]["methods"]["glidr"]["cd"] for f in sorted((here / "eval").glob("*.json")))
    print("| input | lowest val L1, seeds 0 / 1 / 2 | mean +- std | test CD | x GLiDR's CD | EMD | RMSE |")
    print("|---|---|---|---|---|---|---|")
    per_scan = {}
    for v in variants:
        best = [min(float(r["val_l1"]) for r in csv.DictReader((folder / f"{v}-s{s}" / "losses.csv").open())) for s in seeds]
        ms = [methods[f"{v}-s{s}"] for s in seeds]
        per_scan[v] = [statistics.fmean(m["per_scan"][i]["cd"] for m in ms) for i in range(len(ms[0]["per_scan"]))]
        cell = lambda key: f"{statistics.fmean(m[key] for m in ms):.0f} +- {statistics.stdev(m[key] for m in ms):.0f}"
        print(f"| {v} | {' / '.join(f'{b:.1f}' for b in best)} | {statistics.fmean(best):.1f} +- {statistics.stdev(best):.1f} | "
              f"{cell('cd')} | {statistics.fmean(m['cd'] for m in ms) / glidr:.2f} | {cell('emd')} | "
              f"{statistics.fmean(m['rmse'] for m in ms):.2f} |")
    a, b = per_scan["filled"], per_scan["xyz"]
    lo, hi = topology.bootstrap(lambda idx: statistics.fmean(a[i] - b[i] for i in idx), len(a), random.Random(0))
    print(f"\nTest CD, filled - xyz: {statistics.fmean(a) - statistics.fmean(b):+.0f} [{lo:+.0f}, {hi:+.0f}] "
          f"({(statistics.fmean(a) / statistics.fmean(b) - 1) * 100:+.1f} %).")

if __name__ == "__main__":
    main()
    eval_table()
    input_image_table("input-image", "The releases' input image (`--input-image filled-polar`), three seeds",
                      "`dslr-polar-30-noreturn`'s run (1,200 frames x 30 epochs, stages 12, 5, 13) with each pixel's\n"
                      "range and height, every empty pixel filled by max-pooling (`filled`), and as it was, x, y, z\n"
                      "with zeros where empty (`xyz`; its seed 0 is `dslr-polar-30-noreturn` again: the same\n"
                      "losses but for the timings). Test split of town-main (300 frames); the CD column: mean +- std over the seeds; GLiDR's:\n"
                      "the shipped model's on the same split (eval/).\n")
    input_image_table("input-image-moves", "MOVES with the releases' input image, three seeds",
                      "`moves-polar-30`'s run (1,200 frames x 30 epochs, one adversarial stage, its return head; one\n"
                      "thread) with the filled input (`filled`) and as it was (`xyz`; its seed 0 repeats `moves-polar-30`,\n"
                      "trained on two threads, to the last digit of every loss). Test split of town-main\n"
                      "(300 frames); the CD column: mean +- std over the seeds; GLiDR's: the shipped model's (eval/).\n")
