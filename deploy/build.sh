#!/usr/bin/env bash
# Installs what is missing (deploy/install-deps.sh) and builds riderless into ./build.
# Usage: deploy/build.sh [extra cmake -D options]
# RIDERLESS_BUILD_FOR=run (deploy/run.sh): only the packages and the targets that running the
# services needs (riderless and the four programs it starts), not the tests, fuzzers and
# benchmarks; unset: everything.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
if [ "$(id -u)" -eq 0 ]; then
  if [ "${RIDERLESS_BUILD_FOR:-}" = run ]; then
    bash deploy/install-deps.sh --run
  else
    bash deploy/install-deps.sh
  fi
else
  echo "build.sh: not root, skipping package installation (run deploy/install-deps.sh as root)" >&2
fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
# ccache, where the machine has it, makes a rebuild in a fresh clone take minutes less.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# A clone anywhere shares one cache: paths under the clone are hashed relative to it and its
# directory is left out of the hash (ccache's base_dir and hash_dir; the user's own settings win).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$top}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake -S . -B build "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@"
targets=()
if [ "${RIDERLESS_BUILD_FOR:-}" = run ]; then
  targets=(--target riderless riderless-plant riderless-controller riderless-monitor
    riderless-board-emulator)
fi
cmake --build build --parallel "$(nproc)" "${targets[@]}"
