"""Figure of large-amplitude speed sweeps: LCO amplitude and frequency against flow speed.

Up-sweep points are filled upward triangles joined by a solid line, down-sweep points open
downward triangles joined by a dashed line (the order run), one colour per model variant;
runs not yet steady at their end ("not_converged": still growing or decaying) are faded, runs
that stopped early (blow-up, coupling failure) are crosses on the speed axis. The
experiment's jump (30.0 m/s), the lower end of its large LCO (27.3 m/s) with the hysteresis
band between them, and its small-LCO speeds (29.1-29.9 m/s) are marked from
``data/paper_reference.toml``; the linear flutter speed is a vertical line when given. Used by
``flagflutter lco --model large-amplitude --plot`` and the ``reproduce`` report.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from flagflutter.report.figure_tools import (  # noqa: E402
    label_speed_axes,
    new_figure,
    ref_value,
    save_figure,
)

__all__ = ["draw_large_amplitude", "experiment_marks", "fig_large_amplitude",
           "save_large_amplitude_figure"]

FADED = 0.35
"""Marker opacity of runs that were not steady at their end (outcome "not_converged")."""

LEG_STYLE = {"up": dict(marker="^", ls="-", filled=True),
             "down": dict(marker="v", ls="--", filled=False)}


def experiment_marks() -> dict[str, Any]:
    """The experiment's speeds (m/s) from the reference file."""
    from flagflutter.report.reference import reference_value

    small = [float(v) for v in reference_value("experiment_small_lco_speeds_m_s")]
    return {"jump_speed_m_s": float(reference_value("experiment_jump_speed_m_s")),
            "lowest_large_speed_m_s": float(reference_value(
                "experiment_large_lco_lowest_speed_m_s")),
            "small_lco_band_m_s": (min(small), max(small))}


def _rows(results: Sequence[Any]) -> list[dict[str, Any]]:
    out = []
    for r in results:
        d = r if isinstance(r, Mapping) else r.summary()
        out.append(dict(d))
    return out


def _num(v: Any) -> float:
    return float("nan") if v is None else float(v)


def draw_large_amplitude(axes: Sequence, variants: Mapping[str, Sequence[Any]], *,
                         flutter_speed_m_s: float | None = None,
                         experiment: Mapping[str, Any] | None = None) -> None:
    """Draw sweeps on (amplitude axis, frequency axis).

    Parameters
    ----------
    axes : (Axes, Axes)
    variants : mapping
        Label -> results in run order (:class:`~flagflutter.large_amplitude.limit_cycle.
        LargeAmplitudeLcoResult` or their ``to_dict()``/``summary()`` dicts: ``speed_m_s``,
        ``direction``, ``outcome``, ``rms_tip_w_over_l``, ``frequency_hz``).
    flutter_speed_m_s : float, optional
        Linear flutter speed of the same case, m/s.
    experiment : mapping, optional
        Default :func:`experiment_marks`; ``{}`` draws none.
    """
    ax_a, ax_f = axes
    unsteady = False
    for k, (label, results) in enumerate(variants.items()):
        color = f"C{k % 10}"
        rows = _rows(results)
        for leg, style in LEG_STYLE.items():
            sel = [r for r in rows if r.get("direction", "up") == leg]
            ok = [r for r in sel if r.get("outcome") != "diverged"]
            if not ok:
                continue
            u = np.array([_num(r["speed_m_s"]) for r in ok])
            a = np.array([_num(r["rms_tip_w_over_l"]) for r in ok])
            f = np.array([_num(r["frequency_hz"]) if r.get("outcome") != "decay"
                          else np.nan for r in ok])
            steady = np.array([r.get("outcome") in ("lco", "decay") for r in ok])
            mfc = color if style["filled"] else "white"
            for ax, y in ((ax_a, a), (ax_f, f)):
                ax.plot(u, y, color=color, ls=style["ls"], lw=1.0)  # the order run
                name = f"{label}, {leg}-sweep" if ax is ax_a else None
                for sel_, alpha in ((steady, 1.0), (~steady, FADED)):
                    if np.any(sel_):
                        ax.plot(u[sel_], y[sel_], ls="none", marker=style["marker"], ms=7,
                                mfc=mfc, mec=color, alpha=alpha, label=name)
                        name = None
            unsteady = unsteady or not np.all(steady)
        bad = [r for r in rows if r.get("outcome") == "diverged"]
        if bad:
            ax_a.plot([_num(r["speed_m_s"]) for r in bad], [0.0] * len(bad), "x",
                      color=color, ms=9, mew=2, clip_on=False,
                      label=f"{label}: run stopped (blow-up or coupling failure)")
    if unsteady:
        ax_a.plot([], [], ls="none", marker="o", mfc="0.5", mec="0.5", alpha=FADED,
                  label="faded: not steady at the end of the run (still growing or decaying)")
    exp = experiment_marks() if experiment is None else experiment
    low, jump = exp.get("lowest_large_speed_m_s"), exp.get("jump_speed_m_s")
    band = exp.get("small_lco_band_m_s")
    for ax in (ax_a, ax_f):
        first = ax is ax_a
        if low is not None and jump is not None:
            ax.axvspan(low, jump, color="0.88", alpha=0.6, zorder=0,
                       label=f"experiment: large LCO kept from {jump:g} down to {low:g} m/s"
                       if first else None)
            ax.axvline(low, color="m", ls=":", lw=1.2,
                       label=f"experiment: large LCO disappears below {low:g} m/s"
                       if first else None)
        if band is not None:
            ax.axvspan(band[0], band[1], color="g", alpha=0.15, zorder=0,
                       label=f"experiment: small LCO {band[0]:g}-{band[1]:g} m/s"
                       if first else None)
        if jump is not None:
            ax.axvline(jump, color="r", lw=1.6,
                       label=f"experiment: jump to large LCO at {jump:g} m/s" if first else None)
        if flutter_speed_m_s is not None:
            ax.axvline(flutter_speed_m_s, color="k", ls="-.", lw=1.2,
                       label=f"linear flutter speed {flutter_speed_m_s:.2f} m/s"
                       if first else None)
    label_speed_axes(ax_a, ax_f)


