#!/usr/bin/env bash
# The main job: installs what is missing, builds, and reproduces the paper into OUT
# (default out/paper). Idempotent; run from anywhere.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/paper}
BUILD_DIR=${BUILD_DIR:-$root/build} "$root/scripts/build.sh"
export FLEXKANE_CACHE_DIR=${FLEXKANE_CACHE_DIR:-${BUILD_DIR:-$root/build}/kernel-cache}
"${BUILD_DIR:-$root/build}/runtime/cli/flexkane" paper --scenes "$root/scenes" --out "$out"
