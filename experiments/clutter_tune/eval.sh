#!/usr/bin/env bash
# Table 1 of experiments/clutter_tune's fine-tunes (run.sh), plain and with static clutter, per
# scan on the town's test sequence 09 and on the fresh town's (seed 7), so that the clutter's
# effect on reconstruction is measured beside its effect on the mask. The seeds' own models'
# figures are experiments/topology/results/ship/'s (same scans; tables.py checks the identity rows).
#
#   experiments/clutter_tune/eval.sh && python3 experiments/clutter_tune/tables.py > experiments/clutter_tune/TABLES.md
#
# Environment: GLIDR (the binary), TOWN (`glidr simulate --preset town --seed 1`: its test split),
# RUNS (the fine-tunes' folder, and the fresh town town-seed7 of topology/ship.sh). Writes
# results/eval-SET.json (glidr eval --per-scan: plain and clutter) and results/eval-poles-SET.json
# (the poles arm, added later) beside as .part and renamed, and
# results/models.txt (each fine-tune's sha256 and the binary, after each split); a finished file is
# not redone.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
TOWN="${TOWN:-/work/data/town-main}"
RUNS="${RUNS:-/work/runs}"
checkpoints=()
for seed in 0 1 2; do
  for arm in plain clutter poles; do checkpoints+=("$RUNS/tune-$arm-seed$seed/best.pt"); done
done
# The first two arms in one evaluation, poles (added later) in its own: eval-SET.json, eval-poles-SET.json.
for set in town fresh; do
  for group in plain,clutter poles; do
    prefix="" models=""
    [ "$group" = poles ] && prefix="poles-"
    file="$here/results/eval-$prefix$set.json"
    [ -f "$file" ] && continue
    for seed in 0 1 2; do
      for arm in ${group//,/ }; do
        checkpoint="$RUNS/tune-$arm-seed$seed/best.pt"
        python3 "$root/experiments/finished_run.py" "$checkpoint"  # every fine-tune has finished
        models+="${models:+,}$arm-seed$seed=$checkpoint"
      done
    done
    data="$TOWN"
    [ "$set" = fresh ] && data="$RUNS/town-seed7"
    echo "clutter_tune: eval $group $set" >&2
    "$GLIDR" eval --data "$data" --split test --models "$models" --per-scan --threads 2 --json "$file.part" >/dev/null
    mv "$file.part" "$file"
    # After each evaluation, so that a run stopped between them keeps the finished ones' provenance.
    { for checkpoint in "${checkpoints[@]}"; do echo "$(sha256sum "$checkpoint" | cut -d' ' -f1) $checkpoint"; done
      basename "$GLIDR"; } >"$here/results/models.txt.part"
    mv "$here/results/models.txt.part" "$here/results/models.txt"
  done
done
