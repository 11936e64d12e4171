"""The limit-cycle branch figure: amplitude and frequency against flow speed.

Stable cycles solid, unstable dashed, folds and the Hopf point marked; optional time-marching
points and the experiment's speeds over it. Used by ``flagflutter branches --plot`` and by the
``reproduce`` report.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from flagflutter.report.figure_tools import label_speed_axes  # noqa: E402

__all__ = ["CREDIBLE_SLOPE_RAD", "draw_branches", "save_branch_figure"]

CREDIBLE_SLOPE_RAD = 0.5
"""Largest plate slope |dw/dx| (rad) at which the cubic structural model is credible: its
neglected terms are O(w'^4) against O(w'^2), 1/4 relative at 0.5 rad (and the linear planar
aerodynamics assumes small slopes too)."""

COLORS = {"full": "C0", "stiffness": "C1", "inertia": "C3"}
LABELS = {"full": "stiffness + inertia", "stiffness": "stiffness only", "inertia": "inertia only"}


STYLES = {1: "-", 0: "--", -1: ":"}
"""Line style by stability: stable, unstable, unknown (not computed or not resolved)."""


def _segments(speed, value, stable) -> Iterable[tuple[np.ndarray, np.ndarray, int]]:
    """Runs of equal stability, 1 / 0 / -1 (each run shares its end point with the next)."""
    start = 0
    for k in range(1, len(speed) + 1):
        if k == len(speed) or stable[k] != stable[start]:
            stop = min(k + 1, len(speed))
            yield speed[start:stop], value[start:stop], int(stable[start])
            start = k


def draw_branches(axes: Sequence, branches: Sequence[dict], *, marches: Sequence[dict] = (),
                  experiment: dict | None = None) -> None:
    """Draw branches on (amplitude axis, frequency axis).

    Parameters
    ----------
    axes : (Axes, Axes)
    branches : list of dict
        Each with arrays ``speed_m_s``, ``rms_tip_w_over_l``, ``frequency_hz``, ``stable``
        (1/0/NaN), ``max_slope`` and scalars ``label``, ``nonlinearity``, ``hopf_speed_m_s``,
        ``hopf_frequency_hz``, ``fold_speeds_m_s`` (list).
    marches : list of dict
        Time-marching points: ``speed_m_s``, ``rms_tip_w_over_l``, ``frequency_hz`` arrays and
        ``label``.
    experiment : dict, optional
        ``jump_speed_m_s``, ``lowest_large_speed_m_s``, ``small_lco_speeds_m_s``.
    """
    ax_a, ax_f = axes
    for br in branches:
        color = COLORS.get(br["nonlinearity"], "k")
        u = np.asarray(br["speed_m_s"])
        a = np.asarray(br["rms_tip_w_over_l"])
        f = np.asarray(br["frequency_hz"])
        st = np.asarray(br["stable"], dtype=float)
        st = np.where(np.isnan(st), -1, (st > 0.5).astype(int))
        first = True
        for ss, aa, stab in _segments(u, a, st):
            ax_a.plot(ss, aa, STYLES[stab], color=color, lw=1.6,
                      label=br["label"] if first else None)
            first = False
        for ss, ff, stab in _segments(u, f, st):
            ax_f.plot(ss, ff, STYLES[stab], color=color, lw=1.6)
        slope = np.asarray(br.get("max_slope", np.zeros_like(u)))
        beyond = np.nonzero(slope > CREDIBLE_SLOPE_RAD)[0]
        if beyond.size:
            k = beyond[0]
            ax_a.plot([u[k]], [a[k]], "|", color=color, ms=14, mew=2)
        ax_a.plot([br["hopf_speed_m_s"]], [0.0], "o", color=color, ms=6)
        ax_f.plot([br["hopf_speed_m_s"]], [br["hopf_frequency_hz"]], "o", color=color, ms=6)
        for uf in br.get("fold_speeds_m_s", []):
            ax_a.axvline(uf, color=color, ls=":", lw=1.0)
    for m in marches:
        ax_a.plot(m["speed_m_s"], m["rms_tip_w_over_l"], "s", mfc="none", ms=6,
                  color=m.get("color", "k"), label=m["label"])
        ax_f.plot(m["speed_m_s"], m["frequency_hz"], "s", mfc="none", ms=6,
                  color=m.get("color", "k"))
    if experiment:
        low, jump = experiment.get("lowest_large_speed_m_s"), experiment.get("jump_speed_m_s")
        for ax in (ax_a, ax_f):
            if low is not None and jump is not None:
                ax.axvspan(low, jump, color="0.85", alpha=0.5,
                           label=(f"experiment: hysteresis {low}-{jump} m/s" if ax is ax_a
                                  else None))
            for k, s in enumerate(experiment.get("small_lco_speeds_m_s", [])):
                ax.axvline(s, color="g", ls="--", lw=0.8,
                           label="experiment: small LCO" if (k == 0 and ax is ax_a) else None)
            if jump is not None:
                ax.axvline(jump, color="r", lw=1.4,
                           label="experiment: jump" if ax is ax_a else None)
    label_speed_axes(ax_a, ax_f)


def save_branch_figure(path: Path, branches: Sequence[dict], *, marches: Sequence[dict] = (),
                       experiment: dict | None = None, title: str = "") -> Path:
    """Draw :func:`draw_branches` on a new two-panel figure and save it (PNG/SVG by suffix)."""
    fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    axes = fig.subplots(1, 2)
    draw_branches(axes, branches, marches=marches, experiment=experiment)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    fig.suptitle(title or "limit-cycle branches (harmonic balance): solid stable, dashed "
                 f"unstable, dotted unknown, | max slope > {CREDIBLE_SLOPE_RAD} rad",
                 fontsize=10)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def branch_dict(result, label: str | None = None) -> dict:
    """The plotting dict of a :class:`~flagflutter.cubic.branches.BranchResult`."""
    d = result.arrays()
    d.update(
        label=label or f"{LABELS.get(result.nonlinearity, result.nonlinearity)} "
        f"({result.aero}, H = {result.harmonics})",
        nonlinearity=result.nonlinearity,
        hopf_speed_m_s=result.hopf.speed_m_s,
        hopf_frequency_hz=result.hopf.frequency_hz,
        fold_speeds_m_s=list(result.fold_speeds_m_s),
    )
    return d
