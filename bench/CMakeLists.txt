# benchmarks: filled in below
