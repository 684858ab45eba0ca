#!/usr/bin/env python3
"""Rebuilds Table 1 (issue 17) from the committed results of the baselines and the topology ablation.

    python3 experiments/baselines/tables.py > experiments/baselines/TABLES.md

Rows: identity (the input), the baselines of experiments/baselines/results/ROW/seed-S/ (run.sh),
Graph and the GLiDR variants of experiments/topology/results/ (the same data and budget). Each
row: mean +- std over seeds of the test split's per-scan means (sequence 09, 300 frames, paper
metrics, metres, sparse 16 x 128), mask IoU pooled from per-scan counts; then the difference from
the identity, a paired bootstrap over test scans (each scan's value averaged over the row's seeds;
95 % percentile interval). Then the SLAM comparison of experiments/baselines/slam/ (slam.sh): each
row's ATE and RPE per SLAM input, mean +- std over its seeds' checkpoints, beside the reference
inputs; the best baseline is the one with the lowest mean CD in Table 1, as in the paper.
Last, Table 1's dense 64 x 128 columns (issue 20): the baselines of results/ROW-dense-3200x8/
(`BEAMS=64 TRAIN=3200 EPOCHS=8 run.sh`) beside the dense ship runs of experiments/topology/results/
ship/ROW-dense-3200x8/ (the shipped models/glidr-dense-town), all at that recipe, on the dense test
split of the realistic town (/work/data/town-main), with the same statistics, and their SLAM
comparison of slam-dense/ (`BEAMS=64 slam.sh`) when it has been run.
Standard library only.
"""
import json
import os
import random
import statistics
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "topology"))
import tables as topology  # noqa: E402  (the shared statistics)

BASELINES = {
    "cnn": "ConvNets (`--arch cnn --residual`)",
    "dslr": "DSLR (`--arch dslr`)",
    "moves": "MOVES (`--arch moves`)",
    "topoae": "TopoAE (`--arch topoae --lambda-auto 1`)",
}
METRICS = topology.METRICS
sig = topology.sig


def load(results, rows):
    runs = {}
    for row in rows:
        folder = os.path.join(results, row)
        if not os.path.isdir(folder):
            continue
        for seed_dir in sorted(os.listdir(folder)):
            file = os.path.join(folder, seed_dir, "eval.json")
            if os.path.exists(file):
                with open(file) as f:
                    runs.setdefault(row, []).append({"seed": int(seed_dir.split("-")[1]), "eval": json.load(f)})
    return runs


def main():
    baselines = load(os.path.join(here, "results"), BASELINES)
    ablation = load(os.path.join(here, "..", "topology", "results"), topology.ROWS)
    rows = [(row, BASELINES[row], baselines[row]) for row in BASELINES if row in baselines]
    rows += [(row, topology.LABELS[row], ablation[row]) for row in topology.ROWS if row in ablation]
    print("# Table 1 on simulated data: tables\n")
    print("Built by `experiments/baselines/tables.py` from `experiments/baselines/results/` and")
    print("`experiments/topology/results/` (every run: 1,200 training frames x 6 epochs, batch 8).\n")
    if not rows:
        print("(no evaluated run yet)")
        return
    rng = random.Random(17)  # one sequence of draws over the sparse table's cells, as before
    print_table1(rows, "sparse", "method - identity; negative is better but for the mask", lambda name, m: rng)

    slam_tables([(row, label) for row, label, _ in rows], best_baseline(rows, "sparse"), os.path.join(here, "slam"), "sparse 16 x 128")
    dense = dense_tables()
    # The SLAM comparison of `BEAMS=64 slam.sh` (slam-dense/): the baselines' rows, then the ship runs'.
    slam_rows = [(row, BASELINES[row]) for row in BASELINES] + [(row, topology.LABELS[row]) for row in SHIP_MODELS]
    slam_tables(slam_rows, best_baseline(dense, "dense"), os.path.join(here, "slam-dense"), "dense 64 x 128")
    converged_tables()
    shipped_tables()


