"""The report's stages of the large-amplitude model: speed sweeps up and down, run live.

One stage per model variant (:data:`VARIANTS`; the plan runs the full model and the paper's
coupling on the exact plate, the two that carry the argument, as two stages so that the report's
two workers run them side by side). Each stage

1. takes the case on its own lattice (``chordwise`` x ``spanwise`` rings, ``wake_rows`` wake
   rows; None keeps the case's value) with the 3D lattice (``model.aerodynamics = "3d"``: the
   planar-lattice variants need it), and ``model.modes`` Ritz coordinates of the case;
2. computes the linear flutter speed U_f of that lattice (full model, a second or two);
3. runs :func:`flagflutter.large_amplitude.sweep.large_amplitude_sweep` up and back down
   (``direction="both"``, each speed from the previous final state) at ``U_f * speed_ratios``
   (rounded to 0.01 m/s), ``duration`` s per speed, ``march_options`` passed through;
4. returns the runs as a dataset and the numbers and the concluding sentence of
   :mod:`flagflutter.large_amplitude.sweep_rules`, under the prefix ``large_amplitude_<variant>_``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.large_amplitude.sweep_rules import DEFAULT_TOL, conclusion, sweep_numbers
from flagflutter.report.cache import StageOutput, jsonable
from flagflutter.report.stage_tools import finite, flutter_point, var, xarray

__all__ = ["VARIANTS", "stage_case", "stage_large_amplitude", "stage_speeds"]

VARIANTS: dict[str, tuple[str, dict[str, str]]] = {
    "full": ("exact plate + nonlinear lattice (the full model)",
             dict(structure="exact", aerodynamics="nonlinear")),
    "paper": ("exact plate + planar lattice, the paper's coupling (Eqs. 5, 23)",
              dict(structure="exact", aerodynamics="linear", interface="paper")),
    "planar": ("exact plate + planar lattice", dict(structure="exact", aerodynamics="linear")),
    "linear_plate": ("linear plate + nonlinear lattice",
                     dict(structure="linear", aerodynamics="nonlinear")),
}
"""Variant id -> (label, options of the sweep)."""


def stage_case(case: Case, chordwise: int | None, spanwise: int | None,
               wake_rows: int | None) -> Case:
    """``case`` on the stage's lattice (None keeps the case's value), 3D lattice."""
    changes: dict[str, Any] = {"model.aerodynamics": "3d"}
    for name, value in (("chordwise", chordwise), ("spanwise", spanwise),
                        ("wake_rows", wake_rows)):
        if value is not None:
            changes[f"lattice.{name}"] = int(value)
    return case_with(case, **changes)


def stage_speeds(flutter_speed: float, ratios: Sequence[float]) -> list[float]:
    """The sweep's speeds, m/s: ``flutter_speed * ratio``, rounded to 0.01 m/s, distinct."""
    return sorted({round(flutter_speed * float(q), 2) for q in ratios})


def _dataset(rows: list[dict[str, Any]], label: str, attrs: dict[str, Any]):
    xr = xarray()

    def col(key: str) -> list[float]:
        return [np.nan if finite(r.get(key)) is None else float(r[key]) for r in rows]

    def text(key: str) -> list[str]:
        return ["" if r.get(key) is None else str(r[key]) for r in rows]

    return xr.Dataset(
        {
            "speed": var("run", col("speed_m_s"), "m/s", "flow speed U"),
            "direction": var("run", text("direction"), "1", "sweep direction (up/down)"),
            "outcome": var("run", text("outcome"), "1", "decay / lco / diverged / not_converged"),
            "start": var("run", text("start"), "1",
                         "seeded (at rest, seed amplitude) or continued (previous final state)"),
            "rms": var("run", col("rms_tip_w_over_l"), "1",
                       "r.m.s. trailing-edge w/L of the steady part (last window if not steady)"),
            "final_rms": var("run", col("final_rms_tip_w_over_l"), "1",
                             "r.m.s. trailing-edge w/L of the last window"),
            "peak": var("run", col("peak_tip_w_over_l"), "1", "peak trailing-edge w/L"),
            "frequency": var("run", col("frequency_hz"), "Hz", "dominant frequency"),
            "growth_rate": var("run", col("growth_rate_per_s"), "1/s",
                               "growth rate of the window r.m.s. over the last half"),
            "steps": var("run", col("steps"), "1", "time steps marched"),
            "wall_time": var("run", col("wall_time_s"), "s", "wall time of the run"),
            "cost_per_step": var("run", col("cost_per_step_s"), "s", "wall time per time step"),
            "stopped": var("run", text("stopped"), "1", "why the march stopped early ('' if not)"),
        },
        coords={"run": ("run", np.arange(len(rows), dtype=np.int32),
                        {"units": "1", "long_name": "run, in the order run"})},
        attrs={"title": f"large-amplitude sweep up and down: {label}", "label": label, **attrs},
    )


