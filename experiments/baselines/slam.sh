#!/usr/bin/env bash
# The SLAM comparison of Table 1's trained rows (issue 17): experiments/slam/run.sh over every
# seed's checkpoint of the baselines (experiments/baselines/run.sh) and of the topology ablation's
# rows at the same budget (experiments/topology/run.sh), each named ROW-sSEED. Results land in
# experiments/baselines/slam/ (sim.md/json, kitti.md/json, mask-kitti.md, models.txt);
# experiments/baselines/tables.py summarises them over seeds.
#
#   experiments/baselines/slam.sh
#   BEAMS=64 experiments/baselines/slam.sh   (Table 1's dense rows, issue 20: the baselines of
#       `BEAMS=64 TRAIN=3200 EPOCHS=8 run.sh` beside the dense ship runs of experiments/topology/
#       ship.sh, the shipped models/glidr-dense-town as authors-code-s0, on the realistic town;
#       results in experiments/baselines/slam-dense/)
#
# Environment: GLIDR (the binary), DATA (the town data set; default /work/data/town, with
# BEAMS=64 /work/data/town-main), RUNS and TOPOLOGY_RUNS (the run folders of the two experiments;
# with BEAMS=64 SHIP_RUNS, default /work/runs, holds ship.sh's), ROWS (NAME=ROW of the run
# folders, in table order).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
RUNS="${RUNS:-/work/runs/baselines}"
TOPOLOGY_RUNS="${TOPOLOGY_RUNS:-/work/runs/topology}"
SHIP_RUNS="${SHIP_RUNS:-/work/runs}"
BEAMS="${BEAMS:-16}"
dense="-dense-3200x8"  # the dense recipe of models/glidr-dense-town

models=()
case "$BEAMS" in
  16)
    ROWS="${ROWS:-cnn dslr moves topoae graph paper}"
    export DATA="${DATA:-/work/data/town}" OUT="$here/slam"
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
    ;;
  64)
    ROWS="${ROWS:-cnn dslr moves topoae graph authors-code}"
    export DATA="${DATA:-/work/data/town-main}" OUT="$here/slam-dense"
    for row in $ROWS; do
      case "$row" in
        cnn | dslr | moves | topoae)
          for seed in 0 1 2; do
            if [ -f "$RUNS/$row$dense-s$seed/best.pt" ] && [ -f "$here/results/$row$dense/seed-$seed/eval.json" ]; then
              models+=("$row-s$seed=$RUNS/$row$dense-s$seed/best.pt")
            fi
          done
          ;;
        authors-code) models+=("authors-code-s0=$root/models/glidr-dense-town/model.pt") ;;  # its ship run, shipped
        *)
          # Its training finished: ship.sh writes binary.txt after the last epoch, before its evaluations.
          if [ -f "$SHIP_RUNS/ship-$row$dense/best.pt" ] && [ -f "$here/../topology/results/ship/$row$dense/binary.txt" ]; then
            models+=("$row-s0=$SHIP_RUNS/ship-$row$dense/best.pt")
          fi
          ;;
      esac
    done
    ;;
  *) echo "slam.sh: BEAMS must be 16 or 64, not '$BEAMS'" >&2; exit 2 ;;
esac
[ ${#models[@]} -gt 0 ] || { echo "slam.sh: no finished run in $RUNS or $TOPOLOGY_RUNS" >&2; exit 2; }  # dense: the shipped model at least
MODELS="$(IFS=,; echo "${models[*]}")" "$here/../slam/run.sh"
