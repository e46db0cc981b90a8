#!/usr/bin/env bash
# Installs every Debian 12 package riderless needs to build, run and test.
# Idempotent: packages already present are skipped; `apt-get update` runs at most once.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git python3
  # middleware: both vendors, their code generators and tools
  libfastrtps-dev libfastcdr-dev fastddsgen openjdk-17-jre-headless
  cyclonedds-dev cyclonedds-tools
  # DDS Security: keys, certificates, signed permissions (riderless security init / checks)
  libssl-dev openssl
  # maths and the SDP solvers
  libeigen3-dev libsdp-dev libsdpa-dev libdsdp-dev liblapack-dev libblas-dev libopenblas-dev
  libmumps-seq-dev
  # command line, files, logging, systemd notification and watchdog
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libsystemd-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev rt-tests procps
  # network namespaces, packet filtering (multi-host tests), plots, the report's browser
  # test, the .deb (dpkg-shlibdeps) and the unit files' check
  iproute2 nftables gnuplot-nox chromium fonts-dejavu-core dpkg-dev systemd
  # fuzzing (libFuzzer needs clang; deploy/fuzz.sh)
  clang-14 libfuzzer-14-dev
  # live view: HTTP for /metrics and the dashboard; promtool for the tests (chromium above)
  libcpp-httplib-dev prometheus
)

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: must run as root (apt-get install); try: sudo $0" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
# The prometheus package is here for promtool only: its server (which would listen on every
# interface) stays off.
if [[ " ${missing[*]} " == *" prometheus "* ]] && [ -d /run/systemd/system ]; then
  systemctl disable --now prometheus >/dev/null 2>&1 || true
fi
