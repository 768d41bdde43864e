"""SciPy's stiff solvers on the problems of `cargo bench -p stepwise-ode --bench stiff`, for docs/performance.md.

Same problems, spans, tolerances and analytic Jacobians as the Rust benchmark; time = median of 5 runs after
a warm-up, error = max relative error against the Test Set reference. Not part of CI. Run with SciPy from
PyPI in a virtual environment:

    python3 -m venv /tmp/scipyvenv && /tmp/scipyvenv/bin/pip install scipy
    /tmp/scipyvenv/bin/python docs/scripts/stiff_scipy.py
"""
import statistics
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp


def rober(t, y):
    return [-0.04 * y[0] + 1e4 * y[1] * y[2],
            0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2,
            3e7 * y[1] ** 2]


def rober_jac(t, y):
    return [[-0.04, 1e4 * y[2], 1e4 * y[1]],
            [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
            [0.0, 6e7 * y[1], 0.0]]


MU = 1000.0


def vdp(t, y):
    return [y[1], MU * (1 - y[0] ** 2) * y[1] - y[0]]


def vdp_jac(t, y):
    return [[0.0, 1.0], [-2 * MU * y[0] * y[1] - 1.0, MU * (1 - y[0] ** 2)]]


def hires(t, y):
    r = 280.0 * y[5] * y[7]
    f7 = r - 1.81 * y[6]
    return [-1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007,
            1.71 * y[0] - 8.75 * y[1],
            -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4],
            8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3],
            -1.745 * y[4] + 0.43 * (y[5] + y[6]),
            -r + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6],
            f7, -f7]


def hires_jac(t, y):
    j = np.zeros((8, 8))
    j[0, :3] = [-1.71, 0.43, 8.32]
    j[1, :2] = [1.71, -8.75]
    j[2, 2:5] = [-10.03, 0.43, 0.035]
    j[3, 1:4] = [8.32, 1.71, -1.12]
    j[4, 4:7] = [-1.745, 0.43, 0.43]
    j[5, 3:8] = [0.69, 1.71, -0.43 - 280 * y[7], 0.69, -280 * y[5]]
    j[6, 5:8] = [280 * y[7], -1.81, 280 * y[5]]
    j[7, 5:8] = [-280 * y[7], 1.81, -280 * y[5]]
    return j


# (name, f, jac, y0, t_end, reference, atol as a function of rtol) — as in crates/ode/benches/stiff.rs.
PROBLEMS = [
    ("robertson", rober, rober_jac, [1.0, 0.0, 0.0], 1e11,
     [0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050],
     lambda tol: np.array([1e-6, 1e-12, 1e-6]) * tol),
    ("van-der-pol", vdp, vdp_jac, [2.0, 0.0], 2000.0,
     [1.706167732170469, -0.8928097010248125e-3], lambda tol: tol),
    ("hires", hires, hires_jac, [1, 0, 0, 0, 0, 0, 0, 0.0057], 321.8122,
     [0.7371312573325668e-3, 0.1442485726316185e-3, 0.5888729740967575e-4, 0.1175651343283149e-2,
      0.2386356198831331e-2, 0.6238968252742796e-2, 0.2849998395185769e-2, 0.2850001604814231e-2],
     lambda tol: 1e-4 * tol),
]

print(f"SciPy {scipy.__version__}, NumPy {np.__version__}")
print("problem      rtol   method  median_s  min_s     nfev   njev  nlu   max_rel_err")
for name, f, jac, y0, t_end, ref, atol in PROBLEMS:
    for tol in (1e-6, 1e-10):
        for method in ("Radau", "BDF", "LSODA"):
            def run():
                return solve_ivp(f, (0.0, t_end), y0, method=method, rtol=tol, atol=atol(tol), jac=jac)
            sol = run()  # warm-up
            times = []
            for _ in range(5):
                t0 = time.perf_counter()
                sol = run()
                times.append(time.perf_counter() - t0)
            y = sol.y[:, -1]
            err = max(abs((a - b) / b) for a, b in zip(y, ref))
            print(f"{name:12s} {tol:.0e} {method:6s} {statistics.median(times):9.4f} {min(times):8.4f} "
                  f"{sol.nfev:7d} {sol.njev:5d} {sol.nlu:5d}   {err:.2e}  {'' if sol.success else sol.message}")