def stage_large_amplitude(
    case: Case,
    *,
    variant: str,
    speed_ratios: Sequence[float],
    duration: float,
    chordwise: int | None = 30,
    spanwise: int | None = 4,
    wake_rows: int | None = 30,
    initial_amplitude: float = 0.01,
    march_options: dict[str, Any] | None = None,
    coarse: bool = False,
    tol: float = DEFAULT_TOL,
) -> StageOutput:
    """Large-amplitude sweep of ``variant`` up and down around the case's flutter speed.

    Parameters
    ----------
    case : Case
    variant : str
        A key of :data:`VARIANTS`.
    speed_ratios : sequence of float
        Speeds as multiples of the stage lattice's linear flutter speed U_f.
    duration : float
        Simulated time per speed, s.
    chordwise, spanwise, wake_rows : int or None
        The stage's lattice (None: the case's).
    initial_amplitude : float
        Seed trailing-edge w/L (also the smallest r.m.s. that counts as oscillating).
    march_options : dict, optional
        Passed to the sweep as keyword arguments (the marcher's options).
    coarse : bool
        Label the lattice as coarse (the quick run's) on the page.
    tol : float
        Relative r.m.s. difference within which two settled runs agree.

    Returns
    -------
    StageOutput
        Dataset ``large_amplitude_<variant>``; numbers ``large_amplitude_<variant>_*``.
    """
    from flagflutter.large_amplitude.sweep import large_amplitude_sweep
    from flagflutter.linear.system import build_model

    if variant not in VARIANTS:
        raise ValueError(f"variant: one of {', '.join(VARIANTS)} (got {variant!r})")
    label, opts = VARIANTS[variant]
    c = stage_case(case, chordwise, spanwise, wake_rows)
    p = f"large_amplitude_{variant}_"
    extra = dict(march_options or {})
    out = StageOutput()
    out.numbers.update({
        p + "label": label, p + "chordwise": c.lattice.chordwise,
        p + "spanwise": c.lattice.spanwise, p + "wake_rows": c.lattice.wake_rows,
        p + "modes": int(c.model.modes), p + "duration_per_speed_s": float(duration),
        p + "initial_amplitude": float(initial_amplitude), p + "coarse": bool(coarse),
        p + "march_options": json.dumps(jsonable(extra), sort_keys=True),
        p + "speed_ratios": [float(q) for q in speed_ratios],
    })
    t0 = time.perf_counter()
    fl = flutter_point(c, build_model(c), "full")
    u_f, f_f = finite(fl.flutter_speed_m_s), finite(fl.flutter_frequency_hz)
    out.numbers.update({p + "flutter_speed_m_s": u_f, p + "flutter_frequency_hz": f_f,
                        p + "flutter_seconds": time.perf_counter() - t0})
    if u_f is None:
        out.numbers.update({p + "conclusion_kind": "no_flutter", p + "conclusion":
                            "No linear flutter speed in the searched range on this lattice: no "
                            "speeds to sweep around, the sweep was not run."})
        return out
    speeds = stage_speeds(u_f, speed_ratios)
    t0 = time.perf_counter()
    results = large_amplitude_sweep(c, speeds, direction="both", duration=float(duration),
                                    initial_amplitude=float(initial_amplitude), **opts, **extra)
    rows = [dict(r.summary()) for r in results]
    seconds = time.perf_counter() - t0
    nums = sweep_numbers(rows, float(initial_amplitude), tol)
    kind, sentence = conclusion({**nums, "flutter_speed_m_s": u_f})
    out.numbers.update({p + k: v for k, v in nums.items()})
    steps = sum(int(r.get("steps") or 0) for r in rows)
    out.numbers.update({
        p + "conclusion_kind": kind, p + "conclusion": sentence,
        p + "sweep_seconds": seconds, p + "steps": steps,
        p + "dt_s": finite(rows[0].get("dt_s")) if rows else None,
        p + "cost_per_step_seconds": seconds / steps if steps else None,
    })
    out.datasets[f"large_amplitude_{variant}"] = _dataset(
        rows, label, {"variant": variant, "flutter_speed_m_s": u_f,
                      "chordwise": c.lattice.chordwise, "spanwise": c.lattice.spanwise,
                      "wake_rows": c.lattice.wake_rows, "duration_per_speed_s": float(duration),
                      "coarse": int(bool(coarse))})
    return out
