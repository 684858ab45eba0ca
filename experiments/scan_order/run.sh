#!/usr/bin/env bash
# Rows by laser (issue 16, part 4): the real KITTI scans projected with rows from their points'
# stored order (`--sensor hdl64-rings`, data/projection.hpp: scan unfolding) instead of by
# elevation (`hdl64`, every real figure before this experiment). Each model's mask on the three
# labelled real frames at the eight sampling phases of experiments/mask_phase (rotate.py), whose
# results hold the same views by elevation; then odometry on the 50 real frames (slam-eval --kitti,
# frames 20-49 judged) with the shipped model, by elevation and by laser. The simulated scans are
# not touched (`sim-hdl64`: the simulator's beams are its rows). tables.py reads the results.
#
#   experiments/scan_order/run.sh && python3 experiments/scan_order/tables.py > experiments/scan_order/TABLES.md
#
# Environment: GLIDR (the binary), RUNS (the ship runs and fine-tunes, as experiments/mask_phase),
# TOWN (`glidr simulate --preset town --seed 1`: its test sequence 09 for holes.py).
# Writes results/mask-MODEL-k.json (augment --json's mask figures, per frame), results/holes.json
# (holes.py: the sparse images' empty pixels by row, and the lasers' elevation spread), results/slam-SENSOR.md
# and .json (slam-eval's own tables) and results/models.txt; each file is written beside as .part and
# renamed, and a finished one is not redone. augment's messages go to RUNS/scan_order.log.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs}"
TOWN="${TOWN:-/work/data/town-main}"
log="$RUNS/scan_order.log"
names=(shipped town-seed1 town-seed2 graph cnn leafy-seed1 tune-plain-seed0 tune-plain-seed1 tune-plain-seed2
  tune-poles-seed0 tune-poles-seed1 tune-poles-seed2)
declare -A models=([shipped]="$root/models/glidr-sparse-town/model.pt" [graph]="$root/models/graph-sparse-town/model.pt"
  [cnn]="$root/models/cnn-sparse-town/model.pt"
  [town-seed1]="$RUNS/ship-authors-code-3200x8-seed1/best.pt" [town-seed2]="$RUNS/ship-authors-code-3200x8-seed2/best.pt"
  [leafy-seed1]="$RUNS/ship-authors-code-3200x8-town-leafy-seed1/best.pt")
for seed in 0 1 2; do
  for arm in plain poles; do models[tune-$arm-seed$seed]="$RUNS/tune-$arm-seed$seed/best.pt"; done
done
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
column=2.8125  # deg: 360 / 128
results="$here/results"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$results"
touch "$results/models.txt"

for name in "${names[@]}"; do
  model="${models[$name]}"
  [ -f "$model" ] || { echo "scan_order: $name: no checkpoint at $model (skipped)" >&2; continue; }
  measured=0
  for k in 0 1 2 3 4 5 6 7; do
    file="$results/mask-$name-$k.json"
    [ -f "$file" ] && continue
    input="$scratch/kitti-$k"
    [ -d "$input" ] || python3 "$root/experiments/mask_phase/rotate.py" "$kitti" "$input" "$(python3 -c "print($column * $k / 8)")"
    echo "scan_order: $name phase $k/8" >&2
    "$GLIDR" augment --model "$model" --in "$input" --sensor hdl64-rings --threads 1 --out "$scratch/out" --json 2>>"$log" |
      python3 -c 'import json, sys; j = json.load(sys.stdin); print(json.dumps({"mask": j["mask"]}))' >"$file.part"
    mv "$file.part" "$file"
    rm -rf "$scratch/out"
    measured=1
  done
  [ "$measured" = 1 ] || continue
  { grep -v "^$name " "$results/models.txt" || true
    echo "$name $(sha256sum "$model" | cut -d' ' -f1) $(basename "$GLIDR")"; } >"$results/models.txt.part"
  mv "$results/models.txt.part" "$results/models.txt"
done

if [ ! -f "$results/holes.json" ]; then
  python3 "$here/holes.py" "$GLIDR" "$root/../shared/data/kitti-00-frames-0-49/sequences/00" "$TOWN/sequences/09" >"$results/holes.json.part"
  mv "$results/holes.json.part" "$results/holes.json"
fi

for sensor in hdl64 hdl64-rings; do
  [ -f "$results/slam-$sensor.md" ] && continue
  echo "scan_order: slam-eval --kitti --sensor $sensor" >&2
  "$GLIDR" slam-eval --kitti "$root/../shared/data/kitti-00-frames-0-49/sequences/00" --sensor "$sensor" \
    --model "glidr=$root/models/glidr-sparse-town/model.pt" --json "$results/slam-$sensor.json.part" >"$results/slam-$sensor.md.part" 2>>"$log"
  mv "$results/slam-$sensor.json.part" "$results/slam-$sensor.json"
  mv "$results/slam-$sensor.md.part" "$results/slam-$sensor.md"
done
