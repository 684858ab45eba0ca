#!/usr/bin/env bash
# Simulated SLAM at full length (issue 16, part 3): the four 1000-frame SLAM sequences of `town`
# (seed 1), simulated by this binary (undulating roads), every frame, sparse 16 x 128, rows
# dense-static, dynamic, segmented-out and each model x each SLAM input (output, masked, hybrid),
# ground removed (slam-eval's default). Results in experiments/slam/full/: sim.md (the command's
# tables: ATE, RPE, KITTI drift, rigidity), sim.json, png/ (one trajectory picture a sequence),
# models.txt.
#
#   experiments/slam/full.sh
#
# Environment: GLIDR (the binary), DATA (where the SLAM sequences are simulated, 10 GB; kept, and
# reused when its dataset.json is there), MODELS (NAME=CKPT,...; default the shipped models).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town-slam}"
MODELS="${MODELS:-glidr=$root/models/glidr-sparse-town/model.pt,graph=$root/models/graph-sparse-town/model.pt,cnn=$root/models/cnn-sparse-town/model.pt}"
out="$here/full"
mkdir -p "$out/png"
[ -f "$DATA/dataset.json" ] || "$GLIDR" simulate --preset town --split slam --seed 1 --out "$DATA" >/dev/null
: >"$out/models.txt"
IFS=, read -r -a specs <<<"$MODELS"
for spec in "${specs[@]}"; do
  echo "${spec%%=*} ${spec#*=} $(sha256sum "${spec#*=}" | cut -d' ' -f1)" >>"$out/models.txt"
done
"$GLIDR" slam-eval --data "$DATA" --sequences 10,11,12,13 --model "$MODELS" --png "$out/png" --json "$out/sim.json" >"$out/sim.md"
echo "wrote $out" >&2
