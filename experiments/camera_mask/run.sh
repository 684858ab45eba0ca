#!/usr/bin/env bash
# The default model's mask in the camera frames of the real traffic drive (issue 37, part 3): glidr
# augment over the 60 scans (no flags: the default model and settings), then camera_mask.py draws
# each input point in front of the colour camera at the seven frames that have a picture.
#
#   experiments/camera_mask/run.sh
#
# Environment: GLIDR (the binary; default build/apps/glidr/glidr), RUNS (scratch; default /tmp/glidr-runs).
# Writes results/camera-NNNNNN.png and results/augment.json (augment's summary).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
glidr="${GLIDR:-$root/build/apps/glidr/glidr}"
runs="${RUNS:-/tmp/glidr-runs}"
seq="$root/../shared/data/kitti-raw-2011-09-26-traffic/sequences/00"
mkdir -p "$runs"
rm -rf "$runs/camera_mask"
"$glidr" augment --in "$seq" --out "$runs/camera_mask" --json > "$here/results/augment.json.part" 2> "$runs/camera_mask.log"
mv "$here/results/augment.json.part" "$here/results/augment.json"
/usr/bin/python3 "$here/camera_mask.py" "$runs/camera_mask" "$seq/image_02" "$seq/velodyne" "$here/results" 0 10 20 30 40 50 59