def print_table1(rows, setting, sign_note, rng_for):
    """Table 1 in `setting` ("sparse" or "dense"): each row's mean +- std over its seeds, then its
    difference from the identity (each scan's value averaged over the row's seeds), with a paired
    bootstrap interval drawn from rng_for(name, metric), and the relative change of the mean. Rows:
    (method name in eval.json, label, runs)."""
    identity = topology.method(rows[0][2][0], "identity", setting)
    header = "| method | seeds | " + " | ".join(m.upper() for m in METRICS) + " | mask IoU |"
    lines = [header, "|---|---|" + "---|" * (len(METRICS) + 1)]
    lines.append("| identity (the input) | - | " + " | ".join(f"{sig(identity[m], 4)}" for m in METRICS) + f" | {identity['mask_iou']:.3f} |")
    for name, label, entries in rows:
        cells = [topology.mean_std([topology.method(e, name, setting)[m] for e in entries]) for m in METRICS + ["mask_iou"]]
        lines.append(f"| {label} | {len(entries)} | " + " | ".join(cells) + " |")
    print("\n".join(lines))
    print(f"\nDifference from the identity ({sign_note}), paired")
    print("bootstrap over the test scans, 95 % interval, and the relative change of the mean:\n")
    lines = ["| method | " + " | ".join(m.upper() for m in METRICS) + " |", "|---|" + "---|" * len(METRICS)]
    for name, label, entries in rows:
        cells = []
        for m in METRICS:
            a = topology.per_scan_mean(entries, name, m, setting)
            b = [s[m] for s in topology.method(entries[0], "identity", setting)["per_scan"]]
            change = 100 * statistics.fmean(x - y for x, y in zip(a, b)) / statistics.fmean(b)
            cells.append(f"{topology.mean_difference(a, b, rng_for(name, m))} ({change:+.0f} %)")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    print("\n".join(lines))


DENSE = "-dense-3200x8"  # the recipe of models/glidr-dense-town: 3,200 training frames x 8 epochs
SHIP_MODELS = {"graph": "graph-town", "authors-code": "authors-code"}  # ship.sh's model name of each row


def read_json(file):
    with open(file) as f:
        return json.load(f)


def dense_tables():
    """Prints Table 1's dense columns; returns their rows, (method name in eval.json, label, runs) each."""
    runs = load(os.path.join(here, "results"), [row + DENSE for row in BASELINES])
    rows = [(row, BASELINES[row], runs[row + DENSE]) for row in BASELINES if row + DENSE in runs]
    # The mask on the labelled real frames: (label, seed, mask, false alarms by class) a run.
    real = [(BASELINES[row], seed_dir, read_json(os.path.join(folder, seed_dir, "kitti.json"))["mask"],
             read_json(os.path.join(folder, seed_dir, "kitti-classes.json")))
            for row in BASELINES for folder in [os.path.join(here, "results", row + DENSE)] if os.path.isdir(folder)
            for seed_dir in sorted(os.listdir(folder)) if os.path.exists(os.path.join(folder, seed_dir, "kitti.json"))]
    for row, model in SHIP_MODELS.items():
        folder = os.path.join(here, "..", "topology", "results", "ship", row + DENSE)
        if os.path.exists(os.path.join(folder, "test.json")):
            rows.append((model, topology.LABELS[row], [{"seed": 0, "eval": read_json(os.path.join(folder, "test.json"))}]))
        if os.path.exists(os.path.join(folder, f"kitti-{model}.json")):
            real.append((topology.LABELS[row], "seed-0", read_json(os.path.join(folder, f"kitti-{model}.json"))["mask"],
                         read_json(os.path.join(folder, f"kitti-{model}-classes.json"))))
    if not rows:
        return rows
    print("\n## Table 1, dense 64 x 128\n")
    print("Every row at the dense model's recipe (3,200 training frames x 8 epochs, batch 8, seed 0 and up),")
    print("on the dense test split of the realistic town (sequence 09, 300 frames, paper metrics, metres);")
    print("the GLiDR and Graph rows are ship.sh's (`BEAMS=64 TRAIN=3200 EPOCHS=8`), one seed each.\n")
    # Each cell's own draws (seeded by its row and metric), so that a row's interval does not move
    # when another row arrives.
    print_table1(rows, "dense", "method - identity", lambda name, m: random.Random(f"dense {name} {m} identity"))
    if real:
        classes = ["vegetation", "trunk", "pole", "other-object", "building"]
        print("\nThe mask on the three labelled real KITTI frames (`kitti-00-sample`, raw 64-beam points, object")
        print("voting on); false alarms: points of a static class called dynamic, of all that class's points:\n")
        lines = ["| row | seed | precision | recall | IoU | " + " | ".join(classes) + " |", "|---|---|---|---|---|" + "---|" * len(classes)]
        for label, seed, mask, alarms in real:
            cells = [f"{mask['precision']:.3f}", f"{mask['recall']:.3f}", f"{mask['iou']:.3f}"]
            cells += [f"{alarms[k][0]} of {alarms[k][1]}" if k in alarms else "-" for k in classes]
            lines.append(f"| {label} | {seed.split('-')[1]} | " + " | ".join(cells) + " |")
        print("\n".join(lines))
    shipped = [r for r in rows if r[0] == SHIP_MODELS["authors-code"]]
    others = [r for r in rows if r[0] != SHIP_MODELS["authors-code"]]
    if shipped and others:
        print("\nThe shipped dense model against each other row (shipped - row; negative: the shipped model is")
        print("better), paired over the test scans as above:\n")
        glidr = shipped[0]
        lines = ["| row | " + " | ".join(m.upper() for m in METRICS) + " |", "|---|" + "---|" * len(METRICS)]
        for name, label, entries in others:
            cells = [topology.mean_difference(topology.per_scan_mean(glidr[2], glidr[0], m, "dense"),
                                              topology.per_scan_mean(entries, name, m, "dense"), random.Random(f"dense {name} {m} shipped"))
                     for m in METRICS]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        print("\n".join(lines))
    return rows


