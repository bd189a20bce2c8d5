"""flexkane: flexible beams in large overall motion (Seo & Yoo, AIAA J. 40(2), 2002).

The Python face of flexkane's runtime: the same scenes, methods and results as the command
line, with histories as numpy arrays.

    import flexkane
    r = flexkane.simulate("scenes/problem2.toml", method="present", t_end=5.0)
    r.ok, r.reason                  # False and why, when the integration failed
    r.history["tip_lateral"]        # m, u2(L) in frame A; one array per history.csv column
    r.summary["steps"]              # what summary.json holds

Runs release the GIL: threads can run several scenes at once. Bad input (a scene, an
override, an option) raises ValueError with the message the command line gives.
"""

import json
import math
import numbers
import os
import re

from . import _flexkane

__all__ = ["simulate", "generate", "kernels", "stability", "scene_toml", "Result", "StabilityResult"]
__version__ = _flexkane.version


class Result:
    """One run: history (dict of numpy arrays keyed by history.csv's columns, in their order:
    t in s, x_left and y_left in m in frame N, theta in rad, tip_lateral and tip_axial in m in
    frame A, then momenta, energies and the mass matrix's health), summary (dict, as
    summary.json), ok, failure (short kind, "" when ok) and reason (a sentence, "" when ok)."""

    def __init__(self, raw):
        self.columns = list(raw["columns"])
        data = raw["data"]
        self.history = {name: data[i] for i, name in enumerate(self.columns)}
        self.summary = json.loads(raw["summary_json"])
        self.ok = bool(raw["ok"])
        self.failure = raw["failure"]
        self.reason = raw["reason"]

    def __repr__(self):
        status = "ok" if self.ok else "failed: " + self.reason
        n = len(self.history["t"]) if "t" in self.history else 0
        return f"<flexkane.Result {self.summary.get('method', '?')}, {n} samples, {status}>"


class StabilityResult:
    """A stability sweep (paper Figs. 11-13): cells and boundary as dicts of numpy arrays (the
    columns of cells.csv and boundary.csv: cells' eta, load, ok, failure, t_fail, ...;
    boundary's eta and critical_load, NaN where no cell of the row failed), and the spec."""

    def __init__(self, raw):
        self.cells = dict(raw["cells"])
        self.boundary = dict(raw["boundary"])
        self.spec = json.loads(raw["spec_json"])
        self.wall_s = raw["wall_s"]
        self.threads = raw["threads"]

    def __repr__(self):
        return (f"<flexkane.StabilityResult {self.spec.get('load', '?')}, {len(self.cells['eta'])} cells, "
                f"boundary on {int(sum(self.boundary['found']))} of {len(self.boundary['eta'])} rows>")


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(key):
    if not isinstance(key, str):
        raise ValueError(f"scene: keys must be strings; got {key!r}")
    return key if _BARE_KEY.match(key) else json.dumps(key)


def _toml_value(value, where):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes are TOML basic-string escapes
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, where) for v in value) + "]"
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _toml_value(value.tolist(), where)
    raise ValueError(f"scene: {where}: expected a number, string, boolean or list; got {type(value).__name__}")


def scene_toml(scene):
    """The TOML text of a scene given as a dict of the scene file's tables, e.g.
    {"beam": {"rho": 1.0, ...}, "loads": {"torque": {...}}, "output": {"t_end": 5.0}}."""
    lines = []

    def table(d, path):
        scalars = [(k, v) for k, v in d.items() if not isinstance(v, dict)]
        tables = [(k, v) for k, v in d.items() if isinstance(v, dict)]
        if path and (scalars or not tables):
            lines.append("[" + ".".join(_toml_key(p) for p in path) + "]")
        for k, v in scalars:
            lines.append(f"{_toml_key(k)} = {_toml_value(v, '.'.join(path + [str(k)]))}")
        for k, v in tables:
            table(v, path + [k])

    if not isinstance(scene, dict):
        raise ValueError(f"scene: expected a dict of tables; got {type(scene).__name__}")
    table(scene, [])
    return "\n".join(lines) + "\n"


def _scene_source(scene):
    """(text or path, is_path, name for messages)."""
    if isinstance(scene, dict):
        return scene_toml(scene), False, "<dict>"
    if isinstance(scene, os.PathLike):
        return os.fspath(scene), True, os.fspath(scene)
    if isinstance(scene, str):
        if os.path.exists(scene) or ("\n" not in scene and "=" not in scene):
            return scene, True, scene
        return scene, False, "<string>"
    raise ValueError(f"scene: expected a path, a TOML string or a dict; got {type(scene).__name__}")


def simulate(scene, out=None, **overrides):
    """Integrates a scene, as `flexkane simulate` does.

    scene: a path to a scene file, the TOML text of one, or a dict of its tables.
    overrides: the command line's flags by their Python names: method ("present",
      "present-sym", "classical", "fe"), stretch, bending, stretch_treatment, rtol, stepper,
      mass_solve, elements, fe_step (s), fe_scheme, t_end (s), and kernel (a directory that
      generate() wrote: its kernel set is compiled into the cache and must fit the scene).
    out: a directory to write history.csv and summary.json into (none by default).

    Returns a Result; a failed integration is a Result with ok False, not an exception.
    Raises ValueError for bad input, with the command line's message.
    """
    text, is_path, name = _scene_source(scene)
    if overrides.get("kernel") is not None:
        overrides["kernel"] = os.fspath(overrides["kernel"])
    return Result(_flexkane.simulate(text, is_path, name, overrides, "" if out is None else os.fspath(out)))


def kernels():
    """The shipped kernel sets: dicts with model, variant, stretch, bending, n, coordinates,
    speeds, loads, parameters, constants, generator_version, model_hash."""
    return _flexkane.kernels()


def generate(variant="present", stretch=2, bending=3, loads="all", out=None):
    """Derives a model by Kane's method and writes its kernel set into the directory out, as
    `flexkane generate` does; returns the report line (the written file first). loads: "all",
    "none" or comma-separated T, Ra, Rn. Raises ValueError for a bad model."""
    if not _flexkane.has_generator:
        raise RuntimeError("this flexkane was built without the generator (GiNaC)")
    if out is None:
        raise ValueError("--out: required; expected the directory to write the kernel set into")
    return _flexkane.generate(variant, int(stretch), int(bending), loads, os.fspath(out))


def stability(load, **options):
    """A stability sweep over (load maximum, eta), as `flexkane stability` does (paper
    Figs. 11-13). load: "torque", "axial" or "lateral". options: the command line's by their
    Python names (method, stretch, bending, grid, grid_load, grid_eta, load_max, eta_min,
    eta_max, tol, settle, at, direction, theta0, rtol, elements, fe_step, fe_scheme, threads),
    bisect (default True), mechanism (the mechanism runs, default False), out (a directory to
    write cells.csv and boundary.csv into) and charts (with out, default False).
    Returns a StabilityResult; raises ValueError for bad options."""
    if options.get("out") is not None:
        options["out"] = os.fspath(options["out"])
    return StabilityResult(_flexkane.stability(load, options))
