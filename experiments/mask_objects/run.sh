#!/usr/bin/env bash
# The mask's object voting (mask/object_vote.hpp; issue 16, part 4): the shipped default model's
# mask with --mask-objects none and vote, on the three labelled real KITTI frames and on the
# current town's test sequence 09 (300 raw 64-beam frames). tables.py reads the results.
#
#   DATA=/work/data/town-main experiments/mask_objects/run.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town-main}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
mkdir -p "$here/results"
for objects in none vote; do
  for set in kitti town; do
    if [ "$set" = kitti ]; then input=(--in "$kitti" --sensor hdl64); else input=(--in "$DATA/sequences/09" --sensor sim-hdl64); fi
    echo "mask_objects: $objects $set" >&2
    "$GLIDR" augment "${input[@]}" --mask-objects "$objects" --threads 1 --out "$scratch/out" --json 2>/dev/null |
      python3 -c 'import json, sys; j = json.load(sys.stdin); print(json.dumps({"mask": j["mask"]}))' >"$scratch/result.json"
    [ "$set" = kitti ] && python3 "$root/experiments/mask_support/false_alarms.py" "$kitti" "$scratch/out" >"$here/results/$objects-kitti-classes.json"
    mv "$scratch/result.json" "$here/results/$objects-$set.json"
    rm -rf "$scratch/out"
  done
done
sha256sum "$root/models/glidr-sparse-town/model.pt" | cut -c1-16 >"$here/results/model.txt"
