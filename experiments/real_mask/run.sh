#!/usr/bin/env bash
# The real-data protocol for the mask: the shipped default model's mask (glidr augment's defaults
# but for the settings named) on the seven labelled real KITTI 00 frames (kitti-00-sample: 0, 1,
# 2; kitti-00-labelled-more: 52, 88, 850, 4501), one result file per setting with every frame's
# points per SemanticKITTI class and how many the mask calls dynamic (counts.py). tables.py
# chooses the setting leaving one frame out at a time and reports each frame under the setting
# chosen on the other six.
#
#   experiments/real_mask/run.sh && python3 experiments/real_mask/tables.py > experiments/real_mask/TABLES.md
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
shared="$root/../shared/data"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
# name: glidr augment flags. vote-V: the object vote at V m voxels (the candidates the protocol
# chooses among); none: each point's own test; shape-0.2: no network, every vehicle-shaped object.
settings=(
  "none:--mask-objects none"
  "vote-0.15:--mask-objects vote --mask-voxel 0.15"
  "vote-0.2:--mask-objects vote --mask-voxel 0.2"
  "vote-0.25:--mask-objects vote --mask-voxel 0.25"
  "vote-0.3:--mask-objects vote --mask-voxel 0.3"
  "vote-0.4:--mask-objects vote --mask-voxel 0.4"
  "shape-0.2:--mask-objects shape --mask-voxel 0.2"
)
mkdir -p "$here/results"
for setting in "${settings[@]}"; do
  name="${setting%%:*}"
  read -r -a flags <<<"${setting#*:}"
  echo "real_mask: $name" >&2
  for set in kitti-00-sample kitti-00-labelled-more; do
    "$GLIDR" augment --in "$shared/$set/sequences/00" "${flags[@]}" --threads 2 --out "$scratch/$set" --json >/dev/null 2>&1
    python3 "$here/counts.py" "$shared/$set/sequences/00" "$scratch/$set" >"$scratch/$set.json"
  done
  python3 -c 'import json, sys; print(json.dumps({k: v for f in sys.argv[1:] for k, v in json.load(open(f)).items()}, sort_keys=True))' \
    "$scratch"/kitti-00-sample.json "$scratch"/kitti-00-labelled-more.json >"$scratch/all.json"
  mv "$scratch/all.json" "$here/results/$name.json"
  rm -rf "$scratch"/kitti-00-*
done
# The same settings on a freshly simulated town (seed 7, its test sequence 09: 300 raw 64-beam
# frames), pooled: a real-data choice must not cost the simulated scans.
"$GLIDR" simulate --preset town --seed 7 --split test --out "$scratch/town" >/dev/null 2>&1
for setting in "${settings[@]}"; do
  name="${setting%%:*}"
  read -r -a flags <<<"${setting#*:}"
  echo "real_mask: $name, simulated" >&2
  "$GLIDR" augment --in "$scratch/town/sequences/09" --sensor sim-hdl64 "${flags[@]}" --threads 2 --out "$scratch/out" --json 2>/dev/null |
    python3 -c 'import json, sys; m = json.load(sys.stdin)["mask"]; print(json.dumps({k: m[k] for k in ("frames", "precision", "recall", "iou")}))' \
      >"$scratch/sim.json"
  mv "$scratch/sim.json" "$here/results/town-seed7-$name.json"
  rm -rf "$scratch/out"
done
sha256sum "$root/models/glidr-sparse-town/model.pt" | cut -c1-16 >"$here/results/model.txt"
