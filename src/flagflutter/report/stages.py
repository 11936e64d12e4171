"""The analysis stages of ``flagflutter reproduce``: pure functions of (case, options).

Each stage runs one group of analyses of Tang, Yamamoto & Dowell (2003) on a case and returns a
:class:`~flagflutter.report.cache.StageOutput`: a flat dict of headline numbers and xarray
Datasets of its curves (``units`` and ``long_name`` on every variable). Stages do not read or
write files and do not depend on each other (a stage that needs the flutter speed computes it:
a second or two), so they can run in any order, in parallel, and be cached one by one
(:mod:`flagflutter.report.cache`).

The stage list and the settings of a quick and a full run are in :func:`plan`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from flagflutter.case import Case
from flagflutter.case.numbers import nondimensional
from flagflutter.errors import InputError
from flagflutter.report.cache import StageOutput
from flagflutter.report.cubic_stages import (
    stage_branches,
    stage_forced,
    stage_lco_points,
    stage_lco_runaway,
    stage_lco_sweep,
)
from flagflutter.report.flag_stages import (
    FLAG_FULL,
    FLAG_QUICK,
    own_list,
    stage_flag_lco,
    stage_flag_thresholds,
)
from flagflutter.report.large_amplitude_branch_stage import (
    LA_BRANCH_FULL,
    LA_BRANCH_QUICK,
    stage_large_amplitude_branch,
)
from flagflutter.report.large_amplitude_stage import VARIANTS as LA_VARIANTS
from flagflutter.report.large_amplitude_stage import stage_large_amplitude
from flagflutter.report.linear_stages import (
    stage_aero2d,
    stage_convergence,
    stage_flutter,
    stage_flutter_nx,
    stage_lattice,
    stage_modes,
)
from flagflutter.report.reference import reference_value

__all__ = ["LARGE_AMPLITUDE_FULL", "LARGE_AMPLITUDE_QUICK", "LARGE_AMPLITUDE_SPEEDS_DENSE",
           "STAGES", "StageSpec", "flag_specs",
           "large_amplitude_branch_spec", "large_amplitude_specs", "plan", "run_stage_function"]


STAGES: dict[str, Callable[..., StageOutput]] = {
    "large_amplitude": stage_large_amplitude,
    "large_amplitude_branch": stage_large_amplitude_branch,
    "branches": stage_branches,
    "modes": stage_modes,
    "lattice": stage_lattice,
    "flutter": stage_flutter,
    "flutter_nx": stage_flutter_nx,
    "convergence": stage_convergence,
    "aero2d": stage_aero2d,
    "forced": stage_forced,
    "lco_points": stage_lco_points,
    "lco_sweep": stage_lco_sweep,
    "lco_runaway": stage_lco_runaway,
    "flag_thresholds": stage_flag_thresholds,
    "flag_lco": stage_flag_lco,
}


def run_stage_function(function: str, case: Case, options: dict[str, Any]) -> StageOutput:
    """Call stage ``function`` (a key of :data:`STAGES`) with ``options``."""
    return STAGES[function](case, **options)


# ---------------------------------------------------------------------------------------------
# the plan


@dataclass(frozen=True)
class StageSpec:
    """One stage of a run: an id (unique in the run), its function and options.

    ``cost`` is a rough relative cost, used only to start the longest stages first.
    """

    id: str
    function: str
    options: dict[str, Any] = field(default_factory=dict)
    cost: float = 1.0
    title: str = ""


def _speed_list(lo: float, hi: float, step: float) -> list[float]:
    k = int(math.floor((hi - lo) / step + 1e-9))
    return [round(lo + i * step, 6) for i in range(k + 1)]


LARGE_AMPLITUDE_FULL: dict[str, Any] = dict(
    variants=["full", "paper"], chordwise=30, spanwise=4, wake_rows=30, duration=3.0,
    speed_ratios=[0.94, 1.01, 1.04, 1.12, 1.3],
    initial_amplitude=0.01, march_options={"time_step_ratio": 2, "frozen_geometry": True},
    coarse=False)
"""Large-amplitude sweeps of the full run: the lattice, simulated seconds per speed, speeds as
multiples of that lattice's U_f (denser near U_f), variants (keys of
:data:`flagflutter.report.large_amplitude_stage.VARIANTS`) and options passed to the march.

