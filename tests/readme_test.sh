#!/usr/bin/env bash
# Every command README.md and the pages of docs/ show is run by this test, as they show it
# (issue 14; issue 25 moved most of the README's depth, and its commands, to docs/*.md).
#
#   readme_test.sh SOURCE_DIR BUILD_DIR DOMAIN GROUP
#
# GROUP "coverage" reads README.md and every docs/*.md: every indented line that starts with
# one of the project's programs (./deploy/..., riderless..., cmake, cpack, apt-get) must be a
# command of a GROUP below, so a command added to the README or a docs page without a test
# fails here, and one moved from the README to a page stays covered. The other groups run
# their commands from a scratch folder, with BUILD_DIR/bin on PATH and RIDERLESS_DOMAIN set
# (DDS stays on loopback, on this test's own domain).
set -u
src=$1
build=$2
domain=$3
group=$4
export PATH="$build/bin:$PATH" RIDERLESS_DOMAIN=$domain
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp" || exit 1
fail=0

# run CODE COMMAND: runs a page's command line through bash (as a reader would paste
# it), stdout and stderr to out/err; fails unless it exits CODE.
run() {
  local code=$1 cmd=$2
  bash -c "$cmd" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" -ne "$code" ]; then
    echo "FAIL: '$cmd': exit $got, expected $code"
    tail -n 30 "$tmp/out" "$tmp/err"
    fail=1
  else
    echo "ok: '$cmd' (exit $got)"
  fi
}
expect_in() {  # expect_in FILE TEXT
  grep -qF -- "$2" "$1" || { echo "FAIL: '$2' not in $1:"; head -n 30 "$1"; fail=1; }
}
http_get() {  # http_get PORT PATH: the response's body on stdout (bash's /dev/tcp, no client needed)
  exec 3<>"/dev/tcp/127.0.0.1/$1" || return 1
  printf 'GET %s HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n' "$2" >&3
  sed '1,/^\r\{0,1\}$/d' <&3
  exec 3<&-
}
# background NAME COMMAND: starts a page's command as a reader's second terminal would.
background() {
  bash -c "$2" >"$tmp/$1.out" 2>"$tmp/$1.err" &
  pids+=($!)
  echo "ok: '$2' (running, pid $!)"
}
expect_file() {  # expect_file PATH: exists and is not empty
  [ -s "$1" ] || { echo "FAIL: $1 was not written"; fail=1; }
}

# ./deploy/run.sh builds ./build of the source tree: run it only when that is this build
# (as in .ci/run); a build elsewhere says so and skips it.
deploy_run() {
  if [ "$(cd "$build" && pwd)" != "$(cd "$src" && pwd)/build" ]; then
    echo "skipped: '$1' builds $src/build, and this test runs from $build"
    return
  fi
  (cd "$src" && run "$2" "$1")
  cp "$tmp/out" "$tmp/run.out"
}

# The commands, by group. Each line exactly as README.md or its docs/ page shows it.
commands() {
  case $1 in
    quickstart) cat <<'EOF'
./deploy/run.sh
./deploy/run.sh --scenario paper-slap --mode lockstep --plant-middleware fastdds --controller-middleware cyclonedds --json
./deploy/test.sh
EOF
    ;;
    pictures) cat <<'EOF'
riderless run --scenario paper-slap --mode lockstep --record slap.csv --plot slap.png
riderless plot slap.csv --out slap.svg
riderless-gains show gains/schedules/paper-prototype.json --plot schedule.png
riderless-bench-link --delays 20,60 --losses 0 --pairings cyclonedds:cyclonedds --out sweep.json --plot sweep.png
riderless run --bicycles 4 --mixed-vendors --mode lockstep
riderless run --bicycles 4 --rt --cpus bicycle
riderless run --scenario paper-controlled --mode lockstep --link delay=30,jitter=15,loss=0.05,burst=3
EOF
    ;;
    report) cat <<'EOF'
riderless report --out report
EOF
    ;;
    delay) cat <<'EOF'
riderless-synth --delay-ms 150 --v-min 1 --v-max 1.7 --grid 3 --delay-step-ms 10 --out delay150.json
riderless-bench-link --delays 50,60,70,80 --losses 0 --pairings cyclonedds:cyclonedds --delay-design delay150.json --out designed.json
EOF
    ;;
    synth) cat <<'EOF'
