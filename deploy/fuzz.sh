#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, -DRIDERLESS_FUZZ=ON) into ./build-fuzz — only
# them and the libraries they need, no middleware code — and runs each for a while.
# Usage: deploy/fuzz.sh [SECONDS_PER_TARGET (default 8)] [TARGET...]
# CI runs the default (about a minute in all); docs/outside-data.md says how to
# run longer and what to do with a crash.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-8}
shift || true
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# A clone anywhere shares one cache: paths under the clone are hashed relative to it and its
# directory is left out of the hash (ccache's base_dir and hash_dir; the user's own settings win).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$top}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake -S "$top" -B "$top/build-fuzz" -G Ninja "${launcher[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DRIDERLESS_FUZZ=ON \
  -DRIDERLESS_BUILD_TESTS=OFF -DRIDERLESS_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$top/build-fuzz" --target riderless_fuzz --parallel "$(nproc)"
bash "$top/fuzz/run.sh" "$top/build-fuzz" "$seconds" "$@"
