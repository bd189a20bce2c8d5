"""flexkane: flexible beams in large overall motion (Seo & Yoo, AIAA J. 40(2), 2002).

The Python face of flexkane's runtime: the same scenes, methods and results as the command
line, with histories as numpy arrays, and the equations of motion of a scene's generated
kernels for your own integrator.

    import flexkane
    r = flexkane.simulate("scenes/problem2.toml", method="present", t_end=5.0)
    r.ok, r.reason                  # False and why, when the integration failed
    r.history["tip_lateral"]        # m, u2(L) in frame A; one array per history.csv column
    r.units["tip_lateral"]          # "m"
    r.summary["steps"]              # what summary.json holds
    r.to_pandas()                   # a DataFrame (where pandas is installed)

    m = flexkane.model("scenes/problem2.toml")     # M(q) udot = f(t, q, u), PyDy-style
    scipy.integrate.solve_ivp(m.rhs, (0, 5), m.initial_state(), rtol=1e-8, atol=1e-10)

Methods: present, present-sym, classical (the paper's), consistent, nonlinear (field models
beyond the paper) and fe (the nonlinear finite-element reference). Runs release the GIL:
threads can run several scenes at once. Ctrl-C stops a run at its next step and raises
KeyboardInterrupt with the partial result as the exception's `result`. Bad input (a scene, a
keyword, an option) raises ValueError before any work, with the command line's message naming
the keyword.
"""

import json as _json
import math as _math
import numbers as _numbers
import os as _os
import re as _re
import sys as _sys

from . import _flexkane

__all__ = ["simulate", "model", "generate", "kernels", "stability", "scene_toml", "Result", "Model",
           "StabilityResult", "UNITS"]
__version__ = _flexkane.version

# The units of history.csv's columns (docs/spec.md "Command line and files"; frames in Result).
UNITS = {
    "t": "s", "x_left": "m", "y_left": "m", "theta": "rad", "tip_lateral": "m", "tip_axial": "m",
    "omega": "rad/s", "momentum_n1": "kg m/s", "momentum_n2": "kg m/s", "angular_momentum": "kg m^2/s",
    "kinetic_energy": "J", "strain_energy": "J", "energy": "J", "x_cm": "m", "y_cm": "m",
    "mass_det_ratio": "1", "mass_rcond": "1", "mass_min_singular_value": "kg",
    "drive_torque": "N m", "drive_torque_root": "N m", "drive_force_a1": "N", "drive_force_a2": "N",
    "drive_work": "J",
}


def __dir__():
    return sorted(__all__ + ["__version__", "__doc__"])


class Result:
    """One run.

    history: dict of numpy arrays keyed by history.csv's columns, in their order: t (s), x_left
      and y_left (m, the left end in frame N), theta (rad, continuous), tip_lateral and tip_axial
      (m, u2(L) and u1(L) in frame A), then omega, momenta, energies, the mass matrix's health and
      a prescribed motion's drive. units: each column's unit (UNITS).
    summary: dict, as summary.json. ok, failure (short kind, "" when ok), reason (a sentence, ""
      when ok). shape: with simulate(shape=True), the deformed beam at every sample, an array of
      (samples, 21 stations, x and y in m in frame N).
    """

    __slots__ = ("columns", "history", "units", "summary", "ok", "failure", "reason", "shape")

    def __init__(self, raw):
        self.columns = list(raw["columns"])
        data = raw["data"]
        self.history = {name: data[i] for i, name in enumerate(self.columns)}
        self.units = {name: UNITS.get(name, "") for name in self.columns}
        self.summary = _json.loads(raw["summary_json"])
        self.ok = bool(raw["ok"])
        self.failure = raw["failure"]
        self.reason = raw["reason"]
        self.shape = raw.get("shape")

    def to_pandas(self):
        """The history as a pandas DataFrame (one column per history column, units in
        df.attrs["units"], the summary in df.attrs["summary"]). Needs pandas (python3-pandas)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Result.to_pandas() needs pandas (Debian: apt-get install python3-pandas)") from e
        df = pandas.DataFrame({name: self.history[name] for name in self.columns})
        df.attrs["units"] = dict(self.units)
        df.attrs["summary"] = dict(self.summary)
        return df

    def __repr__(self):
        status = "ok" if self.ok else f"{self.failure}: {self.reason}"
        n = len(self.history["t"]) if "t" in self.history else 0
        return f"<flexkane.Result {self.summary.get('method', '?')}, {n} samples, {status}>"


class StabilityResult:
    """A stability sweep (paper Figs. 11-13): cells and boundary as dicts of numpy arrays (the
    columns of cells.csv and boundary.csv: cells' eta, load, ok, failure, t_fail, ...;
    boundary's eta and critical_load, NaN where no cell of the row failed), and the spec."""

    __slots__ = ("cells", "boundary", "spec", "wall_s", "threads")

    def __init__(self, raw):
        self.cells = dict(raw["cells"])
        self.boundary = dict(raw["boundary"])
        self.spec = _json.loads(raw["spec_json"])
        self.wall_s = raw["wall_s"]
        self.threads = raw["threads"]

    def __repr__(self):
        return (f"<flexkane.StabilityResult {self.spec.get('load', '?')}, {len(self.cells['eta'])} cells, "
                f"boundary on {int(sum(self.boundary['found']))} of {len(self.boundary['eta'])} rows>")


Model = _flexkane.Model
Model.__doc__ = """The equations of motion of a scene's kernel set (flexkane.model), PyDy-style.

    M(q) udot = f(t, q, u),  qdot = kinematics(q, u),  x = [q, u]

q and u are in the set's order (coordinates, speeds: the elastic coordinates first, then xs, ys,
theta; the speeds q1d..., q2d..., v1, v2, w3 with v1, v2 in frame A). All on the generated
kernels:
    mass(q)            M, an (n, n) array
    forcing(t, q, u)   f, n values (the scene's loads at t)
    kinematics(q, u)   qdot, n values
    rhs(t, x)          dx/dt, 2n values: hand it to scipy.integrate.solve_ivp
    initial_state()    x at t = 0 from the scene
    outputs(t, x)      dict of the history's columns (tip_lateral, theta, energy, ...) at x, or
                       at each column of a (2n, m) array (solve_ivp's sol.y)
A singular M(q) or a kernel without a value raises FloatingPointError. Attributes: n, model,
method, coordinates, speeds, loads, t_end, interval, rtol, atol (the scene's)."""


_BARE_KEY = _re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(key):
    if not isinstance(key, str):
        raise ValueError(f"scene: keys must be strings; got {key!r}")
    return key if _BARE_KEY.match(key) else _json.dumps(key)


def _toml_value(value, where):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, _numbers.Integral):
        return str(int(value))
    if isinstance(value, _numbers.Real):
        v = float(value)
        if _math.isnan(v):
            return "nan"
        if _math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return _json.dumps(value)  # JSON's escapes are TOML basic-string escapes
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
        # Bounded as the scene reader bounds a file's keys (issue 30: a 2000-deep dict raised
        # RecursionError; the reader refuses more than 32 levels).
        if len(path) > 32:
            raise ValueError(f"scene: tables nested {len(path)} levels deep at {'.'.join(map(str, path[:4]))}...; "
                             "expected at most 32 (a scene's keys are a few levels deep)")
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


