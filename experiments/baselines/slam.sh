#!/usr/bin/env bash
# The SLAM comparison of Table 1's trained rows (issue 17): experiments/slam/run.sh over every
# seed's checkpoint of the baselines (experiments/baselines/run.sh) and of the topology ablation's
# rows at the same budget (experiments/topology/run.sh), each named ROW-sSEED. Results land in
# experiments/baselines/slam/ (sim.md/json, kitti.md/json, mask-kitti.md, models.txt);
# experiments/baselines/tables.py summarises them over seeds.
#
#   experiments/baselines/slam.sh
#
# Environment: GLIDR (the binary), DATA (the town data set), RUNS and TOPOLOGY_RUNS (the run
# folders of the two experiments), ROWS (NAME=ROW of the run folders, in table order).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
RUNS="${RUNS:-/work/runs/baselines}"
TOPOLOGY_RUNS="${TOPOLOGY_RUNS:-/work/runs/topology}"
ROWS="${ROWS:-cnn dslr moves topoae graph paper}"

models=()
for row in $ROWS; do
  case "$row" in  # each row's run folders and committed results
    cnn | dslr | moves | topoae) runs="$RUNS" results="$here/results" ;;
    *) runs="$TOPOLOGY_RUNS" results="$here/../topology/results" ;;
  esac
  for seed in 0 1 2; do
    # A finished run only: its eval.json is committed (the run scripts write it last).
    if [ -f "$runs/$row-s$seed/best.pt" ] && [ -f "$results/$row/seed-$seed/eval.json" ]; then
      models+=("$row-s$seed=$runs/$row-s$seed/best.pt")
    fi
  done
done
[ ${#models[@]} -gt 0 ] || { echo "slam.sh: no finished run in $RUNS or $TOPOLOGY_RUNS" >&2; exit 2; }
MODELS="$(IFS=,; echo "${models[*]}")" OUT="$here/slam" "$here/../slam/run.sh"
