#!/usr/bin/env bash
# Why every sparse SLAM input stands still on the real traffic drive: landscape.py's registration
# cost along the road around the dense scans' own odometry, and the odometry on the same points,
# for 16 x 128 and 16 x 1024 scans, all points, the shipped default model's static points, and
# either without the road. Writes results/landscape.{md,json,png}.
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
/usr/bin/python3 "$here/landscape.py" "$seq" "$runs/augmented/labels" "$runs/reference.txt" "$here/results"
