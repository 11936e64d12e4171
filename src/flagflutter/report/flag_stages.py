"""The report's stages of the bare flag: U*_c(M*) in 2D and at the case's span, and the 2D LCO.

When the case is a **bare flag** (:func:`is_bare_flag`: ``support.length = 0``, the plate
clamped at its leading edge with nothing in front, as in most of the flag literature),
``flagflutter reproduce`` adds these stages (:func:`flagflutter.report.stages.flag_specs`) and
the page its "flag
literature" section (:mod:`.flag_section`). Everything is computed live from the case's plate
(its L, m_p = rho_m h, D and damping); the fluid density is set from each mass ratio
(rho_f = M* m_p / L), the speed is reported as U* = U L sqrt(m_p / D) and the frequency as
omega* = omega tau:

* ``flag_thresholds`` -- for each M*: the first onset of a dense eigenvalue survey on a coarse
  lattice (:func:`flagflutter.linear.onset.first_crossing`: no branch tracking), continued
  through finer lattices (:func:`~flagflutter.linear.onset.refine_onset`); the change between
  the last two lattices and, in 2D, the first-order Richardson value (the 2D error is first order
  in 1/N: docs/flag_literature.md); omega*_c, the largest mode share, and branch numbers along
  M* from the jumps of omega*_c (:data:`BRANCH_JUMP`, only where the M* list is dense enough);
* ``flag_lco`` -- the 2D large-amplitude model at one M*, swept up and down in U* around the
  linear threshold of its own lattice (:func:`flagflutter.large_amplitude.sweep.
  large_amplitude_sweep`), with the verdict up against down per speed
  (:func:`flagflutter.large_amplitude.sweep_rules.compare_up_down`).

Settings of the quick and the full run: :data:`FLAG_QUICK`, :data:`FLAG_FULL`.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.case.numbers import speed_scale
from flagflutter.report.cache import StageOutput
from flagflutter.report.stage_tools import finite, var, xarray

__all__ = ["BRANCH_JUMP", "FLAG_FULL", "FLAG_QUICK", "flag_case", "is_bare_flag", "own_list",
           "stage_flag_lco", "stage_flag_thresholds"]

BRANCH_JUMP = 1.3
"""A new critical branch where omega*_c rises by more than this factor from one M* to the next
(``scripts/flag_thresholds.py``: along a branch it rises by at most 1.19 per factor 1.49 in M*,
at a switch by 1.38 or more; the script applies the same rule to its 3D lists, a factor 2.33
apart, where the switches are jumps by 2 or more). Applied only when neighbouring M* are at most
:data:`BRANCH_MAX_STEP` apart; otherwise no branch number is given."""
BRANCH_MAX_STEP = 2.4

_MASS_RATIOS_FULL = [float(m) for m in np.geomspace(0.01, 20.0, 19)]
FLAG_FULL: dict[str, Any] = dict(
    two_d=dict(mass_ratios=_MASS_RATIOS_FULL, grid_ratio=1.0455,
               survey=dict(chordwise=30, wake_chords=10.0, modes=8),
               refine=[dict(chordwise=n, wake_chords=20.0, modes=8) for n in (60, 120, 240)]),
    three_d=dict(mass_ratios=_MASS_RATIOS_FULL[::2], grid_ratio=1.0455,
                 survey=dict(chordwise=20, spanwise=4, wake_chords=5.0, modes=6),
                 refine=[dict(chordwise=n, spanwise=s, wake_chords=10.0, modes=6)
                         for n, s in ((20, 4), (30, 6), (40, 8))]),
    lco=dict(mass_ratio=1.0, chordwise=16, modes=3, wake_chords=10.0,
             speed_ratios=[0.9, 1.1, 1.25, 1.45], duration_tau=8.0, seed=0.05,
             window_tau=1.5, tol=1e-8),
)
"""The full run's: 2D as ``scripts/flag_thresholds.py`` (survey N = 30, refinement N = 60,
120, 240) on 19 M* from 0.01 to 20 (every second one of them in 3D: survey 20 x 4, refinement
20 x 4, 30 x 6, 40 x 8); the case's own M* added. LCO: M* = 1, 16 panels, 3 Ritz modes, 8 tau
per speed at U*_c x ``speed_ratios`` of the same lattice, up and back down (7 runs). Fewer
panels with 3 modes, or 4 modes undamped, have the spurious weakly unstable high root of the
linear lattice with forces at the vortices (docs/flag_2d_nonlinear.md) below the flutter onset
(N = 8 and 10, 3 modes: growth 0.006 and 0.002 / tau at U* = 1, omega* 21 and 24), so that the
first onset would not be flutter; N = 16 with 3 modes is clean (U*_c = 5.16, omega*_c =
17.3)."""

_MASS_RATIOS_QUICK = _MASS_RATIOS_FULL[::6]
FLAG_QUICK: dict[str, Any] = dict(
    two_d=dict(mass_ratios=_MASS_RATIOS_QUICK, grid_ratio=1.12,
               survey=dict(chordwise=16, wake_chords=10.0, modes=8),
               refine=[dict(chordwise=n, wake_chords=20.0, modes=8) for n in (60, 120)]),
    three_d=dict(mass_ratios=_MASS_RATIOS_QUICK, grid_ratio=1.12,
                 survey=dict(chordwise=12, spanwise=3, wake_chords=5.0, modes=6),
                 refine=[dict(chordwise=n, spanwise=s, wake_chords=10.0, modes=6)
                         for n, s in ((12, 3), (20, 4))]),
    lco=dict(mass_ratio=1.0, chordwise=8, modes=2, wake_chords=10.0,
             speed_ratios=[0.9, 1.3], duration_tau=5.0, seed=0.05, window_tau=1.2,
             tol=1e-8),
)
"""The quick run's: 4 M* (0.01, 0.126, 1.59, 20: a factor 12.6 apart, too sparse to number
branches) and the case's own, a coarser survey grid (12 % apart) and lattice (N = 16, 12 x 3),
refinement to N = 120 (2D) and 20 x 4 (3D); LCO on 8 panels with 2 Ritz modes (3 modes there
have the spurious root; 2 are clean: U*_c = 4.15, 20 % below the full run's lattice), 5 tau per
speed at 0.9 and 1.3 U*_c, up and back down (3 runs: the down run at 0.9 U*_c starts from the
cycle at 1.3, the test of hysteresis). Measured with 7 M*, refinement to 30 x 6 and three LCO
speeds: 519 s of stages at a load of 5.5 on 2 cores, over the budget (about a minute more)."""


def is_bare_flag(case: Case) -> bool:
    """The rule of the report's flag section: the case has no rigid support
    (``support.length == 0``), i.e. the plate is clamped at its leading edge."""
    return float(case.support.length) == 0.0


def flag_case(case: Case, mass_ratio: float, *, chordwise: int, wake_chords: float,
              modes: int, spanwise: int | None = None, aspect_ratio: float | None = None,
              force_sampling: str | None = None) -> Case:
    """``case`` at mass ratio ``mass_ratio`` on a lattice: 3D at H* = ``aspect_ratio`` when
    ``spanwise`` is given, else infinite span; no support, no wake relaxation."""
    p = case.plate
    changes: dict[str, Any] = {
        "support.length": 0.0,
        "flow.density": mass_ratio * p.mass_per_area / p.length,
        "model.modes": int(modes),
        "lattice.chordwise": int(chordwise),
        "lattice.wake_rows": max(1, round(wake_chords * chordwise)),
        "lattice.wake_relaxation": 1.0,
    }
    if spanwise is not None:
        changes.update({"model.aerodynamics": "3d", "lattice.spanwise": int(spanwise),
                        "plate.width": float(aspect_ratio) * p.length})
    else:
        changes["model.aerodynamics"] = "2d"
    if force_sampling is not None:
        changes["lattice.force_sampling"] = force_sampling
    return case_with(case, **changes)


def own_list(mass_ratios: list[float], own: float) -> list[float]:
    """The M* list with the case's own M* added (unless within 0.1 % of one of them)."""
    ms = [float(m) for m in mass_ratios]
    if all(abs(math.log(own / m)) > 1e-3 for m in ms):
        ms.append(float(own))
    return sorted(ms)


def _lattice_label(spec: dict[str, Any]) -> str:
    if spec.get("spanwise") is not None:
        return f"{spec['chordwise']}x{spec['spanwise']}"
    return f"N={spec['chordwise']}"


def _label_branches(omega: list[float | None], mass_ratios: list[float]) -> list[int | None]:
    """Branch numbers along M* (:data:`BRANCH_JUMP`), or all None when the list is sparse."""
    steps = [b / a for a, b in zip(mass_ratios, mass_ratios[1:], strict=False)]
    if not steps or max(steps) > BRANCH_MAX_STEP:
        return [None] * len(omega)
    out: list[int | None] = []
    branch, last = 1, None
    for w in omega:
        if w is None:
            out.append(None)
            continue
        if last is not None and w > BRANCH_JUMP * last:
            branch += 1
        out.append(branch)
        last = w
    return out


def _threshold_row(case: Case, m: float, survey: dict, refine: list[dict], grid: np.ndarray,
                   span: dict[str, Any]) -> dict[str, Any]:
    from flagflutter.linear.onset import first_crossing, participation, refine_onset

    row: dict[str, Any] = {"survey": None, "ustar": [], "omega": [], "share": None, "note": ""}
    sv = first_crossing(flag_case(case, m, **survey, **span), grid)
    if sv is None:
        row["note"] = f"stable to U* = {grid[-1]:g} on the survey lattice"
        return row
    row["survey"] = sv[0]
    u, s = sv
    for spec in refine:
        u, s = refine_onset(flag_case(case, m, **spec, **span), u, s)
        row["ustar"].append(u)
        row["omega"].append(abs(s.imag))
        if not math.isfinite(u):
            row["note"] = f"the refinement lost the branch on {_lattice_label(spec)}"
            row["ustar"] += [math.nan] * (len(refine) - len(row["ustar"]))
            row["omega"] += [math.nan] * (len(refine) - len(row["omega"]))
            return row
    part = participation(flag_case(case, m, **refine[-1], **span), u, complex(0.0, abs(s.imag)))
    row["share"] = int(np.argmax(part)) + 1
    row["share_value"] = float(np.max(part))
    return row


def stage_flag_thresholds(case: Case, *, mass_ratios: list[float], grid_ratio: float,
                          survey: dict[str, Any], refine: list[dict[str, Any]],
                          aspect_ratio: float | None, own_mass_ratio: float) -> StageOutput:
    """U*_c(M*) of the bare flag, infinite span (``aspect_ratio`` None) or at H* =
    ``aspect_ratio``: survey, refinement through ``refine``, branch (module docstring).

    Numbers under ``flag_2d_`` or ``flag_3d_``: per M* (lists in M* order) U*_c on the finest
    lattice, omega*_c, the change between the last two lattices, the Richardson value (2D),
    the branch and the largest mode share; the case's own M* and its U*_c, omega*_c.
    """
    three_d = aspect_ratio is not None
    p = "flag_3d_" if three_d else "flag_2d_"
    span: dict[str, Any] = {"aspect_ratio": aspect_ratio} if three_d else {}
    from flagflutter.linear.onset import ustar_grid

    grid = ustar_grid(2.0, 250.0, grid_ratio)
    t0 = time.perf_counter()
    rows = [_threshold_row(case, m, survey, refine, grid, span) for m in mass_ratios]
    labels = [_lattice_label(s) for s in refine]
    us = np.array([r["ustar"] if r["ustar"] else [math.nan] * len(refine) for r in rows])
    om = np.array([r["omega"] if r["omega"] else [math.nan] * len(refine) for r in rows])
    fine, fine_w = us[:, -1], om[:, -1]
    change = us[:, -1] - us[:, -2] if len(refine) >= 2 else np.full(len(rows), np.nan)
    ratio = refine[-1]["chordwise"] / refine[-2]["chordwise"] if len(refine) >= 2 else 2.0
    rich = fine + change / (ratio - 1.0) if not three_d else np.full(len(rows), np.nan)
    branch = _label_branches([finite(w) for w in fine_w], list(mass_ratios))
    xr = xarray()
    ds = xr.Dataset(
        {
            "ustar_c": var(("mass_ratio", "lattice"), us, "1",
                           "critical reduced velocity U*_c = U_c L sqrt(m_p / D)"),
            "omega_star_c": var(("mass_ratio", "lattice"), om, "1",
                                "reduced angular frequency omega*_c = omega_c tau"),
            "survey_ustar_c": var("mass_ratio", [np.nan if r["survey"] is None else r["survey"]
                                                 for r in rows], "1",
                                  f"U*_c of the survey lattice {_lattice_label(survey)}"),
            "richardson_ustar_c": var("mass_ratio", rich, "1",
                                      "first-order Richardson value of the last two lattices"),
            "branch": var("mass_ratio", [-1 if b is None else b for b in branch], "1",
                          "critical branch along M* (-1: not numbered)"),
            "largest_share_mode": var("mass_ratio", [-1 if r["share"] is None else r["share"]
                                                     for r in rows], "1",
                                      "cantilever mode of largest share in the flutter mode"),
        },
        coords={"mass_ratio": ("mass_ratio", np.asarray(mass_ratios, float),
                               {"units": "1", "long_name": "mass ratio M* = rho_f L / (rho_m h)"}),
                "lattice": ("lattice", labels, {"long_name": "refinement lattice"})},
        attrs={"title": "bare flag U*_c(M*), " + (f"H* = {aspect_ratio:g}" if three_d
                                                 else "infinite span"),
               "aspect_ratio": -1.0 if not three_d else float(aspect_ratio),
               "survey_lattice": _lattice_label(survey)},
    )
    k_own = int(np.argmin([abs(math.log(m / own_mass_ratio)) for m in mass_ratios]))
    ok = np.isfinite(fine)
    nums: dict[str, Any] = {
        p + "aspect_ratio": aspect_ratio,
        p + "mass_ratios": [float(m) for m in mass_ratios],
        p + "lattices": labels,
        p + "survey_lattice": _lattice_label(survey),
        p + "survey_grid_ratio": float(grid_ratio),
        p + "ustar_c": [finite(u) for u in fine],
        p + "omega_star_c": [finite(w) for w in fine_w],
        p + "change_last_two": [finite(c) for c in change],
        p + "relative_change_last_two": [finite(c / u) if u else None
                                         for c, u in zip(change, fine, strict=True)],
        p + "branch": branch,
        p + "branch_jump": float(BRANCH_JUMP),
        p + "largest_share_mode": [r["share"] for r in rows],
        p + "notes": [r["note"] for r in rows],
        p + "own_mass_ratio": float(mass_ratios[k_own]),
        p + "own_ustar_c": finite(fine[k_own]),
        p + "own_omega_star_c": finite(fine_w[k_own]),
        p + "lowest_ustar_c": finite(np.nanmin(fine)) if ok.any() else None,
        p + "lowest_at_mass_ratio": float(mass_ratios[int(np.nanargmin(fine))])
        if ok.any() else None,
        p + "seconds": time.perf_counter() - t0,
    }
    if not three_d:
        nums[p + "richardson"] = [finite(x) for x in rich]
        nums[p + "own_richardson"] = finite(rich[k_own])
    name = "flag_thresholds_3d" if three_d else "flag_thresholds_2d"
    return StageOutput(nums, {name: ds})


def _lco_linear(case: Case) -> tuple[float, float] | None:
    """(U*_c, omega*_c) of the LCO lattice's linear model (dense survey, U* 1 to 30)."""
    from flagflutter.linear.onset import first_crossing, ustar_grid

    sv = first_crossing(case, ustar_grid(1.0, 30.0, 1.05))
    return None if sv is None else (sv[0], abs(sv[1].imag))


def stage_flag_lco(case: Case, *, mass_ratio: float, chordwise: int, modes: int,
                   wake_chords: float, speed_ratios: list[float], duration_tau: float,
                   seed: float, window_tau: float, tol: float) -> StageOutput:
    """Limit cycles of the bare 2D flag at ``mass_ratio``, swept up and back down.

    The case's plate in infinite span, ``chordwise`` panels, ``modes`` Ritz coordinates, the
    linear model's forces at the vortices (as the march's); U*_c, omega*_c of that lattice by a
    dense survey; the sweep at U* = U*_c x ``speed_ratios`` (rounded to 1e-3), ``duration_tau``
    tau a speed, seeded at trailing-edge w/L = ``seed``, steady-state windows of ``window_tau``
    tau; coupling tolerance ``tol``. Numbers under ``flag_lco_``.
    """
    from flagflutter.large_amplitude.limit_cycle import DEFAULT_RTOL
    from flagflutter.large_amplitude.sweep import large_amplitude_sweep
    from flagflutter.large_amplitude.sweep_rules import DEFAULT_TOL, compare_up_down

    c = flag_case(case, mass_ratio, chordwise=chordwise, wake_chords=wake_chords, modes=modes,
                  force_sampling="vortex")
    f, tau = speed_scale(c), c.plate.time_scale
    p = "flag_lco_"
    nums: dict[str, Any] = {p + k: v for k, v in dict(
        mass_ratio=float(mass_ratio), chordwise=int(chordwise), modes=int(modes),
        duration_tau=float(duration_tau), seed=float(seed), window_tau=float(window_tau),
        speed_ratios=[float(q) for q in speed_ratios], tol=float(tol),
        up_down_tol=float(DEFAULT_TOL), steady_rtol=float(DEFAULT_RTOL)).items()}
    lin = _lco_linear(c)
    if lin is None:
        nums[p + "conclusion"] = "No linear onset of the LCO lattice up to U* = 30: not swept."
        return StageOutput(nums)
    uc, wc = lin
    nums.update({p + "ustar_c": uc, p + "omega_star_c": wc})
    ustars = sorted({round(uc * q, 3) for q in speed_ratios})
    t0 = time.perf_counter()
    runs = large_amplitude_sweep(c, [u / f for u in ustars], direction="both",
                                 duration=duration_tau * tau, initial_amplitude=seed, tol=tol,
                                 window_s=window_tau * tau)
    rows = []
    for r in runs:
        row = dict(r.summary())
        row["ustar"] = round(r.speed_m_s * f, 6)
        row["omega_star"] = (2 * math.pi * r.frequency_hz * tau) if r.frequency_hz else None
        g = finite(r.growth_rate_per_s)
        row["growth_per_tau"] = None if g is None else g * tau
        rows.append(row)
    seconds = time.perf_counter() - t0
    pairs = compare_up_down([dict(rw, speed_m_s=rw["ustar"]) for rw in rows], floor=seed)
    for leg in ("up", "down"):
        sel = [rw for rw in rows if rw.get("direction") == leg]
        nums[p + f"{leg}_ustar"] = [rw["ustar"] for rw in sel]
        nums[p + f"{leg}_outcome"] = [rw["outcome"] for rw in sel]
        nums[p + f"{leg}_rms"] = [finite(rw["rms_tip_w_over_l"]) for rw in sel]
        nums[p + f"{leg}_omega_star"] = [finite(rw["omega_star"]) for rw in sel]
        nums[p + f"{leg}_growth_per_tau"] = [rw["growth_per_tau"] for rw in sel]
        nums[p + f"{leg}_start"] = [rw.get("start") for rw in sel]
    nums[p + "compared_ustar"] = [pr["speed_m_s"] for pr in pairs]
    nums[p + "verdicts"] = [pr["verdict"] for pr in pairs]
    nums[p + "differences"] = [finite(pr["difference"]) for pr in pairs]
    nums.update({p + "steps": sum(int(rw.get("steps") or 0) for rw in rows),
                 p + "sweep_seconds": seconds})
    xr = xarray()
    ds = xr.Dataset(
        {
            "ustar": var("run", [rw["ustar"] for rw in rows], "1", "U* of the run"),
            "direction": var("run", [rw.get("direction", "") for rw in rows], "1",
                             "leg of the sweep"),
            "outcome": var("run", [rw["outcome"] for rw in rows], "1", "outcome"),
            "rms": var("run", [np.nan if rw["rms_tip_w_over_l"] is None
                               else rw["rms_tip_w_over_l"] for rw in rows], "1",
                       "r.m.s. trailing-edge w/L (nondimensional)"),
            "omega_star": var("run", [np.nan if rw["omega_star"] is None else rw["omega_star"]
                                      for rw in rows], "1", "omega* = 2 pi f tau"),
            "growth_per_tau": var("run", [np.nan if rw["growth_per_tau"] is None
                                          else rw["growth_per_tau"] for rw in rows], "1",
                                  "growth rate of the window r.m.s. x tau"),
        },
        coords={"run": ("run", np.arange(len(rows)), {"long_name": "run, in sweep order"})},
        attrs={"title": f"bare 2D flag LCO, M* = {mass_ratio:g}", "ustar_c": uc,
               "omega_star_c": wc, "chordwise": int(chordwise), "modes": int(modes)},
    )
    return StageOutput(nums, {"flag_lco": ds})