riderless-synth --v-min 0.2 --trace-weight 100 --label paper-gain-size --out gains/schedules/paper-gain-size.json
EOF
    ;;
    swap) cat <<'EOF'
riderless-controller --gains active.json &
riderless-synth --v-min 0.2 --out new.json
cp new.json active.json.tmp && mv active.json.tmp active.json
riderless-gains push new.json
EOF
    ;;
    bench) cat <<'EOF'
riderless-bench --all-pairings --cycles 500 --period-ms 10 --json --plot out.png
riderless-bench-swaps --swaps 20 --rt
riderless-bench --pairing cyclonedds:cyclonedds --rounds 3 --cycles 900 --period-ms 2 --out rounds.json
riderless-bench-fleet --bicycles 1,2 --duration 5
riderless-bench-fleet --bicycles 2 --duration 5 --domains shared,own
riderless-bench-fleet --bicycles 2 --duration 5 --hosts 2
riderless-bench-fleet --bicycles 1,3 --duration 5 --rt --cpus first-alone
riderless-bench --fleet 1,12 --duration 10
EOF
    ;;
    security) cat <<'EOF'
riderless security init /tmp/riderless-sec
riderless security check /tmp/riderless-sec
riderless run --security /tmp/riderless-sec
riderless-bench --all-pairings --cycles 2000 --period-ms 2 --no-baselines --security /tmp/riderless-sec --compare-plain --json
riderless security bundle /tmp/riderless-sec plant --out plant-host
riderless security bundle /tmp/riderless-sec controller --out ctrl-host
riderless security bundle /tmp/riderless-sec monitor operator --out ops-host
riderless security revoke /tmp/riderless-sec controller
riderless security init /tmp/riderless-fleet --bicycles 4
riderless run --bicycles 4 --mixed-vendors --mode lockstep --security /tmp/riderless-fleet
EOF
    ;;
    hardware) cat <<'EOF'
riderless-board-emulator --pty /tmp/board --scenario paper-controlled --rt &
riderless-controller --gains gains/schedules/paper-prototype.json --json --rt &
riderless-plant --hardware /tmp/board --json --rt
riderless run --scenario paper-controlled --hardware-emulator --rt --json
EOF
    ;;
    failover) cat <<'EOF'
riderless-controller
riderless-controller --standby
EOF
    ;;
    soak) cat <<'EOF'
riderless soak --duration 65 --kill-every 20 --swap-every 5
EOF
    ;;
    live) cat <<'EOF'
riderless-monitor --http 127.0.0.1:9473
riderless-controller --http 127.0.0.1:9472
riderless-plant --scenario paper-controlled --http 127.0.0.1:9471
riderless echo riderless/state --count 5 --json
riderless echo riderless/command --bicycle-id 1
riderless topics
riderless echo riderless/plant_status --count 1 --json
EOF
    ;;
    install) cat <<'EOF'
cmake --install build --prefix /opt/riderless
cpack --config build/CPackConfig.cmake -B build/package
apt-get install ./build/package/riderless_0.1.0_amd64.deb
EOF
    ;;
  esac
}
groups="quickstart pictures report synth delay swap bench security hardware failover soak live install"

