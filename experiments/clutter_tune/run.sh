#!/usr/bin/env bash
# Static clutter as a fine-tune (issue 16, part 4): each of the shipped recipe's three train seeds
# (models/glidr-sparse-town is seed 0; RUNS/ship-authors-code-3200x8-seed1/2, topology/ship.sh)
# trained one more epoch on the same town's 3,200 training frames at lr 1e-4: with
# `--static-clutter 8` (synthetic static poles and porous bushes in input and target alike,
# train/clutter.hpp), with `--static-clutter 8 --clutter-poles 1` (`poles`: poles alone, added
# after the first two arms were measured, to see which kind costs the real frames' recall) and
# without clutter (`plain`, the control: the same extra epoch, the same data order), and `floor`:
# plain at lr 1e-5, the schedule's floor (to see whether plain's gain on the real frames comes
# from the raised learning rate or from the extra epoch), and `hot`: plain at lr 3e-4 (added
# last, to see whether the real frames' gain goes on rising with the rate). Then each fine-tune is
# masked at the eight sampling phases by experiments/mask_phase.
# Safe to rerun: a killed fine-tune resumes, a finished one is skipped.
#
#   experiments/clutter_tune/run.sh && python3 experiments/mask_phase/tables.py > experiments/mask_phase/TABLES.md
#
# Environment: GLIDR (the binary), DATA (`glidr simulate --preset town --seed 1 --split
# train,val,test`), RUNS (the ship runs' folder; the fine-tunes go to RUNS/tune-ARM-seedK).
# Results: results/ARM-seedK/ (config.json, losses.csv, binary.txt); the masks in mask_phase's.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town}"
RUNS="${RUNS:-/work/runs}"
declare -A start=([0]="$root/models/glidr-sparse-town/model.pt" [1]="$RUNS/ship-authors-code-3200x8-seed1/best.pt"
  [2]="$RUNS/ship-authors-code-3200x8-seed2/best.pt")
declare -A arms=([plain]="--lr 1e-4" [clutter]="--lr 1e-4 --static-clutter 8" [poles]="--lr 1e-4 --static-clutter 8 --clutter-poles 1"
  [floor]="--lr 1e-5" [hot]="--lr 3e-4")

for seed in 0 1 2; do
  for arm in plain clutter poles floor hot; do
    name="$arm-seed$seed" run="$RUNS/tune-$arm-seed$seed" keep="$here/results/$arm-seed$seed"
    [ -f "$keep/losses.csv" ] && continue
    [ -f "${start[$seed]}" ] || { echo "clutter_tune: $name: no checkpoint at ${start[$seed]} (skipped)" >&2; continue; }
    if [ -f "$run/last.pt" ]; then how=(--resume); else how=(--init "${start[$seed]}"); fi
    echo "clutter_tune: $name" >&2
    # shellcheck disable=SC2086
    "$GLIDR" train --data "$DATA" --epochs 1 --max-train 3200 --max-val 150 --batch 8 --beams 16 --residual --threads 2 \
      --topo authors-code --seed "$seed" ${arms[$arm]} --out "$run" "${how[@]}" 2>>"$RUNS/clutter_tune.log" >/dev/null
    mkdir -p "$keep"
    cp "$run/config.json" "$run/losses.csv" "$keep/"
    basename "$GLIDR" >"$keep/binary.txt"
  done
done
GLIDR="$GLIDR" RUNS="$RUNS" "$root/experiments/mask_phase/run.sh"
