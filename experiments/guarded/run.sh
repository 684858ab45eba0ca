#!/usr/bin/env bash
# The guarded SLAM input on the real scans we have: glidr slam-eval --kitti with the shipped
# default model's masked, guarded and confirmed inputs (src/odometry/pipeline.hpp), against the raw sparse
# scans, on
#   kitti-00        the 50 real KITTI 00 frames with poses, judged from frame 20 (the official poses
#                   disagree with the scans before it) and from frame 0 (the start from rest),
#                   deskewing off and on;
#   traffic         the 60 KITTI raw scans in dense traffic, no poses: the dense scans' own odometry
#                   is the reference, every frame judged, deskewing off.
# --guard-margin is its default, 0.05 m, fixed before any of these runs (no real frame chose it).
# Results: results/{kitti-00-from-20,kitti-00-from-0,traffic}.{md,json}, models.txt.
#
#   experiments/guarded/run.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
data="$root/../shared/data"
model="$root/models/glidr-sparse-town/model.pt"
out="$here/results"
mkdir -p "$out"
echo "glidr $(sha256sum "$model" | cut -d' ' -f1)" >"$out/models.txt"
run() {  # NAME ARGS...
  local name="$1"
  shift
  "$GLIDR" slam-eval --model "glidr=$model" --slam-points masked,guarded,confirmed "$@" --json "$out/$name.json" >"$out/$name.md"
}
run kitti-00-from-20 --kitti "$data/kitti-00-frames-0-49/sequences/00" --judge-from 20
run kitti-00-from-0 --kitti "$data/kitti-00-frames-0-49/sequences/00" --judge-from 0
run traffic --kitti "$data/kitti-raw-2011-09-26-traffic/sequences/00" --judge-from 0 --deskew off
