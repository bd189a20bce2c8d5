"""The Python package as a library (issue 28; issue 30's Python cases): Ctrl-C, every setting of
the command line by its Python name plus set= for any scene key, checked before any work with the
command line's messages naming the keyword, results with units, and the model functions on the
generated kernels (PyDy-style) against simulate(). Run by ctest as python_module."""
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import flexkane

SCENES = os.environ.get("FLEXKANE_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "scenes"))
EXE = os.environ.get("FLEXKANE_EXE", "flexkane")
P2 = os.path.join(SCENES, "problem2.toml")
P1C2 = os.path.join(SCENES, "problem1_case2.toml")


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def same_message(python_error, cli_stderr, flag, keyword):
    """The command line's message with its flag named by the Python keyword."""
    assert cli_stderr.strip() == "flexkane: " + str(python_error).replace(keyword, flag, 1)


@pytest.mark.parametrize("method", ["fe", "present"])
def test_ctrl_c_raises_keyboard_interrupt_with_the_partial_result(tmp_path, method):
    # Issue 28 item 1 / issue 30 item 7: SIGINT one second into a run that would take minutes.
    script = textwrap.dedent(f"""
        import os, signal, sys, threading, json
        import flexkane
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            flexkane.simulate({P2!r}, method={method!r}, t_end=3000.0, set={{"output.interval": 0.1}}, out={str(tmp_path / "run")!r})
        except KeyboardInterrupt as e:
            r = e.result
            print(json.dumps({{"status": r.summary["status"], "t_reached": r.summary["t_reached"],
                               "samples": len(r.history["t"]), "failure": r.failure}}))
            sys.exit(0)
        sys.exit("no KeyboardInterrupt")
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    import json
    r = json.loads(p.stdout)
    assert r["status"] == "interrupted" and r["failure"] == "interrupted"
    assert 0 < r["t_reached"] < 3000 and r["samples"] > 1
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["signal"] == "SIGINT"


def test_ctrl_c_in_modes_auto_keeps_a_run_of_the_method_asked(tmp_path):
    # Issue 25: modes="auto" goes through the command line's choose_model. Ctrl-C during its
    # reference (nonlinear 3x5 at 5 ms over 10 000 s: seconds) keeps present's first trial (0x1 at
    # 40 ms, about 0.1 s), whole; the summary names present and says which run was stopped.
    script = textwrap.dedent(f"""
        import os, signal, sys, threading, json
        import flexkane
        threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            flexkane.simulate({P2!r}, method="present", modes="auto", tol=1e-9, t_end=10000.0,
                              set={{"output.interval": 1.0}}, out={str(tmp_path / "run")!r})
        except KeyboardInterrupt as e:
            r = e.result
            print(json.dumps({{"summary": r.summary, "samples": len(r.history["t"])}}))
            sys.exit(0)
        sys.exit("no KeyboardInterrupt")
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    import json
    r = json.loads(p.stdout)
    s = r["summary"]
    sel = s["mode_selection"]
    assert s["status"] == "interrupted" and s["signal"] == "SIGINT", s
    assert s["method"] == "present" and sel["interrupted"], sel
    assert sel["kept_run"]["method"] == "present" and sel["kept_run"]["set"] == "0x1", sel
    assert r["samples"] > 1
    if not sel["kept_run"]["stopped"]:  # the signal came in the reference (a machine not too slow)
        assert sel["stopped_run"]["role"] == "reference" and sel["stopped_run"]["method"] == "nonlinear", sel
        assert s["t_reached"] == 10000.0 and r["samples"] == 10001
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert written["method"] == "present" and written["mode_selection"]["kept_run"] == sel["kept_run"]


def test_a_run_after_an_interrupt_starts_clean():
    r = flexkane.simulate(P2, t_end=0.1)
    assert r.ok and r.summary["status"] == "ok"


def test_out_is_checked_first_and_named():
    # Issue 28 item 2: the command line refuses this path up front with exit 2; so does Python,
    # before the scene or any other keyword is looked at.
    bad = os.path.join(P2, "x")
    with pytest.raises(ValueError) as e:
        flexkane.simulate(P2, out=bad, rtoll=1)
    assert str(e.value).startswith("out: ") and "not a directory" in str(e.value)
    p = cli("simulate", P2, "--out", bad)
    assert p.returncode == 2
    same_message(e.value, p.stderr, "--out", "out")


@pytest.mark.parametrize("keyword,flag,value,text", [
    ("t_end", "--t-end", -1.0, "-1"),
    ("rtol", "--rtol", 0.0, "0"),
    ("atol", "--atol", -1e-3, "-0.001"),
    ("bending", "--bending", 41, "41"),
    ("stepper", "--stepper", "euler", "euler"),
    ("fe_scheme", "--fe-scheme", "leapfrog", "leapfrog"),
    ("rho_infinity", "--rho-infinity", 1.5, "1.5"),
    ("step", "--step", -1e-3, "-0.001"),
])
def test_range_errors_are_the_command_lines_naming_the_keyword(tmp_path, keyword, flag, value, text):
    # Issue 28 item 4: range errors named command-line flags, type errors keywords.
    with pytest.raises(ValueError) as e:
        flexkane.simulate(P2, **{keyword: value})
    assert str(e.value).startswith(keyword + ": "), str(e.value)
    p = cli("simulate", P2, flag, text, "--out", str(tmp_path / "never"))
    assert p.returncode == 2
    same_message(e.value, p.stderr, flag, keyword)


def test_type_errors_name_the_keyword_and_show_the_value():
    with pytest.raises(ValueError, match=r"^bending: expected a whole number; got '3'$"):
        flexkane.simulate(P2, bending="3")
    with pytest.raises(ValueError, match=r"^stretch: expected a whole number; got True$"):
        flexkane.simulate(P2, stretch=True)
    with pytest.raises(ValueError, match=r"^rtol: expected a number; got '1e-6'$"):
        flexkane.simulate(P2, rtol="1e-6")
    with pytest.raises(ValueError, match=r"^stretch: expected a whole number of at most 64 bits"):
        flexkane.simulate(P2, stretch=2**70)
    with pytest.raises(ValueError, match="unknown keyword 'rtoll'"):
        flexkane.simulate(P2, rtoll=1e-6)


def test_generalized_alpha_by_its_python_names():
    # docs/stepper_choice.md "generalized-alpha": stepper, step and rho_infinity as keywords; a
    # fixed step of 2 ms over 0.5 s is 250 steps.
    r = flexkane.simulate(P2, t_end=0.5, stepper="generalized-alpha", step=2e-3, rho_infinity=0.6)
    assert r.ok, r.reason
    assert r.summary["stepper"] == "generalized-alpha"
    assert r.summary["steps"] == 250
    with pytest.raises(ValueError, match=r"^step: a fixed step is for stepper"):
        flexkane.simulate(P2, t_end=0.5, stepper="rk8pd", step=2e-3)


def test_every_setting_of_the_command_line_by_its_python_name(tmp_path):
    # Issue 28 item 3: atol, dense_output, measure_interpolation and shape were missing.
    r = flexkane.simulate(P2, t_end=0.5, atol=1e-9, rtol=1e-7, stepper="rk8pd", mass_solve="lu",
                          dense_output="cubic", measure_interpolation=True, shape=True)
    assert r.ok, r.reason
    s = r.summary
    assert (s["atol"], s["rtol"], s["stepper"], s["mass_solve"], s["dense_output"]) == (1e-9, 1e-7, "rk8pd", "lu", "cubic Hermite")
    assert s["interpolation_error"]["samples"] > 0
    assert r.shape.shape == (len(r.history["t"]), 21, 2)
    # The left end of the drawn beam is the history's left end.
    np.testing.assert_allclose(r.shape[:, 0, 0], r.history["x_left"], rtol=0, atol=1e-12)
    # The same as the command line's.
    p = cli("simulate", P2, "--t-end", "0.5", "--atol", "1e-9", "--rtol", "1e-7", "--stepper", "rk8pd",
            "--mass-solve", "lu", "--dense-output", "cubic", "--out", str(tmp_path / "cli"), "--quiet")
    assert p.returncode == 0, p.stderr
    cli_tip = np.genfromtxt(tmp_path / "cli" / "history.csv", delimiter=",", names=True)["tip_lateral"]
    np.testing.assert_allclose(r.history["tip_lateral"], cli_tip, rtol=1e-9, atol=1e-12)
    # Issue 25 part 3: method="auto" is the command line's choice, generalized-alpha at a fixed
    # step from tol among its candidates (docs/stepper_choice.md "generalized-alpha under auto").
    a = flexkane.simulate(P1C2, t_end=2.0, method="auto", tol=1e-2)
    m = a.summary["method_selection"]
    assert any(c["stepper"] == "generalized-alpha" and "fixed_step" in c for c in m["candidates"]), m
    assert a.summary["stepper"] == m["chosen"]["stepper"] and m["cpu_s"] > 0
    with pytest.raises(ValueError, match="^dense_output: expected auto, cubic"):
        flexkane.simulate(P2, dense_output="linear")
    with pytest.raises(ValueError, match="^shape: expected True or False; got 1$"):
        flexkane.simulate(P2, shape=1)


def test_modes_and_method_auto_as_the_command_line(tmp_path):
    # Issue 28 item 3: modes="auto", method="auto" and tol= are --modes auto, --method auto, --tol.
    r = flexkane.simulate(P1C2, t_end=2.0, modes="auto", tol=1e-2)
    assert r.ok, r.reason
    p = cli("simulate", P1C2, "--t-end", "2", "--modes", "auto", "--tol", "1e-2", "--out", str(tmp_path / "cli"), "--quiet")
    assert p.returncode == 0, p.stderr
    import json
    j = json.loads((tmp_path / "cli" / "summary.json").read_text())
    chosen = lambda s: (s["model"], s["stretch_treatment"], s["stepper"], s["mode_selection"]["tol_m"])
    assert chosen(r.summary) == chosen(j)
    cli_tip = np.genfromtxt(tmp_path / "cli" / "history.csv", delimiter=",", names=True)["tip_lateral"]
    np.testing.assert_allclose(r.history["tip_lateral"], cli_tip, rtol=1e-9, atol=1e-12)
    # Issue 25 part 3: method="auto" is the command line's choice, generalized-alpha at a fixed
    # step from tol among its candidates (docs/stepper_choice.md "generalized-alpha under auto").
    a = flexkane.simulate(P1C2, t_end=2.0, method="auto", tol=1e-2)
    m = a.summary["method_selection"]
    assert any(c["stepper"] == "generalized-alpha" and "fixed_step" in c for c in m["candidates"]), m
    assert a.summary["stepper"] == m["chosen"]["stepper"] and m["cpu_s"] > 0
    # The same checks as the command line's, naming the keyword.
    with pytest.raises(ValueError) as e:
        flexkane.simulate(P1C2, modes="auto", tol=-1.0)
    p = cli("simulate", P1C2, "--modes", "auto", "--tol", "-1", "--out", str(tmp_path / "never"))
    same_message(e.value, p.stderr.replace("got -1", "got -1.0"), "--tol", "tol")
    with pytest.raises(ValueError, match="^tol: is the tolerance of"):
        flexkane.simulate(P1C2, tol=1e-3)
    with pytest.raises(ValueError, match='^modes: expected "auto"'):
        flexkane.simulate(P1C2, modes="all")
    with pytest.raises(ValueError, match="^method: auto chooses the model and its mode set; it cannot go with stretch$"):
        flexkane.simulate(P1C2, method="auto", stretch=2)
    with pytest.raises(ValueError, match="^modes: auto chooses the mode set of a modal method; it cannot go with method fe$"):
        flexkane.simulate(P1C2, method="fe", modes="auto")
    assert not (tmp_path / "never").exists()


def test_a_dict_scenes_kernel_is_relative_to_its_origin(tmp_path):
    # Issue 28 item 10: a dict scene's model.kernel, like a scene file's, moves with where the
    # scene is written: the directory of the Python file that calls simulate, not the working
    # directory.
    kdir = tmp_path / "project" / "kernels"
    p = cli("generate", "--variant", "present", "--stretch", "1", "--bending", "2", "--loads", "T", "--out", str(kdir),
            "--quiet")
    assert p.returncode == 0, p.stderr
    script = tmp_path / "project" / "sweep.py"
    script.write_text(textwrap.dedent(f"""
        import tomllib, flexkane
        scene = tomllib.load(open({P1C2!r}, "rb"))
        scene["model"] = {{"kernel": "kernels"}}
        print(flexkane.simulate(scene, t_end=0.2).summary["model"])
        """))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    p = subprocess.run([sys.executable, str(script)], cwd=elsewhere, capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == "present_1x2_T", p.stderr
    # Interactively (no file), the working directory is the origin.
    p = subprocess.run([sys.executable, "-c", script.read_text()], cwd=tmp_path / "project", capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == "present_1x2_T", p.stderr
    p = subprocess.run([sys.executable, "-c", script.read_text()], cwd=elsewhere, capture_output=True, text=True)
    assert p.returncode != 0 and "model.kernel" in p.stderr, p.stderr


def test_set_takes_any_scene_key(tmp_path):
    # A sweep over a load's amplitude without one TOML file per run.
    lower = tmp_path / "lower.toml"
    lower.write_text(open(P2).read().replace("max = 40.0", "max = 30.0"))
    from_file = flexkane.simulate(str(lower), t_end=2.5)
    from_set = flexkane.simulate(P2, t_end=2.5, set={"loads.torque.max": 30.0})
    np.testing.assert_array_equal(from_set.history["tip_lateral"], from_file.history["tip_lateral"])
    assert not np.array_equal(from_set.history["tip_lateral"], flexkane.simulate(P2, t_end=2.5).history["tip_lateral"])
    # Checked as the file's values are, the message naming the key as set gave it.
    with pytest.raises(ValueError, match=r"^set\['loads.torque.max'\]: "):
        flexkane.simulate(P2, set={"loads.torque.max": "thirty"})
    with pytest.raises(ValueError, match=r"set\['integrator.rtoll'\]|integrator.rtoll"):
        flexkane.simulate(P2, set={"integrator.rtoll": 1e-6})
    with pytest.raises(ValueError, match=r"^set\['output.t_end'\]: "):
        flexkane.simulate(P2, set={"output.t_end": -1.0})
    with pytest.raises(ValueError, match="^set: expected a dict"):
        flexkane.simulate(P2, set=[("output.t_end", 1.0)])
    with pytest.raises(ValueError, match=r"^set\['loads.torque.max'\]: expected a number, a string or a boolean"):
        flexkane.simulate(P2, set={"loads.torque.max": [30.0]})


def test_an_empty_kernel_is_refused_as_the_command_line_does(tmp_path):
    # Issue 30: kernel="" ran the shipped kernels.
    with pytest.raises(ValueError, match="^kernel: expected a kernel set's directory"):
        flexkane.simulate(P2, kernel="")
    with pytest.raises(ValueError, match="^kernel: expected a kernel set's directory"):
        flexkane.simulate(P2, kernel=tmp_path / "absent")
    p = cli("simulate", P2, "--kernel", "", "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and "--kernel" in p.stderr


@pytest.mark.parametrize("stretch,message", [
    (2.7, "stretch: expected a whole number; got 2.7"),
    (True, "stretch: expected a whole number; got True"),
    (2**40, "stretch: expected stretch modes mu1, 0..40; got 1099511627776"),
    (-1, "stretch: expected stretch modes mu1, 0..40; got -1"),
])
def test_generate_checks_the_mode_counts(tmp_path, stretch, message):
    # Issue 30: 2.7 generated 2 stretch modes, 2**40 raised TypeError, True was 1.
    with pytest.raises(ValueError) as e:
        flexkane.generate("present", stretch, 2, out=tmp_path / "k")
    assert str(e.value) == message
    assert not (tmp_path / "k").exists()


def test_results_carry_units_and_a_dataframe_view():
    r = flexkane.simulate(P2, t_end=0.2)
    assert r.units["t"] == "s" and r.units["tip_lateral"] == "m" and r.units["theta"] == "rad"
    assert r.units["energy"] == "J" and set(r.units) == set(r.columns)
    assert all(r.units[c] for c in r.columns), "every column has a unit"
    pandas = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pandas.DataFrame) and list(df.columns) == r.columns
    np.testing.assert_array_equal(df["tip_lateral"].to_numpy(), r.history["tip_lateral"])
    assert df.attrs["units"]["tip_lateral"] == "m" and df.attrs["summary"]["method"] == "present"


def test_a_clean_dir_and_up_to_date_help():
    names = set(dir(flexkane))
    assert not names & {"json", "os", "re", "math", "numbers", "_flexkane"}, names
    assert {"simulate", "model", "generate", "kernels", "stability", "Result", "Model"} <= names
    for method in ("present", "present-sym", "classical", "consistent", "nonlinear", "fe"):
        assert f'"{method}"' in flexkane.simulate.__doc__, method
    for keyword in ("atol", "dense_output", "measure_interpolation", "shape", "set=", "kernel", "KeyboardInterrupt"):
        assert keyword in flexkane.simulate.__doc__, keyword


def test_model_functions_are_the_runs_equations():
    m = flexkane.model(P2, t_end=1.0)
    assert m.n == 8 and m.coordinates[-3:] == ["xs", "ys", "theta"] and m.model == "present_2x3_TRn"
    x = m.initial_state()
    assert x.shape == (16,) and x[7] == pytest.approx(0.9272952180016122)  # theta0 = atan2(8, 6)
    x = x.copy()
    x[:5] = [1e-5, -2e-5, 1e-3, -5e-4, 2e-4]
    x[15] = 0.4
    q, u = x[:8], x[8:]
    M, f = m.mass(q), m.forcing(1.0, q, u)
    assert M.shape == (8, 8) and f.shape == (8,)
    dx = m.rhs(1.0, x)
    np.testing.assert_allclose(dx[:8], m.kinematics(q, u), rtol=0, atol=0)
    np.testing.assert_allclose(M @ dx[8:], f, rtol=1e-9, atol=1e-9 * np.abs(f).max())
    # The symmetric variant's M is the Gram matrix int rho v_r . v_s: symmetric.
    ms = flexkane.model(P2, method="present-sym")
    Ms = ms.mass(q)
    np.testing.assert_allclose(Ms, Ms.T, rtol=0, atol=1e-12 * np.abs(Ms).max())
    out = m.outputs(1.0, x)
    assert {"x_left", "y_left", "theta", "tip_lateral", "tip_axial", "energy"} <= set(out)
    assert out["theta"] == x[7]
    with pytest.raises(ValueError, match="^q: expected 8 values"):
        m.mass(np.zeros(5))
    with pytest.raises(ValueError, match="method fe has no kernel set"):
        flexkane.model(P2, method="fe")


def test_model_functions_with_solve_ivp_give_simulates_history():
    # The example of docs/python.md: scipy's integrator on the generated kernels reproduces
    # simulate() (the same equations, another integrator) to its tolerance.
    integrate = pytest.importorskip("scipy.integrate")
    m = flexkane.model(P2, t_end=4.0)
    r = flexkane.simulate(P2, t_end=4.0)
    t = r.history["t"]
    sol = integrate.solve_ivp(m.rhs, (0.0, 4.0), m.initial_state(), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12)
    assert sol.success, sol.message
    out = m.outputs(sol.t, sol.y)
    peak = np.abs(r.history["tip_lateral"]).max()
    assert peak > 0.1
    np.testing.assert_allclose(out["tip_lateral"], r.history["tip_lateral"], rtol=0, atol=1e-6 * peak)
    np.testing.assert_allclose(out["theta"], r.history["theta"], rtol=0, atol=1e-6)