SLAM_INPUTS = ("output", "masked", "hybrid")


def best_baseline(rows, setting):
    """The baseline of `rows` (row, label, runs) with the lowest mean CD, as the paper picks it."""
    baselines = [r for r in rows if r[0] in BASELINES]
    if not baselines:
        return None
    return min(baselines, key=lambda r: statistics.fmean(topology.method(e, r[0], setting)["cd"] for e in r[2]))[0]


def slam_tables(rows, best, folder, setting):
    """The SLAM comparison of slam.sh's `folder`: rows (row, label), each model named ROW-sSEED."""
    sets = [("sim.json", f"Simulated SLAM sequences, first 300 frames, {setting}, ground removed",
             ("dense-static", "dynamic", "segmented-out", "moving-out"), [""]),
            ("kitti.json", f"Real KITTI 00, frames 0-49, scored on 20-49, {setting}, ground kept",
             ("dense", "raw"), ["", "+deskew"])]
    for file, title, references, suffixes in sets:
        path = os.path.join(folder, file)
        if not os.path.exists(path):
            continue
        with open(path) as f:
            results = json.load(f)
        sequences = sorted(results)
        columns = [(s, x) for s in sequences for x in suffixes]
        print(f"\n## SLAM: {title}\n")
        print("ATE (m) / RPE translation (m a frame), mean +- std over the row's seeds; `best baseline`")
        print(f"is the baseline with the lowest mean CD in Table 1 ({best}).\n")
        head = " | ".join(f"{s}{x or ''}" for s, x in columns)
        lines = [f"| method | input | seeds | {head} |", "|---|---|---|" + "---|" * len(columns)]
        for name in (r for r in references if r in results[sequences[0]]):  # moving-out: slam-eval's since 2ecf10f
            cells = [f"{results[s][name + x]['ate_m']:.3f} / {results[s][name + x]['rpe_trans_m']:.3f}" for s, x in columns]
            lines.append(f"| {name} | - | - | " + " | ".join(cells) + " |")
        for row, label in rows:
            for slam_input in SLAM_INPUTS:
                keys = sorted({k.split("/")[0] for k in results[sequences[0]] if k.startswith(row + "-s") and k.endswith("/" + slam_input)})
                if not keys:
                    continue
                cells = []
                for s, x in columns:
                    ate = [results[s][f"{k}/{slam_input}{x}"]["ate_m"] for k in keys]
                    rpe = [results[s][f"{k}/{slam_input}{x}"]["rpe_trans_m"] for k in keys]
                    cells.append(f"{topology.mean_std(ate)} / {topology.mean_std(rpe)}")
                name = label + (" (best baseline)" if row == best else "")
                lines.append(f"| {name} | {slam_input} | {len(keys)} | " + " | ".join(cells) + " |")
        print("\n".join(lines))


