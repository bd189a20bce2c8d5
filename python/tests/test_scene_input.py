"""Hostile scenes through the Python module (issue 30 item 1), beside the command line's
tests/integration/test_bad_input.cpp: deep keys in a TOML text and deep dicts are refused with
ValueError naming the depth, not a crash (SIGSEGV) or RecursionError."""
import pytest

import flexkane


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
