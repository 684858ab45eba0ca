#!/usr/bin/env bash
# Builds the libFuzzer targets with ASan + UBSan (clang) and runs each one: the file parsers
# (build-fuzz/, no Torch) and the checkpoint reader and its training config (build-fuzz-torch/).
#   scripts/fuzz.sh [SECONDS]   each target for SECONDS (default 60), new inputs kept in the build folder
#   scripts/fuzz.sh --ci        each target for a fixed 20,000 runs from the committed corpus, seed 1
# A finding stops the run with libFuzzer's report and the crashing input in the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-60}
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fno-omit-frame-pointer"
configure() {  # BUILD_DIR WITH_TORCH
  cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGLIDR_WITH_TORCH="$2" -DGLIDR_BUILD_TESTS=OFF \
    -DGLIDR_BUILD_BENCH=OFF -DGLIDR_BUILD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
}
run() {  # BUILD_DIR TARGET RSS_MB
  local seeds=fuzz/corpus/$2 work=$1/corpus/$2
  mkdir -p "$work"
  if [ "$mode" = "--ci" ]; then
    set -- "$@" -runs=20000 -seed=1
  else
    set -- "$@" -max_total_time="$mode"
  fi
  echo "== fuzz_$2 ${*:4}"
  (cd "$1" && LSAN_OPTIONS="suppressions=$PWD/../fuzz/lsan.supp" ./fuzz/fuzz_$2 -max_len=65536 -rss_limit_mb="$3" "${@:4}" "../$work" "../$seeds" 2>&1 | tail -3)
}
parsers="bin label npy poses calib times ply pcd bag cloud"
configure build-fuzz OFF
cmake --build build-fuzz -j "$(nproc)" --target $(for p in $parsers; do echo "fuzz_$p"; done)
for p in $parsers; do run build-fuzz "$p" 2048; done
readers="checkpoint config"
configure build-fuzz-torch ON
cmake --build build-fuzz-torch -j "$(nproc)" --target $(for r in $readers; do echo "fuzz_$r"; done)
for r in $readers; do run build-fuzz-torch "$r" 4096; done
