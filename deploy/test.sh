#!/usr/bin/env bash
# Install, build, and run every test (unit and multi-process integration tests; DDS stays
# on loopback and in network namespaces the tests create).
#
# Two passes: everything but the real-time runs, in parallel; then the real-time runs
# (label "realtime": a 10 ms loop through real processes, asserting e.g. no missed period),
# one at a time, each once, with the stall witness (tests/stall_watch) beside it. A shared
# virtual machine can stop a CPU for longer than a period now and then (measured: 10–46 ms),
# which no code under test can answer. So a real-time test that fails while the witness saw a
# CPU stand still for half a period or more is run once more, and the log says which test,
# what the witness saw and what the rerun gave; a failure the witness does not explain fails
# the run, as does a failed rerun.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
bash "$top/deploy/build.sh"
cd "$top/build"
status=0
ctest --output-on-failure --parallel 2 --timeout 300 --label-exclude realtime "$@" || status=1

# One real-time test (by its number: names may hold regex characters) under the witness;
# prints the witness's line on fd 3, returns ctest's.
run_watched() {
  local number=$1 watch_out rc=0
  watch_out=$(mktemp)
  ./tests/stall_watch >"$watch_out" &
  local watch=$!
  ctest --output-on-failure --timeout 300 -I "$number,$number" || rc=$?
  kill -INT "$watch"
  wait "$watch" || true
  cat "$watch_out" >&3
  rm -f "$watch_out"
  return $rc
}

mapfile -t realtime < <(ctest -N --label-regex realtime "$@" | sed -n 's/^ *Test *#\([0-9]*\): \(.*\)$/\1 \2/p')
echo "real-time pass: ${#realtime[@]} tests, each once (reruns only where the stall witness explains a failure)"
reruns=()
ran=0
for entry in "${realtime[@]}"; do
  number=${entry%% *}
  name=${entry#* }
  ran=$((ran + 1))
  exec 3>"$top/build/stall-$$.json"
  if run_watched "$number"; then exec 3>&-; continue; fi
  exec 3>&-
  seen=$(cat "$top/build/stall-$$.json")
  half=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1] or "{}").get("half_period_stalls", 0))' "$seen")
  if [ "$half" -gt 0 ]; then
    echo "test.sh: $name failed while the stall witness saw a CPU stand still for half a period or more ($seen): running it once more"
    exec 3>"$top/build/stall-$$.json"
    if run_watched "$number"; then
      reruns+=("$name: failed in a machine stall ($seen), passed on its rerun ($(cat "$top/build/stall-$$.json"))")
    else
      reruns+=("$name: failed in a machine stall ($seen), FAILED its rerun ($(cat "$top/build/stall-$$.json"))")
      status=1
    fi
    exec 3>&-
  else
    echo "test.sh: $name FAILED and the stall witness saw no stall of half a period ($seen): a finding, not the machine"
    status=1
  fi
done
rm -f "$top/build/stall-$$.json"
echo "real-time pass: $ran of ${#realtime[@]} tests run"
if [ ${#reruns[@]} -gt 0 ]; then
  echo "test.sh: real-time tests rerun because the stall witness explained their failure:"
  printf '  %s\n' "${reruns[@]}"
fi
exit $status
