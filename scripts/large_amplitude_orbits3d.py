"""Limit cycles of the 3D large-amplitude model by shooting against long marches (issue 15).

The paper's plate on a coarse 3D lattice (``--lattice``, 20 x 3 with 20 wake rows by default),
3 Ritz coordinates. First the linear flutter speed of the same lattice (the onset). Then for
each speed: a settling march from the stored start (docs/data/large_amplitude_time_step_20x3
.json, the 30 m/s cycle) at the lattice's dt = k dx / U; the periodic orbit by shooting from
its end (N = round(T / dt) steps per period, dt = T / N) with its Floquet multipliers; and a
long march from the same start at the orbit's own dt = T / N, so that orbit and march are
compared on the same discretisation. Writes docs/data/large_amplitude_orbits3d.json (or
``--out``), after each speed.

    nice python scripts/large_amplitude_orbits3d.py --speeds 29 30 32
    nice python scripts/large_amplitude_orbits3d.py --method dense   # the dense Jacobian
    nice python scripts/large_amplitude_orbits3d.py --lattice 60x5 --k 6 --speeds 30 \\
        --start docs/data/large_amplitude_time_step.json --multipliers newton \\
        --out docs/data/large_amplitude_orbits3d_60x5.json --no-flutter
    nice python scripts/large_amplitude_orbits3d.py --lattice 60x5 --k 6 \\
        --out docs/data/large_amplitude_orbits3d_60x5.json --multipliers-at-orbit
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.large_amplitude.periodic2d import march_cycle_statistics  # noqa: E402
from flagflutter.large_amplitude.periodic3d import (  # noqa: E402
    flow_map_3d,
    march_tip_history,
    periodic_orbit_3d,
    station_indices,
    wake_independence,
)
from flagflutter.large_amplitude.shooting import dense_monodromy, multipliers_of  # noqa: E402
from flagflutter.large_amplitude.stepper3d import Stepper3D  # noqa: E402
from flagflutter.linear.flutter import run_flutter  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _case(lattice: str) -> Case:
    n, m = (int(v) for v in lattice.split("x"))
    return case_with(Case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                "lattice.wake_rows": n})


def _march(stepper: Stepper3D, start: dict, duration: float) -> dict:
    """A march from the stored start: trailing-edge w/L history, its end state, cost."""
    t0, load = time.perf_counter(), os.getloadavg()[0]
    state = stepper.start(np.array(start["a"]), np.array(start["adot"]))
    steps = int(round(duration / stepper.dt))
    w, end = march_tip_history(stepper, state, steps)
    return {"t": np.arange(w.size) * stepper.dt, "w": w, "state": end, "steps": steps,
            "wall_s": time.perf_counter() - t0, "load_average": load}


def _stats(run: dict, periods: int) -> dict:
    out = march_cycle_statistics(run["t"], run["w"], periods)
    half = march_cycle_statistics(run["t"], run["w"], periods // 2)
    out["rms_last_half_of_periods"] = half["rms_tip_w_over_l"]
    out["frequency_last_half_of_periods_hz"] = half["frequency_hz"]
    return out


def _refine(case: Case, args: argparse.Namespace) -> None:
    """The Floquet multipliers from the monodromy matrix at each stored orbit."""
    doc = json.loads(args.out.read_text())
    for res in doc["results"]:
        o = res["orbit"]
        st = Stepper3D(case, res["speed_m_s"], time_step_ratio=args.k, tol=o["coupling_tol"])
        counter: dict = {}
        flow = flow_map_3d(st, counter)
        _, body = station_indices(st)
        skip = np.zeros(st.size, dtype=bool)
        skip[body] = True
        t0, load = time.perf_counter(), os.getloadavg()[0]
        mono, _, _ = dense_monodromy(flow, np.array(o["x"]), o["period_s"],
                                     o["steps_per_period"], scale=st.scale(), fd_step=1e-6,
                                     zero=skip)
        flo = multipliers_of(mono, k=8)
        res["multipliers_at_orbit"] = {
            "multipliers": [[float(m.real), float(m.imag)] for m in flo["multipliers"]],
            "moduli": [float(v) for v in flo["moduli"]],
            "phase_multiplier_distance": flo["nearest_to_one"][1], "stable": flo["stable"],
            "marches": counter["marches"], "wall_s": time.perf_counter() - t0,
            "load_average": [load, os.getloadavg()[0]]}
        print(res["speed_m_s"], res["multipliers_at_orbit"], flush=True)
        args.out.write_text(json.dumps(doc, indent=1, default=float) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lattice", default="20x3")
    ap.add_argument("--k", type=int, default=1, help="time_step_ratio")
    ap.add_argument("--speeds", type=float, nargs="+", default=[29.0, 30.0, 32.0])
    ap.add_argument("--settle", type=float, default=1.5, help="settling march, s")
    ap.add_argument("--march", type=float, default=4.0, help="march at the orbit's dt, s")
    ap.add_argument("--periods", type=int, default=30, help="march periods compared")
    ap.add_argument("--coupling-tol", type=float, default=1e-11)
    ap.add_argument("--no-flutter", action="store_true")
    ap.add_argument("--multipliers", default="orbit", choices=["orbit", "newton", "none"])
    ap.add_argument("--method", default="newton-picard", choices=["newton-picard", "dense"])
    ap.add_argument("--subspace", type=int, default=20, help="Newton-Picard's range size")
    ap.add_argument("--start", default="docs/data/large_amplitude_time_step_20x3.json")
    ap.add_argument("--out", type=Path, default=ROOT / "docs/data/large_amplitude_orbits3d.json")
    ap.add_argument("--multipliers-at-orbit", action="store_true",
                    help="only: the monodromy matrix at the orbits stored in --out (their "
                         "multipliers found with --multipliers newton), added to the file")
    args = ap.parse_args()
    case = _case(args.lattice)
    if args.multipliers_at_orbit:
        _refine(case, args)
        return
    start = json.loads((ROOT / args.start).read_text())["start"]
    out: dict = {"meta": {"case": f"Case() with lattice {args.lattice}, wake_rows = chordwise",
                          "time_step_ratio": args.k, "coupling_tol": args.coupling_tol,
                          "settle_s": args.settle, "march_s": args.march,
                          "periods_compared": args.periods,
                          "start": f"{args.start} start", "multipliers": args.multipliers,
                          "method": args.method, "subspace": args.subspace},
                 "results": []}
    if not args.no_flutter:
        t0 = time.perf_counter()
        fl = run_flutter(case, speed_range=(20.0, 36.0), points=17, tolerance=1e-4)
        out["linear_flutter"] = {"speed_m_s": fl.flutter_speed_m_s,
                                 "frequency_hz": fl.flutter_frequency_hz,
                                 "wall_s": time.perf_counter() - t0}
        print("linear flutter", out["linear_flutter"], flush=True)
    for u in args.speeds:
        base = Stepper3D(case, u, time_step_ratio=args.k, tol=args.coupling_tol)
        settle = _march(base, start, args.settle)
        st0 = march_cycle_statistics(settle["t"], settle["w"], 10)
        print(f"{u} m/s settle: {st0}", flush=True)
        orb = periodic_orbit_3d(case, u, settle["state"], st0["period_s"],
                                time_step_ratio=args.k, coupling_tol=args.coupling_tol,
                                multipliers=args.multipliers, method=args.method,
                                subspace=args.subspace,
                                progress=lambda s: print("  ", s, flush=True))
        d = orb.to_dict()
        print(f"{u} m/s orbit: {d}", flush=True)
        dt = orb.period_s / orb.steps
        indep = wake_independence(base.with_dt(dt), orb.x, orb.period_s, orb.steps)
        long = _march(base.with_dt(dt), start, args.march)
        stat = _stats(long, args.periods)
        d["multipliers_modulus"] = (None if orb.multipliers is None
                                    else [float(abs(m)) for m in orb.multipliers])
        d["x"] = orb.x.tolist()  # the packed state at t = 0 (Stepper3D.pack)
        res = {
            "speed_m_s": u, "orbit": d, "station_dependence": indep,
            "march_orbit_dt": {**stat, "dt_s": dt, "duration_s": args.march,
                               "steps": long["steps"], "wall_s": long["wall_s"],
                               "load_average": long["load_average"]},
            "settle_lattice_dt": {**st0, "dt_s": base.dt, "duration_s": args.settle,
                                  "wall_s": settle["wall_s"]},
            "amplitude_rel_diff": orb.rms_tip_w_over_l / stat["rms_tip_w_over_l"] - 1.0,
            "peak_rel_diff": orb.peak_tip_w_over_l / stat["peak_tip_w_over_l"] - 1.0,
            "frequency_rel_diff": orb.frequency_hz / stat["frequency_hz"] - 1.0,
        }
        res["orbit"].pop("monodromy", None)
        out["results"].append(res)
        print(json.dumps({k: v for k, v in res.items() if k != "orbit"}, default=float),
              flush=True)
        args.out.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
