#!/usr/bin/env bash
# A ThreadSanitizer build of oneTBB from Debian's own source package, for the CI's TSan stage:
# Debian's libtbb is not instrumented, so TSan cannot see TBB hand a task from one thread to
# another and reports every task's data as racy. Prints the CMake TBB_DIR to use.
#   scripts/tsan_tbb.sh [PREFIX]   (default build-tsan-tbb/; idempotent)
set -euo pipefail
cd "$(dirname "$0")/.."
root=${1:-build-tsan-tbb}
case $root in /*) ;; *) root=$(pwd)/$root ;; esac
prefix=$root/prefix
if [ ! -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ]; then
  mkdir -p "$root/apt/lists/partial" "$root/src"
  # A deb-src list of its own, so the machine's apt configuration is left as it is.
  cat > "$root/apt/src.sources" <<SOURCES
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
  apt=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$root/apt" -o "Dir::State::Lists=$root/apt/lists")
  apt-get "${apt[@]}" update >/dev/null
  (cd "$root/src" && apt-get "${apt[@]}" --download-only source onetbb >/dev/null 2>&1)
  tar -C "$root/src" -xf "$root"/src/onetbb_*.orig.tar.*
  source_dir=$(find "$root/src" -maxdepth 1 -type d -iname 'onetbb-*' | head -n1)
  cmake -S "$source_dir" -B "$root/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF \
    -DTBB_SANITIZE=thread -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
  cmake --build "$root/build" -j "$(nproc)" >/dev/null
  cmake --install "$root/build" >/dev/null
fi
echo "$prefix/lib/cmake/TBB"