# Issue 39: DSLR and MOVES as the diagnosis found them to work (experiments/baselines/diagnosis/),
# each at the shipped GLiDR's 45 minutes on its 3,200 frames of town-main (run.sh's rows with their
# own epochs), against the shipped GLiDR's recipe over its three seeds (experiments/topology/
# results/ship/authors-code-3200x8{,-seed1,-seed2}/test.json), on town-main's test split.
CONVERGED = {"dslr-polar-3200x90": ("DSLR (`--arch dslr --coordinates polar --no-return-head`, 90 epochs: 35 minutes)", "dslr-polar", 3.1),
             "dslr-polar-3200x120": ("DSLR (the same, 120 epochs: 45 minutes)", "dslr-polar", 3.1),
             "moves-polar-3200x72": ("MOVES (`--arch moves --coordinates polar`, 72 epochs: 45 minutes)", "moves-polar", 2.2),
             "dslr-polar-6400x60": ("DSLR, 16 towns (towns16.sh: 6,400 frames x 60 epochs: the scans of 3,200 x 120)", "dslr-polar", 3.1),
             "moves-polar-6400x36": ("MOVES, 16 towns (towns16.sh: 6,400 frames x 36 epochs: the scans of 3,200 x 72)", "moves-polar", 2.2),
             "dslr-filled-3200x120": ("DSLR, the releases' input (`--input-image filled-polar`, 120 epochs: 45 minutes)", "dslr-filled", 3.1),
             "moves-filled-3200x72": ("MOVES, the releases' input (`--input-image filled-polar`, 72 epochs: 45 minutes)", "moves-filled", 2.2),
             "dslr-filled-6400x60": ("DSLR, the releases' input, 16 towns (6,400 frames x 60 epochs)", "dslr-filled", 3.1),
             "moves-filled-6400x36": ("MOVES, the releases' input, 16 towns (6,400 frames x 36 epochs)", "moves-filled", 2.2)}
GLIDR_SHIP = ["authors-code-3200x8", "authors-code-3200x8-seed1", "authors-code-3200x8-seed2"]


def converged_tables():
    ship = os.path.join(here, "..", "topology", "results", "ship")
    glidr = [read_json(os.path.join(ship, run, "test.json")) for run in GLIDR_SHIP if os.path.exists(os.path.join(ship, run, "test.json"))]
    rows = [(folder, label, name, paper, load(os.path.join(here, "results"), [folder]).get(folder, []))
            for folder, (label, name, paper) in CONVERGED.items()]
    rows = [r for r in rows if r[4]]
    if not glidr or not rows:
        return
    print("\n## Table 1 at the shipped GLiDR's budget (issue 39)\n")
    print("DSLR and MOVES as `experiments/baselines/diagnosis/` found them to work, each trained for the")
    print("shipped GLiDR's 45 minutes of epochs (the 90-epoch DSLR row: 35) on its 3,200 frames of town-main (`DATA=/work/data/town-main TRAIN=3200")
    print('ROWS="dslr-polar moves-polar" run.sh`) or, as many scans, on 6,400 frames of sixteen towns (the')
    print('"16 towns" rows: `DATA=/work/data/town-main-16 TRAIN=6400`), `best.pt` by validation, against the shipped GLiDR\'s recipe')
    print("over its three seeds (experiments/topology/results/ship/), on town-main's test split (sequence")
    print("09, 300 frames). CD ratio: the row's CD over GLiDR's, each scan's CD averaged over the seeds, with")
    print("a paired bootstrap over the test scans (2,000 resamples, 95 %); per seed: each seed's ratio")
    print("against GLiDR's seed mean. The paper's ratio is its Table 1 (KITTI, sparse).\n")
    methods = lambda e: e["sparse"]["methods"]
    g_scans = [statistics.fmean(methods(e)["authors-code"]["per_scan"][i]["cd"] for e in glidr) for i in range(300)]
    lines = ["| method | seeds | CD | EMD | RMSE | mask IoU | x GLiDR's CD, per seed | x GLiDR's CD [paired bootstrap] | paper |",
             "|---|---|---|---|---|---|---|---|---|"]
    g = [methods(e)["authors-code"] for e in glidr]
    lines.append(f"| GLiDR, the shipped recipe | {len(g)} | " + " | ".join(topology.mean_std([m[k] for m in g]) for k in ("cd", "emd", "rmse", "mask_iou")) + " | 1 | 1 | 1 |")
    identity = methods(glidr[0])["identity"]
    i_scans = [s["cd"] for s in identity["per_scan"]]
    rng = random.Random(39)
    lo, hi = topology.bootstrap(lambda idx: sum(i_scans[i] for i in idx) / sum(g_scans[i] for i in idx), len(g_scans), rng)
    lines.append(f"| identity (the input) | - | {sig(identity['cd'], 4)} | {sig(identity['emd'], 4)} | {sig(identity['rmse'], 4)} | 0 | - | "
                 f"{sum(i_scans) / sum(g_scans):.2f} [{lo:.2f}, {hi:.2f}] | - |")
    for folder, label, name, paper, entries in rows:
        ms = [e["eval"]["sparse"]["methods"][name] for e in entries]
        scans = [statistics.fmean(m["per_scan"][i]["cd"] for m in ms) for i in range(len(g_scans))]
        per_seed = ", ".join(f"{sum(s['cd'] for s in m['per_scan']) / sum(g_scans):.2f}" for m in ms)
        lo, hi = topology.bootstrap(lambda idx: sum(scans[i] for i in idx) / sum(g_scans[i] for i in idx), len(g_scans), rng)
        cells = " | ".join(topology.mean_std([m[k] for m in ms]) for k in ("cd", "emd", "rmse", "mask_iou"))
        lines.append(f"| {label} | {len(ms)} | {cells} | {per_seed} | {sum(scans) / sum(g_scans):.2f} [{lo:.2f}, {hi:.2f}] | {paper} |")
    print("\n".join(lines))
    input_difference(dict((r[0], (r[2], r[4])) for r in rows))


