#!/usr/bin/env python3
"""Tables of experiments/seed_ensemble (run.sh): Table 1's metrics of the shipped recipe's three
train seeds (experiments/topology/results/ship/) and of their ensemble, on the town's test split
and on the fresh town's: each seed, mean +- std over the seeds, the ensemble, and the ensemble
against the shipped model (seed 0) and against the seeds' mean, paired over the same scans.
Standard library only.

    python3 experiments/seed_ensemble/tables.py > experiments/seed_ensemble/TABLES.md
"""
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHIP = HERE.parent / "topology" / "results" / "ship"
sys.path.insert(0, str(HERE.parent))
from experiment_tables import cell_rng, load_tables  # noqa: E402

topology = load_tables("topology")  # paired statistics over test scans
METRICS, mean_difference, sig = topology.METRICS, topology.mean_difference, topology.sig

SEEDS = {"seed 0 (shipped)": "authors-code-3200x8", "seed 1": "authors-code-3200x8-seed1", "seed 2": "authors-code-3200x8-seed2"}
SETS = {"town": ("test", "`town` (seed 1), test sequence 09 (300 scans)"),
        "fresh": ("fresh", "the test sequence of a town of seed 7, never trained on (300 scans)")}


def load(path):
    with open(path) as f:
        return json.load(f)["sparse"]["methods"]


def mask_difference(ensemble, others, rng):
    """The pooled node mask IoU of the ensemble minus the mean of the others' (per-scan counts),
    with its bootstrap 95 % interval over the scans, as a table cell."""
    def counts(scans, idx):
        return [(scans[i]["mask_tp"], scans[i]["mask_fp"], scans[i]["mask_fn"]) for i in idx]

    def stat(idx):
        return topology.iou(counts(ensemble, idx)) - statistics.fmean(topology.iou(counts(o, idx)) for o in others)

    low, high = topology.bootstrap(stat, len(ensemble), rng)
    return f"{stat(range(len(ensemble))):+.3f} [{low:+.3f}, {high:+.3f}]"


def main():
    print("# The shipped recipe's train seeds and their ensemble (issue 16, part 4)\n")
    print("Built by `python3 experiments/seed_ensemble/tables.py` from `experiments/seed_ensemble/results/` and")
    print("`experiments/topology/results/ship/` (`experiments/seed_ensemble/run.sh`). The ensemble takes, node")
    print("by node, the output of the seed whose range is the median, an output its return head calls empty")
    print("counting as infinitely far (augment/ensemble.hpp). Per-scan means of Table 1's metrics; differences")
    print("paired over the same scans with bootstrap 95 % intervals. Mask IoU: the network's sparse nodes,")
    print("pooled, as in Table 1 (the raw scans' masks: experiments/mask_phase). Members (sha256) and binary:\n")
    for line in (HERE / "results" / "models.txt").read_text().splitlines():
        print(f"- {line}")
    print()
    for set_name, (file, title) in SETS.items():
        seeds = {name: load(SHIP / folder / f"{file}.json") for name, folder in SEEDS.items()}
        ensemble = load(HERE / "results" / f"eval-{set_name}.json")
        identity = ensemble["identity"]
        for name, methods in seeds.items():  # the same scans: every file's identity row is the same
            if methods["identity"]["per_scan"] != identity["per_scan"]:
                raise SystemExit(f"tables.py: {SHIP / SEEDS[name] / file}.json: its identity row is not the ensemble's "
                                 "(other scans, or another binary's metrics)")
        rows = {name: methods["authors-code"] for name, methods in seeds.items()}
        rows["ensemble of the three"] = ensemble["town-seeds"]
        print(f"## {title}\n")
        print("| model | " + " | ".join(m.upper() for m in METRICS) + " | mask IoU |")
        print("|---|" + "---|" * (len(METRICS) + 1))
        print("| identity | " + " | ".join(sig(identity[k], 4) for k in METRICS) + f" | {identity['mask_iou']:.3f} |")
        for name, m in rows.items():
            print(f"| {name} | " + " | ".join(sig(m[k], 4) for k in METRICS) + f" | {m['mask_iou']:.3f} |")
        members = [rows[name] for name in SEEDS]
        print("| seeds: mean +- std | " + " | ".join(topology.mean_std([m[k] for m in members]) for k in METRICS) +
              f" | {statistics.fmean(m['mask_iou'] for m in members):.3f} +- {statistics.stdev(m['mask_iou'] for m in members):.3f} |")
        ens = rows["ensemble of the three"]["per_scan"]
        shipped = rows["seed 0 (shipped)"]["per_scan"]
        cells = [mean_difference([s[k] for s in ens], [s[k] for s in shipped], cell_rng(set_name, "shipped", k)) for k in METRICS]
        print("| ensemble - shipped (paired) | " + " | ".join(cells) + f" | {mask_difference(ens, [shipped], cell_rng(set_name, 'shipped', 'mask'))} |")
        seed_mean = {k: [statistics.fmean(seed[k] for seed in one_scan) for one_scan in zip(*(m["per_scan"] for m in members))]
                     for k in METRICS}
        cells = [mean_difference([s[k] for s in ens], seed_mean[k], cell_rng(set_name, "seeds", k)) for k in METRICS]
        print("| ensemble - seeds' mean (paired) | " + " | ".join(cells) +
              f" | {mask_difference(ens, [m['per_scan'] for m in members], cell_rng(set_name, 'seeds', 'mask'))} |")
        print()


if __name__ == "__main__":
    main()
