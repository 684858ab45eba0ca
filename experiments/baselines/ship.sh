#!/usr/bin/env bash
# Issue 39: ship DSLR's and MOVES' inference parts, and judge them as the issue asks. For each row,
# run.sh's converged run of seed SEED (default 0) is exported (`glidr export`: the weights without
# the discriminators, no optimiser state) to models/ROW-sparse-town/model.pt with its losses.csv;
# then
#   fresh-ROW.json  `glidr eval --per-scan` of it beside the shipped default GLiDR (and the
#                   identity) on a freshly simulated town's test split (town seed 7, which no
#                   baseline was trained or tuned on; 300 frames);
#   slam-ROW.json   `glidr slam-eval` of its output and masked inputs on that town's SLAM
#                   sequences 10 and 11 (1000 frames each), beside the dynamic scans.
# Results in experiments/baselines/shipped/; tables.py reads them. Safe to rerun: a finished step
# is skipped (delete its file to redo it).
#
#   GLIDR=/tmp/glidr-COMMIT experiments/baselines/ship.sh
#   ROWS=dslr experiments/baselines/ship.sh
#
# Environment: GLIDR (the binary), RUNS (run.sh's run folders), ROWS (default dslr moves), SEED,
# FRESH (the fresh town, default /work/data/town-seed7: `glidr simulate --preset town --split
# test,slam --seed 7`, simulated when missing).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs/baselines}"
SEED="${SEED:-0}"
FRESH="${FRESH:-/work/data/town-seed7}"
out="$here/shipped"
mkdir -p "$out"
declare -A runs=([dslr]=dslr-polar-3200x90 [moves]=moves-polar-3200x72)
glidr="glidr=$root/models/glidr-sparse-town/model.pt"
[ -f "$FRESH/dataset.json" ] || "$GLIDR" simulate --preset town --split test,slam --seed 7 --out "$FRESH" >/dev/null
for row in ${ROWS:-dslr moves}; do
  [ -n "${runs[$row]+set}" ] || { echo "ship.sh: unknown row '$row' (dslr, moves)" >&2; exit 2; }
  run="$RUNS/${runs[$row]}-s$SEED" ship="$root/models/$row-sparse-town"
  [ -f "$run/best.pt" ] || { echo "ship.sh: $run/best.pt is not there yet: run.sh first" >&2; exit 2; }
  if [ ! -f "$ship/model.pt" ]; then
    mkdir -p "$ship"
    "$GLIDR" export --model "$run/best.pt" --out "$ship/model.pt" >/dev/null
    cp "$run/losses.csv" "$ship/"
  fi
  echo "$row $(sha256sum "$ship/model.pt" | cut -d' ' -f1) seed $SEED $(basename "$GLIDR")" >"$out/$row.txt"
  [ -f "$out/fresh-$row.json" ] ||
    "$GLIDR" eval --data "$FRESH" --split test --models "$glidr,$row=$ship/model.pt" --per-scan --threads 2 \
      --json "$out/fresh-$row.json" >"$out/fresh-$row.md"
  [ -f "$out/slam-$row.json" ] ||
    "$GLIDR" slam-eval --data "$FRESH" --sequences 10,11 --max-frames 0 --model "$row=$ship/model.pt" \
      --slam-points output,masked --threads 2 --png "$out/png-$row" --json "$out/slam-$row.json" >"$out/slam-$row.md"
done
