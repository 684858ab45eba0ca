#!/usr/bin/env bash
# The topology ablation (issue 14): every row x seed trained on the same data and budget, then
# evaluated on the test split (per-scan metrics, for the paired bootstrap) and diagnosed. Safe to
# rerun: finished steps are skipped and a killed run is resumed with --resume.
#
#   experiments/topology/run.sh [WORKERS]     (default 2 processes of 1 thread each)
#
# Environment: GLIDR (the binary: every run of the ablation must use the same one, so pin a copy),
# DATA (the town data set), RUNS (scratch run folders), ROWS and SEEDS (a subset, in the order to
# run them: ROWS="graph matched-out" SEEDS="1 2").
# Results worth keeping land in experiments/topology/results/ROW/seed-S/: config.json,
# losses.csv, eval.json (test split, --per-scan), diagnose.json. tables.py builds the tables.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town}"
RUNS="${RUNS:-/work/runs/topology}"
workers="${1:-2}"

# The budget: the same for every row.
EPOCHS=6
FRAMES=1200
common=(--data "$DATA" --epochs "$EPOCHS" --max-train "$FRAMES" --max-val 150 --batch 8 --residual --threads 1)

# ROW: flags. matched rows weigh each term as a fraction of L1's gradient at initialisation.
declare -A rows=(
  [graph]="--topo none"
  [paper]="--topo paper"
  [authors-code]="--topo authors-code"
  [matched-out]="--topo matched --lambda-128 0 --lambda-512 0 --lambda-auto 0.1"
  [matched-emb]="--topo matched --lambda-out 0 --lambda-auto 0.1"
  [matched-all]="--topo matched --lambda-auto 0.1"
)
read -r -a order <<<"${ROWS:-graph paper authors-code matched-out matched-emb matched-all}"
read -r -a seeds <<<"${SEEDS:-0 1 2}"

one() {  # ROW SEED
  [ -n "${rows[$1]+set}" ] || { echo "run.sh: unknown row '$1'" >&2; exit 2; }
  local row="$1" seed="$2" run="$RUNS/$1-s$2" keep="$here/results/$1/seed-$2"
  if [ -f "$keep/eval.json" ] && [ -f "$keep/diagnose.json" ]; then return; fi
  mkdir -p "$RUNS" "$keep"
  local resume=()
  [ -f "$run/last.pt" ] && resume=(--resume)
  # shellcheck disable=SC2086
  nice -n 10 "$GLIDR" train "${common[@]}" ${rows[$row]} --seed "$seed" --out "$run" "${resume[@]}" \
    2>>"$RUNS/$row-s$seed.log" >/dev/null
  cp "$run/config.json" "$run/losses.csv" "$keep/"
  basename "$GLIDR" >"$keep/binary.txt"  # the pinned binary names its commit
  nice -n 10 "$GLIDR" eval --data "$DATA" --split test --models "$row=$run/best.pt" --per-scan --threads 1 \
    --json "$keep/eval.json" 2>>"$RUNS/$row-s$seed.log" >/dev/null
  # Written beside and renamed, so that tables.py never reads a half-written file.
  nice -n 10 "$GLIDR" diagnose --model "$run/best.pt" --threads 1 --json >"$keep/diagnose.json.part" 2>>"$RUNS/$row-s$seed.log"
  mv "$keep/diagnose.json.part" "$keep/diagnose.json"
  echo "done $row seed $seed" >&2
}

jobs_list=()
for seed in "${seeds[@]}"; do for row in "${order[@]}"; do jobs_list+=("$row $seed"); done; done
worker() {  # take every WORKERS-th job, starting at $1
  for ((i = $1; i < ${#jobs_list[@]}; i += workers)); do one ${jobs_list[$i]}; done
}
for ((w = 0; w < workers; ++w)); do worker "$w" & done
wait
