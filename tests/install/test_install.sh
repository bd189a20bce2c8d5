#!/usr/bin/env bash
# Integration test of the installed package (issue 14): runs docs/library.md's "Use it as a library"
# snippets, in order, as a reader would: from a directory holding `build` (this build tree),
# `examples` and `scenes`, with PREFIX a fresh temporary install prefix. ```sh blocks run in one
# bash script; ```python blocks run there with the Python the module was built for; every line
# of a ```cmake block must appear in examples/CMakeLists.txt (which the snippets build).
# Then: the prefix moved elsewhere still runs, with an on-demand kernel made by the prefix's own
# generator, and no installed file names the build or source tree.
#   test_install.sh SOURCE_DIR BUILD_DIR PYTHON
set -euo pipefail
src=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
python=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/flexkane-install-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
ln -s "$build" "$work/build"
ln -s "$src/examples" "$work/examples"
ln -s "$src/scenes" "$work/scenes"
# `python3` in the snippets is the interpreter the module was built for.
mkdir "$work/shim"
ln -s "$(command -v "$python")" "$work/shim/python3"
export PATH="$work/shim:$PATH"
export PREFIX="$work/prefix"
export FLEXKANE_CACHE_DIR="$work/cache"
unset FLEXKANE_GENERATOR PYTHONPATH PKG_CONFIG_PATH

# The snippets of docs/library.md's section, in order.
script="$work/readme_snippets.sh"
"$python" - "$src/docs/library.md" "$src/examples/CMakeLists.txt" "$script" <<'PY'
import re, sys
readme, cmakelists, out = sys.argv[1:4]
text = open(readme, encoding="utf-8").read()
m = re.search(r"^## Use it as a library\n(.*?)(?=^## |\Z)", text, re.S | re.M)
if not m:
    sys.exit("docs/library.md has no section '## Use it as a library'")
blocks = re.findall(r"^```(\w+)\n(.*?)^```", m.group(1), re.S | re.M)
if not blocks:
    sys.exit("docs/library.md's 'Use it as a library' has no code blocks")
cmake_text = open(cmakelists, encoding="utf-8").read()
lines = ["set -euo pipefail", "set -x"]
counts = {}
for lang, body in blocks:
    counts[lang] = counts.get(lang, 0) + 1
    if lang == "sh":
        lines.append(body)
    elif lang == "python":
        lines += ["python3 - <<'FLEXKANE_README_PYTHON'", body.rstrip("\n"), "FLEXKANE_README_PYTHON"]
    elif lang == "cmake":
        for line in body.splitlines():
            if line.strip() and line.strip() not in cmake_text:
                sys.exit(f"README cmake snippet line not in examples/CMakeLists.txt: {line.strip()}")
    else:
        sys.exit(f"README 'Use it as a library': a ```{lang} block the test cannot run")
open(out, "w").write("\n".join(lines) + "\n")
print("README snippets:", ", ".join(f"{v} {k}" for k, v in sorted(counts.items())))
PY
(cd "$work" && bash "$script")

# The example's own loop (fixed-step RK4, h = 0.2 ms) and the runtime (rkf45, rtol 1e-8) agree on
# Problem 1 case 2's tip deflection over the first 5 s (torque rising to 2 Tmax at 5 s).
(cd "$work" && build-examples/own_loop 5.0 > own_loop.txt && build-examples/simulate_scene scenes/problem1_case2.toml 5.0 > runtime.txt)
"$python" - "$work/own_loop.txt" "$work/runtime.txt" <<'PY'
import sys
own = [tuple(map(float, l.split()[:2])) for l in open(sys.argv[1]) if not l.startswith("#")]
rt = [tuple(map(float, l.split()[:2])) for l in open(sys.argv[2]) if not l.startswith("#")]
assert len(own) == len(rt) == 11, (len(own), len(rt))
worst = max(abs(a[1] - b[1]) for a, b in zip(own, rt))
assert all(abs(a[0] - b[0]) < 1e-9 for a, b in zip(own, rt))
peak = max(abs(b[1]) for b in rt)
print(f"own loop against the runtime: max tip difference {worst:.2e} m over 5 s (peak {peak:.3f} m)")
assert worst < 1e-6, worst
PY

# Moved: nothing in the prefix may depend on where it was installed or on the build tree.
mv "$PREFIX" "$work/moved"
moved="$work/moved"
"$moved/bin/flexkane" kernels | grep -q '^present_2x3 '
# The Python module finds its libraries and, for an unshipped mode set, the prefix's own
# flexkane-gen (found relative to libflexkane_runtime.so; nothing on PATH or in the environment).
rm -rf "$FLEXKANE_CACHE_DIR"
PYTHONPATH=$(echo "$moved"/lib/python3*/*-packages) "$python" - "$src/scenes/problem1_case2.toml" <<'PY'
import sys
import flexkane
r = flexkane.simulate(sys.argv[1], stretch=1, bending=4, t_end=0.2)
assert r.ok, r.reason
assert r.summary["kernel"] == "on-demand" and r.summary["model"] == "present_1x4", r.summary
print("moved prefix: on-demand", r.summary["model"], "ok,", len(r.history["t"]), "samples")
PY
if grep -rlF -e "$build" -e "$src" "$moved"; then
  echo "install test: the installed files above name the build or source tree" >&2
  exit 1
fi
echo "install test: ok"
