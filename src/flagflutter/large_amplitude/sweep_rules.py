"""What a large-amplitude speed sweep shows: its numbers and the sentence that concludes it.

Pure functions of the sweep's rows (the ``summary()`` dicts of
:class:`~flagflutter.large_amplitude.limit_cycle.LargeAmplitudeLcoResult`, in run order, each
with ``direction``), so that the report's section says only what the run computed
(:mod:`flagflutter.report.large_amplitude_stage`) and the rules can be tested on synthetic rows.

Definitions (the section repeats them):

* a run **oscillates** if the r.m.s. trailing-edge w/L of its last window is at least
  ``floor`` (the sweep's seed amplitude); a run **settled** if its outcome is "lco" or "decay";
* **onset**: the first up-sweep speed that oscillates; **lowest down**: the last speed of the
  down-sweep (run from the top) still oscillating before the first that does not;
* **largest rise**: the largest ratio of the last-window r.m.s. between consecutive up-sweep
  speeds into an oscillating run (from ``floor`` when the run before was smaller);
* **up against down**, at each speed run both ways: both settled -> they *agree* if the
  r.m.s. differ by at most ``tol`` relative to the larger (two decays agree), else they
  *differ*; otherwise the pair is *decay* if both runs decay (settled decay, or below
  ``floor`` and shrinking), *hysteresis* if the up run decays while the down run oscillates and
  is not decaying (settled, or a growth rate of at least ``-ln(1/0.9) / duration``: it would
  lose less than 10 % over the run), and *undecided* in every other case (e.g. up growing and
  down decaying towards each other: one attractor approached from both sides, not yet
  reached).

The conclusion (:func:`conclusion`) is chosen from those: no oscillation at all; hysteresis
(settled pairs whose down run is the larger, or hysteresis pairs); settled pairs that differ
the other way; no jump and no hysteresis (every settled pair agrees, at least one with a
cycle); or undecided.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any


def finite(x: Any) -> float | None:
    """``x`` as a float, or None when it is None or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None

__all__ = ["DEFAULT_TOL", "compare_up_down", "conclusion", "sweep_numbers"]

DEFAULT_TOL = 0.05
"""Largest relative difference of the r.m.s. of two settled runs that counts as agreement:
2.5 times the 2 % steadiness tolerance of the runs
(:data:`flagflutter.large_amplitude.limit_cycle.DEFAULT_RTOL`)."""

SETTLED = ("lco", "decay")


def _rms(r: Mapping[str, Any]) -> float | None:
    v = finite(r.get("final_rms_tip_w_over_l"))
    return v if v is not None else finite(r.get("rms_tip_w_over_l"))


def _osc(r: Mapping[str, Any], floor: float) -> bool:
    a = _rms(r)
    return r.get("outcome") != "diverged" and a is not None and a >= floor


def _decays(r: Mapping[str, Any], floor: float) -> bool:
    """Settled to a decay, or below ``floor`` and shrinking."""
    g = finite(r.get("growth_rate_per_s"))
    return r.get("outcome") == "decay" or (not _osc(r, floor) and g is not None and g < 0)


def _decaying_limit(r: Mapping[str, Any]) -> float:
    d = finite(r.get("duration_s"))
    return -math.log(1.0 / 0.9) / d if d else 0.0


def compare_up_down(rows: Sequence[Mapping[str, Any]], floor: float,
                    tol: float = DEFAULT_TOL) -> list[dict[str, Any]]:
    """Per speed run both ways (ascending): the two runs and their verdict.

    Returns
    -------
    list of dict
        ``speed_m_s``, ``up``, ``down`` (the rows), ``difference`` (relative, of the
        last-window r.m.s.; None when both are zero) and ``verdict``: "agree", "differ",
        "decay", "hysteresis" or "undecided" (module docstring).
    """
    up = {float(r["speed_m_s"]): r for r in rows if r.get("direction", "up") == "up"}
    down = {float(r["speed_m_s"]): r for r in rows if r.get("direction") == "down"}
    out = []
    for u in sorted(set(up) & set(down)):
        a, b = up[u], down[u]
        ra, rb = _rms(a), _rms(b)
        diff = None
        if ra is not None and rb is not None and max(ra, rb) > 0:
            diff = abs(ra - rb) / max(ra, rb)
        if a.get("outcome") in SETTLED and b.get("outcome") in SETTLED:
            both_decay = a["outcome"] == b["outcome"] == "decay"
            verdict = "agree" if both_decay or (diff is not None and diff <= tol) else "differ"
        else:
            up_decays, down_decays = _decays(a, floor), _decays(b, floor)
            g_b = finite(b.get("growth_rate_per_s"))
            down_kept = _osc(b, floor) and (b.get("outcome") == "lco" or (
                g_b is not None and g_b >= _decaying_limit(b)))
            verdict = ("decay" if up_decays and down_decays else
                       "hysteresis" if up_decays and down_kept else "undecided")
        out.append(dict(speed_m_s=u, up=a, down=b, difference=diff, verdict=verdict))
    return out


