#!/usr/bin/env bash
# A screen that needs no labels: the share of the input points a model's mask calls dynamic on the
# real KITTI 00 frames 3-49 (../shared/data/kitti-00-frames-0-49 without the labelled frames 0-2),
# glidr augment's defaults. Writes results/NAME/unlabelled.json (augment's summary); tables.py reads it.
#
#   experiments/varied_town/unlabelled.sh NAME=MODEL [NAME=MODEL ...]
#
# Environment: GLIDR (the binary; default build/apps/glidr/glidr), RUNS (scratch; default /tmp/glidr-runs).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
scratch="${RUNS:-/tmp/glidr-runs}/varied_town_unlabelled"
source="$root/../shared/data/kitti-00-frames-0-49/sequences/00"
[ $# -ge 1 ] || { echo "usage: unlabelled.sh NAME=MODEL [NAME=MODEL ...]" >&2; exit 2; }
rm -rf "$scratch" && mkdir -p "$scratch/frames/velodyne"
for i in $(seq 3 49); do
  ln -s "$source/velodyne/$(printf %06d "$i").bin" "$scratch/frames/velodyne/"
done
cp "$source/calib.txt" "$scratch/frames/"
for pair in "$@"; do
  name="${pair%%=*}" model="${pair#*=}"
  [ -d "$here/results/$name" ] || { echo "unlabelled.sh: no results/$name (run.sh first)" >&2; exit 2; }
  [ -f "$model" ] || { echo "unlabelled.sh: $model: no such model" >&2; exit 2; }
  echo "unlabelled: $name" >&2
  rm -rf "$scratch/out"
  "$GLIDR" augment --model "$model" --in "$scratch/frames" --out "$scratch/out" --json > "$here/results/$name/unlabelled.json.part" 2>/dev/null
  mv "$here/results/$name/unlabelled.json.part" "$here/results/$name/unlabelled.json"
done
