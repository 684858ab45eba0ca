#!/usr/bin/env bash
# Training data closer to real streets (issue 16, part 4): the shipped default recipe retrained on
# the town-leafy preset (vegetation 3x town's share, parked vehicles under half: sim/town.hpp) and
# on town-leafy-parked (the same vegetation, town's parked vehicles: which of the two changes does
# what), against the shipped default model (trained on town), on each town's test split, on the
# three labelled real KITTI frames and in the SLAM comparison; and the class shares that the
# presets were set by. tables.py reads the results.
#
#   GLIDR=... TRAIN=3200 EPOCHS=8 DATA=/work/data/town-leafy experiments/topology/ship.sh authors-code          # leafy
#   GLIDR=... SEED=1 TRAIN=3200 EPOCHS=8 DATA=/work/data/town-leafy experiments/topology/ship.sh authors-code   # leafy-seed1
#   GLIDR=... TRAIN=3200 EPOCHS=8 DATA=/work/data/town-leafy-parked experiments/topology/ship.sh authors-code   # leafy-parked
#   GLIDR=... SEED=1 TRAIN=3200 EPOCHS=8 DATA=/work/data/town-leafy-parked experiments/topology/ship.sh authors-code   # -seed1
#   GLIDR=... SEED=2 TRAIN=3200 EPOCHS=8 DATA=/work/data/town-leafy-parked experiments/topology/ship.sh authors-code   # -seed2
#   experiments/leafy_town/run.sh && python3 experiments/leafy_town/tables.py > experiments/leafy_town/TABLES.md
#
# Environment: GLIDR (the binary), TOWN (`glidr simulate --preset town --seed 1`; its test and
# SLAM splits are used), LEAFY_TOWN and PARKED_TOWN (the same with --preset town-leafy and
# town-leafy-parked: the test split, and the parked town's training sequences for its class
# shares), LEAFY_MODEL, LEAFY_SEED1_MODEL, PARKED_MODEL, PARKED_SEED1_MODEL and PARKED_SEED2_MODEL
# (the ship runs' best.pt), SLAM (the models of the SLAM comparison, default "shipped
# leafy-parked": leafy's checkpoint was lost with a machine before its SLAM step had run).
# Writes results/classes-SET.json (class_shares.py), results/eval-MODEL-SET.json (glidr eval per
# scan: MODEL and the identity on SET's test split), results/mask-MODEL-SET.json (augment --json's
# mask figures, per frame) and, for the real frames, mask-MODEL-kitti-classes.json (false alarms by
# class), results/models.txt (each model's sha256 and the binary that evaluated it) and slam/
# (experiments/slam/run.sh). A model whose results are all there is skipped (its
# checkpoint is not needed), as is every finished step; each file is written beside and renamed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
TOWN="${TOWN:-/work/data/town-main}"
SLAM="${SLAM:-shipped leafy-parked}"
names=(shipped leafy leafy-seed1 leafy-parked leafy-parked-seed1 leafy-parked-seed2)
declare -A models=([shipped]="$root/models/glidr-sparse-town/model.pt"
  [leafy]="${LEAFY_MODEL:-/work/runs/ship-authors-code-3200x8-town-leafy/best.pt}"
  [leafy-seed1]="${LEAFY_SEED1_MODEL:-/work/runs/ship-authors-code-3200x8-town-leafy-seed1/best.pt}"
  [leafy-parked]="${PARKED_MODEL:-/work/runs/ship-authors-code-3200x8-town-leafy-parked/best.pt}"
  [leafy-parked-seed1]="${PARKED_SEED1_MODEL:-/work/runs/ship-authors-code-3200x8-town-leafy-parked-seed1/best.pt}"
  [leafy-parked-seed2]="${PARKED_SEED2_MODEL:-/work/runs/ship-authors-code-3200x8-town-leafy-parked-seed2/best.pt}")
declare -A towns=([town]="$TOWN" [town-leafy]="${LEAFY_TOWN:-/work/data/town-leafy}"
  [town-leafy-parked]="${PARKED_TOWN:-/work/data/town-leafy-parked}")
sets=(town town-leafy)  # the test splits each model is measured on
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
results="$here/results"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$results"
touch "$results/models.txt"

# Class shares: each town's training sequences (every 20th frame) and the real frames.
for set in "${sets[@]}" town-leafy-parked kitti; do
  file="$results/classes-$set.json"
  [ -f "$file" ] && continue
  if [ "$set" = kitti ]; then sequences=("$kitti"); else sequences=("${towns[$set]}"/sequences/0[0-7]); fi
  python3 "$here/class_shares.py" "${sequences[@]}" >"$scratch/classes.json"
  mv "$scratch/classes.json" "$file"
done

for name in "${names[@]}"; do
  files=()
  for set in "${sets[@]}"; do files+=("eval-$name-$set.json" "mask-$name-$set.json"); done
  files+=("mask-$name-kitti.json" "mask-$name-kitti-classes.json")
  missing=0
  for file in "${files[@]}"; do [ -f "$results/$file" ] || missing=1; done
  [ "$missing" = 0 ] && continue
  model="${models[$name]}"
  [ -f "$model" ] || { echo "leafy_town: $name: no checkpoint at $model (skipped; tables.py leaves it out)" >&2; continue; }
  python3 "$root/experiments/finished_run.py" "$model" || { [ $? = 1 ] || exit 1; continue; }  # 1: still training
  for set in "${sets[@]}"; do
    file="$results/eval-$name-$set.json"
    [ -f "$file" ] && continue
    echo "leafy_town: eval $name $set" >&2
    "$GLIDR" eval --data "${towns[$set]}" --split test --models "$name=$model" --per-scan --threads 2 \
      --json "$scratch/eval.json" >/dev/null
    mv "$scratch/eval.json" "$file"
  done
  for set in kitti "${sets[@]}"; do
    file="$results/mask-$name-$set.json"
    [ -f "$file" ] && continue
    if [ "$set" = kitti ]; then input=(--in "$kitti" --sensor hdl64); else input=(--in "${towns[$set]}/sequences/09" --sensor sim-hdl64); fi
    echo "leafy_town: mask $name $set" >&2
    "$GLIDR" augment --model "$model" "${input[@]}" --threads 2 --out "$scratch/out" --json 2>/dev/null |
      python3 -c 'import json, sys; j = json.load(sys.stdin); print(json.dumps({"mask": j["mask"]}))' >"$scratch/mask.json"
    [ "$set" = kitti ] && python3 "$root/experiments/mask_support/false_alarms.py" "$kitti" "$scratch/out" >"$results/mask-$name-kitti-classes.json"
    mv "$scratch/mask.json" "$file"
    rm -rf "$scratch/out"
  done
  { grep -v "^$name " "$results/models.txt" || true
    echo "$name $(sha256sum "$model" | cut -d' ' -f1) $(basename "$GLIDR")"; } >"$scratch/models.txt"
  mv "$scratch/models.txt" "$results/models.txt"
done

if [ "$(wc -l <"$here/slam/mask-kitti.md" 2>/dev/null || echo 0)" -lt 4 ]; then  # its last file: a header and two rows
  echo "leafy_town: slam" >&2
  specs=()
  for name in $SLAM; do specs+=("$name=${models[$name]}"); done
  GLIDR="$GLIDR" DATA="$TOWN" OUT="$here/slam" MODELS="$(IFS=,; echo "${specs[*]}")" "$root/experiments/slam/run.sh"
fi
