#!/usr/bin/env python3
"""docs/fastest.md's Summary tables from a Targets sweep (scripts/bench_targets.sh OUT).

    scripts/fastest_summary.py OUT [--runs]

For each scene of OUT, each accuracy level (10 % … 0.1 % of the reference's peak tip) and each of
the tip and the left-end path: FE CPU / modal CPU of the cheapest run of each side within the
level, and whether the target (modal <= FE/3) and the goal (FE/10) are met. Without
cancellations: a fixed-step run (generalized-alpha of a modal model, or an FE run) counts at a
level only if the same model at every finer step of the sweep stays within it too, so that a run
whose truncation error cancels its model error at a large step is not taken for a converged one.
Adaptive runs count as they are. --runs also prints the chosen runs.
"""
import csv
import math
import os
import re
import sys

LEVELS = [0.10, 0.03, 0.01, 0.003, 0.001]
SCENES = {"problem1_case1": "Problem 1 case 1", "problem1_case2": "Problem 1 case 2",
          "problem1_case3": "Problem 1 case 3", "problem2": "Problem 2",
          "spinup_kane1987": "Spin-up of Kane et al. 1987"}


def peak_tip(out, scene):
    text = open(os.path.join(out, scene, "fastest.md")).read()
    return float(re.search(r"peak \|tip_lateral\|, ([0-9.e+-]+) m", text).group(1))


def family(row):
    """(model, step) of a fixed-step run, (None, None) for an adaptive one."""
    m, s = row["method"], row["setting"]
    g = re.match(r"(\d+)el dt=([0-9.e-]+)(.*)", s) if m == "fe" else \
        re.match(r"(.*) generalized-alpha h=([0-9.e-]+)(.*)", s)
    return ((m, g.group(1), g.group(3)), float(g.group(2))) if g else (None, None)


def counts(rows, column, tol):
    def within(r):
        e = float(r[column])
        if not e <= tol:
            return False
        f, h = family(r)
        return f is None or all(math.isnan(float(q[column])) or float(q[column]) <= tol
                                for q in rows if family(q)[0] == f and family(q)[1] < h)
    best = {}
    for r in rows:
        if float(r["cpu_s"]) <= 0 or math.isnan(float(r[column])) or not within(r):
            continue
        side = "fe" if r["method"] == "fe" else "modal"
        if side not in best or float(r["cpu_s"]) < float(best[side]["cpu_s"]):
            best[side] = r
    return best


def main(argv):
    out, show = argv[1], "--runs" in argv
    met = goal = total = 0
    for kind, column in (("Tip deflection", "error_tip"), ("Left-end path", "error_trajectory")):
        print(f"\n**{kind}**\n\n| scene | 10 % | 3 % | 1 % | 0.3 % | 0.1 % |\n|---|---|---|---|---|---|")
        for scene, name in SCENES.items():
            path = os.path.join(out, scene, "work_precision.csv")
            if not os.path.exists(path):
                continue
            rows, peak, cells = list(csv.DictReader(open(path))), peak_tip(out, scene), []
            for level in LEVELS:
                best = counts(rows, column, level * peak)
                total += 1
                if "modal" in best and "fe" in best:
                    ratio = float(best["fe"]["cpu_s"]) / float(best["modal"]["cpu_s"])
                    met, goal = met + (ratio >= 3), goal + (ratio >= 10)
                    cells.append(f"{ratio:.2g}: {'met' if ratio >= 3 else 'missed'}"
                                 + (" (goal too)" if ratio >= 10 else ""))
                else:
                    cells.append("modal only" if "modal" in best else
                                 "missed: no modal run" if "fe" in best else "no run within it")
                if show:
                    for side, r in sorted(best.items()):
                        print(f"  {scene} {column} {level}: {side} {r['method']} {r['setting']} {r['cpu_s']} s")
            print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"\nmet at {met} of {total} scene-levels, the goal at {goal}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv)
