#!/usr/bin/env bash
# Real traffic without poses: `glidr slam-eval --kitti` on the 60 KITTI raw scans in dense traffic
# (../shared/data/kitti-raw-2011-09-26-traffic, no poses.txt), whose reference is then the dense
# scans' own odometry (eval/kitti_slam_eval.hpp), every frame judged (--judge-from 0: there are no
# official poses to disagree with), deskewing off, with the shipped default model's three SLAM
# inputs. Writes results/slam.md and results/slam.json (slam-eval's own tables) and
# results/slam-00.png (the trajectories over the reference).
#
#   experiments/traffic_reference/run.sh
#
# Environment: GLIDR (the binary; default build/apps/glidr/glidr).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
glidr="${GLIDR:-$root/build/apps/glidr/glidr}"
out="$here/results"
mkdir -p "$out"
"$glidr" slam-eval --kitti "$root/../shared/data/kitti-raw-2011-09-26-traffic/sequences/00" \
  --model "glidr=$root/models/glidr-sparse-town/model.pt" --judge-from 0 --deskew off \
  --png "$out/png.part" --json "$out/slam.json.part" > "$out/slam.md.part"
mv "$out/png.part/slam-00.png" "$out/slam-00.png" && rmdir "$out/png.part"
mv "$out/slam.json.part" "$out/slam.json"
mv "$out/slam.md.part" "$out/slam.md"
