"""Headline numbers of a large-amplitude speed sweep: onset, lowest cycle kept, hysteresis.

Shared by the report's stage (:mod:`flagflutter.report.large_amplitude_stage`) and the
studies' ``large-amplitude`` analysis (:mod:`flagflutter.study.analyses`), so that a study map
and the report define the onset and the up/down difference alike. The rows are the
``summary()`` (or ``to_dict()``) dictionaries of
:class:`~flagflutter.large_amplitude.limit_cycle.LargeAmplitudeLcoResult`, in run order.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["sweep_numbers"]


def _finite(x: Any) -> float | None:
    """``x`` as a float, or None when it is None or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def sweep_numbers(rows: Sequence[Mapping[str, Any]], floor: float = 0.01) -> dict[str, Any]:
    """Onset on the up-sweep, lowest oscillation kept on the down-sweep, biggest jump up.

    A run "oscillates" if the r.m.s. trailing-edge w/L at its end is at least ``floor`` (the
    sweep's seed amplitude): a decay, and the slow transients near the onset that have not
    grown to the seed's size, do not count. The jump is the largest ratio of the r.m.s.
    between consecutive up-sweep speeds into an oscillating run.

    Parameters
    ----------
    rows
        One mapping a run, in run order, with ``speed_m_s``, ``direction`` ("up"/"down"),
        ``outcome``, ``rms_tip_w_over_l`` and ``final_rms_tip_w_over_l``.
    floor
        Last-window r.m.s. trailing-edge w/L (nondimensional) from which a run oscillates.

    Returns
    -------
    dict
        ``onset_up_m_s`` (first oscillating up-sweep speed, m/s), ``lowest_down_m_s`` (lowest
        down-sweep speed still oscillating, m/s), ``largest_jump_up_m_s`` and
        ``largest_jump_up_ratio``, ``largest_rms`` (largest steady-part r.m.s. w/L),
        ``runs``, ``stopped_runs``, ``up_down_largest_difference`` (largest relative r.m.s.
        difference between the up- and down-sweep cycles at a speed where both ended steady,
        "lco") and ``up_down_compared`` (how many speeds that compares); None where absent.
    """
    def osc(r):
        rms = _finite(r.get("final_rms_tip_w_over_l"))
        if rms is None:
            rms = _finite(r.get("rms_tip_w_over_l"))
        return r.get("outcome") != "diverged" and rms is not None and rms >= floor

    def amp(r):
        v = _finite(r.get("final_rms_tip_w_over_l"))
        return v if v is not None else _finite(r.get("rms_tip_w_over_l"))

    up = [r for r in rows if r.get("direction", "up") == "up"]
    down = [r for r in rows if r.get("direction") == "down"]
    onset = next((r["speed_m_s"] for r in up if osc(r)), None)
    low = None
    for r in down:  # descending: the last one still oscillating, before the first that is not
        if low is None and r.get("outcome") == "diverged":
            continue  # runs that blew up at the top of the sweep
        if not osc(r):
            break
        low = r["speed_m_s"]
    jump, ratio = None, 1.0
    for a, b in zip(up[:-1], up[1:], strict=False):
        ra, rb = amp(a), amp(b)
        if osc(b) and ra and rb and rb / max(ra, floor) > ratio:
            jump, ratio = b["speed_m_s"], rb / max(ra, floor)
    top = max((_finite(r.get("rms_tip_w_over_l")) or 0.0 for r in rows), default=None)
    # hysteresis: the largest relative difference between the up- and down-sweep cycles at a
    # speed where both ended steady ("lco")
    steady_up = {r["speed_m_s"]: _finite(r.get("rms_tip_w_over_l")) for r in up
                 if r.get("outcome") == "lco"}
    diffs = [abs(steady_up[r["speed_m_s"]] - b) / max(steady_up[r["speed_m_s"]], b)
             for r in down if r.get("outcome") == "lco" and r["speed_m_s"] in steady_up
             and (b := _finite(r.get("rms_tip_w_over_l"))) and steady_up[r["speed_m_s"]]]
    return {"onset_up_m_s": onset, "lowest_down_m_s": low, "largest_jump_up_m_s": jump,
            "largest_jump_up_ratio": ratio if jump is not None else None,
            "largest_rms": top, "runs": len(rows),
            "stopped_runs": sum(r.get("outcome") == "diverged" for r in rows),
            "up_down_largest_difference": max(diffs) if diffs else None,
            "up_down_compared": len(diffs)}
