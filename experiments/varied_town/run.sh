#!/usr/bin/env bash
# Issue 37: a model's mask by SemanticKITTI class on simulated towns it never saw, and on the seven
# labelled real KITTI 00 frames, with `glidr augment`'s defaults but the model:
#   - the test sequence 09 (300 raw 64-beam frames) of a fresh `town` and of a fresh `town-varied`
#     (seed 7 each: never trained on, never chosen on), RESULTS/town-seed7.json and
#     town-varied-seed7.json: the mask's precision, recall and IoU, and every frame's points per
#     class with how many the mask calls dynamic;
#   - on the same sequences, what the network does at the movable objects' sparse input nodes
#     (nodes.py: removed or kept), RESULTS/nodes-town-seed7.json and nodes-town-varied-seed7.json;
#   - the seven labelled real frames (experiments/real_mask's protocol), RESULTS/real.json.
# RESULTS = experiments/varied_town/results/NAME. Finished files are skipped; each is written
# beside and renamed. tables.py rebuilds TABLES.md from them.
#
#   experiments/varied_town/run.sh NAME MODEL
#   experiments/varied_town/run.sh shipped models/glidr-sparse-town/model.pt
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs}"
[ $# -eq 2 ] || { echo "usage: run.sh NAME MODEL" >&2; exit 2; }
name="$1" model="$2"
[ -f "$model" ] || { echo "run.sh: $model: no such model" >&2; exit 2; }
out="$here/results/$name" shared="$root/../shared/data" counts="$root/experiments/real_mask/counts.py"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$out"
merge() {  # JSON files of {frame: ...} -> one object
  python3 -c 'import json, sys; print(json.dumps({k: v for f in sys.argv[1:] for k, v in json.load(open(f)).items()}, sort_keys=True))' "$@"
}
for preset in town town-varied; do
  town="$RUNS/$preset-seed7"
  [ -f "$town/dataset.json" ] || "$GLIDR" simulate --preset "$preset" --split test --seed 7 --out "$town" >/dev/null 2>&1
  if [ ! -f "$out/nodes-$preset-seed7.json" ]; then  # the network at the movable objects' nodes (the build's Python module)
    /usr/bin/python3 "$here/nodes.py" "$model" "$town/sequences/09" 2>/dev/null >"$out/nodes-$preset-seed7.json.part"
    mv "$out/nodes-$preset-seed7.json.part" "$out/nodes-$preset-seed7.json"
  fi
  [ -f "$out/$preset-seed7.json" ] && continue
  echo "varied_town: $name on a fresh $preset" >&2
  "$GLIDR" augment --model "$model" --in "$town/sequences/09" --sensor sim-hdl64 --threads 2 --out "$scratch/sim" --json \
    2>/dev/null | python3 -c 'import json, sys; m = json.load(sys.stdin)["mask"]; print(json.dumps({"mask": {k: m[k] for k in ("frames", "precision", "recall", "iou")}}))' \
    >"$scratch/mask.json"
  python3 "$counts" "$town/sequences/09" "$scratch/sim" | python3 -c 'import json, sys; print(json.dumps({"frames": json.load(sys.stdin)}))' >"$scratch/frames.json"
  merge "$scratch/mask.json" "$scratch/frames.json" >"$out/$preset-seed7.json.part"
  mv "$out/$preset-seed7.json.part" "$out/$preset-seed7.json"
  rm -rf "$scratch/sim"
done
if [ ! -f "$out/real.json" ]; then
  echo "varied_town: $name on the seven labelled real frames" >&2
  for set in kitti-00-sample kitti-00-labelled-more; do
    "$GLIDR" augment --model "$model" --in "$shared/$set/sequences/00" --threads 2 --out "$scratch/$set" --json >/dev/null 2>&1
    python3 "$counts" "$shared/$set/sequences/00" "$scratch/$set" >"$scratch/$set.json"
  done
  merge "$scratch"/kitti-00-sample.json "$scratch"/kitti-00-labelled-more.json >"$out/real.json.part"
  mv "$out/real.json.part" "$out/real.json"
fi
sha256sum "$model" | cut -c1-16 >"$out/model.txt"
basename "$GLIDR" >"$out/binary.txt"
