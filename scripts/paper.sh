#!/usr/bin/env bash
# The main job: installs what is missing, builds what it runs (target main-job: the command line
# and the generator for on-demand kernels; no tests, benchmarks or Python module), and reproduces the
# paper into OUT (default out/paper). Idempotent; run from anywhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/paper}
build=${BUILD_DIR:-$root/build}
BUILD_DIR=$build DEPS=paper TARGETS=main-job "$root/scripts/build.sh"
export FLEXKANE_CACHE_DIR=${FLEXKANE_CACHE_DIR:-$build/kernel-cache}
"$build/runtime/cli/flexkane" paper --scenes "$root/scenes" --out "$out"
