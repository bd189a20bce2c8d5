#!/usr/bin/env bash
# Configures and builds flexkane into BUILD_DIR (default build/), after installing what is missing.
#   build.sh [CMAKE_ARGS...]       everything: tests, benchmarks and the Python module included
# DEPS=paper installs only what the paper needs, and configures without the tests, benchmarks
# and Python module (which need more); TARGETS="a b" builds only those targets.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/deps.sh" "${DEPS:-all}"
parts=ON
[ "${DEPS:-all}" = paper ] && parts=OFF
# Ninja where it is installed (deps.sh installs it): it compiles every target's sources side by
# side, where Make's target order leaves a core idle through the library chain (docs/results.md,
# "The main job's build"). A build directory keeps the generator it was configured with.
generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake "${generator[@]}" -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} -DFLEXKANE_BUILD_TESTS=$parts \
      -DFLEXKANE_BUILD_BENCHMARKS=$parts -DFLEXKANE_BUILD_PYTHON=$parts "$@" >/dev/null
targets=()
for t in ${TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build" -j"${JOBS:-$(nproc)}" "${targets[@]}"