def input_difference(rows):
    """The releases' input against ours on sixteen towns (diagnosis item 9): test CD, filled - xyz,
    each scan's CD averaged over each row's seeds, paired over the test scans."""
    if "dslr-filled-6400x60" not in rows or "dslr-polar-6400x60" not in rows:
        return
    scans = {}
    for folder in ("dslr-filled-6400x60", "dslr-polar-6400x60"):
        name, entries = rows[folder]
        ms = [e["eval"]["sparse"]["methods"][name] for e in entries]
        scans[folder] = [statistics.fmean(m["per_scan"][i]["cd"] for m in ms) for i in range(len(ms[0]["per_scan"]))]
    a, b = scans["dslr-filled-6400x60"], scans["dslr-polar-6400x60"]
    lo, hi = topology.bootstrap(lambda idx: statistics.fmean(a[i] - b[i] for i in idx), len(a), random.Random("dslr 16 towns filled - xyz"))
    mean_a, mean_b = statistics.fmean(a), statistics.fmean(b)
    print(f"\nDSLR on 16 towns, test CD, the releases' input - ours: {mean_a - mean_b:+.0f} [{lo:+.0f}, {hi:+.0f}] "
          f"({(mean_a / mean_b - 1) * 100:+.1f} % [{lo / mean_b * 100:+.1f}, {hi / mean_b * 100:+.1f}]).")


