#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for fluentgrasp, builds it into build/, and runs one job:
#   deploy/bootstrap.sh demo   — the main job (see README.md for what it runs today)
#   deploy/bootstrap.sh test   — the whole test suite (CTest)
# Idempotent: packages already installed are not fetched again; the build is incremental.
# Runs as root (apt-get); set FG_SKIP_APT=1 to skip the package step on a prepared machine.
set -euo pipefail

job=${1:-}
case "$job" in
  demo|test) ;;
  *) echo "usage: $0 demo|test" >&2; exit 2 ;;
esac

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

packages=(
  build-essential cmake ccache pkg-config
  libeigen3-dev liburdfdom-dev liburdfdom-tools libfcl-dev libassimp-dev liboctomap-dev
  libpcl-dev libnanoflann-dev libqhull-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liborocos-kdl-dev libkdl-parser-dev libompl-dev
)

if [ "${FG_SKIP_APT:-0}" != 1 ]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ] && [ "$(id -u)" != 0 ]; then
    echo "deploy/bootstrap.sh: ${#missing[@]} Debian packages are missing (${missing[*]}); installing them" \
         "needs root: run this as root (or sudo), or install them and run with FG_SKIP_APT=1" >&2
    exit 1
  fi
  if [ ${#missing[@]} -gt 0 ]; then
    echo "== installing ${#missing[@]} Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
fi

jobs=$(nproc)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
echo "== configuring and building (build/, ${jobs} jobs)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build build -j "$jobs"

case "$job" in
  demo)
    echo "== demo"
    exec "$top/deploy/demo.sh"
    ;;
  test)
    echo "== tests"
    cd build
    ctest --output-on-failure -j "$jobs" --timeout 600
    ;;
esac
