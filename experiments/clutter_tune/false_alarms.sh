#!/usr/bin/env bash
# The false alarms by class of experiments/clutter_tune's models on the three labelled real
# frames, at each of mask_phase's eight sampling phases: which static classes the static clutter
# stops the mask from calling dynamic (mask_support/false_alarms.py). The models: the shipped
# recipe's three seeds and their fine-tunes: plain, with clutter, with poles alone and at the
# floor's learning rate (run.sh).
#
#   experiments/clutter_tune/false_alarms.sh && python3 experiments/clutter_tune/tables.py > experiments/clutter_tune/TABLES.md
#
# Environment: GLIDR (the binary), RUNS (the ship runs' and fine-tunes' folder). Writes
# results/classes-NAME-k.json (false_alarms.py's JSON: each class's [false alarms, points]),
# each beside as .part and renamed; a finished one is not redone.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs}"
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
declare -A models=([shipped]="$root/models/glidr-sparse-town/model.pt" [town-seed1]="$RUNS/ship-authors-code-3200x8-seed1/best.pt"
  [town-seed2]="$RUNS/ship-authors-code-3200x8-seed2/best.pt")
names=(shipped town-seed1 town-seed2)
for seed in 0 1 2; do
  for arm in plain clutter poles floor hot; do
    models[tune-$arm-seed$seed]="$RUNS/tune-$arm-seed$seed/best.pt"
    names+=("tune-$arm-seed$seed")
  done
done
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
for k in 0 1 2 3 4 5 6 7; do
  python3 "$root/experiments/mask_phase/rotate.py" "$kitti" "$scratch/kitti-$k" "$(python3 -c "print(2.8125 * $k / 8)")"
done
for name in "${names[@]}"; do
  model="${models[$name]}"
  [ -f "$model" ] || { echo "false_alarms: $name: no checkpoint at $model (skipped)" >&2; continue; }
  python3 "$root/experiments/finished_run.py" "$model" || { [ $? = 1 ] || exit 1; continue; }  # 1: still training
  for k in 0 1 2 3 4 5 6 7; do
    file="$here/results/classes-$name-$k.json"
    [ -f "$file" ] && continue
    echo "false_alarms: $name phase $k/8" >&2
    "$GLIDR" augment --model "$model" --in "$scratch/kitti-$k" --sensor hdl64 --threads 2 --out "$scratch/out" >/dev/null 2>&1
    python3 "$root/experiments/mask_support/false_alarms.py" "$scratch/kitti-$k" "$scratch/out" >"$file.part"
    mv "$file.part" "$file"
    rm -rf "$scratch/out"
  done
done