def shipped_tables():
    """The baselines judged by ship.sh (experiments/baselines/shipped/NAME-sSEED/): CD on the fresh
    town (seed 7) as a multiple of the shipped GLiDR's, and their SLAM inputs' ATE against the
    dynamic scans'."""
    folder = os.path.join(here, "shipped")
    judged = [(name, open(os.path.join(folder, name, "model.txt")).read().split()[0]) for name in sorted(os.listdir(folder))
              if os.path.exists(os.path.join(folder, name, "fresh.json"))]
    if not judged:
        return
    print("\n## The judged baselines on a town they never saw (issue 39)\n")
    print("`experiments/baselines/ship.sh`: run.sh's runs NAME-sSEED, exported without the discriminators,")
    print("beside the shipped default GLiDR on a freshly simulated town's test split (`glidr simulate")
    print("--preset town --seed 7`, 300 frames), CD as a multiple of GLiDR's with a paired bootstrap over")
    print("the scans (2,000 resamples, 95 %; the issue's bar: at most 5); then `glidr slam-eval` on that")
    print("town's SLAM sequences 10 and 11, ATE of each input over the dynamic scans' (the bar: at most 2);")
    print("`static_input.sh`'s rows give a model each frame's static twin instead of the dynamic scan.\n")
    lines = ["| model | CD | x GLiDR's CD [paired bootstrap] | EMD | RMSE | mask IoU |", "|---|---|---|---|---|---|"]
    fresh = {name: read_json(os.path.join(folder, name, "fresh.json"))["sparse"]["methods"] for name, _ in judged}
    for i, (name, row) in enumerate(judged):
        methods = fresh[name]
        g = [x["cd"] for x in methods["glidr"]["per_scan"]]
        for method in (["identity", "glidr"] if i == 0 else []) + [row]:
            m = methods[method]
            cd = [x["cd"] for x in m["per_scan"]]
            label = name if method == row else method
            rng = random.Random(f"fresh {label}")  # a row's interval stays as it is when rows are added
            lo, hi = topology.bootstrap(lambda idx: sum(cd[j] for j in idx) / sum(g[j] for j in idx), len(g), rng)
            lines.append(f"| {label} | {sig(m['cd'], 4)} | {sum(cd) / sum(g):.2f} [{lo:.2f}, {hi:.2f}] | {sig(m['emd'], 4)} | "
                         f"{sig(m['rmse'], 4)} | {m.get('mask_iou', 0):.3f} |")
    print("\n".join(lines))
    slams = {(name, row): read_json(os.path.join(folder, name, "slam.json")) for name, row in judged
             if os.path.exists(os.path.join(folder, name, "slam.json"))}
    if not slams:
        return
    print("\n| input | sequence 10 ATE (m) | sequence 11 ATE (m) | mean ATE / the dynamic scans' |")
    print("|---|---|---|---|")
    first = next(iter(slams.values()))
    sequences = sorted(first)
    dynamic = statistics.fmean(first[q]["dynamic"]["ate_m"] for q in sequences)
    # static_input.sh: the same models given each frame's static twin (no dynamic object at all)
    static_inputs = {(name, row): read_json(os.path.join(folder, name, "slam-static-input.json")) for name, row in judged
                     if os.path.exists(os.path.join(folder, name, "slam-static-input.json"))}
    references = [(name, first, name) for name in ("dense-static", "dynamic")]
    if static_inputs:  # the static twins' own sparse scans, the same whichever model ran
        references.append(("the static twins themselves, sparse", next(iter(static_inputs.values())), "dynamic"))
    rows = references + [(f"{name}/{slam_input}", result, f"{row}/{slam_input}") for (name, row), result in slams.items()
                         for slam_input in ("output", "masked")]
    rows += [(f"{name}/output of the static twins", result, f"{row}/output") for (name, row), result in static_inputs.items()]
    for label, result, key in rows:
        ate = [result[q][key]["ate_m"] for q in sequences]
        print(f"| {label} | " + " | ".join(f"{a:.3f}" for a in ate) + f" | {statistics.fmean(ate) / dynamic:.2f} |")
    judged_over_seeds(judged, fresh, slams, dynamic)


def judged_over_seeds(judged, fresh, slams, dynamic):
    """The runs judged at more than one seed (NAME-s0, NAME-s1, ...): the fresh town's CD over
    GLiDR's, per seed and with each scan's CD averaged over the seeds (a paired bootstrap over the
    scans), and the mean ATE over the dynamic scans', mean +- std over the seeds."""
    runs = {}
    for name, row in judged:
        runs.setdefault((name.rsplit("-s", 1)[0], row), []).append(name)
    runs = {k: v for k, v in runs.items() if len(v) > 1}
    if not runs:
        return
    print("\n| run | seeds | x GLiDR's CD, per seed | mean +- std | seeds pooled [paired bootstrap] | "
          "output ATE / dynamic's, mean +- std | masked ATE / dynamic's |")
    print("|---|---|---|---|---|---|---|")
    for (run, row), names in sorted(runs.items()):
        methods = [fresh[name] for name in names]
        g = [x["cd"] for x in methods[0]["glidr"]["per_scan"]]
        per_seed = [sum(x["cd"] for x in m[row]["per_scan"]) / sum(g) for m in methods]
        cd = [statistics.fmean(m[row]["per_scan"][j]["cd"] for m in methods) for j in range(len(g))]
        lo, hi = topology.bootstrap(lambda idx: sum(cd[j] for j in idx) / sum(g[j] for j in idx), len(g),
                                    random.Random(f"fresh {run} over seeds"))
        cells = [", ".join(f"{r:.2f}" for r in per_seed), topology.mean_std(per_seed), f"{sum(cd) / sum(g):.2f} [{lo:.2f}, {hi:.2f}]"]
        for slam_input in ("output", "masked"):
            ratios = [statistics.fmean(slams[(name, row)][q][f"{row}/{slam_input}"]["ate_m"] for q in slams[(name, row)]) / dynamic
                      for name in names if (name, row) in slams]
            cells.append(f"{topology.mean_std(ratios)} ({len(ratios)} of {len(names)} seeds)" if ratios else "-")
        print(f"| {run} | {len(names)} | " + " | ".join(cells) + " |")

if __name__ == "__main__":
    main()
