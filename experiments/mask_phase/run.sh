#!/usr/bin/env bash
# The mask's sampling phase (issue 16, part 4): each model's mask (`glidr augment`'s default) on
# the three labelled real KITTI frames and on the current town's test sequence 09 (every third
# frame: 100 raw 64-beam frames), each turned about the sensor's vertical axis by k/8 of the
# sparse image's column (360 / 128 deg), k = 0..7 (rotate.py). Phase 0 is the frames as they are,
# on the real frames the figure every other table reports. The turn moves the objects against the columns that the
# network samples (and against the object voting's grids, which are the sensor's: the
# `shipped-no-vote` row is the shipped model without the voting), so the spread over phases is
# how far one phase's figure can be from the model's. tables.py reads the results.
#
#   experiments/mask_phase/run.sh && python3 experiments/mask_phase/tables.py > experiments/mask_phase/TABLES.md
#
# Environment: GLIDR (the binary), TOWN (`glidr simulate --preset town --seed 1`: its test
# split), RUNS (the ship runs' folder: experiments/leafy_town/run.sh, experiments/topology/ship.sh;
# their best.pt, experiments/seed_ensemble's manifest town-seeds/ensemble.json and
# experiments/clutter_tune's fine-tunes tune-ARM-seedK). A model
# without its checkpoint, or whose run is still training, is skipped. Writes
# results/mask-MODEL-SET-k.json (augment --json's mask figures, per frame) and results/models.txt
# (sha256 and binary of each model measured here); each file is written beside as .part and
# renamed, and a finished one is not redone. augment's messages go to RUNS/mask_phase.log.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
TOWN="${TOWN:-/work/data/town-main}"
RUNS="${RUNS:-/work/runs}"
log="$RUNS/mask_phase.log"
names=(shipped shipped-no-vote graph cnn town-seed1 town-seed2 town-seeds leafy-seed1 leafy-parked-seed2
  tune-plain-seed0 tune-clutter-seed0 tune-plain-seed1 tune-clutter-seed1 tune-plain-seed2 tune-clutter-seed2
  tune-poles-seed0 tune-poles-seed1 tune-poles-seed2 tune-floor-seed0 tune-floor-seed1 tune-floor-seed2
  tune-hot-seed0 tune-hot-seed1 tune-hot-seed2)
declare -A models=([shipped]="$root/models/glidr-sparse-town/model.pt"
  [shipped-no-vote]="$root/models/glidr-sparse-town/model.pt" [graph]="$root/models/graph-sparse-town/model.pt"
  [cnn]="$root/models/cnn-sparse-town/model.pt"
  [town-seed1]="$RUNS/ship-authors-code-3200x8-seed1/best.pt" [town-seed2]="$RUNS/ship-authors-code-3200x8-seed2/best.pt"
  [town-seeds]="$RUNS/town-seeds/ensemble.json"
  [leafy-seed1]="$RUNS/ship-authors-code-3200x8-town-leafy-seed1/best.pt"
  [leafy-parked-seed2]="$RUNS/ship-authors-code-3200x8-town-leafy-parked-seed2/best.pt")
for seed in 0 1 2; do  # experiments/clutter_tune: each seed one more epoch, without and with static clutter
  for arm in plain clutter poles floor hot; do models[tune-$arm-seed$seed]="$RUNS/tune-$arm-seed$seed/best.pt"; done
done
declare -A flags=([shipped-no-vote]="--mask-objects none")
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
column=2.8125  # deg: 360 / 128
results="$here/results"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$results"
touch "$results/models.txt"

for name in "${names[@]}"; do
  model="${models[$name]}"
  [ -f "$model" ] || { echo "mask_phase: $name: no checkpoint at $model (skipped)" >&2; continue; }
  python3 "$root/experiments/finished_run.py" "$model" || { [ $? = 1 ] || exit 1; continue; }  # 1: still training
  measured=0
  for set in kitti town; do
    for k in 0 1 2 3 4 5 6 7; do
      file="$results/mask-$name-$set-$k.json"
      [ -f "$file" ] && continue
      input="$scratch/$set-$k"
      if [ ! -d "$input" ]; then  # the real frames all, the town's every third frame
        degrees="$(python3 -c "print($column * $k / 8)")"
        if [ "$set" = kitti ]; then rotate=("$kitti" "$input" "$degrees"); else rotate=("$TOWN/sequences/09" "$input" "$degrees" 3); fi
        python3 "$here/rotate.py" "${rotate[@]}"
      fi
      extra=(${flags[$name]:-} --threads 1)
      if [ "$set" = town ]; then extra+=(--sensor sim-hdl64); else extra+=(--sensor hdl64); fi  # real: by elevation, as measured
      echo "mask_phase: $name $set phase $k/8" >&2
      "$GLIDR" augment --model "$model" --in "$input" "${extra[@]}" --out "$scratch/out" --json 2>>"$log" |
        python3 -c 'import json, sys; j = json.load(sys.stdin); print(json.dumps({"mask": j["mask"]}))' >"$file.part"
      mv "$file.part" "$file"
      rm -rf "$scratch/out"
      measured=1
    done
  done
  [ "$measured" = 1 ] || continue
  { grep -v "^$name " "$results/models.txt" || true
    echo "$name $(sha256sum "$model" | cut -d' ' -f1) $(basename "$GLIDR")"; } >"$results/models.txt.part"
  mv "$results/models.txt.part" "$results/models.txt"
done
