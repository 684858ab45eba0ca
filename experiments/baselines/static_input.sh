#!/usr/bin/env bash
# Issue 39: does a judged baseline's `output` stand still in SLAM because of the dynamic objects, or
# because its decoder cannot reproduce a scan that registers at all? The fresh town's SLAM
# sequences 10 and 11 with each frame's static twin as the input (links: velodyne/ and labels/ are
# static/'s), through `glidr slam-eval` with ship.sh's export of run NAME-sSEED. Writes
# experiments/baselines/shipped/NAME-sSEED/slam-static-input.{json,md}; tables.py reads them.
#
#   GLIDR=/tmp/glidr-COMMIT RUN=dslr-filled-6400x60 SEED=1 experiments/baselines/static_input.sh
#
# Environment: GLIDR, RUN (required), SEED (default 0), RUNS and FRESH as in ship.sh (the judged
# folder, its export and the fresh town must be there: ship.sh makes them). The model's name is
# the judged row's, from model.txt.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs/baselines}"
FRESH="${FRESH:-/work/data/town-seed7}"
SEED="${SEED:-0}"
[ -n "${RUN:-}" ] || { echo "static_input.sh: RUN names the judged run (e.g. dslr-filled-6400x60)" >&2; exit 2; }
name="$RUN-s$SEED" judged="$here/shipped/$name"
[ -f "$RUNS/$name/export.pt" ] || { echo "static_input.sh: $RUNS/$name/export.pt is not there: ship.sh first" >&2; exit 2; }
[ -f "$FRESH/dataset.json" ] || { echo "static_input.sh: $FRESH/dataset.json is not there: ship.sh first" >&2; exit 2; }
[ -f "$judged/model.txt" ] || { echo "static_input.sh: $judged/model.txt is not there: ship.sh first" >&2; exit 2; }
row="$(cut -d' ' -f1 "$judged/model.txt")"
copy="$FRESH-static-input"
rm -rf "$copy"
mkdir -p "$copy/sequences"
cp "$FRESH/dataset.json" "$copy/"
for q in 10 11; do
  mkdir -p "$copy/sequences/$q"
  for f in calib.txt poses.txt times.txt static; do ln -s "$FRESH/sequences/$q/$f" "$copy/sequences/$q/$f"; done
  ln -s "$FRESH/sequences/$q/static/velodyne" "$copy/sequences/$q/velodyne"
  ln -s "$FRESH/sequences/$q/static/labels" "$copy/sequences/$q/labels"
done
"$GLIDR" slam-eval --data "$copy" --sequences 10,11 --max-frames 0 --model "$row=$RUNS/$name/export.pt" \
  --slam-points output --threads 2 --json "$judged/slam-static-input.json.part" >"$judged/slam-static-input.md.part"
mv "$judged/slam-static-input.md.part" "$judged/slam-static-input.md"
mv "$judged/slam-static-input.json.part" "$judged/slam-static-input.json"
