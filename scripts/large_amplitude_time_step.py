"""Convergence of the large-amplitude limit cycle in the time step (issue 14, lever 1).

The 3D march takes dt = k dx / U (``time_step_ratio`` k; k = 1 is the paper's lattice, whose
wake rows are one element long). A longer step is an approximation: this script measures its
effect on the limit cycle of the paper's plate at 30 m/s, exact plate + nonlinear lattice,
prescribed wake, on the paper's 60 x 5 lattice (60 wake rows; ``--lattice 20x3`` for the
sweep lattice).

Protocol: a spin-up march at k = 4 from 0.2 L to near the cycle; from that one state every k
(and solver tolerance) is marched for ``--duration`` s. Cycle by cycle (between upward zero
crossings of the trailing-edge w/L) the peak-to-peak amplitude and the r.m.s.; the run's
amplitude is the value A of a least-squares fit A + B exp(-s t) over the last 2 s (the cycle
it settles on; the last cycle's value and the rate s are given beside it), its frequency the
number of cycles of the last second over their duration; and the wall time per step and per
simulated second. Results are written after every run to
docs/data/large_amplitude_time_step[_LATTICE].json; a run already there is not repeated.

Run:  python scripts/large_amplitude_time_step.py            (about 15 minutes)
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.aero.nonlinear.rings3d import Wake3DOptions  # noqa: E402
from flagflutter.case import case_with, paper_case  # noqa: E402
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
RUNS = [(1, 1e-8), (4, 1e-8), (2, 1e-8), (3, 1e-8), (6, 1e-8), (8, 1e-8), (4, 1e-6),
        (6, 1e-6)]
RUNS_TOLERANCE = [(6, 1e-6), (6, 1e-5), (6, 1e-4), (6, 3e-4), (4, 1e-4), (1, 1e-4)]
"""``--tolerance``: the solver tolerance with the load predictor of v_m (issue 14), from the
same start as the main file's runs (whose k = 1, tol = 1e-8 run is the reference)."""
RUNS_LUMPING = [(6, 1e-4, 0), (6, 1e-4, 4), (6, 1e-4, 8), (6, 1e-4, 16), (6, 1e-4, 2)]
"""``--lumping``: the far wake lumped (``Wake3DOptions.lumped_beyond``; 0: none), same start."""
RUNS_FROZEN = [(6, 1e-4, 8, 1), (6, 1e-6, 8, 1), (1, 1e-8, 0, 1), (6, 1e-4, 8, 0),
               (2, 1e-4, 8, 1), (3, 1e-4, 8, 1), (4, 1e-4, 8, 1)]
"""``--frozen``: the coupling's corrections with the step's first lattice operators
(``frozen_geometry``, lever 19; the 4th field 1), same start; the last run without, at the
fast setting, for the same-run cost ratio."""


