"""The 2D large-amplitude model's branch of limit cycles from its Hopf point (issue 15).

The paper's plate and support in the 2D lattice of docs/large_amplitude_orbits.md (20 panels,
forces at the vortices, prescribed wake of ``--rows`` vortices, 3 Ritz coordinates):

1. the Hopf point of the march at N = ``--steps`` per period (dt = T / N: the branch's start);
2. the branch from it, continued in the amplitude a_1 at the section adot_1 = 0, with
   Floquet multipliers, folds and the criticality (``--amplitudes``; stops above
   ``--max-speed`` or at a trailing-edge peak above ``--max-peak``);
3. the Hopf point of the march at the lattice's dt = dx / U, against the linear discrete-time
   flutter speed of the same lattice (``run_flutter`` with ``lattice.wake_rows = rows + 1``
   and a vanishing last-row relaxation: the same wake of fixed size);
4. the branch against the orbits of docs/data/large_amplitude_orbits2d.json (at equal dt
   where their N is the branch's; ``--compare-only --reshoot 13`` shoots a stored orbit again
   at the branch's N).

Writes docs/data/large_amplitude_branch2d.json (or ``--out``) after every point.

    nice python scripts/large_amplitude_branch2d.py
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from flagflutter.aero.nonlinear.sheet2d import WakeOptions
from flagflutter.case import Case, case_with
from flagflutter.large_amplitude.branch2d import Model2D, branch_2d, hopf_2d
from flagflutter.large_amplitude.march2d import Stepper2D
from flagflutter.large_amplitude.periodic2d import periodic_orbit_2d
from flagflutter.linear.flutter import run_flutter

AMPLITUDES = [0.004, 0.008, 0.016, 0.024, 0.032, 0.040, 0.048, 0.056, 0.064, 0.072, 0.080]


def _case(panels: int, flag_mass_ratio: float | None = None) -> Case:
    """The paper case in 2D, or (``flag_mass_ratio``) the bare 2D flag of
    docs/flag_2d_nonlinear.md: the paper's plate with no support, rho from M*, 4 Ritz
    coordinates."""
    if flag_mass_ratio is None:
        return case_with(Case(), **{"lattice.chordwise": panels, "model.aerodynamics": "2d",
                                    "lattice.force_sampling": "vortex"})
    base = case_with(Case(), **{"support.length": 0.0})
    p = base.plate
    return case_with(base, **{"flow.density": flag_mass_ratio * p.density * p.thickness / p.length,
                              "model.aerodynamics": "2d", "model.modes": 4,
                              "lattice.chordwise": panels, "lattice.force_sampling": "vortex"})


def _interp(points: list[dict], speed: float, key: str) -> float | None:
    """``key`` at ``speed`` by the cubic through the four points nearest in U (a branch
    monotonic in U there)."""
    u = np.array([p["speed_m_s"] for p in points])
    if u.size < 4 or not (u.min() <= speed <= u.max()):
        return None
    idx = np.sort(np.argsort(np.abs(u - speed))[:4])
    c = np.polyfit(u[idx] - speed, [points[i][key] for i in idx], 3)
    return float(c[-1])


def _compare(branch: dict, orbits: Path, steps: int, rows: int) -> list[dict]:
    """The branch (interpolated in U) against each stored orbit; ``same_dt`` when the orbit
    has the branch's N (then dt = T / N agrees to the period's difference)."""
    cmp = []
    pts = branch["branch"]
    for r in json.loads(orbits.read_text())["results"]:
        o = r["orbit"]
        if o.get("rows", rows) != rows:
            continue
        row = {"speed_m_s": r["speed_m_s"], "orbit_steps_per_period": o["steps_per_period"],
               "orbit_dt_s": o["period_s"] / o["steps_per_period"],
               "same_dt": o["steps_per_period"] == steps,
               "orbit_rms_tip_w_over_l": o["rms_tip_w_over_l"],
               "orbit_frequency_hz": o["frequency_hz"]}
        period = _interp(pts, r["speed_m_s"], "period_s")
        row["branch_dt_s"] = None if period is None else period / steps
        for key in ("rms_tip_w_over_l", "frequency_hz"):
            v = _interp(pts, r["speed_m_s"], key)
            row[f"branch_{key}"] = v
            row[f"{key}_rel_diff"] = None if v is None else v / o[key] - 1.0
        cmp.append(row)
    return cmp


def _orbit_at_steps(case: Case, orbits: Path, speed: float, steps: int, rows: int) -> dict:
    """The stored orbit at ``speed`` shot again at the branch's N (from its own state, after
    the re-spacing march of ``periodic_orbit_2d``): an equal-dt point for the comparison."""
    o = next(r["orbit"] for r in json.loads(orbits.read_text())["results"]
             if r["speed_m_s"] == speed)
    st = Stepper2D(case, speed, wake=WakeOptions(rows=rows), tol=1e-12).with_dt(
        o["period_s"] / o["steps_per_period"])
    t0 = time.perf_counter()
    orb = periodic_orbit_2d(case, speed, st.unpack(np.array(o["x"])), o["period_s"],
                            rows=rows, steps=steps, multipliers=0)
    return {"speed_m_s": speed, "steps_per_period": steps, "period_s": orb.period_s,
            "frequency_hz": orb.frequency_hz, "rms_tip_w_over_l": orb.rms_tip_w_over_l,
            "peak_tip_w_over_l": orb.peak_tip_w_over_l, "residual": orb.residual,
            "flow_evaluations": orb.info["flow_evaluations"],
            "wall_s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--panels", type=int, default=20)
    ap.add_argument("--rows", type=int, default=200)
    ap.add_argument("--steps", type=int, default=26, help="N per period along the branch")
    ap.add_argument("--bracket", type=float, nargs=2, default=[9.2, 9.3],
                    help="speeds below / above the Hopf point at N, m/s")
    ap.add_argument("--dt-guess", type=float, default=1.5e-3, help="T / N at the Hopf point, s")
    ap.add_argument("--lattice-bracket", type=float, nargs=2, default=[9.1, 9.3])
    ap.add_argument("--amplitudes", type=float, nargs="+", default=AMPLITUDES)
    ap.add_argument("--max-speed", type=float, default=13.0)
    ap.add_argument("--max-peak", type=float, default=0.4)
    ap.add_argument("--multipliers", type=int, default=4)
    ap.add_argument("--floquet-every", type=int, default=1)
    ap.add_argument("--orbits", type=Path, default=Path("docs/data/large_amplitude_orbits2d.json"))
    ap.add_argument("--out", type=Path, default=Path("docs/data/large_amplitude_branch2d.json"))
    ap.add_argument("--flag-mass-ratio", type=float, default=None,
                    help="the bare 2D flag of docs/flag_2d_nonlinear.md at this M* instead")
    ap.add_argument("--compare-only", action="store_true",
                    help="redo only the comparison with the orbits in --out")
    ap.add_argument("--reshoot", type=float, nargs="*", default=[],
                    help="with --compare-only: shoot these stored orbits again at --steps")
    args = ap.parse_args()
    if args.compare_only:
        out = json.loads(args.out.read_text())
        out["orbits_comparison"] = _compare(out["branch"], args.orbits, args.steps, args.rows)
        for u in args.reshoot:
            again = _orbit_at_steps(_case(args.panels), args.orbits, u, args.steps, args.rows)
            row = next(r for r in out["orbits_comparison"] if r["speed_m_s"] == u)
            row["orbit_at_branch_steps"] = again
            for key in ("rms_tip_w_over_l", "frequency_hz"):
                row[f"{key}_rel_diff_at_branch_steps"] = row[f"branch_{key}"] / again[key] - 1.0
        args.out.write_text(json.dumps(out, indent=1, default=float))
        print(json.dumps(out["orbits_comparison"], indent=1))
        return
    case = _case(args.panels, args.flag_mass_ratio)
    model = Model2D(case, args.rows)
    log = lambda s: print(s, flush=True)  # noqa: E731
    name = "Case()" if args.flag_mass_ratio is None else (
        f"bare flag (Case(), support.length = 0) at M* = {args.flag_mass_ratio:g}")
    out: dict = {"meta": {"case": f"{name} 2D lattice, {args.panels} panels, forces at the "
                                  f"vortices, prescribed wake of {args.rows} rows, "
                                  f"{case.model.modes} Ritz coordinates",
                          "steps_per_period": args.steps,
                          "dt_convention": "dt = T / N, N fixed along the branch",
                          "amplitude": "a_1 at the section adot_1 = 0 (t = 0)"}}

    def save() -> None:
        args.out.write_text(json.dumps(out, indent=1, default=float))

    t0 = time.perf_counter()
    hopf = hopf_2d(model, tuple(args.bracket), steps=args.steps, dt_guess=args.dt_guess,
                  progress=log)
    out["hopf_fixed_steps"] = hopf.to_dict()
    save()
    pts: list = []

    def on_point(p) -> None:
        pts.append(p.to_dict())
        out["branch_so_far"] = pts
        save()

    br = branch_2d(model, hopf, args.amplitudes, max_speed=args.max_speed,
                   max_peak=args.max_peak, multipliers=args.multipliers,
                   floquet_every=args.floquet_every, progress=log, on_point=on_point)
    out.pop("branch_so_far", None)
    out["branch"] = br.to_dict()
    out["branch"]["wall_s"] = br.wall_s
    save()
    # the orbits of the orbits page (same rows; at equal dt only if N is the branch's)
    if args.orbits.exists():
        out["orbits_comparison"] = _compare(out["branch"], args.orbits, args.steps, args.rows)
        save()
    # the lattice's own step and the linear analysis of the same lattice
    t1 = time.perf_counter()
    lat = hopf_2d(model, tuple(args.lattice_bracket), progress=log)
    out["hopf_lattice_dt"] = lat.to_dict()
    lin = {}
    # WakeOptions(rows=K) induces like the linear lattice's wake_rows = K + 1 with the last
    # row's relaxation -> 0 (measured: the step map's eigenvalues at K = 30 equal the linear
    # ones at 31 rows to 1e-6, against 5e-4 at 30)
    for label, rows, relax in [("same wake (rows + 1, relaxation 1e-9)", args.rows + 1, 1e-9),
                               ("rows, relaxation 1e-9", args.rows, 1e-9),
                               ("case default (60 rows, relaxation 0.992)", None, None)]:
        c = case if rows is None else case_with(case, **{"lattice.wake_rows": rows,
                                                         "lattice.wake_relaxation": relax})
        f = run_flutter(c, speed_range=(6.0, 14.0), tolerance=1e-7)
        lin[label] = {"flutter_speed_m_s": f.flutter_speed_m_s,
                      "flutter_frequency_hz": f.flutter_frequency_hz}
    out["linear_flutter"] = lin
    out["meta"]["wall_s"] = {"branch": time.perf_counter() - t0 - (time.perf_counter() - t1),
                             "lattice_hopf_and_linear": time.perf_counter() - t1}
    save()
    log(json.dumps({k: v for k, v in out.items() if k != "branch"}, default=float, indent=1))


if __name__ == "__main__":
    main()