case $group in
  coverage)
    known=$(for g in $groups; do commands "$g"; done)
    pages=("$src/README.md" "$src"/docs/*.md)
    # Indented lines of the pages that start with a program of ours, their comment cut; a
    # line "program: message" is what a program prints, not a command.
    shown() {
      grep -E '^    (\./deploy/|riderless|cmake |cpack |apt-get )' "$1" | grep -vE '^    [a-z-]+: '
    }
    n=0
    for page in "${pages[@]}"; do
      [ -f "$page" ] || { echo "FAIL: $page is missing"; fail=1; continue; }
      name=${page#"$src"/}
      while IFS= read -r line; do
        n=$((n + 1))
        if ! grep -qxF -- "$line" <<<"$known"; then
          echo "FAIL: $name shows '$line', which no test runs (add it to tests/readme_test.sh)"
          fail=1
        fi
      done < <(shown "$page" | sed -E 's/^    //; s/[[:space:]]+#.*$//')
    done
    echo "README.md and docs/*.md (${#pages[@]} pages) show $n commands; each must be run by a group of this test"
    ;;
  quickstart)
    deploy_run "./deploy/run.sh" 0
    [ -e "$tmp/run.out" ] && expect_in "$tmp/run.out" "paper-controlled: UPRIGHT for 10.50 s (controlled run) — as expected"
    rm -f "$tmp/run.out"
    deploy_run "./deploy/run.sh --scenario paper-slap --mode lockstep --plant-middleware fastdds --controller-middleware cyclonedds --json" 0
    [ -e "$tmp/run.out" ] && expect_in "$tmp/run.out" '"scenario":"paper-slap"'
    # ./deploy/test.sh is .ci/run itself: the run this test is part of.
    echo "ok: './deploy/test.sh' is .ci/run, the run this test belongs to"
    ;;
  synth)
    # The shipped paper-sized schedule made again, into a folder of this test's own (never the
    # source tree's), and held against the shipped one: it passes the check, and its gains are
    # the shipped file's.
    mkdir -p gains/schedules
    while IFS= read -r cmd; do run 0 "$cmd"; done < <(commands synth)
    expect_file gains/schedules/paper-gain-size.json
    run 0 "riderless-gains check gains/schedules/paper-gain-size.json"
    python3 - "$src/gains/schedules/paper-gain-size.json" gains/schedules/paper-gain-size.json <<'PY' || fail=1
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
flat = lambda rows: [x for r in rows for x in r]
fa, fb = flat(a["K"]), flat(b["K"])
if len(fa) != len(fb) or a["speeds"] != b["speeds"]:
    sys.exit(f"{len(fb)} gains made at {len(b['speeds'])} speeds, {len(fa)} shipped at {len(a['speeds'])}")
worst = max(abs(x - y) / max(1.0, abs(x)) for x, y in zip(fa, fb))
print(f"paper-gain-size made again: {len(fa)} gains, largest relative difference {worst:.2e}")
if worst > 1e-2:
    sys.exit("the schedule made again differs from the shipped one by more than 1 %")
PY
    ;;
  pictures)
    ln -s "$src/gains" gains
    while IFS= read -r cmd; do
      run 0 "$cmd"
      case $cmd in *--bicycles*) expect_in "$tmp/out" "4 bicycles on domain $domain: 4 of 4 as expected" ;; esac
    done < <(commands pictures)
    expect_file slap.png
    expect_file slap.svg
    expect_file schedule.png
    expect_in "$tmp/out" "paper-controlled: UPRIGHT for 10.50 s (controlled run) — as expected"
    expect_file sweep.png
    # The sweep's point: the controller's --predict keeps the bicycle up at 60 ms each way,
    # where the plain loop (margin 110 ms round trip at 1 m/s) falls.
    python3 - sweep.json <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1]))["up_to_one_way_ms"]["cyclonedds:cyclonedds"]
assert r["plain"]["0"] == 20, r
assert r["predict"]["0"] == 60, r
print("ok: the sweep's region: plain up to 20 ms, --predict up to 60 ms one way")
PY
    ;;
  delay)
    # Issue 26: a schedule designed for a delay widens the sweep's region past the plain
    # schedule's (its margin 110 ms round trip at 1 m/s) and falls at 80 ms, where --predict
    # stays up.
    while IFS= read -r cmd; do run 0 "$cmd"; done < <(commands delay)
    run 0 "riderless-gains check delay150.json"
    expect_in "$tmp/out" "PASS: stable at every delay in [0, 150] ms"
    python3 - designed.json <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
r = j["up_to_one_way_ms"]["cyclonedds:cyclonedds"]
assert r["plain"]["0"] == 50, r
assert r["designed"]["0"] == 70, r
assert r["predict"]["0"] == 80, r
assert j["designed_delay_margin_ms"] > j["delay_margin_ms"] + 40, j["designed_delay_margin_ms"]
print("ok: the sweep's region: plain up to 50 ms, the design for 150 ms up to 70, --predict 80 (the grid's end) one way")
PY
    ;;
  report)
    run 0 "$(commands report)"
    expect_file report/index.html
    expect_in report/index.html "Every number the paper prints"
    # The controlled run on the sensor chain (issue 29): drawn, and every number the report
    # quotes of it read off its own record — computed again here from the CSV, independently.
    expect_file report/fig9-sensors.png
    expect_in report/index.html 'id="fig9-sensors"'
    python3 - report <<'PY' || fail=1
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/paper-controlled-sensors.csv")))
head = list(rows[0].keys())
want = ["phi_hat", "delta_hat", "phi_dot_hat", "delta_dot_hat", "v_hat", "gyro_bias", "gyro_bias_hat"]
if head[:10] != "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us".split(",") or head[-7:] != want:
    sys.exit(f"the sensor run's record has the columns {head}")
deg = 180 / math.pi
f = lambda r, k: float(r[k])
t = [f(r, "t") for r in rows]
if t[-1] < 119.9:
    sys.exit(f"the sensor run ended at {t[-1]} s, not after 120 s")
err = [(f(r, "phi_hat") - f(r, "phi")) * deg for r in rows]
ours = {
    "max_abs_phi_after_settle_deg": max(abs(f(r, "phi")) * deg for r in rows if f(r, "t") >= 10),
    "max_abs_phi_after_late_deg": max(abs(f(r, "phi")) * deg for r in rows if f(r, "t") >= 60),
    "roll_error_rms_deg": math.sqrt(sum(e * e for e in err) / len(err)),
    "roll_error_max_deg": max(abs(e) for e in err),
    "gyro_bias_end_deg_s": f(rows[-1], "gyro_bias") * deg,
}
if max(abs(e) for e in err) == 0 or len({r["gyro_bias_hat"] for r in rows}) < 100:
    sys.exit("the estimate is a copy of the truth, or the bias estimate does not move")
j = json.load(open(f"{d}/report.json"))
measured = j["sensor_run"]["measured"]
for k, v in ours.items():
    if not math.isclose(measured[k], v, rel_tol=1e-6, abs_tol=1e-9):
        sys.exit(f"report.json sensor_run.measured.{k} = {measured[k]}, the record gives {v}")
row = [c for c in j["claims"] if c["figure"] == "Fig. 9, Sensors"]
if len(row) != 1:
    sys.exit("no claims row for the run on the sensor chain")
text = row[0]["ours"]
for k, fmt in [("max_abs_phi_after_settle_deg", "%.2f°"), ("max_abs_phi_after_late_deg", "%.2f°"),
               ("roll_error_rms_deg", "%.3f°"), ("roll_error_max_deg", "%.3f°")]:
    if fmt % ours[k] not in text:
        sys.exit(f"the claims row does not quote {k} = {fmt % ours[k]}: {text}")
if measured["max_abs_phi_after_late_deg"] >= 1.0:
    sys.exit(f"|phi| reached {measured['max_abs_phi_after_late_deg']:.2f} deg after the first minute")
print(f"sensor run: |phi| <= {ours['max_abs_phi_after_late_deg']:.3f} deg after 60 s, "
      f"estimate error {ours['roll_error_rms_deg']:.3f} deg rms; the report's numbers are the record's")
PY
    ;;
  swap)
    cp "$src/gains/schedules/paper-prototype.json" active.json
    # The first line starts the controller and leaves it running, as a reader's terminal would.
    riderless-controller --gains active.json >controller.out 2>controller.err &
    pids+=($!)
    echo "ok: 'riderless-controller --gains active.json &' (running, pid $!)"
    sleep 2
    commands swap | tail -n +2 | while IFS= read -r cmd; do
      bash -c "$cmd" >"$tmp/out" 2>"$tmp/err" || { echo "FAIL: '$cmd': exit $?"; cat "$tmp/err"; exit 1; }
      echo "ok: '$cmd'"
      sleep 1.5  # the controller sees the replaced file (inotify) before the push
    done || fail=1
    sleep 1
    accepted=$(grep -c "accepted" controller.err)
    [ "$accepted" -ge 3 ] || { echo "FAIL: the controller accepted $accepted schedules, expected 3 (start, file, push):"; cat controller.err; fail=1; }
    ;;
  bench)
    while IFS= read -r cmd; do run 0 "$cmd"; done < <(commands bench)
    expect_file out.png
    expect_file rounds.json
    expect_in rounds.json '"latency_p50_to_raw_rtt_p50"'
    expect_in rounds.json '"round": 3'
    expect_in "$tmp/out" "fleet on one host, cyclonedds, partitions bicycle"
    ;;
  security)
    # docs/security.md's path, as it shows it; this test owns it for its run.
    rm -rf /tmp/riderless-sec /tmp/riderless-fleet
    while IFS= read -r cmd; do
      run 0 "$cmd"
      case $cmd in
        *--bicycles*--security*) expect_in "$tmp/out" "4 bicycles on domain $domain: 4 of 4 as expected" ;;
        'riderless run '*) expect_in "$tmp/out" "UPRIGHT" ;;
        *--compare-plain*) expect_in "$tmp/out" '"security_ratio_p50"' ;;
      esac
    done < <(commands security)
    expect_file plant-host/plant/fastdds/key.pem
    [ ! -e plant-host/controller ] && [ ! -e plant-host/ca-keys ] || { echo "FAIL: plant-host holds more than the plant's identity"; fail=1; }
    run 2 "riderless-controller --security /tmp/riderless-sec"
    expect_in "$tmp/err" "cert.pem: revoked (serial"
    # The fault docs/security.md shows: permissions changed after signing stop the plant at start,
    # with the file and the fault on one line, exit 2.
    perm=/tmp/riderless-sec/plant/fastdds/permissions.p7s
    sed -i '0,/<allow_rule>/s//<allow_rule> /' "$perm"
    run 2 "riderless-plant --middleware fastdds --security /tmp/riderless-sec --scenario paper-controlled"
    expect_in "$tmp/err" "riderless-plant: --security: $perm: signature does not verify against the permissions CA"
    rm -rf /tmp/riderless-sec /tmp/riderless-fleet
    ;;
  hardware)
    # docs/board-link.md's three terminals: the board emulator and the controller left running (as
    # a reader's terminals would), the plant as the gateway in front; then the one command.
    ln -s "$src/gains" gains
    rm -f /tmp/board
    while IFS= read -r cmd; do
      case $cmd in
        *'&')
          bash -c "${cmd%&}" >"$tmp/bg.out" 2>"$tmp/bg.err" &
          pids+=($!)
          echo "ok: '$cmd' (running, pid $!)"
          # the emulator makes the pty; the plant needs it there
          for _ in $(seq 50); do [ -e /tmp/board ] && break; sleep 0.1; done
          ;;
        *) run 0 "$cmd"
           expect_in "$tmp/out" '"fallen":false'
           # the terminals' run is over: their controller is not the one command's
           for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
           pids=()
           ;;
      esac
    done < <(commands hardware)
    expect_in "$tmp/out" '"board":{'
    ;;
  soak)
    # docs/failover.md's soak, a minute long: three kills of the controller in charge, each
    # restarted plain, a swap every 5 s; it passes (exit 0) and says so.
    while IFS= read -r cmd; do run 0 "$cmd"; done < <(commands soak)
    expect_in "$tmp/out" "kills      3"
    expect_in "$tmp/out" "verdict    passed"
    ;;
  failover)
    # docs/failover.md's two terminals, a primary and a hot standby, and a plant in front of them;
    # the primary killed (kill -9) 4 s into the run: the standby steers on, the bicycle stays up.
    primary=""
    while IFS= read -r cmd; do
      bash -c "exec $cmd" >"$tmp/bg.out" 2>"$tmp/bg.err" &
      pids+=($!)
      [ -z "$primary" ] && primary=$!
      echo "ok: '$cmd' (running, pid $!)"
    done < <(commands failover)
    sleep 1
    riderless-plant --scenario paper-controlled --json >"$tmp/plant.out" 2>"$tmp/plant.err" &
    plant=$!
    sleep 4
    kill -9 "$primary"
    wait "$plant"
    rc=$?
    [ "$rc" -eq 0 ] || { echo "FAIL: riderless-plant: exit $rc"; cat "$tmp/plant.err"; fail=1; }
    expect_in "$tmp/plant.out" '"fallen":false'
    changes=$(tail -n 1 "$tmp/plant.out" | sed -n 's/.*"commander_changes":\([0-9]*\).*/\1/p')
    [ "${changes:-0}" -ge 1 ] || { echo "FAIL: no takeover after the primary's death (commander_changes ${changes:-none})"; tail -n 1 "$tmp/plant.out"; fail=1; }
    echo "ok: the standby took over ($changes change(s)), the bicycle stayed up"
    ;;
  live)
    # The services with --http, each in its own "terminal"; the tools while the bicycle runs.
    mapfile -t cmd < <(commands live)
    background monitor "${cmd[0]}"
    background controller "${cmd[1]}"
    sleep 1
    background plant "${cmd[2]}"
    plant_pid=${pids[-1]}
    run 0 "${cmd[3]}"
    [ "$(grep -c '"sequence_number"' "$tmp/out")" -eq 5 ] || { echo "FAIL: not 5 JSON states:"; cat "$tmp/out"; fail=1; }
    # Until Ctrl-C, as docs/live.md says: two seconds' worth, then SIGINT (exit 0).
    bash -c "${cmd[4]}" >"$tmp/echo.out" 2>"$tmp/echo.err" &
    echo_pid=$!
    sleep 2
    kill -INT "$echo_pid"
    wait "$echo_pid"
    rc=$?
    [ "$rc" -eq 0 ] || { echo "FAIL: '${cmd[4]}' then Ctrl-C: exit $rc"; cat "$tmp/echo.err"; fail=1; }
    expect_in "$tmp/echo.out" "riderless/command  bicycle_id=1 "
    echo "ok: '${cmd[4]}' (Ctrl-C after 2 s, exit $rc)"
    run 0 "${cmd[5]}"
    expect_in "$tmp/out" "riderless/state  [riderless::msg::State]"
    expect_in "$tmp/out" "riderless/plant_status  [riderless::msg::PlantStatus]"
    run 0 "${cmd[6]}"
    expect_in "$tmp/out" '"model_name":"paper"'
    for port in 9471 9472 9473; do
      http_get "$port" /metrics >"$tmp/metrics" || { echo "FAIL: nothing on port $port"; fail=1; }
      expect_in "$tmp/metrics" "process_cpu_seconds_total"
    done
    expect_in "$tmp/metrics" 'riderless_health_level{bicycle_id="1",rule="roll"}'
    http_get 9473 / >"$tmp/page"
    expect_in "$tmp/page" "riderless — live"
    wait "$plant_pid"
    rc=$?
    [ "$rc" -eq 0 ] || { echo "FAIL: '${cmd[2]}': exit $rc"; tail -n 20 "$tmp/plant.err"; fail=1; }
    ;;
  install)
    # `cmake --install`, as docs/install.md shows it, into a scratch root (DESTDIR): the
    # installed riderless must run from outside the source and build trees, from a place
    # other than its prefix (it is relocatable), and find its shipped schedule there.
    (cd "$src" && DESTDIR="$tmp/root" run 0 "cmake --install ${build#$src/} --prefix /opt/riderless")
    installed="$tmp/root/opt/riderless"
    (cd / && env PATH=/usr/bin:/bin "$installed/bin/riderless" run --scenario paper-controlled --mode lockstep \
        --domain "$domain" >"$tmp/inst.out" 2>"$tmp/inst.err")
    rc=$?
    [ "$rc" -eq 0 ] || { echo "FAIL: installed riderless run: exit $rc"; cat "$tmp/inst.out" "$tmp/inst.err"; fail=1; }
    expect_in "$tmp/inst.err" "from $installed/share/riderless/gains/schedules/paper-prototype.json accepted"
    # The package, and apt's own view of installing it on this Debian 12 (every dependency
    # resolvable); then its files unpacked into a scratch root and run from there.
    (cd "$src" && run 0 "cpack --config ${build#$src/}/CPackConfig.cmake -B ${build#$src/}/package")
    deb="$build/package/riderless_0.1.0_amd64.deb"
    expect_file "$deb"
    (cd "$src" && run 0 "apt-get install --simulate ./${build#$src/}/package/riderless_0.1.0_amd64.deb")
    expect_in "$tmp/out" "Inst riderless"
    dpkg-deb -x "$deb" "$tmp/deb" || fail=1
    (cd / && env PATH=/usr/bin:/bin "$tmp/deb/usr/bin/riderless" run --scenario paper-uncontrolled --mode lockstep \
        --domain "$((domain + 1))" >"$tmp/deb.out" 2>&1)
    rc=$?
    [ "$rc" -eq 0 ] || { echo "FAIL: riderless from the .deb: exit $rc"; cat "$tmp/deb.out"; fail=1; }
    expect_in "$tmp/deb.out" "paper-uncontrolled: FELL at"
    for unit in riderless-plant@.service riderless-controller@.service riderless-monitor@.service; do
      expect_file "$tmp/deb/lib/systemd/system/$unit"
    done
    ;;
  *) echo "usage: readme_test.sh SOURCE_DIR BUILD_DIR DOMAIN coverage|$groups" >&2; exit 2 ;;
esac
exit $fail