def sweep_numbers(rows: Sequence[Mapping[str, Any]], floor: float = 0.01,
                  tol: float = DEFAULT_TOL) -> dict[str, Any]:
    """The headline numbers of one sweep (flat: numbers, strings and lists of them).

    Parameters
    ----------
    rows : sequence of mapping
        The runs in the order run (``speed_m_s``, ``direction``, ``outcome``,
        ``rms_tip_w_over_l``, ``final_rms_tip_w_over_l``, ``growth_rate_per_s``,
        ``duration_s``).
    floor : float
        The seed amplitude (trailing-edge w/L): the smallest r.m.s. that counts as oscillating.
    tol : float
        Agreement of two settled runs (relative r.m.s. difference).
    """
    up = [r for r in rows if r.get("direction", "up") == "up"]
    down = [r for r in rows if r.get("direction") == "down"]
    onset = next((float(r["speed_m_s"]) for r in up if _osc(r, floor)), None)
    low = None
    for r in down:  # descending: the last one still oscillating, before the first that is not
        if low is None and r.get("outcome") == "diverged":
            continue  # runs that blew up at the top of the sweep
        if not _osc(r, floor):
            break
        low = float(r["speed_m_s"])
    jump, ratio, jump_from = None, None, None
    for a, b in zip(up[:-1], up[1:], strict=False):
        ra, rb = _rms(a), _rms(b)
        if _osc(b, floor) and rb is not None:
            q = rb / max(ra or 0.0, floor)
            if ratio is None or q > ratio:
                jump, ratio, jump_from = float(b["speed_m_s"]), q, float(a["speed_m_s"])
    pairs = compare_up_down(rows, floor, tol)
    settled = [p for p in pairs if p["verdict"] in ("agree", "differ")]
    lco_pairs = [p for p in settled if p["up"].get("outcome") == "lco"
                 or p["down"].get("outcome") == "lco"]
    worst = max((p for p in settled if p["difference"] is not None),
                key=lambda p: p["difference"], default=None)
    unsettled = [r for r in rows if r.get("outcome") not in SETTLED]
    rms_all = [v for r in rows if (v := finite(r.get("rms_tip_w_over_l"))) is not None]

    def speeds(verdict: str) -> list[float]:
        return [p["speed_m_s"] for p in pairs if p["verdict"] == verdict]

    def bigger_down(p: Mapping[str, Any]) -> bool:
        return (_rms(p["down"]) or 0.0) > (_rms(p["up"]) or 0.0)

    return {
        "runs": len(rows),
        "speeds_m_s": sorted({float(r["speed_m_s"]) for r in rows}),
        "onset_up_m_s": onset,
        "lowest_down_m_s": low,
        "lowest_speed_m_s": min((float(r["speed_m_s"]) for r in rows), default=None),
        "largest_rise_up_m_s": jump,
        "largest_rise_up_from_m_s": jump_from,
        "largest_rise_up_ratio": ratio,
        "largest_rms": max(rms_all) if rms_all else None,
        "oscillating_runs": sum(_osc(r, floor) for r in rows),
        "stopped_runs": sum(r.get("outcome") == "diverged" for r in rows),
        "up_down_compared_m_s": [p["speed_m_s"] for p in settled],
        "up_down_compared_cycles": len(lco_pairs),
        "up_down_largest_difference": None if worst is None else worst["difference"],
        "up_down_largest_difference_m_s": None if worst is None else worst["speed_m_s"],
        "up_down_agree_m_s": speeds("agree"),
        "up_down_differ_m_s": speeds("differ"),
        "up_down_differ_down_larger_m_s": [p["speed_m_s"] for p in pairs
                                           if p["verdict"] == "differ" and bigger_down(p)],
        "up_down_decay_m_s": speeds("decay"),
        "up_down_hysteresis_m_s": speeds("hysteresis"),
        "up_down_undecided_m_s": speeds("undecided"),
        "unsettled_speeds_m_s": [float(r["speed_m_s"]) for r in unsettled],
        "unsettled_directions": [str(r.get("direction", "up")) for r in unsettled],
        "unsettled_outcomes": [str(r.get("outcome")) for r in unsettled],
        "floor": floor,
        "tol": tol,
    }


