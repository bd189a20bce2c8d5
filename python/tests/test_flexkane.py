"""Tests of the Python module flexkane (issue 14), run by ctest as python_module (label
integration) with PYTHONPATH=build/python. The scenes are the repository's (scenes/, Seo &
Yoo 2002 Problems 1 and 2); the command line they are compared with is the build's flexkane."""
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import flexkane

SCENES = os.environ.get("FLEXKANE_SCENES", os.path.join(os.path.dirname(__file__), "..", "..", "scenes"))
EXE = os.environ.get("FLEXKANE_EXE", "flexkane")
P1C2 = os.path.join(SCENES, "problem1_case2.toml")
P2 = os.path.join(SCENES, "problem2.toml")

# Problem 1's beam (Table 1) with a short torque pulse, as a dict of the scene file's tables.
P1_DICT = {
    "title": "Problem 1 beam, short torque pulse",
    "beam": {"rho": 1.2, "E": 70.0e9, "S": 4.0e-4, "I": 2.0e-7, "L": 10.0},
    "model": {"method": "present", "stretch": 2, "bending": 3},
    "loads": {"torque": {"type": "torque", "at": 0.0, "history": "cosine-pulse", "max": 150.0, "duration": 1.0}},
    "output": {"t_end": 1.0, "interval": 0.01},
}


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def test_simulate_a_path_returns_the_contract_columns_as_arrays():
    r = flexkane.simulate(P1C2, t_end=0.5)
    assert r.ok and r.failure == "" and r.reason == ""
    assert list(r.history)[:6] == ["t", "x_left", "y_left", "theta", "tip_lateral", "tip_axial"]
    t = r.history["t"]
    assert isinstance(t, np.ndarray) and t.dtype == np.float64
    assert len(t) == 51 and t[0] == 0.0 and t[-1] == pytest.approx(0.5)
    assert all(len(v) == len(t) for v in r.history.values())
    assert r.summary["status"] == "ok" and r.summary["method"] == "present"
    assert r.summary["model"] == "present_2x3_T" and r.summary["samples"] == 51


def test_path_toml_string_and_dict_give_the_same_run():
    from_dict = flexkane.simulate(P1_DICT)
    text = flexkane.scene_toml(P1_DICT)
    from_text = flexkane.simulate(text)
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"flexkane-pytest-{os.getpid()}.toml")
    with open(path, "w") as f:
        f.write(text)
    try:
        from_path = flexkane.simulate(path)
    finally:
        os.remove(path)
    assert from_dict.ok and from_dict.summary["steps"] > 0
    for other in (from_text, from_path):
        assert other.columns == from_dict.columns
        for name in from_dict.columns:
            np.testing.assert_array_equal(other.history[name], from_dict.history[name])