def _origin():
    """Where a dict scene comes from, as a scene file's directory is a file's: the directory of
    the Python file that called flexkane (a script moves with its kernel sets), else (an
    interactive session, python -c, a notebook) the working directory."""
    frame = _sys._getframe(1)
    while frame is not None and frame.f_globals.get("__name__", "").partition(".")[0] == __name__:
        frame = frame.f_back
    file = frame.f_globals.get("__file__") if frame is not None else None
    return _os.path.dirname(_os.path.abspath(file)) if file else _os.getcwd()


def _with_origin(scene):
    """A dict scene whose relative model.kernel is resolved against its origin (_origin), as a
    scene file's is against the file's directory."""
    model = scene.get("model")
    kernel = model.get("kernel") if isinstance(model, dict) else None
    if isinstance(kernel, _os.PathLike):
        kernel = _os.fspath(kernel)
    if not isinstance(kernel, str) or not kernel or _os.path.isabs(kernel):
        return scene
    return dict(scene, model=dict(model, kernel=_os.path.join(_origin(), kernel)))


def _scene_source(scene):
    """(text or path, is_path, name for messages)."""
    if isinstance(scene, dict):
        return scene_toml(_with_origin(scene)), False, "<dict>"
    if isinstance(scene, _os.PathLike):
        return _os.fspath(scene), True, _os.fspath(scene)
    if isinstance(scene, str):
        if _os.path.exists(scene) or ("\n" not in scene and "=" not in scene):
            return scene, True, scene
        return scene, False, "<string>"
    raise ValueError(f"scene: expected a path, a TOML string or a dict; got {type(scene).__name__}")


def _paths(keywords, *names):
    for name in names:
        if isinstance(keywords.get(name), _os.PathLike):
            keywords[name] = _os.fspath(keywords[name])


