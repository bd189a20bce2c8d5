"""Hostile scenes through the Python module (issue 30 item 1), beside the command line's
tests/integration/test_bad_input.cpp: deep keys in a TOML text and deep dicts are refused with
ValueError naming the depth, not a crash (SIGSEGV) or RecursionError."""
import math
import os

import pytest

import flexkane

SCENES = os.environ.get("FLEXKANE_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "scenes"))


def test_a_key_50000_levels_deep_is_refused():
    with pytest.raises(ValueError, match="keys nested 50000 levels deep; expected at most 32"):
        flexkane.simulate(".".join(["x"] * 50000) + " = 1\n")


def test_a_dict_2000_levels_deep_is_refused():
    scene = {"beam": {"rho": 1.0, "EA": 1e4, "EI": 500.0, "L": 10.0}}
    d = scene
    for _ in range(2000):
        d["x"] = {}
        d = d["x"]
    with pytest.raises(ValueError, match="tables nested 33 levels deep"):
        flexkane.simulate(scene)


# Issue 25's options (docs/python.md, docs/stepper_choice.md "generalized-alpha"): a keyword that
# would do nothing is refused, as the command line refuses its flag, and a value is echoed as given.
P1C1 = os.path.join(SCENES, "problem1_case1.toml")


@pytest.mark.parametrize("keywords, message", [
    ({"method": "fe", "stepper": "generalized-alpha"}, "^stepper: does nothing with method fe"),
    ({"method": "fe", "mode_family": "static-correction"}, "^mode_family: does nothing with method fe"),
    ({"rho_infinity": 0.4}, "^rho_infinity: a spectral radius is for stepper = \"generalized-alpha\"; got stepper = \"rkf45\""),
    ({"stepper": "generalized-alpha", "rho_infinity": 1.0000001}, r"^rho_infinity: .*\[0, 1\]; got 1\.0000001$"),
    ({"stepper": "generalized-alpha", "step": "0.01"}, "^step: expected a number; got '0.01'"),
    ({"stepper": "generalized-alpha", "rho_infinity": True}, "^rho_infinity: expected a number; got True"),
    ({"stepper": "generalized-alpha", "step": 1.0, "t_end": 0.5}, "^step: expected a fixed step .* at most t_end = 0.5"),
    # the choice replaces the stepper unless stepper= is given (this reached the driver: RuntimeError)
    ({"set": {"integrator.stepper": "generalized-alpha", "integrator.step": 0.01}, "modes": "auto"},
     "^modes: auto chooses the stepper too"),
    ({"set": {"integrator.stepper": "generalized-alpha", "integrator.step": 0.01}, "method": "auto"},
     "^method: auto chooses the stepper too"),
    # one value a key: set= replaced the keyword's quietly (the run took step 0.02)
    ({"stepper": "generalized-alpha", "step": 0.01, "set": {"integrator.step": 0.02}},
     r"^set\['integrator.step'\]: is also given as step=; expected one of them"),
    # a whole number is a number of a real keyword, however large ("a whole number of at most 64 bits")
    ({"stepper": "generalized-alpha", "step": 2**63}, "^step: expected a number of magnitude at most 1e\\+15"),
    ({"stepper": "generalized-alpha", "step": 10**400}, "^step: expected a finite number; got 1000"),
])
def test_generalized_alpha_keywords_are_checked(keywords, message):
    with pytest.raises(ValueError, match=message):
        flexkane.simulate(P1C1, **keywords)


@pytest.mark.parametrize("keyword, value", [("stepper", "generalized-alpha"), ("step", 0.01), ("rho_infinity", 0.5),
                                            ("rtol", 1e-6)])
def test_model_refuses_an_integrators_keywords(keyword, value):
    with pytest.raises(ValueError, match=f"^model: '{keyword}' is a setting of a run"):
        flexkane.model(P1C1, **{keyword: value})


def test_rho_infinity_minus_zero_is_zero():
    # -0 is in [0, 1] and is 0: summary.json said "rho_infinity": -0.0
    r = flexkane.simulate(P1C1, stepper="generalized-alpha", rho_infinity=-0.0, t_end=0.05)
    assert r.ok
    assert math.copysign(1.0, r.summary["generalized_alpha"]["rho_infinity"]) == 1.0
