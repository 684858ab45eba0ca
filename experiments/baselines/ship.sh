#!/usr/bin/env bash
# Issue 39: judge DSLR's and MOVES' converged runs as the issue asks, and ship one that passes. For
# each row, run.sh's run NAME-sSEED (NAME: the row's judged run below, or RUN for a single row) is
# exported (`glidr export`: the weights without the discriminators, no optimiser state) to
# RUNS/NAME-sSEED/export.pt, then judged into experiments/baselines/shipped/NAME-sSEED/:
#   model.txt   the row, the export's SHA-256, the seed, the binary;
#   fresh.json  `glidr eval --per-scan` of it beside the shipped default GLiDR (and the identity)
#               on a freshly simulated town's test split (town seed 7, which no baseline was
#               trained or tuned on; 300 frames);
#   slam.json   `glidr slam-eval` of its output and masked inputs on that town's SLAM sequences 10
#               and 11 (1000 frames each), beside the dynamic scans; pictures in png/.
# tables.py reads every judged folder. With SHIP=1 the export and its losses.csv are copied to
# models/ROW-sparse-town/ (its RUN.md is written by hand, with the figures). Safe to rerun: a
# finished step is skipped (delete its file to redo it).
#
#   GLIDR=/tmp/glidr-COMMIT experiments/baselines/ship.sh
#   ROWS=dslr RUN=dslr-filled-6400x60 experiments/baselines/ship.sh
#
# Environment: GLIDR (the binary), RUNS (run.sh's run folders), ROWS (default dslr moves), RUN,
# SEED (default 0), SHIP, FRESH (the fresh town, default /work/data/town-seed7: `glidr simulate
# --preset town --split test,slam --seed 7`, simulated when missing).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs/baselines}"
SEED="${SEED:-0}"
FRESH="${FRESH:-/work/data/town-seed7}"
read -r -a order <<<"${ROWS:-dslr moves}"
[ -z "${RUN:-}" ] || [ "${#order[@]}" = 1 ] || { echo "ship.sh: RUN names one run: give one row in ROWS" >&2; exit 2; }
declare -A runs=([dslr]=dslr-polar-3200x90 [moves]=moves-polar-3200x72)
glidr="glidr=$root/models/glidr-sparse-town/model.pt"
[ -f "$FRESH/dataset.json" ] || "$GLIDR" simulate --preset town --split test,slam --seed 7 --out "$FRESH" >/dev/null
for row in "${order[@]}"; do
  [ -n "${runs[$row]+set}" ] || { echo "ship.sh: unknown row '$row' (dslr, moves)" >&2; exit 2; }
  name="${RUN:-${runs[$row]}}-s$SEED"
  run="$RUNS/$name" judged="$here/shipped/$name"
  [ -f "$run/best.pt" ] || { echo "ship.sh: $run/best.pt is not there yet: run.sh first" >&2; exit 2; }
  mkdir -p "$judged"
  [ -f "$run/export.pt" ] || "$GLIDR" export --model "$run/best.pt" --out "$run/export.pt" >/dev/null
  echo "$row $(sha256sum "$run/export.pt" | cut -d' ' -f1) seed $SEED $(basename "$GLIDR")" >"$judged/model.txt"
  [ -f "$judged/fresh.json" ] ||
    "$GLIDR" eval --data "$FRESH" --split test --models "$glidr,$row=$run/export.pt" --per-scan --threads 2 \
      --json "$judged/fresh.json" >"$judged/fresh.md"
  [ -f "$judged/slam.json" ] ||
    "$GLIDR" slam-eval --data "$FRESH" --sequences 10,11 --max-frames 0 --model "$row=$run/export.pt" \
      --slam-points output,masked --threads 2 --png "$judged/png" --json "$judged/slam.json" >"$judged/slam.md"
  if [ "${SHIP:-0}" = 1 ]; then
    mkdir -p "$root/models/$row-sparse-town"
    cp "$run/export.pt" "$root/models/$row-sparse-town/model.pt"
    cp "$run/losses.csv" "$root/models/$row-sparse-town/"
  fi
done
