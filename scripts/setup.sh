#!/usr/bin/env bash
# One-command set-up on Debian 12 (as root, or with sudo):
#   scripts/setup.sh run    install, configure, build (Release), run the default scene
#   scripts/setup.sh test   install, configure, build (Release), run the whole test suite
set -euo pipefail
mode=${1:-run}
top=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$top/build}
jobs=${JOBS:-$(nproc)}

packages="libdeal.ii-dev libeigen3-dev libgtest-dev nlohmann-json3-dev openmpi-bin cmake g++ make ccache"
missing=""
for p in $packages; do
  dpkg -s "$p" > /dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends $missing
fi

cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
case "$mode" in
  run)
    cd "$build"
    ./micropolar "$top/prm/micropolar_poiseuille.prm"
    echo "output: $build/output/micropolar_poiseuille (open solution.pvd in ParaView)"
    ;;
  test)
    cd "$build"
    ctest --output-on-failure -j "$jobs"
    ;;
  *)
    echo "usage: scripts/setup.sh run|test" >&2
    exit 2
    ;;
esac
