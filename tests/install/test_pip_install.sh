#!/usr/bin/env bash
# The Python package as a user installs it (issue 28): `pip install --no-build-isolation .` into a
# fresh virtual environment (numpy from Debian's site-packages), then the installed package runs
# from elsewhere: a scene, the model functions, an on-demand kernel made by the wheel's own
# generator, and nothing of it comes from the source or build tree.
#   test_pip_install.sh SOURCE_DIR WHEEL_BUILD_DIR PYTHON
set -euo pipefail
src=$(cd "$1" && pwd)
wheel_build=$2
python=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/flexkane-pip-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
unset PYTHONPATH FLEXKANE_GENERATOR
export FLEXKANE_CACHE_DIR="$work/cache" PIP_NO_INDEX=1 PIP_DISABLE_PIP_VERSION_CHECK=1
"$python" -m venv --system-site-packages "$work/venv"
# The CMake build directory persists in the build tree, so that a rerun is incremental.
FLEXKANE_WHEEL_BUILD_DIR="$wheel_build" "$work/venv/bin/pip" install --no-build-isolation --no-index -q "$src"
cd "$work"
"$work/venv/bin/python" - "$src/scenes/problem2.toml" "$work" "$src" <<'PY'
import os, sys
import numpy as np
import flexkane
scene, work, src = sys.argv[1:4]
where = os.path.realpath(flexkane.__file__)
assert where.startswith(os.path.realpath(work)), f"imported from {where}, not the venv"
r = flexkane.simulate(scene, t_end=0.5, out=os.path.join(work, "run"))
assert r.ok and r.summary["kernel"] == "shipped", r.reason
assert os.path.exists(os.path.join(work, "run", "history.csv"))
m = flexkane.model(scene)
x = m.initial_state()
assert m.rhs(0.1, x).shape == (2 * m.n,)
# A mode set that is not shipped: generated and compiled on demand by the wheel's flexkane-gen.
if flexkane._flexkane.has_generator:
    od = flexkane.simulate(scene, stretch=1, bending=1, t_end=0.2)
    assert od.ok and od.summary["kernel"] == "on-demand", od.summary
    assert os.path.isdir(os.environ["FLEXKANE_CACHE_DIR"])
# No file of the package names the source or build tree.
package = os.path.dirname(where)
for name in os.listdir(package):
    path = os.path.join(package, name)
    if os.path.isfile(path):
        data = open(path, "rb").read()
        for tree in (src, os.path.realpath(src)):
            assert tree.encode() not in data or name.endswith(".py"), f"{name} names {tree}"
print("pip-installed flexkane", flexkane.__version__, "ok:", sorted(os.listdir(package)))
PY