def simulate(scene, out=None, **settings):
    """Integrates a scene, as `flexkane simulate` does.

    scene: a path to a scene file, the TOML text of one, or a dict of its tables. A relative
      model.kernel is resolved against the scene file's directory, a dict's against the
      directory of the Python file that calls simulate (else the working directory).
    settings, the command line's flags by their Python names:
      method: "present", "present-sym", "classical", "consistent", "nonlinear", "fe", or
        "auto" (the cheapest modal model within tol, as --method auto)
      stretch, bending: mode counts; modes: "auto" (the smallest mode set within tol, then the
        stretch treatment and the stepper unless given, as --modes auto); tol: their tolerance
        (m, default 1e-3); stretch_treatment: "dynamic" or "quasi-static"
      rtol, atol; stepper: "auto", "rkf45", "rkck", "rk8pd", "rk4imp", "msbdf", "bsimp", "sdirk4",
        "generalized-alpha" (step: its fixed step in s, 0 adaptive; rho_infinity in [0, 1]);
      mass_solve: "auto", "structured", "lu", "cholesky"
      elements, fe_step (s), fe_scheme ("generalized-alpha", "energy-momentum"): the FE's
      t_end (s)
      kernel: a directory that generate() wrote (compiled into the cache); its set decides the
        method and the mode counts (a method, stretch or bending that says otherwise is refused)
      dense_output: "auto", "cubic", "quintic", "extended" or "off"; measure_interpolation: bool
      shape: bool, the deformed beam at every sample (Result.shape)
      set: a dict of any scene keys and values, e.g. set={"loads.torque.max": 30.0}
    out: a directory to write history.csv and summary.json into (none by default), checked
      first.

    Returns a Result; a failed integration is a Result with ok False, not an exception. Raises
    ValueError for bad input, before any work, with the command line's message naming the
    keyword. Ctrl-C ends the run at its next step and raises KeyboardInterrupt whose `result` is
    the Result so far (status "interrupted"; written to out as well).
    """
    text, is_path, name = _scene_source(scene)
    _paths(settings, "kernel")
    raw = _flexkane.simulate(text, is_path, name, settings, "" if out is None else _os.fspath(out))
    result = Result(raw)
    if raw["interruption"] is not None:
        exc = raw["interruption"]
        exc.result = result
        raise exc
    return result


def model(scene, **settings):
    """The equations of motion of a scene's kernel set, for your own integrator (a Model:
    mass(q), forcing(t, q, u), kinematics(q, u), rhs(t, x), initial_state(), outputs(t, x)).

    scene and settings as simulate()'s that decide the model: method (a modal one), stretch,
    bending, t_end, the loads through set={...}, kernel. The model is free flight with every
    coordinate integrated (no prescribed motion, stretch_treatment dynamic). Raises ValueError
    for bad input.

        m = flexkane.model("scenes/problem2.toml")
        sol = scipy.integrate.solve_ivp(m.rhs, (0, m.t_end), m.initial_state(), rtol=1e-8, atol=1e-10)
        tip = m.outputs(sol.t, sol.y)["tip_lateral"]
    """
    text, is_path, name = _scene_source(scene)
    _paths(settings, "kernel")
    return _flexkane.model(text, is_path, name, settings)


def kernels():
    """The shipped kernel sets: dicts with model, variant, stretch, bending, n, coordinates,
    speeds, loads, parameters, constants, generator_version, model_hash."""
    return _flexkane.kernels()


def _whole(name, value, lo, hi, what):
    """A mode count as the command line reads --stretch and --bending: a whole number in range."""
    if isinstance(value, bool) or not isinstance(value, _numbers.Integral):
        raise ValueError(f"{name}: expected a whole number; got {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{name}: expected {what}, {lo}..{hi}; got {value}")
    return int(value)


def generate(variant="present", stretch=2, bending=3, loads="all", out=None):
    """Derives a model by Kane's method and writes its kernel set (fk_<model>.cpp and its
    header fk_<model>.h) into the directory out, as `flexkane generate` does; returns the report
    line (the written file first). variant: present, present-sym, classical, consistent or
    nonlinear; stretch 0..40 and bending 1..40 modes; loads: "all", "none" or comma-separated T,
    Ra, Rn. Raises ValueError for a bad model."""
    stretch = _whole("stretch", stretch, 0, _flexkane.max_modes, "stretch modes mu1")
    bending = _whole("bending", bending, 1, _flexkane.max_modes, "bending modes mu2")
    if not _flexkane.has_generator:
        raise RuntimeError("this flexkane was built without the generator (GiNaC)")
    if out is None:
        raise ValueError("out: required; expected the directory to write the kernel set into")
    if not isinstance(variant, str) or not isinstance(loads, str):
        raise ValueError(f"variant, loads: expected strings; got {variant!r}, {loads!r}")
    return _flexkane.generate(variant, stretch, bending, loads, _os.fspath(out))


def stability(load, **options):
    """A stability sweep over (load maximum, eta), as `flexkane stability` does (paper
    Figs. 11-13). load: "torque", "axial" or "lateral". options: the command line's by their
    Python names (method, stretch, bending, grid, grid_load, grid_eta, load_max, eta_min,
    eta_max, tol, settle, at, direction, theta0, rtol, elements, fe_step, fe_scheme, threads),
    bisect (default True), mechanism (the mechanism runs, default False), out (a directory to
    write cells.csv and boundary.csv into) and charts (with out, default False).
    Returns a StabilityResult; raises ValueError for bad options; Ctrl-C raises
    KeyboardInterrupt (a sweep keeps no partial result)."""
    _paths(options, "out")
    return StabilityResult(_flexkane.stability(load, options))


# Linear models (issue 26, docs/linear.md): flexkane.linearize, in flexkane/linear.py.
from .linear import LinearModel, linearize  # noqa: E402

__all__ += ["linearize", "LinearModel"]
