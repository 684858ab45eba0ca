#!/usr/bin/env bash
# The paper's Table 1 baselines (issue 17) on the topology ablation's data and budget (6 epochs of
# 1,200 training frames, batch 8, 150 validation frames: experiments/topology/run.sh), 3 seeds a
# row, each evaluated on the test split per scan. Safe to rerun: finished runs are skipped, a
# killed one resumed with --resume.
#
#   experiments/baselines/run.sh            (one process of 2 threads at a time)
#   BEAMS=64 TRAIN=3200 EPOCHS=8 experiments/baselines/run.sh   (the dense 64 x 128 setting, issue 20:
#                                            the recipe of models/glidr-dense-town, on its data)
#   DATA=/work/data/town-main TRAIN=3200 ROWS="dslr-polar moves-polar" experiments/baselines/run.sh
#                                           (issue 39: DSLR and MOVES as the diagnosis found them
#                                            to work, at the shipped GLiDR's 45 minutes: their
#                                            own epochs, below, on its data and frames)
#   DATA=/work/data/town-main-16 TRAIN=6400 ROWS="dslr-polar moves-polar" experiments/baselines/run.sh
#                                           (the same budget over twice the training towns:
#                                            towns16.sh builds DATA)
#   DATA=/work/data/town-main TRAIN=3200 ROWS="dslr-filled moves-filled" experiments/baselines/run.sh
#                                           (the same with the releases' input image, filled polar:
#                                            diagnosis/README.md, item 7)
#   for s in 1 2; do SEEDS=$s THREADS=1 ... run.sh & done
#                                           (two seeds side by side, a core each: a run of two
#                                            threads keeps about one core busy, and training is
#                                            the same on one thread as on two)
#
# Environment: GLIDR (the binary; pin a copy, named by its commit), DATA (the town data set;
# default /work/data/town, /work/data/town-main with BEAMS=64: the dense model's town), RUNS
# (scratch run folders), ROWS and SEEDS (a subset, in the order to run them), BEAMS, TRAIN and
# EPOCHS (16, 1200 and 6 unless set).
# Results land in experiments/baselines/results/ROW/seed-S/ (ROW-dense-TRAINxEPOCHS/seed-S/ with
# BEAMS=64): config.json, losses.csv, eval.json, binary.txt (and, dense, kitti.json and
# kitti-classes.json: the mask on the labelled real frames). experiments/baselines/tables.py
# builds Table 1 from them and the topology rows.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
RUNS="${RUNS:-/work/runs/baselines}"
THREADS="${THREADS:-2}"
BEAMS="${BEAMS:-16}"
TRAIN="${TRAIN:-1200}"
EPOCHS="${EPOCHS:-6}"
suffix=""
case "$BEAMS" in
  16) DATA="${DATA:-/work/data/town}"
      [ "$TRAIN.$EPOCHS" = 1200.6 ] || suffix="-${TRAIN}x$EPOCHS" ;;
  64) DATA="${DATA:-/work/data/town-main}" suffix="-dense-${TRAIN}x$EPOCHS" ;;
  *) echo "run.sh: BEAMS must be 16 or 64, not '$BEAMS'" >&2; exit 2 ;;
esac