def _speeds(values: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in values) + " m/s" if values else "none"


def conclusion(nums: Mapping[str, Any]) -> tuple[str, str]:
    """The kind and the sentence that conclude a sweep, from :func:`sweep_numbers` (and
    ``flutter_speed_m_s``, the linear flutter speed, if given: speeds are also quoted in U_f).

    Returns
    -------
    (str, str)
        Kind -- "no_oscillation", "hysteresis", "differ", "no_hysteresis" or "undecided" --
        and the sentence.
    """
    tol = 100.0 * float(nums.get("tol", DEFAULT_TOL))
    undecided = list(nums.get("up_down_undecided_m_s") or [])
    tail = (f" Not decided at {_speeds(undecided)}, where a run did not settle."
            if undecided else "")
    onset, low = nums.get("onset_up_m_s"), nums.get("lowest_down_m_s")
    u_f = finite(nums.get("flutter_speed_m_s"))

    def rel(u: float) -> str:
        return f" ({u / u_f:.3f} U_f)" if u_f else ""

    lowest = nums.get("lowest_speed_m_s")
    if not nums.get("oscillating_runs"):
        n_open = len(nums.get("unsettled_speeds_m_s") or [])
        return "no_oscillation", (
            f"No oscillation at the speeds run ({_speeds(nums.get('speeds_m_s') or [])}): "
            "every run ended below the seed amplitude" + (
                f" ({n_open} of {nums.get('runs')} runs not settled at their end: a longer "
                "run may still grow)." if n_open else "."))
    hyst = list(nums.get("up_down_hysteresis_m_s") or []) + list(
        nums.get("up_down_differ_down_larger_m_s") or [])
    if hyst:
        rise, u_rise = nums.get("largest_rise_up_ratio"), nums.get("largest_rise_up_m_s")
        if u_rise is not None and rise is not None:
            at = (f"A jump at U = {u_rise:g} m/s ({rel(u_rise)[2:-1] + '; ' if u_f else ''}"
                  f"r.m.s. x {rise:.3g} from {nums.get('largest_rise_up_from_m_s'):g} m/s"
                  + ("" if u_rise == onset or onset is None
                     else f"; first oscillation up at {onset:g} m/s") + ")")
        else:
            at = "A jump"
        notes = ([rel(low)[2:-1]] if u_f and low is not None else []) + (
            ["the lowest speed run: the band may reach lower"] if low == lowest else [])
        down = "" if low is None else f" and hysteresis down to {low:g} m/s" + (
            f" ({'; '.join(notes)})" if notes else "")
        return "hysteresis", (
            f"{at}{down}: at {_speeds(sorted(hyst))} the down-sweep keeps an oscillation where "
            "the up-sweep decayed or had a smaller one." + tail)
    differ = list(nums.get("up_down_differ_m_s") or [])
    if differ:
        return "differ", (
            f"Up and down settle on different states at {_speeds(differ)} (r.m.s. differing by "
            f"up to {100.0 * (nums.get('up_down_largest_difference') or 0.0):.3g} %, more than "
            f"{tol:g} %), the up-sweep's the larger." + tail)
    if nums.get("up_down_compared_cycles"):
        n = len(nums.get("up_down_compared_m_s") or [])
        diff = 100.0 * (nums.get("up_down_largest_difference") or 0.0)
        onset_txt = ("" if onset is None
                     else f"; the up-sweep starts oscillating at {onset:g} m/s{rel(onset)}")
        return "no_hysteresis", (
            f"No jump and no hysteresis: up and down agree within {diff:.2g} % (at most "
            f"{tol:g} % allowed) at every speed where both settled ({n} speed{'s' * (n > 1)}: "
            f"{_speeds(nums.get('up_down_compared_m_s') or [])}){onset_txt}." + tail)
    return "undecided", ("Undecided: at no speed did both sweeps settle on a cycle." + tail)
