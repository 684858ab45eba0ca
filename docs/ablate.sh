#!/bin/bash
# The short ablation of the topology terms in docs/RESULTS.md: 2 epochs, 800 training frames,
# 1 thread, seed 0. Resumable: a finished variant is skipped, a killed one continues (--resume).
#   GLIDR=build/apps/glidr/glidr DATA=/work/data/town RUNS=runs bash docs/ablate.sh
set -u
glidr=${GLIDR:-build/apps/glidr/glidr}
runs=${RUNS:-runs}
mkdir -p "$runs"
common=(--data "${DATA:-/work/data/town}" --epochs 2 --max-train 800 --max-val 150 --residual --threads 1 --seed 0 --json)
run() {
  local name=$1 out=$runs/ab-$1
  shift
  [ -s "$out.json" ] && return
  if [ -f "$out/last.pt" ]; then set -- "$@" --resume; fi
  "$glidr" train "${common[@]}" --out "$out" "$@" > "$out.json" 2>> "$out.log"
}
run graph --no-topo
run paper
run out-only --lambda-128 0 --lambda-512 0
run embed-only --lambda-out 0
run element --loss-norm element
