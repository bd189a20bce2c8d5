"""flexkane.linearize (issue 26, docs/linear.md): the linear model as numpy arrays, the same as
the command line's linear_model.npz; bad input raises ValueError naming the keyword."""
import os
import subprocess

import numpy as np
import pytest

import flexkane

SCENES = os.environ.get("FLEXKANE_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "scenes"))
EXE = os.environ.get("FLEXKANE_EXE", "flexkane")
P1C1 = os.path.join(SCENES, "problem1_case1.toml")

SPIN = {
    "beam": {"rho": 1.2, "E": 70.0e9, "S": 4.0e-4, "I": 2.0e-7, "L": 10.0},
    "model": {"method": "present", "stretch": 2, "bending": 3},
    "motion": {"type": "prescribed", "hub_radius": 0.0, "angular_velocity": {"history": "constant", "value": 0.0}},
    "output": {"t_end": 1.0},
}


def test_linearize_returns_matrices_names_and_eigenvalues(tmp_path):
    m = flexkane.linearize(P1C1, at=2.0)
    assert m.A.shape == (16, 16) and m.B.shape == (16, 1) and m.C.shape == (6, 16) and m.D.shape == (6, 1)
    assert m.state_names[0] == "q1_1" and m.state_names[-1] == "w3"
    assert m.input_names == ["torque"] and m.output_names[0] == "tip_lateral"
    assert m.eigenvalues.dtype == np.complex128 and len(m.eigenvalues) == 16
    # numpy's eigenvalues of A are ours (the elastic ones; the rigid cluster at 0 is defective).
    for lam in np.linalg.eigvals(m.A):
        if abs(lam) > 1.0:
            assert np.min(abs(m.eigenvalues - lam)) < 1e-8 * abs(lam)
    assert m.operating_point["kind"] == "at_time" and m.operating_point["t"] == 2.0
    # The command line writes the same model.
    out = tmp_path / "cli"
    r = subprocess.run([EXE, "linearize", P1C1, "--at", "2", "--quiet", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = np.load(out / "linear_model.npz")
    assert np.array_equal(d["A"], m.A) and np.array_equal(d["B"], m.B)
    assert list(d["output_names"]) == m.output_names


def test_frequencies_at_rest_are_the_cantilevers():
    m = flexkane.linearize(SPIN, steady=True)
    b = SPIN["beam"]
    w0 = np.sqrt(b["E"] * b["I"] / (b["rho"] * b["L"] ** 4))
    chord = [x["frequency"] for x in m.modes if x["kind"] == "chordwise"]
    assert chord[0] == pytest.approx(1.8751040687 ** 2 * w0, rel=1e-8)
    assert m.fe_modes and m.fe_modes[0][0]["frequency"] == pytest.approx(chord[0], rel=1e-4)


def test_bad_input_raises_value_error_naming_the_keyword():
    with pytest.raises(ValueError, match="at"):
        flexkane.linearize(P1C1, at=100.0)
    with pytest.raises(ValueError, match="at: expected a time"):
        flexkane.linearize(P1C1, at="soon")
    with pytest.raises(ValueError, match="steady"):
        flexkane.linearize(P1C1, steady="yes")
    with pytest.raises(ValueError, match="method"):
        flexkane.linearize(P1C1, method="bogus")
    with pytest.raises(ValueError, match="out: expected a directory"):
        flexkane.linearize(P1C1, out=5)
    for bad in (float("nan"), float("inf"), -1.0, True, [1]):
        with pytest.raises(ValueError, match="at"):
            flexkane.linearize(P1C1, at=bad)
    with pytest.raises(ValueError, match="elements"):
        flexkane.linearize(P1C1, method="fe", elements=0)
    with pytest.raises(ValueError, match="unknown keyword"):
        flexkane.linearize(P1C1, frequency=3)


def test_the_fe_linear_model():
    # The FE's own linear model about its state at T (docs/linear.md "The FE's linear model").
    m = flexkane.linearize(P1C1, method="fe", elements=6, at=1.0)
    n = 4 * 7  # dofs of 6 elements, all free in free flight
    assert m.A.shape == (2 * n, 2 * n) and m.B.shape == (2 * n, 1) and m.C.shape == (6, 2 * n)
    assert m.state_names[0] == "x_0" and m.state_names[n] == "x_0_dot"
    mine = sorted(abs(e) for e in m.eigenvalues)
    numpys = sorted(abs(e) for e in np.linalg.eigvals(m.A))
    for a, b in zip(mine[6:14], numpys[6:14]):  # past the rigid motions' cluster
        assert abs(a - b) <= 1e-6 * b
    assert any(mode["kind"] == "chordwise" for mode in m.modes)
