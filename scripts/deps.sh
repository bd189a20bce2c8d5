#!/usr/bin/env bash
# Installs the Debian packages flexkane needs, only those missing (idempotent).
#   deps.sh          everything: the build, the tests, the benchmarks, the Python package
#   deps.sh paper    only what scripts/paper.sh builds and runs (the command line and gnuplot)
set -euo pipefail
paper=(g++ cmake make ninja-build pkg-config
       libginac-dev libcln-dev libeigen3-dev libgsl-dev
       libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
       gnuplot-nox)
rest=(googletest libgtest-dev libbenchmark-dev
      pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
      python3-scipy python3-pandas python3-venv python3-pip python3-setuptools python3-wheel)
case "${1:-all}" in
  paper) packages=("${paper[@]}") ;;
  all) packages=("${paper[@]}" "${rest[@]}") ;;
  *) echo "deps.sh: expected 'paper' or nothing; got '$1'" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "flexkane: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -q
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
