#!/usr/bin/env bash
# The main job on built-in data: the real KITTI sample scan, described and projected; a simulated
# town-tiny data set; the shipped models on its test split (metrics and mask quality against the
# identity baseline); augmentation of its test sequence and of the real KITTI frames (mask against
# their SemanticKITTI labels); odometry on static, dynamic, segmented-out and augmented versions
# of the test sequence.
set -euo pipefail
build=${1:-build}
glidr="$build/apps/glidr/glidr"
sample=../shared/data/kitti-00-sample/sequences/00
out=demo-output
model=models/glidr-sparse-town/model.pt        # GLiDR, the topology ablation's pick: the default
graph_model=models/graph-sparse-town/model.pt  # the same network without topology terms
rm -rf "$out"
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
echo "== glidr eval: the shipped models on the simulated test split, 16 x 128 sparse"
"$glidr" eval --data "$out/town-tiny" --split test --models "glidr=$model,graph=$graph_model" --with-target --json "$out/eval.json"
echo
echo "== glidr augment ($model): the simulated test sequence (simulator sensor profile), then the real KITTI frames"
"$glidr" augment --model "$model" --in "$out/town-tiny/sequences/02" --sensor sim-hdl64 --out "$out/augment-town" --png
"$glidr" augment --model "$model" --in "$sample" --out "$out/augment-kitti" --png --npy
"$glidr" view --in "$out/augment-town" --out "$out/augment-town/view.html"
"$glidr" view --in "$out/augment-kitti" --out "$out/augment-kitti/view.html"
echo
echo "== glidr slam-eval: odometry on the test sequence, dense static / dynamic / segmented-out / both models"
"$glidr" slam-eval --data "$out/town-tiny" --sequences 02 --model "glidr=$model,graph=$graph_model" --png "$out/slam"
echo
echo "Pictures: $out/town-tiny/preview/*.png (bird's-eye views by class); $out/augment-*/png/*.png"
echo "(input, augmented static scan, mask: dynamic blue, static red); $out/slam/slam-02.png (trajectories);"
echo "$out/augment-*/view.html: the same in 3D, in a browser (orbit, zoom, frames, mask or height colours)."
