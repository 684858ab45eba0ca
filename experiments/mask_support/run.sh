#!/usr/bin/env bash
# The mask's input support (issue 16, part 4): each shipped model's mask on the three labelled
# real KITTI frames and on the simulated test sequence's raw 64-beam scans (300 frames), with
# `--mask-support none` (a raw point is dynamic wherever it lies more than tau in front of the
# augmented static scan) and `input` (only where the network's input is dynamic too).
#
#   experiments/mask_support/run.sh && python3 experiments/mask_support/tables.py > experiments/mask_support/TABLES.md
#
# Environment: GLIDR (the binary), DATA (the town data set). Writes results/MODEL-SUPPORT-SET.json:
# augment --json, whose mask.per_frame holds each frame's TP, FP, FN for the paired bootstrap;
# and, for the real frames, MODEL-SUPPORT-kitti-classes.json: false_alarms.py's count by class.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
mkdir -p "$here/results"
for model in graph-sparse-town glidr-paper-sparse-town cnn-sparse-town; do
  for support in none input; do
    for set in kitti town; do
      if [ "$set" = kitti ]; then
        input=(--in "$kitti" --sensor hdl64)  # rows by elevation, as measured (augment's default is now hdl64-rings)
      else
        input=(--in "$DATA/sequences/09" --sensor sim-hdl64)
      fi
      echo "mask_support: $model $support $set" >&2
      "$GLIDR" augment --model "$root/models/$model/model.pt" "${input[@]}" --mask-support "$support" --threads 1 \
        --out "$scratch/out" --json 2>/dev/null | python3 -c 'import json, sys; j = json.load(sys.stdin); j.pop("out"); print(json.dumps(j))' \
        >"$scratch/result.json"
      mv "$scratch/result.json" "$here/results/$model-$support-$set.json"
      if [ "$set" = kitti ]; then
        python3 "$here/false_alarms.py" "$kitti" "$scratch/out" >"$here/results/$model-$support-kitti-classes.json"
      fi
      rm -rf "$scratch/out"
    done
  done
done
