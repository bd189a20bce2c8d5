#!/usr/bin/env bash
# The test command: installs what is missing, configures, builds and runs every test
# (labels unit, golden, integration, slow). Idempotent; run from anywhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
BUILD_DIR=$build "$root/scripts/build.sh"
# On-demand kernels compiled by the tests go to a cache inside the build tree.
export FLEXKANE_CACHE_DIR=${FLEXKANE_CACHE_DIR:-$build/kernel-cache}
ctest --test-dir "$build" --output-on-failure -j"${JOBS:-$(nproc)}" "$@"
