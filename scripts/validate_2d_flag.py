"""Validation study of the infinite-span ("2d") flag: critical reduced velocity against mass ratio.

A bare flag (``support.length = 0``) clamped at its leading edge, undamped
(``plate.damping_ratio = 0``), in the 2D vortex lattice. Nondimensional groups (the plate is
fixed at the built-in case's and the fluid density sets M*):

    M* = rho_f L / (rho_m h),   U* = U L sqrt(rho_m h / D),   omega* = omega L^2 sqrt(rho_m h / D)

What it does, for each M*:

1. **Survey** -- the largest growth rate over *all* eigenvalues of the full pencil (dense solve,
   the wake's neutral pole z = 1 of ``wake_relaxation = 1`` excluded) on a coarse lattice over
   U* in [1, 40]. This finds the first crossing and the unstable windows just above it without
   relying on branch tracking (section 4 checks ``run_flutter`` against it).
2. **Continuation** -- the first crossing is corrected on finer lattices with the package's
   secant refinement on the wake-condensed exact model (``refine_flutter`` +
   ``AeroelasticModel.condensed``), chordwise N = 60, 120, 240 (and 480 with ``--fine``) with
   n_x = 8 modes and a 20-chord wake without relaxation (``wake_relaxation = 1``: the last wake
   row then keeps the whole far wake's circulation, and U*_c is within 0.1 % of its
   long-wake value by 20 chords; with the default 0.992 it oscillates with the wake length by
   a few per cent and settles only beyond ~100 chords). Checks: a 40-chord wake, n_x = 12, and
   the package's default wake (5 chords, 0.992). U*_c converges at first order in 1/N, so the
   table gives the observed order p and a Richardson (p = 1) extrapolation to N -> infinity.
3. **3D** -- at M* = 1, the 3D lattice at aspect ratios H* = b / L, to check the published
   qualitative result that a finite span is more stable than an infinite one (Eloy, Souilliez &
   Schouveiler 2007, J. Fluids Struct. 23, 904-919, abstract) and approaches it as H* grows.
4. **API check** -- ``run_flutter`` (branch tracking) on the default-like 2D lattice at M* = 1
   against the dense survey on the same lattice.

No published numerical U*_c(M*) values are embedded: none could be retrieved in a form that can
be cited (the curves of Eloy et al. 2007/2008, Huang 1995, Kornecki et al. 1976, Guo & Paidoussis
2000 and Tang & Paidoussis 2007 are figures in the papers). Compare the printed table with them
by reading the figures (mind that some authors scale U on the semi-chord, U_b* = U* / 2, and
some use the inverse mass ratio 1 / M*).

Run:  python scripts/validate_2d_flag.py [--quick | --fine] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np
from scipy.optimize import brentq

from flagflutter.case import Case, case_with
from flagflutter.case.numbers import speed_scale
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.onset import max_growth, participation
from flagflutter.linear.onset import refine_onset as refine
from flagflutter.linear.system import build_model

BARE_FLAG = {"support.length": 0.0, "plate.damping_ratio": 0.0}
MASS_RATIOS = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
MODES = 8  # n_x; 6 is not enough at M* >= 5 (at M* = 20 the flutter mode itself changes)
SURVEY = {"chordwise": 30, "wake_chords": 10.0, "modes": MODES, "relaxation": 1.0}
SURVEY_GRID = np.arange(1.0, 40.0 + 1e-9, 0.5)


def flag_case(
    mstar: float,
    *,
    chordwise: int,
    wake_chords: float,
    modes: int = MODES,
    relaxation: float = 1.0,
    aerodynamics: str = "2d",
    aspect_ratio: float | None = None,
    spanwise: int = 5,
) -> Case:
    """The bare undamped flag at mass ratio ``mstar`` (fluid density set from the plate)."""
    base = case_with(Case(), **BARE_FLAG)
    p = base.plate
    changes = {
        "flow.density": mstar * p.mass_per_area / p.length,
        "model.aerodynamics": aerodynamics,
        "model.modes": modes,
        "lattice.chordwise": chordwise,
        "lattice.wake_rows": max(1, round(wake_chords * chordwise)),
        "lattice.wake_relaxation": relaxation,
    }
    if aerodynamics == "3d":
        changes["plate.width"] = float(aspect_ratio) * p.length
        changes["lattice.spanwise"] = spanwise
    return case_with(base, **changes)


def survey(mstar: float, grid: np.ndarray = SURVEY_GRID, beyond: float = 6.0, **lattice) -> dict:
    """Dense stability survey: growth-rate sign changes on ``grid`` (up to ``beyond`` past the
    first onset), each refined by Brent's method."""
    model = build_model(flag_case(mstar, **lattice))
    growth = []
    for u in grid:  # stop `beyond` past the first onset
        growth.append(max_growth(model, u)[0])
        onset = next((grid[i] for i, g in enumerate(growth) if g > 0), None)
        if onset is not None and u >= onset + beyond:
            break
    grid, growth = grid[: len(growth)], np.array(growth)
    if growth[0] > 0:
        raise RuntimeError(f"M* = {mstar}: already unstable at U* = {grid[0]}")
    crossings = []
    for i in np.nonzero(np.diff(np.sign(growth)) != 0)[0]:
        u = brentq(lambda v: max_growth(model, v)[0], grid[i], grid[i + 1], xtol=1e-5)
        crossings.append(
            {
                "ustar": u,
                "s_star": max_growth(model, u)[1],
                "onset": bool(growth[i + 1] > growth[i]),
            }
        )
    return {"mstar": mstar, "crossings": crossings}


