#!/usr/bin/env bash
# Builds riderless with AddressSanitizer + UndefinedBehaviorSanitizer (-DRIDERLESS_SANITIZE=ON)
# into ./build-asan and runs the unit tests (everything but the multi-process tests in tests/
# and the real-time runs, whose timing the sanitizers' slowdown would break). Any report fails.
# Usage: deploy/sanitize.sh [ctest options]
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# A clone anywhere shares one cache: paths under the clone are hashed relative to it and its
# directory is left out of the hash (ccache's base_dir and hash_dir; the user's own settings win).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$top}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake -S "$top" -B "$top/build-asan" -G Ninja "${launcher[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DRIDERLESS_SANITIZE=ON -DRIDERLESS_BUILD_BENCHMARKS=OFF \
  "-DRIDERLESS_COMPONENTS=services/check;services/input;idl;services/security;services/bus;services/stats;services/process;services/live;model;board;gains;plant;controller;monitor;bench;tools;fuzz" \
  >/dev/null
cmake --build "$top/build-asan" --parallel "$(nproc)"
cd "$top/build-asan"
# halt_on_error: the first report ends the test; detect_leaks: a leak is a finding too.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 --label-exclude realtime "$@"