The lattice (issue 14: within 2 % of the paper lattice's amplitude at 30 m/s): 30 x 4 with 30
wake rows and dt = 2 dx / U (0.82 ms) gives an r.m.s. trailing-edge w/L of 0.16602 at 30 m/s,
0.58 % above the paper's 60 x 5 lattice at dt = dx / U (0.16506), frequency 20.76 Hz against
21.01 (-1.2 %; docs/data/large_amplitude_time_step_30x4.json and docs/large_amplitude_speed.md,
whole-cycle r.m.s.: the values 0.16463 / 0.16471 given here before counted a sample twice a
cycle). The speed
list fits the full run's budget (5 minutes more on 2 cores): 9 runs of 3 s a variant. The
coupling's corrections reuse each step's lattice operators (``frozen_geometry``: one lattice
build a step instead of ~2.6; the cycle moves by ~2e-7 at the default tolerance,
docs/large_amplitude_speed.md, lever 19)."""

LARGE_AMPLITUDE_SPEEDS_DENSE = [0.93, 0.97, 1.01, 1.03, 1.06, 1.1, 1.16, 1.22, 1.3]
"""The speed ratios to use once the march is 2x faster (denser near U_f)."""

LARGE_AMPLITUDE_QUICK: dict[str, Any] = dict(
    LARGE_AMPLITUDE_FULL, chordwise=10, spanwise=2, wake_rows=10, duration=2.0,
    speed_ratios=[0.94, 1.04, 1.3], march_options={"frozen_geometry": True}, coarse=True)
"""The quick run's: a coarse lattice (labelled so on the page; dt = dx / U, already 26 steps a
period), 3 speeds of 2 s (runs shorter
than 1.5 s cannot settle: the steady-state test needs 3 windows of 0.5 s). 4 speeds (7 runs a
variant, 11191 steps) took 147-176 CPU-s at load 3-5, over the quick run's budget of 1 minute
more on 2 cores; these 3 speeds (5 runs, 7975 steps a variant) took 133 CPU-s at load 4.5
(about 50 CPU-s from the per-step cost measured unloaded, 3.4 and 2.8 ms)."""


def large_amplitude_specs(quick: bool = False,
                          settings: dict[str, Any] | None = None) -> list[StageSpec]:
    """One stage per large-amplitude variant (they run side by side on the report's workers).

    ``settings`` overrides keys of :data:`LARGE_AMPLITUDE_FULL` (or :data:`LARGE_AMPLITUDE_QUICK`
    when ``quick``): ``variants``, ``chordwise``, ``spanwise``, ``wake_rows``, ``duration``,
    ``speed_ratios``, ``initial_amplitude``, ``march_options``, ``coarse``.
    """
    conf = dict(LARGE_AMPLITUDE_QUICK if quick else LARGE_AMPLITUDE_FULL)
    unknown = set(settings or {}) - set(conf)
    if unknown:
        raise InputError(f"large_amplitude: settings {', '.join(conf)} (got {sorted(unknown)})",
                         field="large_amplitude")
    conf.update(settings or {})
    variants = list(conf.pop("variants"))
    bad = [v for v in variants if v not in LA_VARIANTS]
    if bad:
        raise InputError(f"large_amplitude.variants: {', '.join(LA_VARIANTS)} (got {bad})",
                         field="large_amplitude.variants")
    # relative cost: rings x simulated seconds (the planar lattice about half the full's)
    rings = (conf["chordwise"] or 60) * (conf["spanwise"] or 5)
    runs = 2 * len(conf["speed_ratios"]) - 1
    specs = []
    for v in variants:
        cost = 0.05 * rings * runs * conf["duration"] * (1.0 if v in ("full", "linear_plate")
                                                          else 0.5)
        lattice = f"{conf['chordwise']} x {conf['spanwise']}"
        specs.append(StageSpec(f"large_amplitude_{v}", "large_amplitude",
                               dict(variant=v, **conf), cost,
                               f"large-amplitude sweep up and down, {LA_VARIANTS[v][0]} "
                               f"({lattice}{', coarse' if conf['coarse'] else ''})"))
    return specs


def large_amplitude_branch_spec(quick: bool = False) -> StageSpec:
    """The stage of the large-amplitude model's branch of limit cycles
    (:data:`~flagflutter.report.large_amplitude_branch_stage.LA_BRANCH_QUICK` or
    :data:`~flagflutter.report.large_amplitude_branch_stage.LA_BRANCH_FULL`); relative cost
    rings x orbits (measured: about 7 s an orbit on 8 x 2, 15-20 s on 20 x 3)."""
    conf = dict(LA_BRANCH_QUICK if quick else LA_BRANCH_FULL)
    lattice = f"{conf['chordwise']} x {conf['spanwise']}"
    cost = 0.1 * conf["chordwise"] * conf["spanwise"] * len(conf["amplitudes"])
    return StageSpec("large_amplitude_branch", "large_amplitude_branch", conf, cost,
                     f"large-amplitude branch of limit cycles ({lattice}"
                     f"{', coarse' if conf['coarse'] else ''})")


def plan(quick: bool = False,
         large_amplitude: dict[str, Any] | None = None) -> list[StageSpec]:
    """The stages of a run and their settings (quick: coarser; see the report's notes).

    The paper's speeds and forcing come from the reference file: LCO at
    ``lco_speed_m_s`` (30 m/s) and at the same ratio U / U_f as the paper,
    ``lco_speed_m_s / flutter_speed_m_s`` (30 / 29.5); forced response of amplitude
    ``forced_amplitude_f0`` from ``forced_start_hz`` to ``forced_stop_hz``.
    ``large_amplitude`` changes the settings of the large-amplitude sweeps
    (:func:`large_amplitude_specs`).
    """
    u_lco = float(reference_value("lco_speed_m_s"))
    ratio = u_lco / float(reference_value("flutter_speed_m_s"))
    ra = int(reference_value("rom_modes"))
    f_lo, f_hi = float(reference_value("forced_start_hz")), float(reference_value("forced_stop_hz"))
    f0 = float(reference_value("forced_amplitude_f0"))
    dt_forced = float(reference_value("forced_time_step_s"))
    nx_paper = [2, 3] + [int(n) for n in reference_value("lco_nx_values") if int(n) != 2]
    s_lo = float(reference_value("experiment_large_lco_lowest_speed_m_s"))
    if quick:
        forced = dict(step_hz=0.25, dwell_s=2.0, measure_s=1.0)
        sweep_speeds = _speed_list(round(s_lo), 32.0, 1.0)
        lco_duration, sweep_duration = 20.0, 10.0
        conv = [0.5, 1.0, 2.0]
        nx_flutter = [2, 3, 4, 5]
        nx_lco = [2, 3]
        probe = [0.03, 0.1, 0.2]
        runaway_speeds = _speed_list(round(s_lo), 32.0, 1.0)
        aero_full_lco: list[str] = []
    else:
        # the forced module's default dwell (5 s, settled to well under 1 % away from jumps)
        forced = dict(step_hz=0.1, dwell_s=5.0, measure_s=1.0)
        sweep_speeds = _speed_list(s_lo, 32.0, 0.25)
        lco_duration, sweep_duration = 30.0, 20.0
        conv = [0.5, 1.0, 2.0, 4.0]
        nx_flutter = [2, 3, 4, 5, 6]
        nx_lco = nx_paper
        probe = [0.01, 0.03, 0.06, 0.1, 0.2]
        runaway_speeds = _speed_list(s_lo, 32.0, 0.5)
        aero_full_lco = ["stiffness", "full"]
    specs = [
        StageSpec("modes", "modes", {}, 0.1, "in-vacuo modes"),
        StageSpec("lattice", "lattice", {}, 0.1, "vortex lattice"),
        StageSpec("flutter", "flutter", dict(speed_min=5.0, speed_max=50.0, points=46,
                                             rom_modes=ra), 3, "flutter, full and ROM"),
        StageSpec("flutter_nx", "flutter_nx",
                  dict(modes=nx_flutter, rom_modes=ra,
                       aeros=["full"] if quick else ["full", "rom"]),
                  2 * len(nx_flutter), "flutter against n_x"),
        StageSpec("convergence", "convergence", dict(factors=conv),
                  150 if 4.0 in conv else 5, "lattice convergence"),
        StageSpec("aero2d", "aero2d", dict(factors=[1.0, 2.0, 4.0] if not quick else [1.0, 2.0],
                                           speed_min=2.0, speed_max=40.0, points=39),
                  2, "2D theory"),
    ]
    for v in ("full", "stiffness", "inertia", "none"):
        cost = (100.0 / forced["step_hz"]) * forced["dwell_s"] * (0.004 if v != "none" else 0.001)
        specs.append(StageSpec(f"forced_{v}", "forced",
                               dict(nonlinearity=v, amplitude=f0, start_hz=f_lo, stop_hz=f_hi,
                                    dt=dt_forced, decimate=4, **forced),
                               cost, f"forced response, {v}"))
    variants = ["full", "stiffness", "inertia", "none"]
    specs.append(StageSpec("lco_rom", "lco_points",
                           dict(aero="rom", rom_modes=ra, nonlinearities=variants, speed=u_lco,
                                speed_ratio=ratio, duration=lco_duration, decimate=4,
                                spectrum_s=10.0), 4, "LCO at 30 m/s and 1.017 U_f, ROM"))
    if aero_full_lco:
        specs.append(StageSpec("lco_full", "lco_points",
                               dict(aero="full", rom_modes=ra, nonlinearities=aero_full_lco,
                                    speed=u_lco, speed_ratio=ratio, duration=lco_duration,
                                    decimate=4, spectrum_s=10.0),
                               40, "LCO at 30 m/s and 1.017 U_f, full model"))
    for nx in nx_lco:
        dirs = ["down", "up"] if nx == 3 else ["down"]
        specs.append(StageSpec(f"sweep_nx{nx}", "lco_sweep",
                               dict(nx=nx, nonlinearity="stiffness", speeds=sweep_speeds,
                                    directions=dirs, rom_modes=ra, duration=sweep_duration),
                               0.06 * len(sweep_speeds) * sweep_duration * len(dirs),
                               f"LCO sweep, stiffness only, n_x = {nx}"))
    specs.append(StageSpec("branches", "branches",
                           dict(aeros=["rom"] if quick else ["rom", "full"],
                                nonlinearities=["full", "stiffness", "inertia"],
                                harmonics=3 if quick else 5, rom_modes=ra, amplitude_max=0.3),
                           2 if quick else 8, "LCO branches by harmonic balance"))
    specs.append(StageSpec("lco_runaway", "lco_runaway",
                           dict(nonlinearities=["full", "inertia"], speeds=runaway_speeds,
                                rom_modes=ra, duration=sweep_duration, probe_ratio=0.97,
                                probe_amplitudes=probe, probe_nonlinearities=["full", "inertia",
                                                                              "stiffness"],
                                probe_duration=10.0 if not quick else 5.0),
                           5, "runaway with the inertia nonlinearity"))
    specs.extend(large_amplitude_specs(quick, large_amplitude))
    specs.append(large_amplitude_branch_spec(quick))
    return specs


def flag_specs(case: Case, quick: bool = False) -> list[StageSpec]:
    """The stages of the flag section for ``case`` (the case's own M* and H* added).

    Costs (for the order in which the report starts its stages, longest first) on the scale of
    :func:`plan`'s; measured CPU time of the full run's: 125 s (2D), 34 s (3D), 231 s (LCO)."""
    conf = FLAG_QUICK if quick else FLAG_FULL
    nd = nondimensional(case)
    own_m = float(nd["mass_ratio"])
    specs = []
    two = dict(conf["two_d"], mass_ratios=own_list(conf["two_d"]["mass_ratios"], own_m),
               aspect_ratio=None, own_mass_ratio=own_m)
    specs.append(StageSpec("flag_thresholds_2d", "flag_thresholds", two,
                           (0.6 if quick else 3.0) * len(two["mass_ratios"]),
                           "bare flag: U*_c(M*), infinite span"))
    if not nd["infinite_span"]:
        three = dict(conf["three_d"], mass_ratios=own_list(conf["three_d"]["mass_ratios"], own_m),
                     aspect_ratio=float(nd["aspect_ratio"]), own_mass_ratio=own_m)
        specs.append(StageSpec("flag_thresholds_3d", "flag_thresholds", three,
                               (0.6 if quick else 3.0) * len(three["mass_ratios"]),
                               f"bare flag: U*_c(M*), H* = {nd['aspect_ratio']:g}"))
    lco = conf["lco"]
    specs.append(StageSpec("flag_lco", "flag_lco", dict(lco),
                           0.1 * lco["chordwise"] * lco["duration_tau"]
                           * (2 * len(lco["speed_ratios"]) - 1),
                           f"bare flag: 2D LCO up and down, M* = {lco['mass_ratio']:g}"))
    return specs
