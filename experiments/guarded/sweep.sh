#!/usr/bin/env bash
# The guarded SLAM input's one setting, --guard-margin, chosen on simulated towns that no reported
# figure uses (seed 7): a busy one (`town-busy`, where the masked points should overrule) and a
# quiet one (`town`, where the guard should stay out of the way), two SLAM sequences of 300 frames
# each, sparse 16 x 128, the shipped default model. One slam-eval per margin; results in
# results/sweep-PRESET-MARGIN.{md,json}; tables.py reads them.
#
#   experiments/guarded/sweep.sh
#
# Environment: GLIDR (the binary), SCRATCH (where the towns are simulated, kept: 1.5 GB), MARGINS.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
SCRATCH="${SCRATCH:-/work/data}"
MARGINS="${MARGINS:-0 0.02 0.05 0.1 0.2}"
model="glidr=$root/models/glidr-sparse-town/model.pt"
mkdir -p "$here/results"
for preset in town-busy town; do
  data="$SCRATCH/guard-choice-$preset-seed7"
  [ -f "$data/dataset.json" ] ||
    "$GLIDR" simulate --preset "$preset" --split slam --sequences 2 --frames 300 --seed 7 --out "$data" >/dev/null
  for margin in $MARGINS; do
    out="$here/results/sweep-$preset-$margin"
    [ -f "$out.json" ] && continue
    "$GLIDR" slam-eval --data "$data" --sequences 10,11 --model "$model" --slam-points masked,guarded \
      --guard-margin "$margin" --json "$out.json.part" >"$out.md"
    mv "$out.json.part" "$out.json"
  done
done
