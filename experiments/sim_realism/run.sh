#!/usr/bin/env bash
# Simulated scans that register like real ones (issue 16, part 0): the figures of docs/RESULTS.md.
#   results/ground.jsonl     ground_stats.py on the real KITTI frames and on simulated static scans
#   results/town-tiny.jsonl  glidr odometry on the dense static twin, ground included, of every
#                            town-tiny sequence of seeds 0-3 (24, 8 and 16 frames)
#   results/slam.jsonl       the same on the four 1000-frame SLAM sequences of `town` (seed 1)
#
#   experiments/sim_realism/run.sh
#
# Environment: GLIDR (the binary), SCRATCH (simulated data, default /work/data/sim-realism; the
# four SLAM sequences take 10 GB).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
SCRATCH="${SCRATCH:-/work/data/sim-realism}"
out="$here/results"
mkdir -p "$out"

odometry() {  # SEQUENCE_FOLDER LABEL: one JSON line of the dense static odometry, ground included
  "$GLIDR" odometry --in "$1" --source static --sensor sim-hdl64 --json 2>/dev/null |
    python3 -c "import json, sys; d = json.load(sys.stdin); print(json.dumps({'run': '$2', **{k: d[k] for k in ('frames', 'ate_m', 'rpe_trans_m', 'rpe_rot_deg', 'kitti_t_err_pct', 'kitti_r_err_deg_per_100m')}}))"
}

python3 "$here/ground_stats.py" "$root/../shared/data/kitti-00-sample/sequences/00" >"$out/ground.jsonl"
: >"$out/town-tiny.jsonl"
for seed in 0 1 2 3; do
  rm -rf "$SCRATCH/town-tiny"
  "$GLIDR" simulate --preset town-tiny --seed "$seed" --out "$SCRATCH/town-tiny" >/dev/null 2>&1
  for s in 00 01 02; do odometry "$SCRATCH/town-tiny/sequences/$s" "town-tiny seed $seed sequence $s" >>"$out/town-tiny.jsonl"; done
  if [ "$seed" = 0 ]; then python3 "$here/ground_stats.py" "$SCRATCH/town-tiny/sequences/00" --source static --frames 6 >>"$out/ground.jsonl"; fi
done
rm -rf "$SCRATCH/town-slam"
"$GLIDR" simulate --preset town --split slam --seed 1 --out "$SCRATCH/town-slam" >"$out/slam-simulate.json" 2>/dev/null
: >"$out/slam.jsonl"
for s in 10 11 12 13; do odometry "$SCRATCH/town-slam/sequences/$s" "town seed 1 sequence $s" >>"$out/slam.jsonl"; done
python3 "$here/ground_stats.py" "$SCRATCH/town-slam/sequences/10" --source static --frames 6 >>"$out/ground.jsonl"
rm -rf "$SCRATCH"
echo "wrote $out" >&2
