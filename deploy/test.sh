#!/usr/bin/env bash
# Install, build, and run every test (unit and multi-process integration tests; DDS stays
# on loopback and in network namespaces the tests create).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/deploy/build.sh"
cd "$top/build"
ctest --output-on-failure --parallel 2 --timeout 300 "$@"
