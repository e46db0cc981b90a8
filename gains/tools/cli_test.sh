#!/bin/sh
# Exit codes and "no file written" of riderless-synth and riderless-gains.
# usage: cli_test.sh BIN_DIR SCHEDULES_DIR
set -u
bin=$1
schedules=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect CODE DESCRIPTION -- COMMAND...
  code=$1; what=$2; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"
  got=$?
  if [ "$got" -ne "$code" ]; then
    echo "FAIL: $what: exit $got, expected $code"; cat "$tmp/err"; fail=1
  else
    echo "ok: $what (exit $got)"
  fi
}
expect 2 "bad option value" -- "$bin/riderless-synth" --grid abc --out "$tmp/a.json"
[ "$(wc -l <"$tmp/err")" -eq 1 ] || { echo "FAIL: bad option message is not one line"; fail=1; }
expect 2 "unknown solver" -- "$bin/riderless-synth" --solver mosek --out "$tmp/a.json"
expect 2 "zeta out of range" -- "$bin/riderless-synth" --zeta 1.5 --out "$tmp/a.json"
expect 2 "missing --out" -- "$bin/riderless-synth"
expect 1 "infeasible (tiny omega_n)" -- "$bin/riderless-synth" --v-min 1.5 --v-max 2.5 --grid 4 \
  --omega-n 0.5 --max-refinements 0 --out "$tmp/inf.json"
grep -q "disk (9)" "$tmp/err" || { echo "FAIL: infeasible message does not name disk (9)"; fail=1; }
[ ! -e "$tmp/inf.json" ] || { echo "FAIL: a file was written for an infeasible design"; fail=1; }
expect 0 "small design" -- "$bin/riderless-synth" --v-min 1.5 --v-max 2.5 --grid 10 --quiet \
  --out "$tmp/ok.json"
# The README's measurement command: the shipped design with the time of each step in JSON.
expect 0 "the paper's design with --json" -- "$bin/riderless-synth" --v-min 0.2 --json --quiet \
  --out "$tmp/paper.json"
for key in '"steps_ms"' '"solver_setup"' '"solve"' '"check"' '"total"' '"wall"' '"cpu"' \
  '"iterations"' '"schedule_id"'; do
  grep -q "$key" "$tmp/out" || { echo "FAIL: --json has no $key"; fail=1; }
done
[ "$(wc -l <"$tmp/out")" -eq 1 ] || { echo "FAIL: --json is not one line"; fail=1; }
expect 0 "check the small design" -- "$bin/riderless-gains" check "$tmp/ok.json"
expect 0 "show" -- "$bin/riderless-gains" show "$tmp/ok.json"
expect 0 "check the shipped schedule" -- "$bin/riderless-gains" check "$schedules/paper-prototype.json"
# Issue 26: the check tells the delay margin, in its text and as check --json's delay_margin
# (one entry per grid speed), with the keys it had before unchanged.
grep -q "delay margin" "$tmp/out" || { echo "FAIL: check's text has no delay margin"; fail=1; }
expect 0 "check --json the shipped schedule" -- "$bin/riderless-gains" check --json \
  "$schedules/paper-prototype.json"
for key in '"file"' '"schedule_id"' '"passed"' '"region"' '"certified"' '"failing"' \
  '"worst_damping"' '"rate"' '"torque"' '"weak_control"' '"failing_samples"' \
  '"checked_on_model"' '"delay_margin":[{"v":0.2,"delay_ms":' '"lost_periods"' \
  '"delay_margin_limits"'; do
  grep -qF "$key" "$tmp/out" || { echo "FAIL: check --json has no $key"; fail=1; }
done
[ "$(grep -o '"delay_ms"' "$tmp/out" | wc -l)" -eq 101 ] ||
  { echo "FAIL: check --json delay_margin has not one entry per grid speed (101)"; fail=1; }
expect 0 "show --plot the shipped schedule" -- "$bin/riderless-gains" show \
  "$schedules/paper-prototype.json" --plot "$tmp/schedule.svg"
grep -q "delay margin and lost commands over v" "$tmp/schedule.svg" ||
  { echo "FAIL: show --plot does not draw the delay margin"; fail=1; }
