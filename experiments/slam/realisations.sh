#!/usr/bin/env bash
# Simulated SLAM at full length over several realisations (issue 16, part 3). One town's four
# 1000-frame SLAM sequences give one ATE a sequence, and over 1,000 sparse frames the ATE is
# chaotic (full-4223a12/NOTE.md: inputs equal to seven digits end 0.05-0.5 m apart), so each row
# is measured on the SLAM sequences of several towns (simulator seeds): every frame, sparse
# 16 x 128, ground removed (slam-eval's default), each model x each SLAM input beside
# dense-static, dynamic, segmented-out and moving-out. Results in OUT/seed-S/
# (slam-eval's sim.md and sim.json, models.txt, odometry.txt: the kernel scale); tables.py pools them. Resumable: a finished
# seed is skipped.
#
#   experiments/slam/realisations.sh
#   SEEDS="1 2 3" experiments/slam/realisations.sh
#   MODELS=none OUT=experiments/slam/moving-out experiments/slam/realisations.sh   (the reference rows
#       only, moving-out among them: slam-eval gained it after the realisations above were run)
#   KERNEL=1000 MODELS=none OUT=experiments/slam/kernel-1000 experiments/slam/realisations.sh   (the
#       reference rows with the odometry's robust kernel all but off: what it does with the movers)
#   PRESET=town-busy SEEDS="1 2 3" OUT=experiments/slam/busy experiments/slam/realisations.sh   (the
#       towns in dense traffic, the ego in a queue beside a platoon of lorries and buses)
#
# Environment: GLIDR (the binary), SEEDS (default 1 2 3 4 5), MODELS (NAME=CKPT,...; default the
# shipped default model; none: no model), OUT (default experiments/slam/realisations), TOWN1
# (seed 1's town when it is already simulated, default /work/data/town-main: `glidr simulate
# --preset town --seed 1`, kept), SCRATCH (where the other seeds' SLAM sequences are simulated,
# 10 GB each, deleted after their run), KERNEL (slam-eval --kernel-scale-factor, default 1), PRESET (the
# simulator's preset, default town; TOWN1 is used for town only), SLAM_POINTS (slam-eval --slam-points;
# default its own), SEQUENCES (default 10,11,12,13).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
SEEDS="${SEEDS:-1 2 3 4 5}"
MODELS="${MODELS:-glidr=$root/models/glidr-sparse-town/model.pt}"
TOWN1="${TOWN1:-/work/data/town-main}"
SCRATCH="${SCRATCH:-/work/data}"

OUT="${OUT:-$here/realisations}"
PRESET="${PRESET:-town}"
SEQUENCES="${SEQUENCES:-10,11,12,13}"
inputs=()
[ -z "${SLAM_POINTS:-}" ] || inputs=(--slam-points "$SLAM_POINTS")

specs=() model=()
[ "$MODELS" = none ] || { IFS=, read -r -a specs <<<"$MODELS"; model=(--model "$MODELS"); }
kernel="${KERNEL:-1}"
for seed in $SEEDS; do
  out="$OUT/seed-$seed"
  if [ -f "$out/sim.json" ]; then  # finished: with this odometry (odometry.txt; none: the default kernel)?
    done_kernel="$(sed -n 's/^kernel-scale-factor //p' "$out/odometry.txt" 2>/dev/null || true)"
    [ "${done_kernel:-1}" = "$kernel" ] ||
      { echo "realisations: $out ran with kernel scale ${done_kernel:-1}, not KERNEL=$kernel: another OUT" >&2; exit 2; }
    continue
  fi
  mkdir -p "$out/png"
  echo "kernel-scale-factor $kernel" >"$out/odometry.txt"
  echo "preset $PRESET seed $seed" >"$out/simulator.txt"
  data="$SCRATCH/$PRESET-slam-seed$seed" simulated=1
  if [ "$PRESET" = town ] && [ "$seed" = 1 ] && [ -f "$TOWN1/dataset.json" ]; then
    data="$TOWN1" simulated=0
  elif [ ! -f "$data/dataset.json" ]; then
    echo "realisations: simulating seed $seed's SLAM sequences into $data" >&2
    "$GLIDR" simulate --preset "$PRESET" --split slam --seed "$seed" --out "$data" >/dev/null
  fi
  : >"$out/models.txt"
  for spec in "${specs[@]+"${specs[@]}"}"; do
    echo "${spec%%=*} $(sha256sum "${spec#*=}" | cut -d' ' -f1)" >>"$out/models.txt"
  done
  "$GLIDR" slam-eval --data "$data" --sequences "$SEQUENCES" --max-frames 0 --kernel-scale-factor "$kernel" \
    "${model[@]+"${model[@]}"}" "${inputs[@]+"${inputs[@]}"}" \
    --png "$out/png" --json "$out/sim.json.part" >"$out/sim.md"
  mv "$out/sim.json.part" "$out/sim.json"
  [ "$simulated" = 0 ] || rm -rf "$data"
  echo "realisations: seed $seed done ($out)" >&2
done
