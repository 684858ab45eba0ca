#!/usr/bin/env bash
# The ship run of the topology issue (issue 14, part 5): the ablation's best row by validation,
# trained at the shipped models' budget (1,600 frames x 8 epochs, 2 threads; TRAIN and EPOCHS change it) on the current
# simulator's town, then evaluated on its test split (per scan, for the paired bootstrap) and its
# validation frames beside the Graph model (models/graph-sparse-town, the default before it), and
# diagnosed. Safe to rerun: a killed run is
# resumed with --resume, finished steps are skipped.
#
#   experiments/topology/ship.sh [ROW]        (default authors-code)
#   TRAIN=3200 EPOCHS=8 experiments/topology/ship.sh authors-code
#   BEAMS=64 TRAIN=3200 EPOCHS=8 experiments/topology/ship.sh authors-code   (the dense model, issue 20)
#   BEAMS=64 TRAIN=3200 EPOCHS=8 experiments/topology/ship.sh authors-code carry   (see below)
#
# Environment: GLIDR (the binary), DATA (a town from this commit's simulator:
# `glidr simulate --preset town --out DATA --seed 1 --preview`), RUNS (the scratch run folder),
# SEED (train's --seed, default 0; another seed's run is NAME-seedSEED).
# Results land in experiments/topology/results/ship/ROW/ (ROW-TRAINxEPOCHS/ for another budget,
# ROW-dense-TRAINxEPOCHS/ with BEAMS=64: the dense 64 x 128 setting, evaluated without the sparse
# Graph reference; -PRESET appended for DATA of another preset than town, whose fresh town is
# still a `town` one, the shipped model's; -seedSEED last for SEED other than 0): config.json, losses.csv, test.json,
# val.json, diagnose.json (and graph-diagnose.json: the Graph model's), fresh.json (the test split of
# a town of seed FRESH_SEED, default 7, simulated for this check), kitti-MODEL.json and
# kitti-MODEL-classes.json (the mask on the labelled real frames), binary.txt. tables.py reads
# them; the checkpoint is RUNS/ship-NAME/best.pt.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
DATA="${DATA:-/work/data/town-main}"
RUNS="${RUNS:-/work/runs}"
FRESH_SEED="${FRESH_SEED:-7}"
TRAIN="${TRAIN:-1600}"
EPOCHS="${EPOCHS:-8}"
BEAMS="${BEAMS:-16}"
SEED="${SEED:-0}"
[[ "$SEED" =~ ^(0|[1-9][0-9]*)$ ]] || { echo "ship.sh: SEED must be a whole number, not '$SEED'" >&2; exit 2; }
row="${1:-authors-code}"
declare -A rows=([graph]="--topo none" [authors-code]="--topo authors-code" [matched-out]="--topo matched --lambda-128 0 --lambda-512 0 --lambda-auto 0.1")
[ -n "${rows[$row]+set}" ] || { echo "ship.sh: unknown row '$row'" >&2; exit 2; }
name="$row" model="$row"
[ "$row" = graph ] && model=graph-town  # the Graph row retrained here, beside the Graph reference
[ "$TRAIN.$EPOCHS" = 1600.8 ] || name="$row-${TRAIN}x$EPOCHS"
case "$BEAMS" in
  16) ;;
  64) name="$row-dense-${TRAIN}x$EPOCHS" ;;
  *) echo "ship.sh: BEAMS must be 16 or 64, not '$BEAMS'" >&2; exit 2 ;;
esac
# A town of another preset (town-leafy): its name after the row's, as ROW-TRAINxEPOCHS-town-leafy/.
preset="$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["preset"])' "$DATA/dataset.json")"
[ "$preset" = town ] || name="$name-$preset"
[ "$SEED" = 0 ] || name="$name-seed$SEED"
run="$RUNS/ship-$name" keep="$here/results/ship/$name" log="$RUNS/ship-$name.log"
mkdir -p "$RUNS" "$keep"

# A run longer than a session: its checkpoints, committed beside its results when a session ended
# (`carry` below), start the next session's run folder.
if [ ! -f "$run/last.pt" ] && [ -f "$keep/last.pt" ]; then
  mkdir -p "$run"
  cp "$keep/last.pt" "$keep/best.pt" "$keep/config.json" "$keep/losses.csv" "$run/"
