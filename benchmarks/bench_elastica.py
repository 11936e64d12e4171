"""Benchmark: cost per time step of the exact elastica against the cubic model (structure only).

Both are undamped, unforced, released from w_tip = 0.3 L in mode 1 and marched with an implicit
midpoint/trapezoidal step and Newton's method to 1e-12:

* elastica: :func:`flagflutter.structure.elastica.march.march_elastica` (canonical implicit
  midpoint, finite-difference Jacobian once per step, quadrature on ~Q = 700-1400 nodes);
* cubic: the structural part of the package's step (Eq. 21; model notes 2.7), the velocity row
  ``(I + dM(q_m))(v' - v) + h [Omega^2 q_m + F_K(q_m) + F_M(q_m, v_m)] = 0`` and
  ``q' = q + h v_m``, with the analytic Jacobian of
  :meth:`flagflutter.structure.cubic_terms.NonlinearTerms.step_residual`.

Also the cost of one evaluation of the right-hand side (``acceleration``). Reports the median of
``--repeat`` runs in microseconds.

Run:  python benchmarks/bench_elastica.py [--steps 400] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from functools import partial

import numpy as np
from scipy.optimize import brentq

from flagflutter.structure import structural_tensors
from flagflutter.structure.cubic_terms import NonlinearTerms
from flagflutter.structure.elastica.march import march_elastica
from flagflutter.structure.elastica.plate import Elastica


def cubic_march(tensors, q0: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Structural trapezoidal march of Eq. 21 with Newton (the package's step, no aero)."""
    n = tensors.n_modes
    terms = NonlinearTerms(tensors)
    om2 = np.diag(tensors.omega**2)
    theta = np.concatenate([np.zeros(n), q0])
    eye = np.eye(n)
    for _ in range(steps):
        new = theta.copy()
        for _ in range(30):
            g, jac = terms.step_residual(new, theta, dt)
            v1, q1 = new[:n], new[n:]
            qm = 0.5 * (q1 + theta[n:])
            rv = (v1 - theta[:n]) + dt * om2 @ qm + g
            rq = q1 - theta[n:] - 0.5 * dt * (v1 + theta[:n])
            big = np.block([[eye + jac[:, :n], 0.5 * dt * om2 + jac[:, n:]],
                            [-0.5 * dt * eye, eye]])  # fmt: skip
            step = np.linalg.solve(big, -np.concatenate([rv, rq]))
            new = new + step
            if np.linalg.norm(step) < 1e-12 * max(1.0, np.linalg.norm(new)):
                break
        theta = new
    return theta


def _median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _repeat(fn, *args) -> None:
    for _ in range(200):
        fn(*args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    dt = 0.005
    out = {}
    for n in (2, 4, 8):
        model = Elastica(n)
        tensors = structural_tensors(n)
        amp = brentq(lambda q, m=model, k=n: m.tip(np.r_[q, np.zeros(k - 1)])[1] - 0.3, 0.01, 1)
        a0 = np.r_[amp, np.zeros(n - 1)]
        q0 = np.r_[0.15, np.zeros(n - 1)]
        v = np.ones(n)
        t_el = _median_time(partial(march_elastica, model, a0, np.zeros(n), dt, args.steps),
                            args.repeat)  # fmt: skip
        t_cu = _median_time(partial(cubic_march, tensors, q0, dt, args.steps), args.repeat)
        t_acc_el = _median_time(partial(_repeat, model.acceleration, a0, v), args.repeat) / 200
        t_acc_cu = _median_time(partial(_repeat, tensors.acceleration, q0, v), args.repeat) / 200
        out[f"n{n}"] = {
            "quadrature_nodes": model.quadrature.size,
            "elastica_us_per_step": 1e6 * t_el / args.steps,
            "cubic_us_per_step": 1e6 * t_cu / args.steps,
            "ratio_step": t_el / t_cu,
            "elastica_us_per_acceleration": 1e6 * t_acc_el,
            "cubic_us_per_acceleration": 1e6 * t_acc_cu,
        }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
