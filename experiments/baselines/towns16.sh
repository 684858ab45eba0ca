#!/usr/bin/env bash
# Issue 39: sixteen training towns for the baselines that overfit eight. town-main (`glidr simulate
# --preset town --seed 1`: 8 training towns of 400 frames, validation sequence 08, test 09) and the
# training split of the same preset at seed 2 (8 more towns, none of seed 1's) joined into one pair
# set by links: OUT/train/{dynamic,static}/0-15.npy are seed 1's, 16-31 seed 2's; OUT/val and
# OUT/test are seed 1's, so validation and test are those of every other town-main row.
#
#   GLIDR=/tmp/glidr-COMMIT experiments/baselines/towns16.sh     (about 4 minutes, 29 GB)
#
# Environment: GLIDR (the binary), MAIN (default /work/data/town-main, simulated when missing),
# MORE (default /work/data/town-main-s2), OUT (default /work/data/town-main-16).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
GLIDR="${GLIDR:-$root/build/apps/glidr/glidr}"
MAIN="${MAIN:-/work/data/town-main}"
MORE="${MORE:-/work/data/town-main-s2}"
OUT="${OUT:-/work/data/town-main-16}"
[ -f "$MAIN/dataset.json" ] || "$GLIDR" simulate --preset town --seed 1 --out "$MAIN" >/dev/null
[ -f "$MORE/dataset.json" ] || "$GLIDR" simulate --preset town --seed 2 --split train --out "$MORE" >/dev/null
rm -rf "$OUT.part"
for kind in dynamic static; do
  mkdir -p "$OUT.part/train/$kind"
  offset=0
  for set in "$MAIN" "$MORE"; do
    files=("$set/pairs/train/$kind"/*.npy)
    for ((i = 0; i < ${#files[@]}; ++i)); do
      [ -f "$set/pairs/train/$kind/$i.npy" ] || { echo "towns16.sh: $set/pairs/train/$kind/$i.npy is missing" >&2; exit 2; }
      ln -s "$set/pairs/train/$kind/$i.npy" "$OUT.part/train/$kind/$((offset + i)).npy"
    done
    offset=$((offset + ${#files[@]}))
  done
done
ln -s "$MAIN/pairs/val" "$OUT.part/val"
ln -s "$MAIN/pairs/test" "$OUT.part/test"
rm -rf "$OUT"
mv "$OUT.part" "$OUT"
