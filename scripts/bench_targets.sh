#!/usr/bin/env bash
# Issue 25's Targets sweep: `flexkane bench accuracy` on the four paper scenes and the spin-up,
# one scene after another (never two at once: the CPU times are compared within a scene).
#   scripts/bench_targets.sh [OUT_DIR]        (default out/bench-targets; FLEXKANE=path/to/flexkane)
# The on-demand kernel sets of the sweep are made first (a 0.02 s run each), so that no run's
# CPU time includes generating or compiling its kernel. Each scene writes OUT_DIR/<scene>/
# (fastest.md, work_precision.csv, the charts); docs/fastest.md collects them. Problem 1's
# reference takes an 8x finer step than bench accuracy's default: its own left-end path error is
# second order in the step (about 3 mm at 0.25 ms, 0.19 mm at 62.5 µs, 0.046 mm at 31.25 µs;
# docs/field_models.md "The 4 mm path floor"), and at 62.5 µs it still hid the path levels at and
# below 0.3 % of the tip (docs/fastest.md). The FE's sweep also runs down to twice the reference's
# step (widen_fe_steps_to_reference), so that the FE can reach those path levels too.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
flexkane=${FLEXKANE:-$root/build/runtime/cli/flexkane}
out=${1:-out/bench-targets}
scenes="problem1_case1 problem1_case2 problem1_case3 problem2 spinup_kane1987"
mkdir -p "$out"
warm() {  # scene method sets...
  local s=$1 m=$2
  shift 2
  for set in "$@"; do
    "$flexkane" simulate "$root/scenes/$s.toml" --method "$m" --stretch "${set%x*}" --bending "${set#*x}" \
      --t-end 0.02 --quiet --out "$out/warm" >/dev/null 2>&1 || true
  done
}
for s in $scenes; do  # the sets of default_work_precision_plan (runtime/work_precision)
  for m in present present-sym; do warm "$s" "$m" 0x1 1x1 1x2 2x2 2x3 2x4 3x5; done
  warm "$s" classical 2x3
  for m in consistent nonlinear; do warm "$s" "$m" 1x2 2x3 3x4 3x5 4x6 4x8 6x10; done
done
rm -rf "$out/warm"
for s in $scenes; do
  echo "== $s $(date -u +%H:%M:%S)"
  ref=()
  case $s in problem1_*) ref=(--ref-step 3.125e-5) ;; esac
  /usr/bin/time -f "$s: %e s wall, %U s user" "$flexkane" bench accuracy --scene "$root/scenes/$s.toml" \
    "${ref[@]}" --out "$out/$s"
done
echo "== done $(date -u +%H:%M:%S)"