expect 0 "check the shipped paper-sized schedule" -- "$bin/riderless-gains" check "$schedules/paper-gain-size.json"
# Every shipped schedule passes, proof included (the robust one of issue 29 was first made
# without issue 30's segment conditions: 99 of its 100 segments unproved, a file the controller
# refuses).
expect 0 "check the shipped speed-error-robust schedule" -- "$bin/riderless-gains" check "$schedules/paper-prototype-robust.json"
expect 0 "check the shipped model-box-robust schedule" -- "$bin/riderless-gains" check "$schedules/paper-prototype-box.json"
# Issue 29's parameter boxes: a robust design with the default solver (SDPA does not converge
# on it; the same LMIs go to CSDP), its box in the file, and what it cost in gain.
expect 0 "a model-box design" -- "$bin/riderless-synth" --v-min 1.5 --v-max 2.5 --grid 10 \
  --model-box gravity=0.27,stiffness=0.15 --quiet --out "$tmp/box.json"
grep -q "cost of robustness: |K(v)| " "$tmp/out" || { echo "FAIL: no cost of robustness"; fail=1; }
python3 -c 'import json, sys; b = json.load(open(sys.argv[1]))["design"]["model_box"]
assert b == {"gravity": 0.27, "damping": 0.0, "stiffness": 0.15, "input": 0.0}, b' "$tmp/box.json" ||
  { echo "FAIL: the model box is not in the file"; fail=1; }
expect 2 "a model box with an unknown term" -- "$bin/riderless-synth" --model-box mass=0.1 --out "$tmp/x.json"
grep -q "no term called 'mass'" "$tmp/err" || { echo "FAIL: the unknown term is not named"; fail=1; }
# Issue 30: the proof between the grid points, in --json; a design with its LMIs at the grid
# points only is written (exit 3: certified on part of the range) and refused by the check,
# the unproved segments named.
expect 0 "check --json with the proof" -- "$bin/riderless-gains" check "$schedules/paper-prototype.json" --json
grep -q '"proof":{"proved":true' "$tmp/out" || { echo "FAIL: check --json has no proved proof"; fail=1; }
expect 3 "a grid-points-only design" -- "$bin/riderless-synth" --v-min 1.5 --v-max 2.5 --grid 10 \
  --grid-points-only --max-refinements 0 --quiet --out "$tmp/grid.json"
expect 1 "check the grid-points-only design" -- "$bin/riderless-gains" check "$tmp/grid.json"
grep -q "NOT PROVED            segment" "$tmp/out" || { echo "FAIL: no unproved segment named"; cat "$tmp/out"; fail=1; }
expect 1 "the proof alone of the grid-points-only design" -- "$bin/riderless-gains" check --proof-only "$tmp/grid.json"
expect 0 "the proof alone of the shipped schedule" -- "$bin/riderless-gains" check --proof-only "$schedules/paper-prototype.json"
grep -q "PROVED on every segment" "$tmp/out" || { echo "FAIL: --proof-only does not say PROVED"; fail=1; }
head -c 300 "$tmp/ok.json" >"$tmp/truncated.json"
expect 2 "check a truncated file" -- "$bin/riderless-gains" check "$tmp/truncated.json"
grep -q "truncated" "$tmp/err" || { echo "FAIL: truncation not reported"; fail=1; }
expect 1 "check on another bicycle" -- "$bin/riderless-gains" check "$tmp/ok.json" --model benchmark
expect 2 "no subcommand" -- "$bin/riderless-gains"
# Issue 10: a pathologically nested document crashed show and push --force (SIGSEGV).
awk 'BEGIN { for (i = 0; i < 200000; i++) printf "["; for (i = 0; i < 200000; i++) printf "]" }' \
  >"$tmp/deep.json"
expect 2 "show a deeply nested document" -- "$bin/riderless-gains" show "$tmp/deep.json"
grep -q "(nesting depth)" "$tmp/err" || { echo "FAIL: the depth limit is not named"; fail=1; }
expect 2 "push a deeply nested document" -- "$bin/riderless-gains" push "$tmp/deep.json"
# --force sends it anyway; no controller listens on domain 70 (tests/test_domains.h), so the
# push times out (exit 3) instead of crashing.
expect 3 "push --force a deeply nested document" -- "$bin/riderless-gains" push --force \
  --domain 70 --timeout 1 "$tmp/deep.json"
head -c 2000000 /dev/zero | tr '\0' ' ' >"$tmp/big.json"
expect 2 "check an oversized file" -- "$bin/riderless-gains" check "$tmp/big.json"
grep -q "(file size)" "$tmp/err" || { echo "FAIL: the size limit is not named"; fail=1; }
expect 2 "show /dev/zero" -- "$bin/riderless-gains" show /dev/zero
exit $fail