def cycles(t: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cycle by cycle between upward zero crossings of w - mean(w) (linear interpolation):
    crossing times (c + 1,), and per cycle its peak-to-peak amplitude and r.m.s. (c,).

    A cycle's r.m.s. is over its own samples, those after one crossing up to the sample
    before the next (b - a of them). Until 2026-12-17 it took the samples a..b, one more, which
    counted the phase of the crossing twice and biased the r.m.s. low by about 1 / (2 N), N
    the steps a period: 0.2 % at dt = dx / U on the paper's lattice, 1.3 % at 6 dx / U --
    a bias that changed with the time step and hid a first-order error of the scheme
    (docs/large_amplitude_speed.md, "The r.m.s. of a cycle")."""
    y = w - np.mean(w)
    k = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    tc = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    p2p = np.array([np.ptp(w[a:b + 1]) for a, b in zip(k[:-1], k[1:], strict=True)])
    rms = np.array([np.std(w[a + 1:b + 1]) for a, b in zip(k[:-1], k[1:], strict=True)])
    return tc, p2p, rms


def settled(tm: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """Fit values = A + B exp(-s t) (least squares; s >= 0) and return (A, s): the amplitude the
    run tends to and the rate it settles at, 1/s."""
    from scipy.optimize import curve_fit

    def model(x, a, b, s):
        return a + b * np.exp(-s * (x - x[0]))

    try:
        (a, _, s), _ = curve_fit(model, tm, values, p0=(values[-1], values[0] - values[-1], 1.0),
                                 bounds=([0.0, -np.inf, 0.0], [np.inf, np.inf, 100.0]))
    except (RuntimeError, ValueError):
        return float(values[-1]), float("nan")
    return float(a), float(s)


def measure(t: np.ndarray, w: np.ndarray) -> dict:
    """Last-second frequency and amplitudes, and the fitted settled ones (last 2 s)."""
    tc, p2p, rms = cycles(t, w)
    mid = 0.5 * (tc[:-1] + tc[1:])
    last = mid >= t[-1] - 1.0
    fit = mid >= t[-1] - 2.0
    a_p2p, rate = settled(mid[fit], p2p[fit])
    a_rms, _ = settled(mid[fit], rms[fit])
    n_last = int(np.count_nonzero(last))
    return {"frequency_hz": float(n_last / (tc[-1] - tc[-1 - n_last])),
            "rms_tip_w_over_l_last_s": float(np.sqrt(np.mean(rms[last] ** 2))),
            "p2p_tip_w_over_l_last_cycle": float(p2p[-1]),
            "rms_tip_w_over_l_settled": a_rms, "p2p_tip_w_over_l_settled": a_p2p,
            "settling_rate_per_s": rate}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lattice", default="60x5", help="N x m (wake rows = N)")
    ap.add_argument("--speed", type=float, default=30.0)
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--spinup", type=float, default=2.0)
    ap.add_argument("--end-loads", action="store_true",
                    help="loads with the surface terms of t + 1 (centred_loads=False, the "
                         "scheme before issue 14's time-centring): ..._end_loads.json")
    ap.add_argument("--tolerance", action="store_true",
                    help="the solver-tolerance runs (RUNS_TOLERANCE) from the main file's "
                         "start: ..._tolerance.json")
    ap.add_argument("--lumping", action="store_true",
                    help="the far-wake lumping runs (RUNS_LUMPING) from the main file's "
                         "start: ..._lumping.json")
    ap.add_argument("--frozen", action="store_true",
                    help="the frozen-geometry corrections (RUNS_FROZEN) from the main file's "
                         "start: ..._frozen.json")
    ap.add_argument("--runs", default=None,
                    help="the runs instead of the mode's list: "
                         "'k,tol[,lumped_beyond[,frozen]];...'")
    args = ap.parse_args()
    n, m = (int(v) for v in args.lattice.split("x"))
    case = case_with(paper_case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                      "lattice.wake_rows": n})
    suffix = ("" if args.lattice == "60x5" else f"_{args.lattice}") + (
        "_end_loads" if args.end_loads else "")
    path = ROOT / "docs" / "data" / f"large_amplitude_time_step{suffix}.json"
    runs = RUNS
    mode = ("tolerance" if args.tolerance else "lumping" if args.lumping
            else "frozen" if args.frozen else None)
    if mode:  # the same start as the main file's runs
        start = json.loads(path.read_text())
        path = path.with_name(f"{path.stem}_{mode}.json")
        runs = {"tolerance": RUNS_TOLERANCE, "lumping": RUNS_LUMPING,
                "frozen": RUNS_FROZEN}[mode]
        if not path.exists():
            path.write_text(json.dumps({**{k: v for k, v in start.items() if k != "runs"},
                                        "reference": start["runs"]["k=1 tol=1e-08"],
                                        "runs": {}}, indent=1) + "\n")
    if args.runs:
        runs = [tuple(int(f) if i != 1 else float(f) for i, f in enumerate(item.split(",")))
                for item in args.runs.split(";")]
    doc = json.loads(path.read_text()) if path.exists() else {}
    if "start" not in doc:
        k0 = 4
        spin = march_large_amplitude_3d(case, args.speed, args.spinup, initial_amplitude=0.2,
                                        time_step_ratio=k0, centred_loads=not args.end_loads)
        doc = {"lattice": args.lattice, "speed_m_s": args.speed, "duration_s": args.duration,
               "spinup": {"time_step_ratio": k0, "duration_s": args.spinup},
               "start": {"a": spin.a[-1].tolist(), "adot": spin.adot[-1].tolist()},
               "runs": {}}
    a0, adot0 = (np.array(doc["start"][k]) for k in ("a", "adot"))
    for k, tol, *rest in runs:
        lump = rest[0] if rest else None
        frozen = bool(rest[1]) if len(rest) > 1 else False
        key = (f"k={k:g} tol={tol:g}" + ("" if lump is None else f" lumped_beyond={lump}")
               + (" frozen" if frozen else ""))
        if key in doc["runs"]:
            continue
        clock = time.perf_counter()
        r = march_large_amplitude_3d(case, args.speed, args.duration, a0=a0, adot0=adot0,
                                     time_step_ratio=k, tol=tol,
                                     centred_loads=not args.end_loads,
                                     wake=Wake3DOptions(lumped_beyond=lump or 0),
                                     frozen_geometry=frozen)
        wall = time.perf_counter() - clock
        row = {"time_step_ratio": k, "tol": tol, "lumped_beyond": lump or 0,
               "frozen_geometry": frozen, "dt_s": r.dt_s,
               "stopped": r.stopped,
               **measure(r.t, r.tip_w_over_l),
               "cost_per_step_s": r.info["cost_per_step_s"], "steps": r.info["steps"],
               "wall_s_per_simulated_s": wall / args.duration,
               "corrections_per_step": r.info["mean_iterations"],
               "lattice_evaluations_per_step": r.info["lattice_evaluations"] / r.info["steps"],
               "frozen_evaluations_per_step": r.info["frozen_evaluations"] / r.info["steps"],
               "load_1min": os.getloadavg()[0]}
        doc["runs"][key] = row
        path.write_text(json.dumps(doc, indent=1) + "\n")
        print(key, {k2: (round(v, 6) if isinstance(v, float) else v) for k2, v in row.items()},
              flush=True)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