fi
if [ "${2:-}" = carry ]; then  # ship.sh ROW carry: keep an unfinished run's checkpoints for the next session
  cp "$run/last.pt" "$run/best.pt" "$run/config.json" "$run/losses.csv" "$keep/"
  echo "ship: $name carried at epoch $(($(wc -l <"$keep/losses.csv") - 1)) of $EPOCHS ($keep)" >&2
  exit 0
fi
if [ ! -f "$keep/losses.csv" ] || [ "$(($(wc -l <"$keep/losses.csv") - 1))" -lt "$EPOCHS" ]; then
  resume=()
  [ -f "$run/last.pt" ] && resume=(--resume)
  # shellcheck disable=SC2086
  "$GLIDR" train --data "$DATA" --epochs "$EPOCHS" --max-train "$TRAIN" --max-val 150 --batch 8 --beams "$BEAMS" --residual --threads 2 \
    ${rows[$row]} --seed "$SEED" --out "$run" "${resume[@]}" 2>>"$log" >/dev/null
  cp "$run/config.json" "$run/losses.csv" "$keep/"
  rm -f "$keep/last.pt" "$keep/best.pt"  # carried checkpoints: done with (git history keeps them)
  basename "$GLIDR" >"$keep/binary.txt"
fi
# Beside the Graph model (the shipped default until this run), on the same frames; the dense model
# alone (every model we have beside it is sparse).
graph="$root/models/graph-sparse-town/model.pt"
references=("graph=$graph")
[ "$BEAMS" = 64 ] && references=()
models="$model=$run/best.pt${references:+,${references[*]}}"
evaluate() {  # NAME FLAGS...: written beside and renamed, so that tables.py never reads half a file
  local name="$1"
  shift
  [ -f "$keep/$name.json" ] && return
  "$GLIDR" eval --data "$DATA" --models "$models" --threads 2 --json "$keep/$name.json.part" "$@" 2>>"$log" >/dev/null
  mv "$keep/$name.json.part" "$keep/$name.json"
}
evaluate test --split test --per-scan
evaluate val --split val --max-frames 150 --no-emd
diagnose() {  # NAME CHECKPOINT: BatchNorm norms, effective ranks and val L1 on DATA's 150 validation frames
  [ -f "$keep/$1.json" ] && return
  "$GLIDR" diagnose --model "$2" --data "$DATA" --threads 2 --json >"$keep/$1.json.part" 2>>"$log"
  mv "$keep/$1.json.part" "$keep/$1.json"
}
diagnose diagnose "$run/best.pt"
[ ${#references[@]} -eq 0 ] || diagnose graph-diagnose "$graph"
# A town of a seed never used for training or selection (the issue's own check), test split only.
fresh="$RUNS/town-seed$FRESH_SEED"
[ -f "$fresh/dataset.json" ] || "$GLIDR" simulate --preset town --split test --seed "$FRESH_SEED" --out "$fresh" 2>>"$log" >/dev/null
fresh_flags=()
[ "$BEAMS" = 64 ] && fresh_flags=(--no-emd)  # dense EMD: about 10 s a scan a model on one thread
DATA="$fresh" evaluate fresh --split test --per-scan "${fresh_flags[@]}"
# The mask of each model on the three labelled real KITTI frames: augment --json's mask figures and
# the false alarms by SemanticKITTI class (experiments/mask_support/false_alarms.py).
kitti="$root/../shared/data/kitti-00-sample/sequences/00"
for spec in "$model=$run/best.pt" "${references[@]}"; do
  kitti_model="${spec%%=*}"
  [ -f "$keep/kitti-$kitti_model.json" ] && continue
  rm -rf "$RUNS/ship-kitti-$name"
  "$GLIDR" augment --model "${spec#*=}" --in "$kitti" --sensor hdl64 --threads 2 --out "$RUNS/ship-kitti-$name" --json 2>>"$log" |
    python3 -c 'import json, sys; j = json.load(sys.stdin); print(json.dumps({"mask": j["mask"]}))' >"$keep/kitti-$kitti_model.json.part"
  python3 "$root/experiments/mask_support/false_alarms.py" "$kitti" "$RUNS/ship-kitti-$name" >"$keep/kitti-$kitti_model-classes.json"
  mv "$keep/kitti-$kitti_model.json.part" "$keep/kitti-$kitti_model.json"
done
echo "ship: $name done ($run/best.pt)" >&2
