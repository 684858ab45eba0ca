#!/usr/bin/env bash
# Simulated SLAM at full length (issue 16, part 3): experiments/slam/run.sh on the four 1000-frame
# SLAM sequences of `town` (seed 1), simulated by this binary (undulating roads), every frame,
# sparse 16 x 128, ground removed (slam-eval's default), each model x each SLAM input. Results in
# experiments/slam/full/ (run.sh's files: sim.md with ATE, RPE, KITTI drift and rigidity, sim.json,
# png/, models.txt, and its real-data tables kitti.md/json and mask-kitti.md).
#
#   experiments/slam/full.sh
#
# Environment: GLIDR (the binary), DATA (where the SLAM sequences are simulated, 10 GB; kept, and
# reused when its dataset.json is there), MODELS (NAME=CKPT,...; default the shipped models).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
export GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
export DATA="${DATA:-/work/data/town-slam}"
export MODELS="${MODELS:-glidr=$root/models/glidr-sparse-town/model.pt,graph=$root/models/graph-sparse-town/model.pt,cnn=$root/models/cnn-sparse-town/model.pt}"
[ -f "$DATA/dataset.json" ] || "$GLIDR" simulate --preset town --split slam --seed 1 --out "$DATA" >/dev/null
SEQUENCES=10,11,12,13 FRAMES=0 OUT="$here/full" "$here/run.sh"