def convergence(mstar: float, start: dict, chordwise: tuple[int, ...]) -> dict:
    """Continue the survey's first crossing through the lattice refinements."""
    u, s = refine(flag_case(mstar, **SURVEY), start["ustar"], start["s_star"])
    rows: dict[str, tuple[float, complex]] = {}
    for n in chordwise:  # wake 20 chords, no relaxation
        u, s = refine(flag_case(mstar, chordwise=n, wake_chords=20.0), u, s)
        rows[f"N={n}"] = (u, s)
    u120, s120 = rows["N=120"]
    rows["N=120 wake 40c"] = refine(flag_case(mstar, chordwise=120, wake_chords=40.0), u120, s120)
    rows["N=120 n_x=12"] = refine(
        flag_case(mstar, chordwise=120, wake_chords=20.0, modes=12), u120, s120
    )
    u60, s60 = rows["N=60"]
    rows["N=60 default wake"] = refine(
        flag_case(mstar, chordwise=60, wake_chords=5.0, relaxation=0.992), u60, s60
    )
    ns = list(chordwise)
    us = [rows[f"N={n}"][0] for n in ns]
    order = math.log2((us[-3] - us[-2]) / (us[-2] - us[-1])) if len(us) >= 3 else float("nan")
    extrap = 2.0 * us[-1] - us[-2]  # Richardson, first order in 1/N
    fine_case = flag_case(mstar, chordwise=ns[-1], wake_chords=20.0)
    part = participation(fine_case, *rows[f"N={ns[-1]}"])
    return {"rows": rows, "order": order, "extrapolated": extrap, "participation": part}


def api_check() -> dict:
    """run_flutter (the public API, branch tracking) against the dense survey, same lattice."""
    lat = dict(chordwise=60, wake_chords=5.0, relaxation=0.992)
    case = flag_case(1.0, **lat)
    f = speed_scale(case)
    t0 = time.perf_counter()
    r = run_flutter(case, speed_range=(2.0 / f, 20.0 / f), points=40)
    seconds = time.perf_counter() - t0
    dense = survey(1.0, np.arange(2.0, 9.0, 0.25), **lat)
    return {
        "run_flutter_ustar": r.reduced_flutter_velocity,
        "run_flutter_omega_star": 2 * math.pi * r.flutter_frequency_hz * case.plate.time_scale,
        "dense_ustar": dense["crossings"][0]["ustar"],
        "dense_omega_star": abs(dense["crossings"][0]["s_star"].imag),
        "notes": list(r.notes),
        "seconds": seconds,
    }


