#!/usr/bin/env bash
# The main job on built-in data: the real KITTI sample scan, described and projected; a simulated
# town-tiny data set; odometry on its test sequence.
set -euo pipefail
build=${1:-build}
glidr="$build/apps/glidr/glidr"
sample=../shared/data/kitti-00-sample/sequences/00
out=demo-output
mkdir -p "$out"

echo "== glidr info: a real KITTI scan (sequence 00, frame 0) with its SemanticKITTI labels"
"$glidr" info "$sample/velodyne/000000.bin" --labels "$sample/labels/000000.label"
echo
echo "== glidr project: 64 x 1024 range image (HDL-64E profile) and the paper's sparse 16 x 128 input"
"$glidr" project --in "$sample/velodyne/000000.bin" --labels "$sample/labels/000000.label" \
  --out "$out/000000.npy" --png "$out/000000.png"
"$glidr" project --in "$sample/velodyne/000000.bin" --col-stride 8 --beam-stride 4 \
  --out "$out/000000_sparse.npy" --png "$out/000000_sparse.png"
echo
echo "Pictures: $out/000000.png (dense) and $out/000000_sparse.png (sparse), coloured by range."
echo
echo "== glidr simulate: a small procedural town, paired dynamic/static sequences with labels and poses"
"$glidr" simulate --preset town-tiny --out "$out/town-tiny" --preview
echo
echo "== glidr odometry on the simulated test sequence (static twin, then the dynamic scans)"
"$glidr" odometry --in "$out/town-tiny/sequences/02" --source static --png "$out/odometry_static.png"
"$glidr" odometry --in "$out/town-tiny/sequences/02" --png "$out/odometry_dynamic.png"
echo
echo "Pictures: $out/town-tiny/preview/*.png (bird's-eye views by class), $out/odometry_*.png."
