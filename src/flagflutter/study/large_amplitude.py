"""The ``large-amplitude`` analysis of a study: one run, or one up/down speed sweep, a point.

A point with ``speed`` is :func:`flagflutter.large_amplitude.limit_cycle.run_large_amplitude_lco`
(what ``flagflutter lco --model large-amplitude --speed U --json`` prints, without the time
history); a point with ``speeds`` is
:func:`flagflutter.large_amplitude.sweep.large_amplitude_sweep`, continued from speed to speed
as in the experiment, so that a jump and a hysteresis band show. A whole sweep is one point:
the grid maps it over case fields (a hysteresis map over, e.g., plate thickness), and the
point's numbers are those of :func:`flagflutter.large_amplitude.sweep_rules.sweep_numbers`
(the report's definitions) plus the per-speed values of each leg on the sorted speed list.
"""

from __future__ import annotations

import importlib
from typing import Any

from flagflutter.case import Case
from flagflutter.large_amplitude.sweep_rules import sweep_numbers

__all__ = ["LA_KEYWORDS", "run_point", "sweep_point"]

LA_KEYWORDS = {"aerodynamics": "aerodynamics", "structure": "structure",
               "interface": "interface", "duration": "duration",
               "initial-amplitude": "initial_amplitude", "window": "window_s", "rtol": "rtol",
               "time-step-ratio": "time_step_ratio", "tol": "tol",
               "lumped-wake": "lumped_wake", "frozen-geometry": "frozen_geometry"}
"""Study option -> keyword of the large-amplitude functions (a new marcher option that a study
should reach is one more entry here and one more :class:`~flagflutter.study.analyses.Option`)."""

_PER_SPEED = ("rms_tip_w_over_l", "peak_tip_w_over_l", "frequency_hz", "final_rms_tip_w_over_l")


def _function(module: str, name: str) -> Any:
    return getattr(importlib.import_module(module), name)


def run_point(case: Case, options: dict[str, Any]) -> dict[str, Any]:
    """Run one point of the ``large-amplitude`` analysis.

    Parameters
    ----------
    case
        The point's case (``model.aerodynamics``: the 2D or 3D lattice).
    options
        The resolved options (:meth:`flagflutter.study.analyses.Analysis.resolve`): ``speed``
        (m/s) or ``speeds`` (m/s) with ``direction``, and the run's options.

    Returns
    -------
    dict
        One speed: the run's ``to_dict(history=False)`` (outcome, r.m.s. and peak trailing-edge
        w/L, frequency, growth rate, final state, cost). A sweep: :func:`sweep_point`.
    """
    kw = {name: options[key] for key, name in LA_KEYWORDS.items() if key in options}
    if kw.get("interface") == "exact":  # as the command: the marcher's default, not passed
        del kw["interface"]
    for name, default in (("time_step_ratio", 1), ("lumped_wake", 0), ("tol", None),
                          ("frozen_geometry", False)):
        if name in kw and kw[name] == default:  # the same: the defaults stay out of the keys
            del kw[name]
    if "speed" in options:
        run = _function("flagflutter.large_amplitude.limit_cycle", "run_large_amplitude_lco")
        return run(case, options["speed"], **kw).to_dict(history=False)
    sweep = _function("flagflutter.large_amplitude.sweep", "large_amplitude_sweep")
    results = sweep(case, options["speeds"], direction=options["direction"], **kw)
    return sweep_point(results, options["direction"], float(kw.get("initial_amplitude", 0.01)))


def sweep_point(results: list[Any], direction: str, seed: float) -> dict[str, Any]:
    """The study record of one large-amplitude speed sweep.

    Parameters
    ----------
    results : list of LargeAmplitudeLcoResult
        The runs in run order, each with ``direction`` set.
    direction : {"up", "down", "both"}
    seed : float
        The sweep's seed amplitude (trailing-edge w/L), the floor above which a run
        oscillates (0 counts as the report's 0.01).

    Returns
    -------
    dict
        ``speeds_m_s`` (ascending, m/s); for each leg run ("up", "down"), lists aligned with
        ``speeds_m_s`` -- ``LEG_outcome`` and ``LEG_start`` ("seeded" or "continued"; "not
        run" where the leg has no run at that speed: the top speed of a "both" sweep is run
        once, up), ``LEG_rms_tip_w_over_l``,
        ``LEG_peak_tip_w_over_l``, ``LEG_frequency_hz`` (Hz), ``LEG_final_rms_tip_w_over_l``
        (None where not run); the numbers of
        :func:`~flagflutter.large_amplitude.sweep_rules.sweep_numbers` (``onset_up_m_s``,
        ``lowest_down_m_s``, ``up_down_largest_difference``, ``largest_rms``, ...);
        ``hysteresis_width_m_s`` = onset_up - lowest_down (m/s; None without both; a lower
        bound when the down-sweep still oscillates at the lowest speed); the model's settings;
        and the sweep's total ``steps`` and ``wall_time_s`` (s).
    """
    rows = [r.summary() for r in results]
    first = results[0]
    speeds = sorted({r.speed_m_s for r in results})
    out: dict[str, Any] = {
        "model": "large-amplitude", "direction": direction, "speeds_m_s": speeds,
        "aerodynamics": first.aerodynamics, "structure": first.structure,
        "interface": first.interface, "lattice": first.lattice, "modes": first.modes,
        "duration_s": first.duration_s,
    }
    for leg in ("up", "down"):
        runs = {r.speed_m_s: r for r in results if r.direction == leg}
        if not runs:
            continue
        out[f"{leg}_outcome"] = [runs[u].outcome if u in runs else "not run" for u in speeds]
        out[f"{leg}_start"] = [runs[u].start if u in runs else "not run" for u in speeds]
        for key in _PER_SPEED:
            out[f"{leg}_{key}"] = [getattr(runs[u], key) if u in runs else None
                                   for u in speeds]
    # the report's definitions; the scalars only (the lists of speeds per verdict stay there)
    numbers = {k: v for k, v in sweep_numbers(rows, seed or 0.01).items()
               if v is None or isinstance(v, int | float | str)}
    onset, low = numbers["onset_up_m_s"], numbers["lowest_down_m_s"]
    numbers["hysteresis_width_m_s"] = None if onset is None or low is None else onset - low
    out.update(numbers)
    out["steps"] = sum(r.steps for r in results)
    out["wall_time_s"] = sum(r.wall_time_s for r in results)
    return out
