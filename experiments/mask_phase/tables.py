#!/usr/bin/env python3
"""Tables of experiments/mask_phase (run.sh): each model's mask at eight sampling phases (the
frames turned by k/8 of the sparse image's column), on the three labelled real KITTI frames and
on 100 frames of the simulated test sequence 09: the phase-0 figure every other table reports,
the spread over phases, all phases' views pooled, and each model against the shipped one, paired
over frames (bootstrap; a frame keeps its eight phases). Standard library only.

    python3 experiments/mask_phase/tables.py > experiments/mask_phase/TABLES.md
"""
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from experiment_tables import load_tables  # noqa: E402

mask_support = load_tables("mask_support")  # pooled masks, paired bootstrap over frames
pooled, bootstrap = mask_support.pooled, mask_support.bootstrap

MODELS = {"shipped": "shipped default (`models/glidr-sparse-town`: authors-code, `town`, train seed 0)",
          "shipped-no-vote": "the shipped model with `--mask-objects none` (the mask before object voting)",
          "town-seed1": "the shipped recipe and data, train seed 1",
          "town-seed2": "the shipped recipe and data, train seed 2",
          "graph": "Graph (`models/graph-sparse-town`, the flat-road town)",
          "cnn": "ConvNets (`models/cnn-sparse-town`)",
          "leafy-seed1": "the shipped recipe on `town-leafy`, train seed 1 (experiments/leafy_town)",
          "leafy-parked-seed2": "the shipped recipe on `town-leafy-parked`, train seed 2 (experiments/leafy_town)",
          "town-seeds": "the ensemble of the shipped recipe's three seeds (experiments/seed_ensemble)"}
for _seed, _start in enumerate(["the shipped model", "town-seed1", "town-seed2"]):
    MODELS[f"tune-plain-seed{_seed}"] = f"{_start} trained one more epoch (experiments/clutter_tune, the control)"
    MODELS[f"tune-clutter-seed{_seed}"] = f"{_start} trained one more epoch with static clutter (experiments/clutter_tune)"
    MODELS[f"tune-poles-seed{_seed}"] = f"{_start} trained one more epoch with static poles alone (experiments/clutter_tune)"
    MODELS[f"tune-floor-seed{_seed}"] = f"{_start} trained one more epoch at lr 1e-5 (experiments/clutter_tune)"
    MODELS[f"tune-hot-seed{_seed}"] = f"{_start} trained one more epoch at lr 3e-4 (experiments/clutter_tune)"
SEEDS = ["shipped", "town-seed1", "town-seed2"]  # one recipe, train seeds 0, 1 and 2
SETS = {"kitti": "real KITTI 00, the three labelled frames",
        "town": "`town` (seed 1), test sequence 09, every third frame (100 raw 64-beam frames)"}
PHASES = range(8)


def load(name, set_name, k):
    with open(HERE / "results" / f"mask-{name}-{set_name}-{k}.json") as f:
        return json.load(f)["mask"]["per_frame"]


def views(name, set_name):
    """[phase][frame] = (tp, fp, fn)."""
    return [load(name, set_name, k) for k in PHASES]


def per_frame_sums(phases):
    """Each frame's counts summed over its phases: the units the bootstrap resamples."""
    return [tuple(sum(phase[f][i] for phase in phases) for i in range(3)) for f in range(len(phases[0]))]


def main():
    models = [m for m in MODELS if all((HERE / "results" / f"mask-{m}-{s}-{k}.json").exists() for s in SETS for k in PHASES)]
    shas = dict(line.split(" ", 1) for line in (HERE / "results" / "models.txt").read_text().splitlines())
    print("# The mask's sampling phase (issue 16, part 4)\n")
    print("Built by `python3 experiments/mask_phase/tables.py` from `experiments/mask_phase/results/`")
    print("(`experiments/mask_phase/run.sh`). Each frame is turned about the sensor's vertical axis by k/8 of")
    print("the sparse image's column (2.8125 deg), k = 0..7, and masked by `glidr augment`'s default (input")
    print("support, object voting). Phase 0 is the frames as they are: on the real frames, the figure every")
    print("other table reports.")
    print("The turn moves the objects against the columns the network samples, and against the object")
    print("voting's grids (the sensor's; `shipped-no-vote` is the mask without the voting). Models (sha256,")
    print("and the binary that ran them):\n")
    for m in models:
        sha, binary = shas[m].split()
        print(f"- `{m}`: {MODELS[m]}, {sha[:16]}..., {binary}")
    print("\n## Each model over the phases\n")
    print("Precision, recall and IoU of the dynamic class, pooled over the frames of one phase; the IoU's")
    print("mean +- std (sample) over the eight phases, its range, and the IoU of all 8 x frames views pooled.\n")
    print("| data | model | phase 0: P / R / IoU | IoU over phases: mean +- std | min - max | all views pooled: P / R / IoU |")
    print("|---|---|---|---|---|---|")
    for set_name, title in SETS.items():
        for m in models:
            phases = views(m, set_name)
            ious = [pooled(p)[2] for p in phases]
            p0, r0, i0 = pooled(phases[0])
            pa, ra, ia = pooled([f for p in phases for f in p])
            print(f"| {title} | {m} | {p0:.3f} / {r0:.3f} / {i0:.3f} | {statistics.mean(ious):.3f} +- {statistics.stdev(ious):.3f} "
                  f"| {min(ious):.3f} - {max(ious):.3f} | {pa:.3f} / {ra:.3f} / {ia:.3f} |")
    print("\n## Against the shipped model\n")
    print("IoU difference, phase 0 alone and all views pooled, with a paired bootstrap over frames (10,000")
    print("resamples; a resampled frame brings its eight phases; three real frames can only say so much).\n")
    print("| data | models | phase 0 [95 %] | all views [95 %] |")
    print("|---|---|---|---|")
    for set_name, title in SETS.items():
        base = views("shipped", set_name)
        for m in models:
            if m == "shipped":
                continue
            other = views(m, set_name)
            cells = []
            for a, b in ((base[0], other[0]), (per_frame_sums(base), per_frame_sums(other))):
                low, high = bootstrap(a, b)
                cells.append(f"{pooled(b)[2] - pooled(a)[2]:+.3f} [{low:+.3f}, {high:+.3f}]")
            print(f"| {title} | {m} - shipped | {cells[0]} | {cells[1]} |")
    if all(m in models for m in SEEDS):
        print("\n## The shipped recipe over its three train seeds\n")
        print("The IoU of seeds 0 (the shipped model), 1 and 2: mean +- std over the seeds, at phase 0 and")
        print("with all views pooled.\n")
        print("| data | phase 0: seeds 0 / 1 / 2 | mean +- std | all views: seeds 0 / 1 / 2 | mean +- std |")
        print("|---|---|---|---|---|")
        for set_name, title in SETS.items():
            first = [pooled(views(m, set_name)[0])[2] for m in SEEDS]
            every = [pooled([f for p in views(m, set_name) for f in p])[2] for m in SEEDS]
            print(f"| {title} | " + " / ".join(f"{v:.3f}" for v in first) + f" | {statistics.mean(first):.3f} +- {statistics.stdev(first):.3f} | "
                  + " / ".join(f"{v:.3f}" for v in every) + f" | {statistics.mean(every):.3f} +- {statistics.stdev(every):.3f} |")
    print()


if __name__ == "__main__":
    main()
