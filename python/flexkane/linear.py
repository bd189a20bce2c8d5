"""Linear models of a scene (issue 26, docs/linear.md): flexkane.linearize."""

import json
import os

from . import _flexkane

__all__ = ["linearize", "LinearModel"]


class LinearModel:
    """The linear model x' = A x + B w, y = C x + D w about an operating point, as
    `flexkane linearize` writes it: A, B, C, D (numpy arrays), state_names, input_names,
    output_names (and their units), eigenvalues (complex numpy array, by |lambda|), modes (dicts:
    number, kind, order, eigenvalue, frequency in rad/s and Hz, natural, damping_ratio, and the
    shape: x, lateral, axial), fe_modes (the FE's at a prescribed steady spin), operating_point
    (dict: kind, how, t, omega, state, inputs, residual, iterations) and notes.

    Ready for scipy.signal.StateSpace(m.A, m.B, m.C, m.D) or control.ss(m.A, m.B, m.C, m.D)."""

    def __init__(self, raw):
        for k in ("A", "B", "C", "D", "eigenvalues", "modes", "fe_modes", "method", "model"):
            setattr(self, k, raw[k])
        for k in ("state_names", "state_units", "input_names", "input_units", "output_names", "output_units", "notes"):
            setattr(self, k, list(raw[k]))
        self.operating_point = json.loads(raw["point_json"])

    def __repr__(self):
        return (f"<flexkane.LinearModel {self.model} about {self.operating_point['kind']}: "
                f"{len(self.state_names)} states, {len(self.input_names)} inputs, {len(self.output_names)} outputs>")


def linearize(scene, at=None, steady=False, out=None, **overrides):
    """The linear model of a scene about an operating point, as `flexkane linearize` does.

    scene: a path to a scene file, the TOML text of one, or a dict of its tables.
    at: a time in s of the scene's run (default: its initial state); steady: True for the
      stretched equilibrium under the scene's prescribed constant spin, or a steady free spin.
    overrides: method, stretch, bending, rtol, t_end, elements.
    out: a directory to write linear_model.json, the matrices and the modes into.
    Returns a LinearModel; raises ValueError for bad input (a time outside the run, a steady
    state that does not exist, an unknown method), naming the keyword. method="fe": the FE's own
    linear model (docs/linear.md "The FE's linear model"); elements= sets its element count."""
    from . import _scene_source  # flexkane/__init__.py: path, TOML text or dict

    if not isinstance(steady, bool):
        raise ValueError(f"steady: expected True or False; got {steady!r}")
    if out is not None and not isinstance(out, (str, bytes, os.PathLike)):
        raise ValueError(f"out: expected a directory path; got {out!r}")
    text, is_path, name = _scene_source(scene)
    return LinearModel(_flexkane.linearize(text, is_path, name, at, steady, overrides,
                                           "" if out is None else os.fspath(out)))
