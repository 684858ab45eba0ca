#!/usr/bin/env bash
# Builds the parsers' libFuzzer targets with ASan + UBSan (clang) and runs each one.
#   scripts/fuzz.sh [SECONDS]   each target for SECONDS (default 60), new inputs kept in build-fuzz/
#   scripts/fuzz.sh --ci        each target for a fixed 20,000 runs from the committed corpus, seed 1
# A finding stops the run with libFuzzer's report and the crashing input in build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-60}
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGLIDR_WITH_TORCH=OFF -DGLIDR_BUILD_TESTS=OFF \
  -DGLIDR_BUILD_BENCH=OFF -DGLIDR_BUILD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
parsers="bin label npy poses calib times ply"
cmake --build build-fuzz -j "$(nproc)" --target $(for p in $parsers; do echo "fuzz_$p"; done)
for p in $parsers; do
  seeds=fuzz/corpus/$p
  work=build-fuzz/corpus/$p
  mkdir -p "$work"
  if [ "$mode" = "--ci" ]; then
    flags=(-runs=20000 -seed=1)
  else
    flags=(-max_total_time="$mode")
  fi
  echo "== fuzz_$p ${flags[*]}"
  (cd build-fuzz && ./fuzz/fuzz_$p -max_len=65536 -rss_limit_mb=2048 "${flags[@]}" "../$work" "../$seeds" 2>&1 | tail -3)
done
