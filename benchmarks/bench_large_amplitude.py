"""Benchmark: cost per time step of the 3D large-amplitude model against the linear model.

For each lattice (the sweep lattice 20 x 3 with 20 wake rows, 30 x 4 x 30, and the paper's
60 x 5 x 60) and each variant of :func:`flagflutter.large_amplitude.march3d.
march_large_amplitude_3d` (exact plate + nonlinear lattice, exact plate + planar lattice,
linear plate + nonlinear lattice), a march at 30 m/s from a limit-cycle-sized deflection
(w_tip = 0.2 L) is timed; the linear model is the package's full-model march (Eq. 24) on the
same lattice (its compiled march, as `flagflutter bench` times it). Also one lattice step
(influence matrix, wake and loads) alone.

Prints JSON: wall seconds per step (median of ``--repeat``), per simulated second, and the
ratio to the linear model; mean coupling iterations per step.

Run:  python benchmarks/bench_large_amplitude.py [--steps 150] [--repeat 3] [--no-paper]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from flagflutter.aero.nonlinear.rings3d import RingSheet3D  # noqa: E402
from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.cubic.march import march  # noqa: E402
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d  # noqa: E402
from flagflutter.linear.system import build_model  # noqa: E402

VARIANTS = {
    "exact plate + nonlinear lattice": dict(structure="exact", aerodynamics="nonlinear"),
    "exact plate + planar lattice": dict(structure="exact", aerodynamics="linear"),
    "linear plate + nonlinear lattice": dict(structure="linear", aerodynamics="nonlinear"),
}


def _median(fun, repeat: int) -> float:
    return statistics.median(fun() for _ in range(repeat))


def bench_lattice(n: int, m: int, w: int, steps: int, repeat: int, speed: float = 30.0) -> dict:
    case = case_with(Case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                "lattice.wake_rows": w})
    dt = case.chord / n / speed
    out: dict = {"lattice": f"{n} x {m}, {w} wake rows", "dt_s": dt}

    # the linear model's (Eq. 24) compiled march alone, as `flagflutter bench` times it
    model = build_model(case)
    system = model.full(speed)
    kw = dict(time_scale=model.time_scale, tip_values=model.tensors.tip)
    theta0 = np.zeros(system.n_struct)
    theta0[0] = 1e-3
    march(system, None, theta0, 20 * dt, **kw)  # compile / load the kernel
    reps = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        march(system, None, theta0, 20000 * dt, **kw)
        reps.append((time.perf_counter() - t0) / 20000)
    out["linear_model_s_per_step"] = statistics.median(reps)
    sheet = RingSheet3D(n, case.plate.width, m, w, 0.992, case.chord / n, speed, 1.2)
    body = sheet.reference
    state = sheet.start(body)
    sheet.step(state, body)

    def one_step() -> float:
        t0 = time.perf_counter()
        for _ in range(20):
            sheet.step(state, body)
        return (time.perf_counter() - t0) / 20

    out["lattice_step_s"] = _median(one_step, repeat)
    for name, kw in VARIANTS.items():
        march_large_amplitude_3d(case, speed, 3 * dt, initial_amplitude=0.2, **kw)
        runs = [march_large_amplitude_3d(case, speed, steps * dt, initial_amplitude=0.2, **kw)
                for _ in range(repeat)]
        cost = statistics.median(r.info["cost_per_step_s"] for r in runs)
        out[name] = {"s_per_step": cost, "s_per_simulated_s": cost / dt,
                     "x_linear_model": cost / out["linear_model_s_per_step"],
                     "mean_iterations": runs[0].info["mean_iterations"]}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-paper", action="store_true", help="skip the 60 x 5 lattice")
    args = ap.parse_args()
    lattices = [(20, 3, 20), (30, 4, 30)] + ([] if args.no_paper else [(60, 5, 60)])
    res = {"load_before": os.getloadavg()[0]}
    res["lattices"] = [bench_lattice(*lat, args.steps, args.repeat) for lat in lattices]
    res["load_after"] = os.getloadavg()[0]
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