def save_large_amplitude_figure(path: str | Path, variants: Mapping[str, Sequence[Any]], *,
                                flutter_speed_m_s: float | None = None,
                                experiment: Mapping[str, Any] | None = None,
                                title: str = "") -> Path:
    """Draw :func:`draw_large_amplitude` on a new two-panel figure and save it (by suffix)."""
    fig = Figure(figsize=(11.0, 5.2), layout="constrained")
    axes = fig.subplots(1, 2)
    draw_large_amplitude(axes, variants, flutter_speed_m_s=flutter_speed_m_s,
                         experiment=experiment)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    fig.suptitle(title or "large-amplitude model, speed sweeps: filled triangles up-sweep, open "
                 "down-sweep (each speed continues from the previous one)", fontsize=10)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def fig_large_amplitude(data, nums, refs, out):
    """The report's figure of the large-amplitude sweeps run by the report (the datasets
    ``large_amplitude_<variant>`` of :mod:`.large_amplitude_stage`); None (no figure) without
    them."""
    from flagflutter.report.large_amplitude_stage import VARIANTS

    variants = {}
    flutter = None
    for v in VARIANTS:
        ds = data.get(f"large_amplitude_{v}")
        if ds is None:
            continue
        flutter = flutter if flutter is not None else nums.get(
            f"large_amplitude_{v}_flutter_speed_m_s")
        variants[str(ds.attrs["label"])] = [
            {"speed_m_s": float(u), "direction": str(d), "outcome": str(o),
             "rms_tip_w_over_l": None if np.isnan(a) else float(a),
             "frequency_hz": None if np.isnan(f) else float(f)}
            for u, d, o, a, f in zip(ds["speed"].values, ds["direction"].values,
                                     ds["outcome"].values, ds["rms"].values,
                                     ds["frequency"].values, strict=True)]
    if not variants:
        return None
    small = ref_value(refs, "experiment_small_lco_speeds_m_s") or []
    exp = {"jump_speed_m_s": ref_value(refs, "experiment_jump_speed_m_s"),
           "lowest_large_speed_m_s": ref_value(refs, "experiment_large_lco_lowest_speed_m_s"),
           "small_lco_band_m_s": (min(small), max(small)) if small else None}
    fig, axes = new_figure(11.0, 5.2, 1, 2)
    draw_large_amplitude(axes[0], variants, experiment=exp, flutter_speed_m_s=flutter)
    fig.suptitle("large-amplitude model, sweeps of this run: filled triangles up-sweep, open "
                 "down-sweep, x stopped", fontsize=10)
    fig.legend(fontsize=7, loc="outside lower center", ncols=3)
    return save_figure(fig, out, "large_amplitude")