def three_d(mstar: float, aspect_ratios: tuple[float, ...], u2d: float) -> list[dict]:
    """Coarse 3D lattice (N = 30, 5 strips, 5-chord wake) U*_c against H* = b / L."""
    out = []
    for h in aspect_ratios:
        lat = dict(
            chordwise=30,
            wake_chords=5.0,
            relaxation=0.992,
            aerodynamics="3d",
            aspect_ratio=h,
            spanwise=5,
        )
        sv = survey(mstar, np.arange(1.0, 60.0 + 1e-9, 1.0), **lat)
        first = sv["crossings"][0] if sv["crossings"] else None
        out.append(
            {
                "H*": h,
                "ustar": first and first["ustar"],
                "omega_star": first and abs(first["s_star"].imag),
                "ratio_to_2d": first and first["ustar"] / u2d,
            }
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true", help="fewer M*, N up to 120, no 3D")
    group.add_argument("--fine", action="store_true", help="also N = 480 (slow)")
    ap.add_argument("--json", help="write the results to this file")
    args = ap.parse_args()
    mass_ratios = (0.1, 1.0, 5.0) if args.quick else MASS_RATIOS
    chordwise = (30, 60, 120) if args.quick else (60, 120, 240) + ((480,) if args.fine else ())
    t0 = time.perf_counter()
    results: dict = {"surveys": [], "convergence": {}}

    print(f"## 1. Survey (dense, N = 30, wake 10 chords, no relaxation, n_x = {MODES})\n")
    print("| M* | first U*_c | omega*_c | all crossings U* (+ onset / - restabilisation) |")
    print("|---|---|---|---|")
    for m in mass_ratios:
        sv = survey(m, **SURVEY)
        results["surveys"].append(sv)
        cr = sv["crossings"]
        marks = ", ".join(f"{c['ustar']:.3f}{'+' if c['onset'] else '-'}" for c in cr)
        first = cr[0] if cr else None
        print(
            f"| {m:g} | {first['ustar']:.3f} | {abs(first['s_star'].imag):.2f} | {marks} |"
            if first
            else f"| {m:g} | stable to U* = 40 | | |",
            flush=True,
        )

    print(
        f"\n## 2. Lattice convergence of the first crossing (n_x = {MODES}, wake 20 chords, "
        "no relaxation unless stated; omega*_c and modes at the finest N)\n"
    )
    keys = [f"N={n}" for n in chordwise] + ["N=120 wake 40c", "N=120 n_x=12", "N=60 default wake"]
    print("| M* | " + " | ".join(keys) + " | order p | U*_c(N->inf), p=1 | omega*_c | modes |")
    print("|---" * (len(keys) + 5) + "|")
    for sv in results["surveys"]:
        if not sv["crossings"]:
            continue
        m = sv["mstar"]
        cv = convergence(m, sv["crossings"][0], chordwise)
        results["convergence"][m] = cv
        last = cv["rows"][f"N={chordwise[-1]}"]
        part = "/".join(f"{p:.2f}" for p in cv["participation"][:4])
        print(
            f"| {m:g} | "
            + " | ".join(f"{cv['rows'][k][0]:.3f}" for k in keys)
            + f" | {cv['order']:.2f} | {cv['extrapolated']:.3f} | {last[1].imag:.2f} | {part} |",
            flush=True,
        )

    if not args.quick:
        print("\n## 3. Finite span at M* = 1 (3D lattice N = 30 x 5 strips, wake 5 chords)\n")
        u2d = results["convergence"][1.0]["rows"]["N=60"][0]
        c2d = survey(
            1.0, np.arange(1.0, 20.0 + 1e-9, 0.5), chordwise=30, wake_chords=5.0, relaxation=0.992
        )["crossings"][0]["ustar"]
        rows = three_d(1.0, (0.5, 1.0, 2.0, 5.0), c2d)
        results["three_d"] = rows
        print(f"2D on the same lattice: U*_c = {c2d:.3f} (N = 60, 20-chord wake: {u2d:.3f})\n")
        print("| H* = b/L | U*_c | omega*_c | U*_c / U*_c(2D) |\n|---|---|---|---|")
        for r in rows:
            print(
                f"| {r['H*']:g} | {r['ustar']:.3f} | {r['omega_star']:.2f} | "
                f"{r['ratio_to_2d']:.3f} |"
                if r["ustar"]
                else f"| {r['H*']:g} | stable | | |"
            )

        print(
            "\n## 4. Public API: run_flutter vs the dense survey (M* = 1, N = 60, wake 5 chords)\n"
        )
        ac = api_check()
        results["api"] = ac
        print(
            f"run_flutter: U*_c = {ac['run_flutter_ustar']:.4f}, omega*_c = "
            f"{ac['run_flutter_omega_star']:.3f} ({ac['seconds']:.0f} s); dense survey: U*_c = "
            f"{ac['dense_ustar']:.4f}, omega*_c = {ac['dense_omega_star']:.3f}"
        )
        for note in ac["notes"]:
            print(f"  note: {note}")

    print(f"\n({time.perf_counter() - t0:.0f} s)")
    if args.json:

        def enc(o):
            if isinstance(o, complex):
                return [o.real, o.imag]
            if isinstance(o, np.ndarray):
                return o.tolist()
            raise TypeError(type(o))

        with open(args.json, "w") as fh:
            json.dump({str(k): v for k, v in results.items()}, fh, default=enc, indent=1)


if __name__ == "__main__":
    main()
