#!/usr/bin/env bash
# The shipped recipe's three train seeds and their ensemble (augment/ensemble.hpp; issue 16,
# part 4). Seed 0 is the shipped default model, seeds 1 and 2 its ship runs
# (`SEED=1 TRAIN=3200 EPOCHS=8 DATA=... experiments/topology/ship.sh authors-code`; their Table 1
# on the test split and on the fresh town are in experiments/topology/results/ship/). Here the
# ensemble of the three (node by node, the output of the member with the median range, an empty
# output counting as infinitely far) is measured the same way: Table 1 per scan on the town's
# test split and on the fresh town's. Its masks, at eight sampling phases, are
# experiments/mask_phase's `town-seeds` row. tables.py reads the results.
#
#   experiments/seed_ensemble/run.sh && python3 experiments/seed_ensemble/tables.py > experiments/seed_ensemble/TABLES.md
#
# Environment: GLIDR (the binary), TOWN (`glidr simulate --preset town --seed 1`: its test split),
# RUNS (ship.sh's run folder: the seeds' best.pt, the fresh town town-seed7). Writes
# RUNS/town-seeds/ensemble.json (the manifest), results/eval-town.json and results/eval-fresh.json
# (glidr eval --per-scan: the ensemble and the identity) and results/models.txt (each member's
# sha256 and the binary, written with the evaluations); each file is written beside as .part and
# renamed, and a finished one is not redone.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
TOWN="${TOWN:-/work/data/town-main}"
RUNS="${RUNS:-/work/runs}"
members=("$root/models/glidr-sparse-town/model.pt" "$RUNS/ship-authors-code-3200x8-seed1/best.pt"
  "$RUNS/ship-authors-code-3200x8-seed2/best.pt")
manifest="$RUNS/town-seeds/ensemble.json"
results="$here/results"
mkdir -p "$RUNS/town-seeds" "$results"
python3 -c 'import json, sys; print(json.dumps({"ensemble": sys.argv[1:]}))' "${members[@]}" >"$manifest.part"
mv "$manifest.part" "$manifest"
python3 "$root/experiments/finished_run.py" "$manifest"  # every member's training has finished
for set in town fresh; do
  file="$results/eval-$set.json"
  [ -f "$file" ] && continue
  data="$TOWN"
  [ "$set" = fresh ] && data="$RUNS/town-seed7"
  echo "seed_ensemble: eval $set" >&2
  "$GLIDR" eval --data "$data" --split test --models "town-seeds=$manifest" --per-scan --threads 2 --json "$file.part" >/dev/null
  mv "$file.part" "$file"
  evaluated=1
done
[ "${evaluated:-0}" = 1 ] || exit 0
{ for member in "${members[@]}"; do echo "$(sha256sum "$member" | cut -d' ' -f1) $member"; done
  basename "$GLIDR"; } >"$results/models.txt.part"
mv "$results/models.txt.part" "$results/models.txt"
