"""The 3D large-amplitude model's branch of limit cycles from its Hopf point (issue 15).

The paper's plate and support on a 3D lattice (``--lattice``, wake rows = chordwise panels,
relaxation 0.992 of the last row), 3 Ritz coordinates, the exact plate in the lattice that
follows it (``Stepper3D``), k = ``--k`` wake rows a step:

1. the linear discrete-time flutter speed of the same lattice (``run_flutter``) and the
   march's own Hopf point at its step dt = k dx / U (equal for k = 1: the same lattice);
2. the Hopf point at N = ``--steps`` per period (default round(T_h / dt_h): the branch
   starts at the lattice's own step), dt = T / N along the branch;
3. the branch, continued in a_1 at the section p_1 = 0 by Newton-Picard, with the projected
   Floquet multipliers at every orbit, folds and the criticality (stops above
   ``--max-speed`` or at a trailing-edge peak above ``--max-peak``);
4. ``--check-speeds``: at those speeds, a long march at the branch's dt (T / N at the
   interpolated branch point) from the branch's orbit perturbed, its cycle over the last
   periods against the branch (amplitude and frequency), and the decay of the perturbation
   per period against the leading non-phase multiplier;
5. ``--lattice-dt-speeds``: at those speeds, the orbit at the lattice's own step (N =
   round(T U / (k dx)), so dt = T / N is k dx / U to 1 / (2 N)) shot from the nearest branch
   point: the branch at fixed N is the march at dt = T / N_h, whose wake rows are U T / (k N_h)
   long instead of dx, and this measures what that changes (``--only-lattice-dt`` adds it to
   an existing ``--out``).

Writes ``--out`` (default docs/data/large_amplitude_branch3d.json) after every point.

    nice python scripts/large_amplitude_branch3d.py                       # 20 x 3
    nice python scripts/large_amplitude_branch3d.py --lattice 60x5 \\
        --out docs/data/large_amplitude_branch3d_60x5.json
    nice python scripts/large_amplitude_branch3d.py --defect 1 0.03 --max-speed 34 \\
        --check-speeds --out docs/data/large_amplitude_branch3d_defect1_0.03.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.large_amplitude.branch3d import Model3D, branch_3d, hopf_3d  # noqa: E402
from flagflutter.large_amplitude.periodic2d import march_cycle_statistics  # noqa: E402
from flagflutter.linear.flutter import run_flutter  # noqa: E402

AMPLITUDES = [0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.11, 0.12,
              0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.20, 0.22, 0.24, 0.26]


def _case(lattice: str) -> Case:
    n, m = (int(v) for v in lattice.split("x"))
    return case_with(Case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                "lattice.wake_rows": n})


def _check(model: Model3D, point: dict, steps: int, periods: int, size: float) -> dict:
    """A march of ``periods`` periods at the point's dt from its orbit perturbed by ``size``
    (scaled, random): its cycle over the last third against the orbit, and the decay of the
    period-to-period change (the phase multiplier's neutral part cancels in the difference)."""
    u, period = point["speed_m_s"], point["period_s"]
    st = model.stepper(u, period / steps)
    x = np.array(point["x"])
    s = st.scale()
    rng = np.random.default_rng(1)
    xp = x + size * s * rng.standard_normal(x.size) * ~model.zero
    state = st.unpack(xp)
    cpl = st.coupling(state)
    w, sections = [], [st.pack(state)]
    t0 = time.perf_counter()
    for _ in range(periods):
        for _ in range(steps):
            w.append(float(st.tip(state.a)[1]))
            state = st.step(state, cpl)
        sections.append(st.pack(state))
    w.append(float(st.tip(state.a)[1]))
    w = np.array(w)
    t = np.arange(w.size) * period / steps
    last = w[-(periods // 3) * steps - 1:]
    cyc = march_cycle_statistics(t[-last.size:], last, max(2, periods // 3 - 1))
    d = [np.max(np.abs((sections[i + 1] - sections[i]) / s)) for i in range(periods)]
    ratios = [d[i + 1] / d[i] for i in range(len(d) - 1) if d[i] > 0]
    return {"speed_m_s": u, "periods": periods, "perturbation": size,
            "march": cyc, "rms_rel_diff": cyc["rms_tip_w_over_l"] / point["rms_tip_w_over_l"] - 1,
            "frequency_rel_diff": cyc["frequency_hz"] / point["frequency_hz"] - 1,
            "change_per_period": d, "decay_ratios": ratios,
            "max_multiplier": point["max_multiplier"], "wall_s": time.perf_counter() - t0}


def _lattice_dt_orbit(case: Case, model: Model3D, point: dict, steps: int) -> dict:
    """The orbit at N = round(T U / (k dx)) from the branch point (marched two periods at
    the new dt, then shot at the point's speed), against the branch point."""
    from flagflutter.large_amplitude.periodic3d import periodic_orbit_3d

    u, period = point["speed_m_s"], point["period_s"]
    n_lat = int(round(period * u / (model.k * model.dx)))
    st = model.stepper(u, period / steps)
    t0 = time.perf_counter()
    orb = periodic_orbit_3d(case, u, st.unpack(np.array(point["x"])), period, steps=n_lat,
                            time_step_ratio=model.k, coupling_tol=model.coupling_tol,
                            **model.options)
    return {"speed_m_s": u, "steps_per_period": n_lat, "dt_s": orb.period_s / n_lat,
            "lattice_dt_s": model.k * model.dx / u, "rms_tip_w_over_l": orb.rms_tip_w_over_l,
            "frequency_hz": orb.frequency_hz, "residual": orb.residual,
            "stable": orb.stable, "branch_steps_per_period": steps,
            "branch_rms_tip_w_over_l": point["rms_tip_w_over_l"],
            "branch_frequency_hz": point["frequency_hz"],
            "rms_rel_diff_branch_minus_lattice_dt":
            point["rms_tip_w_over_l"] / orb.rms_tip_w_over_l - 1.0,
            "frequency_rel_diff_branch_minus_lattice_dt":
            point["frequency_hz"] / orb.frequency_hz - 1.0,
            "marches": orb.info["marches"], "wall_s": time.perf_counter() - t0}


def _remeasure(model: Model3D, path: Path) -> None:
    """Each stored orbit's measures again (``Model3D.measure``: with the mean and the r.m.s.
    about it) and the criticality from the first three orbits' r.m.s. about the mean."""
    from flagflutter.large_amplitude.continuation import criticality_fit

    out = json.loads(path.read_text())
    br = out["branch"]
    steps = out["hopf_fixed_steps"]["steps_per_period"]
    for p in br["branch"]:
        p.update(model.measure(np.array(p["x"]), p["period_s"],
                               p.get("steps_per_period") or steps, p["speed_m_s"]))
    pts = br["branch"][:3]
    crit, c2, _ = criticality_fit(np.array([p["std_tip_w_over_l"] for p in pts]),
                                  np.array([p["speed_m_s"] for p in pts]), br["hopf_speed_m_s"])
    br.update(criticality=crit, speed_coefficient_m_s=c2, criticality_measure="std_tip_w_over_l")
    path.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"{path}: {crit}, c2 = {c2:.4g} m/s (r.m.s. about the mean)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lattice", default="20x3")
    ap.add_argument("--k", type=int, default=1, help="time_step_ratio")
    ap.add_argument("--bracket", type=float, nargs=2, default=[27.0, 28.5],
                    help="speeds below / above the Hopf point, m/s")
    ap.add_argument("--steps", type=int, default=None, help="N per period along the branch")
    ap.add_argument("--amplitudes", type=float, nargs="+", default=AMPLITUDES)
    ap.add_argument("--max-speed", type=float, default=36.0)
    ap.add_argument("--max-peak", type=float, default=0.45)
    ap.add_argument("--subspace", type=int, default=20)
    ap.add_argument("--lattice-steps", action="store_true",
                    help="each orbit at N = round(T U / (k dx)): the lattice's own step")
    ap.add_argument("--hopf-method", default="dense", choices=["dense", "arnoldi"])
    ap.add_argument("--check-speeds", type=float, nargs="*", default=[29.0, 30.0, 32.0])
    ap.add_argument("--check-periods", type=int, default=60)
    ap.add_argument("--lattice-dt-speeds", type=float, nargs="*", default=[29.0, 30.0, 32.0])
    ap.add_argument("--remeasure", action="store_true",
                    help="only the measures of the stored orbits again (mean and r.m.s. about "
                         "it) and the criticality from the r.m.s. about the mean, in --out")
    ap.add_argument("--only-lattice-dt", action="store_true",
                    help="only the orbits at the lattice's dt, added to an existing --out")
    ap.add_argument("--coupling-tol", type=float, default=1e-11)
    ap.add_argument("--defect", type=float, nargs=2, default=None, metavar=("MODE", "DELTA"),
                    help="a plate curved at rest: the stress-free shape is Ritz mode MODE "
                         "(1-based) scaled to a trailing-edge w/L of DELTA")
    ap.add_argument("--out", type=Path, default=Path("docs/data/large_amplitude_branch3d.json"))
    args = ap.parse_args()
    case = _case(args.lattice)
    options: dict = {}
    if args.defect is not None:
        probe = Model3D(case).base
        mode, delta = int(args.defect[0]), float(args.defect[1])
        e = np.zeros(probe.n)
        e[mode - 1] = 1e-6
        rest = np.zeros(probe.n)
        rest[mode - 1] = delta / (float(probe.tip(e)[1]) / 1e-6)
        options["rest"] = rest
    model = Model3D(case, time_step_ratio=args.k, coupling_tol=args.coupling_tol, **options)
    if args.remeasure:
        _remeasure(model, args.out)
        return
    if args.only_lattice_dt:
        out = json.loads(args.out.read_text())
        steps = out["hopf_fixed_steps"]["steps_per_period"]
        rows = out.setdefault("lattice_dt_orbits", [])
        for u in args.lattice_dt_speeds:
            near = min(out["branch"]["branch"], key=lambda p: abs(p["speed_m_s"] - u))
            rows.append(_lattice_dt_orbit(case, model, near, steps))
            print(json.dumps(rows[-1]), flush=True)
            args.out.write_text(json.dumps(out, indent=1, default=float) + "\n")
        return
    log = lambda s: print(s, flush=True)  # noqa: E731
    out: dict = {"meta": {"case": f"Case() with lattice {args.lattice}, wake_rows = chordwise, "
                                  f"{case.model.modes} Ritz coordinates, exact plate in the "
                                  "lattice that follows it",
                          "time_step_ratio": args.k, "coupling_tol": args.coupling_tol,
                          "subspace": args.subspace, "lattice_steps": args.lattice_steps,
                          "defect": None if args.defect is None else {
                              "mode": int(args.defect[0]), "trailing_edge_w_over_l":
                              float(args.defect[1]), "rest": options["rest"].tolist()},
                          "amplitude": "a_1 at the section p_1 = 0 (t = 0)",
                          "dt_convention": "dt = T / N, N fixed along the branch",
                          "load_average_start": os.getloadavg()[0]}}

    def save() -> None:
        args.out.write_text(json.dumps(out, indent=1, default=float) + "\n")

    t0 = time.perf_counter()
    fl = run_flutter(case, speed_range=(20.0, 36.0), points=17, tolerance=1e-7)
    out["linear_flutter"] = {"speed_m_s": fl.flutter_speed_m_s,
                             "frequency_hz": fl.flutter_frequency_hz,
                             "wall_s": time.perf_counter() - t0}
    log(f"linear flutter {out['linear_flutter']}")
    t1 = time.perf_counter()
    lat = hopf_3d(model, tuple(args.bracket), xtol=1e-7, method=args.hopf_method, progress=log)
    out["hopf_lattice_dt"] = lat.to_dict()
    out["hopf_lattice_dt"]["minus_linear_m_s"] = lat.speed_m_s - fl.flutter_speed_m_s
    save()
    steps = args.steps or int(round(1.0 / (lat.frequency_hz * lat.dt_s)))
    if args.lattice_steps:  # the branch starts at the lattice-step Hopf point itself
        hopf = dataclasses.replace(lat, steps=steps)
    else:
        hopf = hopf_3d(model, tuple(args.bracket), steps=steps, dt_guess=lat.dt_s, xtol=1e-7,
                       method=args.hopf_method, progress=log)
    out["hopf_fixed_steps"] = hopf.to_dict()
    out["fixed_point_tip_w_over_l"] = float(model.base.tip(hopf.x_star[:model.n])[1])
    out["meta"]["hopf_wall_s"] = time.perf_counter() - t1
    save()
    pts: list = []

    def on_point(p) -> None:
        d = p.to_dict()
        d["x"] = p.x.tolist()
        pts.append(d)
        out["branch_so_far"] = pts
        save()

    t2 = time.perf_counter()
    br = branch_3d(model, hopf, args.amplitudes, max_speed=args.max_speed,
                   max_peak=args.max_peak, subspace=args.subspace,
                   lattice_steps=args.lattice_steps, progress=log,
                   on_point=on_point)
    out.pop("branch_so_far", None)
    out["branch"] = br.to_dict()
    for d, p in zip(out["branch"]["branch"], pts, strict=True):
        d["x"] = p["x"]
    out["meta"]["branch_wall_s"] = time.perf_counter() - t2
    out["meta"]["load_average_end"] = os.getloadavg()[0]
    save()
    checks = []
    for u in args.check_speeds:
        near = min(out["branch"]["branch"], key=lambda p: abs(p["speed_m_s"] - u))
        checks.append(_check(model, near, near.get("steps_per_period") or steps,
                             args.check_periods, 1e-3))
        log(json.dumps({k: v for k, v in checks[-1].items()
                        if k not in ("change_per_period",)}, default=float))
        out["march_checks"] = checks
        save()
    rows = []
    for u in args.lattice_dt_speeds:
        near = min(out["branch"]["branch"], key=lambda p: abs(p["speed_m_s"] - u))
        rows.append(_lattice_dt_orbit(case, model, near, near.get("steps_per_period") or steps))
        log(json.dumps(rows[-1]))
        out["lattice_dt_orbits"] = rows
        save()
    log(json.dumps({k: v for k, v in out.items() if k != "branch"}, default=float)[:2000])


if __name__ == "__main__":
    main()