def test_the_same_history_as_the_command_line(tmp_path):
    # Same scene, same overrides, same code path: history.csv byte for byte, and the arrays
    # equal to the CSV's 10 significant digits.
    out = tmp_path / "cli"
    p = cli("simulate", P1C2, "--t-end", "0.3", "--stretch", "1", "--bending", "2", "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    r = flexkane.simulate(P1C2, t_end=0.3, stretch=1, bending=2, out=tmp_path / "py")
    assert (tmp_path / "py" / "history.csv").read_bytes() == (out / "history.csv").read_bytes()
    with open(out / "history.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out / "history.csv", delimiter=",", skiprows=1, ndmin=2)
    assert header == r.columns
    for i, name in enumerate(header):
        np.testing.assert_allclose(r.history[name], data[:, i], rtol=6e-10, atol=0, err_msg=name)


def test_overrides_method_fe_and_elements():
    r = flexkane.simulate(P2, method="fe", elements=4, t_end=0.2)
    assert r.ok, r.reason
    assert r.summary["method"] == "fe" and r.summary["elements"] == 4
    assert r.history["t"][-1] == pytest.approx(0.2)


def test_out_writes_history_and_summary(tmp_path):
    r = flexkane.simulate(P2, t_end=0.1, out=tmp_path / "run")
    assert r.ok
    assert (tmp_path / "run" / "history.csv").exists() and (tmp_path / "run" / "summary.json").exists()


def test_bad_scene_raises_value_error_with_the_command_lines_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(open(P2).read().replace("L = 10.0", "L = -10.0"))
    with pytest.raises(ValueError) as e:
        flexkane.simulate(str(bad))
    p = cli("simulate", str(bad), "--out", str(tmp_path / "never"))
    assert p.returncode == 2
    assert p.stderr.strip() == "flexkane: " + str(e.value)
    assert "beam.L" in str(e.value) and str(bad) in str(e.value)
    assert not (tmp_path / "never").exists()


def test_bad_override_raises_value_error_with_the_command_lines_message(tmp_path):
    with pytest.raises(ValueError) as e:
        flexkane.simulate(P2, stepper="euler")
    p = cli("simulate", P2, "--stepper", "euler", "--out", str(tmp_path / "never"))
    assert p.returncode == 2
    # The same message, naming the keyword where the command line names its flag.
    assert str(e.value).startswith("stepper: ")
    assert p.stderr.strip() == "flexkane: " + str(e.value).replace("stepper", "--stepper", 1)


def test_unknown_override_and_wrong_type_raise_value_error():
    with pytest.raises(ValueError, match="unknown keyword 'rtoll'"):
        flexkane.simulate(P2, rtoll=1e-6)
    with pytest.raises(ValueError, match="stretch: expected a whole number"):
        flexkane.simulate(P2, stretch="two")
    with pytest.raises(ValueError, match="expected a path, a TOML string or a dict"):
        flexkane.simulate(42)


def test_mode_family_keyword_is_the_scene_key():
    # docs/scenes.md "mode_family" (issue 25): the end torque asks for its static shape; the keyword
    # is checked as the flag is, and named in the message.
    d = dict(P1_DICT, loads={"torque": dict(P1_DICT["loads"]["torque"], at=10.0)})
    r = flexkane.simulate(d, mode_family="static-correction")
    assert r.ok
    assert r.summary["mode_family"] == "static-correction"
    assert r.summary["mode_family_shapes"][0]["bending_mode"] == 3
    assert flexkane.simulate(P1_DICT, mode_family="static-correction").summary["mode_family"] == "cantilever"
    with pytest.raises(ValueError, match="^mode_family: .*cantilever or static-correction"):
        flexkane.simulate(d, mode_family="free-free")
    with pytest.raises(ValueError, match="^mode_family: .*inside the span"):
        flexkane.simulate(dict(d, loads={"torque": dict(d["loads"]["torque"], at=5.0)}), method="nonlinear",
                          mode_family="static-correction")


def test_a_failed_integration_is_a_result_not_an_exception():
    # Paper Fig. 3: the classical linear method diverges on Problem 1 case 1 (it fails at 3.21 s
    # in the full run); a step budget of 200 makes any method fail fast, with the history kept.
    scene = dict(P1_DICT, integrator={"step_budget": 200})
    r = flexkane.simulate(scene)
    assert not r.ok
    assert r.failure == "step_budget" and "step" in r.reason
    assert r.summary["status"] == "failed" and r.summary["failure"] == "step_budget"
    assert 0 < r.summary["t_reached"] < 1.0
    assert len(r.history["t"]) >= 1


def test_runs_release_the_gil():
    # While a run is in C++, another Python thread must keep running: with the GIL held it
    # could not tick at all until the run returned.
    result = {}
    worker = threading.Thread(target=lambda: result.update(r=flexkane.simulate(P1C2)))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert result["r"].ok
    wall = result["r"].summary["wall_s"]
    assert wall > 0.03, f"a {wall:.3f} s run is too short to tell"
    assert ticks >= 10, f"only {ticks} ticks of 1 ms sleeps during a {wall:.3f} s run"


def test_threads_run_scenes_at_once_with_the_serial_results():
    serial = [flexkane.simulate(P1C2, t_end=0.5, stretch=s, bending=b) for s, b in ((2, 3), (1, 2), (0, 1))]
    threaded = [None] * 3
    threads = [threading.Thread(target=lambda i=i, s=s, b=b: threaded.__setitem__(
        i, flexkane.simulate(P1C2, t_end=0.5, stretch=s, bending=b))) for i, (s, b) in enumerate(((2, 3), (1, 2), (0, 1)))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, threaded):
        np.testing.assert_array_equal(a.history["tip_lateral"], b.history["tip_lateral"])


def test_kernels_lists_the_shipped_sets():
    k = {s["model"]: s for s in flexkane.kernels()}
    p = cli("kernels")
    assert p.returncode == 0
    assert sorted(k) == sorted(line.split()[0] for line in p.stdout.splitlines())
    s = k["present_2x3"]
    assert s["variant"] == "present" and (s["stretch"], s["bending"], s["n"]) == (2, 3, 8)
    assert s["coordinates"][-1] == "theta" and s["speeds"][-1] == "w3"
    assert k["present_2x3_T"]["loads"] == ["T"]


@pytest.mark.skipif(not flexkane._flexkane.has_generator, reason="built without the generator")
def test_generate_writes_the_same_bytes_as_the_command_line(tmp_path):
    report = flexkane.generate("present", 1, 2, loads="T", out=tmp_path / "py")
    assert report.startswith(str(tmp_path / "py" / "fk_present_1x2_T.cpp"))
    p = cli("generate", "--variant", "present", "--stretch", "1", "--bending", "2", "--loads", "T",
            "--out", str(tmp_path / "cli"), "--quiet")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "py" / "fk_present_1x2_T.cpp").read_bytes() == (tmp_path / "cli" / "fk_present_1x2_T.cpp").read_bytes()
    # With its header (issue 28): the same bytes too.
    assert (tmp_path / "py" / "fk_present_1x2_T.h").read_bytes() == (tmp_path / "cli" / "fk_present_1x2_T.h").read_bytes()
    with pytest.raises(ValueError) as e:
        flexkane.generate("present", -1, 2, out=tmp_path / "bad")
    p = cli("generate", "--variant", "present", "--stretch", "-1", "--bending", "2", "--out", str(tmp_path / "bad"))
    assert p.returncode == 2 and p.stderr.strip() == "flexkane generate: " + str(e.value).replace("stretch", "--stretch", 1)


def test_stability_gives_cells_and_boundary_as_arrays(tmp_path):
    # A 3 x 2 torque plane (paper Fig. 11's axes) with the smallest model, without bisection.
    r = flexkane.stability("torque", stretch=0, bending=1, grid_load=3, grid_eta=2, bisect=False, threads=2,
                           out=tmp_path / "st")
    assert len(r.cells["eta"]) == 6 and len(r.boundary["eta"]) == 2
    assert r.cells["ok"].dtype == np.bool_ and r.cells["load"].dtype == np.float64
    np.testing.assert_allclose(sorted(set(r.cells["load"])), [0.8 / 3, 1.6 / 3, 0.8])
    assert r.spec["load"] == "torque" and r.spec["stretch"] == 0
    # The arrays are what boundary.csv holds.
    csv = np.loadtxt(tmp_path / "st" / "boundary.csv", delimiter=",", skiprows=1, ndmin=2)
    np.testing.assert_allclose(csv[:, 0], r.boundary["eta"], rtol=1e-12)
    np.testing.assert_allclose(csv[:, 1], r.boundary["critical_load"], rtol=1e-12, equal_nan=True)
    with pytest.raises(ValueError) as e:
        flexkane.stability("twist")
    p = cli("stability", "--load", "twist", "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and p.stderr.strip() == "flexkane stability: " + str(e.value)


def test_a_generated_kernel_directory_runs_and_must_fit_the_scene(tmp_path):
    # `flexkane generate --out DIR` then `flexkane simulate --kernel DIR` (issue 14): compiled into
    # the cache, checked against the scene, the same run as the shipped set of the same model.
    kdir = tmp_path / "kernels"
    p = cli("generate", "--variant", "present", "--stretch", "1", "--bending", "2", "--loads", "T", "--out", str(kdir),
            "--quiet")
    assert p.returncode == 0, p.stderr
    out = tmp_path / "run"
    p = cli("simulate", P1C2, "--kernel", str(kdir), "--stretch", "1", "--bending", "2", "--t-end", "0.5",
            "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    r = flexkane.simulate(P1C2, kernel=kdir, stretch=1, bending=2, t_end=0.5)
    assert r.ok and r.summary["kernel"] == "directory" and r.summary["model"] == "present_1x2_T"
    assert (out / "history.csv").exists()
    shipped = flexkane.simulate(P1C2, stretch=1, bending=2, t_end=0.5)  # present_1x2_T is not shipped: the all-loads set
    assert shipped.summary["kernel"] == "shipped"
    np.testing.assert_allclose(r.history["tip_lateral"], shipped.history["tip_lateral"], rtol=1e-7, atol=1e-12)
    # The same set named by the scene itself: [model] kernel, relative to the scene file.
    text = open(P1C2).read().replace("stretch = 2 ", "stretch = 1 ").replace("bending = 3", 'bending = 2\nkernel = "kernels"')
    own = tmp_path / "own_kernel.toml"
    own.write_text(text)
    p = cli("simulate", str(own), "--t-end", "0.5", "--out", str(tmp_path / "own"), "--quiet")
    assert p.returncode == 0, p.stderr
    j = json.loads((tmp_path / "own" / "summary.json").read_text())
    assert j["kernel"] == "directory" and j["kernel_directory"] == str(kdir)
    own_history = np.genfromtxt(tmp_path / "own" / "history.csv", delimiter=",", names=True)
    # history.csv holds ten significant digits.
    np.testing.assert_allclose(own_history["tip_lateral"], r.history["tip_lateral"], rtol=1e-9, atol=1e-12)
    # A kernel set is a modal model: with method fe the scene is refused, naming the key.
    p = cli("simulate", str(own), "--method", "fe", "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and "model.kernel" in p.stderr, p.stderr
    (tmp_path / "own_bad.toml").write_text(text.replace('kernel = "kernels"', 'kernel = ""'))
    p = cli("simulate", str(tmp_path / "own_bad.toml"), "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and "model.kernel" in p.stderr, p.stderr
    # Issue 28 item 10: the set decides the method and the mode counts; the scene file's 2x3
    # gives way to --kernel as to any flag. A flag or keyword that says otherwise is refused by
    # both, naming it, nothing written.
    p = cli("simulate", P1C2, "--kernel", str(kdir), "--t-end", "0.5", "--out", str(tmp_path / "taken"), "--quiet")
    assert p.returncode == 0, p.stderr
    taken = json.loads((tmp_path / "taken" / "summary.json").read_text())
    assert (taken["model"], taken["stretch_modes"], taken["bending_modes"]) == ("present_1x2_T", 1, 2), taken
    assert flexkane.simulate(P1C2, kernel=kdir, t_end=0.5).summary["model"] == "present_1x2_T"
    with pytest.raises(ValueError) as e:
        flexkane.simulate(P1C2, kernel=kdir, bending=3)
    assert str(e.value) == ("bending: the kernel set " + str(kdir) + " is present 1x2; this gives 3 bending modes "
                            "(leave it out: the set decides the method and the mode counts)")
    p = cli("simulate", P1C2, "--kernel", str(kdir), "--bending", "3", "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and p.stderr.strip() == "flexkane: " + str(e.value).replace("bending", "--bending", 1)
    p = cli("simulate", P1C2, "--kernel", str(kdir), "--method", "classical", "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and p.stderr.startswith("flexkane: --method: the kernel set"), p.stderr
    assert not (tmp_path / "never").exists()
    # In the scene file itself, model.kernel with other mode counts is refused at their line; with
    # none, the set's are taken.
    (tmp_path / "own_2x3.toml").write_text(text.replace("stretch = 1 ", "stretch = 2 "))
    p = cli("simulate", str(tmp_path / "own_2x3.toml"), "--out", str(tmp_path / "never"))
    assert p.returncode == 2 and "model.stretch" in p.stderr and "is present 1x2" in p.stderr, p.stderr
    (tmp_path / "own_none.toml").write_text(text.replace("stretch = 1 ", "").replace("bending = 2\n", "\n"))
    assert flexkane.simulate(str(tmp_path / "own_none.toml"), t_end=0.5).summary["model"] == "present_1x2_T"
    # Problem 2 has a force along n1: a torque-only set lacks its load term.
    with pytest.raises(ValueError, match="lacks the load terms Rn"):
        flexkane.simulate(P2, kernel=kdir, stretch=1, bending=2)
    with pytest.raises(ValueError, match="expected one fk_<model>.cpp"):
        flexkane.simulate(P1C2, kernel=tmp_path, stretch=1, bending=2)


def test_a_generated_set_under_a_shipped_name_runs_its_own_code(tmp_path):
    # `--kernel DIR` with a set that has a shipped set's name (present_2x3_T): the loaded library
    # must call its own functions, not the shipped ones that the program already holds under the
    # same symbols (issue 14). The copy is edited to add 1 m to its tip output, so it must differ.
    kdir = tmp_path / "kernels"
    p = cli("generate", "--variant", "present", "--stretch", "2", "--bending", "3", "--loads", "T", "--out", str(kdir),
            "--quiet")
    assert p.returncode == 0, p.stderr
    src = kdir / "fk_present_2x3_T.cpp"
    text = src.read_text()
    start = text.index("int fk_present_2x3_T_outputs(")
    end = text.index("\n  return ", start) + 1
    src.write_text(text[:end] + "  out[FK_OUTPUT_TIP_LATERAL] += 1.0;\n" + text[end:])
    # The command line links the shipped kernels into its global scope (the Python module does
    # not): both must run the edited copy.
    p = cli("simulate", P1C2, "--kernel", str(kdir), "--t-end", "0.2", "--out", str(tmp_path / "own"), "--quiet")
    assert p.returncode == 0, p.stderr
    cli_own = np.genfromtxt(tmp_path / "own" / "history.csv", delimiter=",", names=True)
    own = flexkane.simulate(P1C2, kernel=kdir, t_end=0.2)
    shipped = flexkane.simulate(P1C2, t_end=0.2)
    assert own.ok and shipped.ok and own.summary["kernel"] == "directory" and shipped.summary["kernel"] == "shipped"
    np.testing.assert_allclose(own.history["tip_lateral"] - shipped.history["tip_lateral"], 1.0, rtol=0, atol=1e-9)
    # history.csv holds ten significant digits.
    np.testing.assert_allclose(cli_own["tip_lateral"] - shipped.history["tip_lateral"], 1.0, rtol=0, atol=1e-8)
