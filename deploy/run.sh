#!/usr/bin/env bash
# The main job: install, build, then the paper's controlled experiment with all three
# services on this machine on the default middleware (DDS on loopback only).
# Extra arguments go to `riderless run` (e.g. --scenario paper-slap --mode lockstep).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
# Build output to stderr: stdout is the run's summary.
bash "$top/deploy/build.sh" >&2
exec "$top/build/bin/riderless" run --scenario paper-controlled "$@"
