#!/usr/bin/env bash
# The ensemble's cost in time: `glidr augment --json` on the 60 real traffic scans
# (../shared/data/kitti-raw-2011-09-26-traffic), the shipped model and the town-people ensemble
# twice each, alternating, in one run; its inference and whole-frame times a scan (infer_ms and
# frame_ms, means over the frames). Writes results/people-ensemble/speed.md. Stop other work first:
# the figures are only comparable within one run.
#
#   experiments/varied_town/speed.sh
#
# Environment: GLIDR (the binary; default build/apps/glidr/glidr), RUNS (scratch; default /tmp/glidr-runs).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
scratch="${RUNS:-/tmp/glidr-runs}/varied_town_speed"
seq="$root/../shared/data/kitti-raw-2011-09-26-traffic/sequences/00"
out="$here/results/people-ensemble/speed.md"
{
  echo "| run | model | infer_ms | frame_ms |"
  echo "|---|---|---|---|"
  for run in 1 2; do
    for model in "$root/models/glidr-sparse-town/model.pt" "$here/results/people-ensemble/ensemble.json"; do
      rm -rf "$scratch"
      "$GLIDR" augment --model "$model" --in "$seq" --out "$scratch" --json 2>/dev/null |
        /usr/bin/python3 -c 'import json, sys; d = json.load(sys.stdin); print("| %s | %s | %.1f | %.1f |" % (sys.argv[1], sys.argv[2], d["infer_ms"], d["frame_ms"]))' \
          "$run" "${model#"$root"/}"
    done
  done
  echo
  echo "blas_core ${OPENBLAS_CORETYPE:-unset}, $(nproc) cores, binary $(basename "$GLIDR")"
} > "$out.part"
mv "$out.part" "$out"
