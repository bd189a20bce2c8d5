#!/usr/bin/env bash
# Kernel cost against mode count, in one Google Benchmark run (docs/kernel_bench.md):
#   bench/kernel_sweep.sh [BUILD_DIR] [OUT_DIR] [extra bench_kernels flags]
# Runs BUILD_DIR/bench/bench_kernels once (every benchmark: the 2x3 hand-written comparison and
# the rhs/ size sweep over every shipped set and present 4x8, 6x10, 10x20), keeps its CSV in
# OUT_DIR/kernel_bench.csv and writes OUT_DIR/kernel_growth.csv: for each path of the present
# family (present_<s>x<b> with every load term), the least-squares exponent p of
# ns = a * n^p over n, and the cost at the smallest and largest n.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=${2:-$build/kernel-bench}
shift $(($# < 2 ? $# : 2))
exe=$build/bench/bench_kernels
[[ -x $exe ]] || { echo "kernel_sweep: $exe not found (build with FLEXKANE_BUILD_BENCHMARKS=ON)" >&2; exit 2; }
mkdir -p "$out"
export FLEXKANE_CACHE_DIR=${FLEXKANE_CACHE_DIR:-$build/kernel-cache}
tmp=$(mktemp "$out/.kernel_bench.XXXXXX")
trap 'rm -f "$tmp" "$tmp.g"' EXIT
"$exe" --benchmark_format=csv "$@" >"$tmp"
# CSV rows: "name",iterations,real_time,cpu_time,time_unit,... ; sweep names are
# rhs/<model>/n=<n>/<path>:<solve>.
awk -F, '
  function ns(v, unit) { return unit == "us" ? v * 1e3 : (unit == "ms" ? v * 1e6 : (unit == "s" ? v * 1e9 : v)) }
  {
    name = $1; gsub(/"/, "", name)
    if (name !~ /^rhs\/present_[0-9]+x[0-9]+\/n=/) next
    split(name, part, "/"); n = substr(part[3], 3) + 0; key = part[4]
    # With --benchmark_repetitions the aggregates carry a suffix: keep the median.
    if (key ~ /_(mean|stddev|cv)$/) next
    sub(/_median$/, "", key)
    t = ns($4, $5); lx = log(n); ly = log(t)
    c[key]++; sx[key] += lx; sy[key] += ly; sxx[key] += lx * lx; sxy[key] += lx * ly
    if (!(key in nmin) || n < nmin[key]) { nmin[key] = n; tmin[key] = t }
    if (!(key in nmax) || n > nmax[key]) { nmax[key] = n; tmax[key] = t }
  }
  END {
    print "path,sets,exponent,n_min,ns_at_n_min,n_max,ns_at_n_max"
    for (k in c) {
      d = c[k] * sxx[k] - sx[k] * sx[k]
      p = d > 0 ? (c[k] * sxy[k] - sx[k] * sy[k]) / d : 0
      printf "%s,%d,%.2f,%d,%.0f,%d,%.0f\n", k, c[k], p, nmin[k], tmin[k], nmax[k], tmax[k]
    }
  }' "$tmp" | { IFS= read -r h; echo "$h"; sort; } >"$tmp.g"
mv "$tmp" "$out/kernel_bench.csv"
mv "$tmp.g" "$out/kernel_growth.csv"
echo "kernel_sweep: wrote $out/kernel_bench.csv and $out/kernel_growth.csv"
column -s, -t "$out/kernel_growth.csv" 2>/dev/null || cat "$out/kernel_growth.csv"
