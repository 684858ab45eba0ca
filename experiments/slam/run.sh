#!/usr/bin/env bash
# SLAM inputs (issue 16): every SLAM input (output, masked, hybrid) of each model on the simulated
# SLAM sequences and on the real KITTI 00 frames 0-49, and each model's mask on the three
# labelled real frames. Results land in experiments/slam/results/ (the tables are the commands'
# own Markdown; the JSON beside them):
#   sim.md/json     glidr slam-eval --data: dense-static, dynamic, segmented-out, MODEL/INPUT
#   kitti.md/json   glidr slam-eval --kitti: dense, raw, MODEL/INPUT, deskew off and on, frames 20-49
#   mask-kitti.md   mask precision / recall / IoU on ../shared/data/kitti-00-sample
#   models.txt      each model's name, checkpoint and SHA-256
#
#   experiments/slam/run.sh
#
# Environment: GLIDR (the binary), DATA (the town data set), MODELS (NAME=CKPT,...; default the
# shipped models), SEQUENCES (default 10,11), FRAMES (frames per simulated sequence, default 300),
# OUT (the results folder, default experiments/slam/results), GROUND (slam-eval --ground: remove,
# the default, or keep), KITTI_SENSOR (the real scans' profile: hdl64, rows by elevation, as every
# result here was measured before `glidr augment` took hdl64-rings as its default; or hdl64-rings).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town}"
MODELS="${MODELS:-glidr=$root/models/glidr-sparse-town/model.pt,graph=$root/models/graph-sparse-town/model.pt}"
SEQUENCES="${SEQUENCES:-10,11}"
FRAMES="${FRAMES:-300}"
KITTI_SENSOR="${KITTI_SENSOR:-hdl64}"
out="${OUT:-$here/results}"
mkdir -p "$out/png"

: >"$out/models.txt"
IFS=, read -r -a specs <<<"$MODELS"
for spec in "${specs[@]}"; do
  echo "${spec%%=*} ${spec#*=} $(sha256sum "${spec#*=}" | cut -d' ' -f1)" >>"$out/models.txt"
done

"$GLIDR" slam-eval --data "$DATA" --sequences "$SEQUENCES" --max-frames "$FRAMES" --model "$MODELS" --ground "${GROUND:-remove}" \
  --png "$out/png" --json "$out/sim.json" >"$out/sim.md"
"$GLIDR" slam-eval --kitti "$root/../shared/data/kitti-00-frames-0-49/sequences/00" --sensor "$KITTI_SENSOR" --model "$MODELS" \
  --png "$out/png" --json "$out/kitti.json" >"$out/kitti.md"

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
{
  echo "| model | precision | recall | IoU |"
  echo "|---|---|---|---|"
  for spec in "${specs[@]}"; do
    "$GLIDR" augment --model "${spec#*=}" --in "$root/../shared/data/kitti-00-sample/sequences/00" --sensor "$KITTI_SENSOR" \
      --out "$scratch/${spec%%=*}" --json 2>/dev/null |
      python3 -c "import json, sys; m = json.load(sys.stdin)['mask']; print('| ${spec%%=*} | %.3f | %.3f | %.3f |' % (m['precision'], m['recall'], m['iou']))"
  done
} >"$out/mask-kitti.md"
echo "wrote $out" >&2
