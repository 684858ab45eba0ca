#!/usr/bin/env bash
# Why every sparse SLAM input stands still on the real traffic drive: landscape.py's registration
# cost along the road around the dense scans' own odometry, and the odometry on the same points,
# for 16 x 128 and 16 x 1024 scans, all points, the shipped default model's static points, and
# either without the road, and with chords drawn in between a 16 x 128 scan's columns. Writes
# results/landscape.{md,json,png}, and results/strides.md: `glidr odometry` on the raw scans by
# beam and column stride, the distance each travels.
#
#   experiments/traffic_reference/landscape.sh
#
# Environment: GLIDR (the binary; default build/apps/glidr/glidr; the Python module is build/python),
# RUNS (scratch; default /tmp/glidr-runs).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
glidr="${GLIDR:-$root/build/apps/glidr/glidr}"
runs="${RUNS:-/tmp/glidr-runs}/traffic_landscape"
seq="$root/../shared/data/kitti-raw-2011-09-26-traffic/sequences/00"
rm -rf "$runs" && mkdir -p "$runs"
"$glidr" augment --in "$seq" --out "$runs/augmented" > /dev/null 2> "$runs/augment.log"
"$glidr" odometry --in "$seq" --sensor hdl64-rings --out "$runs/reference.txt" > /dev/null
{
  echo "| glidr odometry ... | distance (m) |"
  echo "|---|---|"
  for flags in "--sensor hdl64-rings" "--sensor hdl64-rings --col-stride 8" "--sensor hdl64-rings --beam-stride 2 --col-stride 4" \
               "--sensor hdl64 --beam-stride 2 --col-stride 4" "--sensor hdl64-rings --beam-stride 4" \
               "--sensor hdl64-rings --beam-stride 4 --voxel-size 0.5" "--sensor hdl64-rings --beam-stride 4 --col-stride 8"; do
    # shellcheck disable=SC2086  # separate flags
    "$glidr" odometry --in "$seq" $flags --out "$runs/strides.txt" > /dev/null 2>&1
    echo "| $flags | $(/usr/bin/python3 -c 'import numpy as n, sys; p = n.loadtxt(sys.argv[1]).reshape(-1, 3, 4)[:, :, 3]; print(f"{n.linalg.norm(n.diff(p, axis=0), axis=1).sum():.2f}")' "$runs/strides.txt") |"
  done
} > "$here/results/strides.md.part"
mv "$here/results/strides.md.part" "$here/results/strides.md"
/usr/bin/python3 "$here/landscape.py" "$seq" "$runs/augmented/labels" "$runs/reference.txt" "$here/results"
