"""The model functions with SciPy's integrator: Seo & Yoo (2002) Problem 2 integrated by
scipy.integrate.solve_ivp on flexkane's generated kernels (flexkane.model), compared with
flexkane.simulate (the same equations, GSL's integrator).

    python3 solve_ivp.py [SCENE] [T_END]

SCENE defaults to the repository's scenes/problem2.toml, T_END to 5 s. Prints the largest
difference of the tip deflection and of theta, and the time each integration took.
"""
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

import flexkane


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    scene = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "scenes", "problem2.toml")
    t_end = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0

    m = flexkane.model(scene, t_end=t_end)  # M(q) udot = f(t, q, u), qdot = kinematics(q, u)
    print(f"model {m.model}: {m.n} coordinates {', '.join(m.coordinates)}")

    t0 = time.perf_counter()
    r = flexkane.simulate(scene, t_end=t_end)
    t_simulate = time.perf_counter() - t0

    t0 = time.perf_counter()
    sol = solve_ivp(m.rhs, (0.0, t_end), m.initial_state(), method="DOP853", t_eval=r.history["t"],
                    rtol=1e-10, atol=1e-12)
    t_scipy = time.perf_counter() - t0
    if not sol.success:
        sys.exit(f"solve_ivp failed: {sol.message}")

    out = m.outputs(sol.t, sol.y)  # the history's columns at every state
    tip = np.abs(out["tip_lateral"] - r.history["tip_lateral"]).max()
    theta = np.abs(out["theta"] - r.history["theta"]).max()
    peak = np.abs(r.history["tip_lateral"]).max()
    print(f"peak tip deflection {peak:.6g} m; solve_ivp - simulate: tip {tip:.3g} m, theta {theta:.3g} rad")
    print(f"simulate {t_simulate:.3f} s ({r.summary['rhs_evals']} evaluations); "
          f"solve_ivp {t_scipy:.3f} s ({sol.nfev} evaluations)")
    return 0 if tip <= 1e-6 * peak else 1


if __name__ == "__main__":
    sys.exit(main())
