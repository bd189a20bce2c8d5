#!/usr/bin/env python3
"""Work against precision of the modal steppers (issue 12, docs/stepper_choice.md).

For each scene, stretch treatment, stepper and rtol: `flexkane simulate` (the scene's mode set,
atol = rtol / 100 as in `bench accuracy`), its CPU time, right-hand-side and Jacobian evaluations, steps, and its integration error:
max over time of |tip_lateral - reference| and of the left end's distance from the reference's,
the reference being the same model and treatment with rk8pd at rtol 1e-12, atol 1e-14 (so the
error is the stepper's, not the model's). Writes CSV to stdout.

  scripts/stepper_fronts.py FLEXKANE_BINARY SCENE... [--t-end S] [--steppers a,b] [--rtols x,y] [--treatments a,b]
"""
import argparse, csv, json, math, os, subprocess, sys, tempfile

def run(binary, scene, out, extra):
    cmd = [binary, "simulate", scene, "--quiet", "--out", out] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    summary = json.load(open(os.path.join(out, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(out, "history.csv"))))
    return summary, rows

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--t-end", default=None, help="end time, s (default: the scene's)")
    ap.add_argument("--steppers", default="rkf45,rkck,rk8pd,msbdf,rk4imp,bsimp")
    ap.add_argument("--rtols", default="1e-4,1e-6,1e-8,1e-10")
    ap.add_argument("--treatments", default="dynamic,quasi-static")
    a = ap.parse_args()
    w = csv.writer(sys.stdout)
    w.writerow(["scene", "treatment", "stepper", "rtol", "ok", "cpu_s", "rhs_evals", "jacobian_evals", "steps",
                "error_tip_m", "error_trajectory_m"])
    with tempfile.TemporaryDirectory() as tmp:
        for scene in a.scenes:
            name = os.path.splitext(os.path.basename(scene))[0]
            for treatment in a.treatments.split(","):
                base = (["--t-end", a.t_end] if a.t_end else []) + ["--stretch-treatment", treatment]
                ref_summary, ref = run(a.binary, scene, os.path.join(tmp, "ref"),
                                       base + ["--stepper", "rk8pd", "--rtol", "1e-12", "--atol", "1e-14"])
                if ref_summary.get("status") != "ok":
                    print(f"# {name} {treatment}: reference failed: {ref_summary.get('reason')}", file=sys.stderr)
                    continue
                for stepper in a.steppers.split(","):
                    for rtol in a.rtols.split(","):
                        s, rows = run(a.binary, scene, os.path.join(tmp, "run"), base + ["--stepper", stepper, "--rtol", rtol, "--atol", "%g" % (float(rtol) * 1e-2)])
                        ok = s.get("status") == "ok"
                        et = ej = float("nan")
                        if ok and len(rows) == len(ref):
                            et = max(abs(float(r["tip_lateral"]) - float(q["tip_lateral"])) for r, q in zip(rows, ref))
                            ej = max(math.hypot(float(r["x_left"]) - float(q["x_left"]), float(r["y_left"]) - float(q["y_left"]))
                                     for r, q in zip(rows, ref))
                        w.writerow([name, treatment, stepper, rtol, int(ok), s.get("cpu_s"), s.get("rhs_evals"),
                                    s.get("jacobian_evals"), s.get("steps"), "%.3g" % et, "%.3g" % ej])
                        sys.stdout.flush()

if __name__ == "__main__":
    main()