kitti="$root/../shared/data/kitti-00-sample/sequences/00"
common=(--data "$DATA" --max-train "$TRAIN" --max-val 150 --batch 8 --beams "$BEAMS" --threads "$THREADS")
# ROW: flags. The CNN predicts offsets as the Graph rows do; DSLR decodes its 160-d code (no
# offsets), in its three stages (2, 1 and 3 epochs: trainer.hpp's default split), MOVES the same
# code in one adversarial stage; TopoAE its 2-d
# code, the signature loss weighted so that its gradient equals L1's at initialisation.
declare -A rows=(
  [cnn]="--arch cnn --residual --topo none"
  [dslr]="--arch dslr"
  [moves]="--arch moves"
  [topoae]="--arch topoae --lambda-auto 1"
  [dslr-polar]="--arch dslr --coordinates polar --no-return-head"
  [moves-polar]="--arch moves --coordinates polar"
  [dslr-filled]="--arch dslr --coordinates polar --no-return-head --input-image filled-polar"
  [moves-filled]="--arch moves --coordinates polar --input-image filled-polar"
)
# Rows trained for their own number of epochs: the shipped GLiDR's wall-clock (45 minutes of
# epochs on 2 threads, its losses.csv) at each one's undisturbed speed, as scans seen (DSLR 22-23 s
# an epoch of 3,200 frames, MOVES about 38 s): 120 and 72 epochs of 3,200 frames, 60 and 36 of
# 6,400 (TRAIN=6400 on towns16.sh's sixteen training towns). Their results land in
# ROW-TRAINxEPOCHS/. (The first DSLR seed ran 90 epochs, from a speed measured under load:
# results/dslr-polar-3200x90/, about 35 minutes.)
declare -A row_scans=([dslr-polar]=384000 [moves-polar]=230400 [dslr-filled]=384000 [moves-filled]=230400)
read -r -a order <<<"${ROWS:-cnn dslr moves topoae}"
read -r -a seeds <<<"${SEEDS:-0 1 2}"

for seed in "${seeds[@]}"; do
  for row in "${order[@]}"; do
    [ -n "${rows[$row]+set}" ] || { echo "run.sh: unknown row '$row'" >&2; exit 2; }
    epochs="$EPOCHS" name="$row$suffix"
    if [ -n "${row_scans[$row]+set}" ]; then
      epochs=$((row_scans[$row] / TRAIN)) name="$row-${TRAIN}x$epochs"
    fi
    run="$RUNS/$name-s$seed" keep="$here/results/$name/seed-$seed"
    if [ ! -f "$keep/eval.json" ]; then
      mkdir -p "$RUNS" "$keep"
      resume=()
      [ -f "$run/last.pt" ] && resume=(--resume)
      # shellcheck disable=SC2086
      nice -n 10 "$GLIDR" train "${common[@]}" --epochs "$epochs" ${rows[$row]} --seed "$seed" --out "$run" "${resume[@]}" \
        2>>"$run.log" >/dev/null
      cp "$run/config.json" "$run/losses.csv" "$keep/"
      basename "$GLIDR" >"$keep/binary.txt"
      nice -n 10 "$GLIDR" eval --data "$DATA" --split test --models "$row=$run/best.pt" --per-scan --threads "$THREADS" \
        --json "$keep/eval.json" 2>>"$run.log" >/dev/null
      echo "done $row seed $seed" >&2
    fi
    # Whether the outputs follow their scans (the diagnosis' figures) for the rows with their own
    # epochs.
    if [ -n "${row_scans[$row]+set}" ] && [ ! -f "$keep/diag.json" ] && [ -f "$run/best.pt" ]; then
      nice -n 10 "$GLIDR" diagnose --model "$run/best.pt" --json --threads "$THREADS" >"$keep/diag.json.part" 2>>"$run.log"
      mv "$keep/diag.json.part" "$keep/diag.json"
    fi
    # The mask on the three labelled real KITTI frames (dense rows; the sparse ones are in the mask
    # section of docs/RESULTS.md): augment --json's mask figures and the false alarms by class.
    if [ "$BEAMS" = 64 ] && [ ! -f "$keep/kitti.json" ] && [ -f "$run/best.pt" ]; then
      rm -rf "$run-kitti"
      nice -n 10 "$GLIDR" augment --model "$run/best.pt" --in "$kitti" --sensor hdl64 --threads "$THREADS" --out "$run-kitti" --json 2>>"$run.log" |
        python3 -c 'import json, sys; print(json.dumps({"mask": json.load(sys.stdin)["mask"]}))' >"$keep/kitti.json.part"
      python3 "$root/experiments/mask_support/false_alarms.py" "$kitti" "$run-kitti" >"$keep/kitti-classes.json"
      mv "$keep/kitti.json.part" "$keep/kitti.json"
    fi
  done
done
