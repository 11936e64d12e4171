"""What the report's figures share: the figure and its files, colours, the paper's marks.

Figures are matplotlib (Agg backend) figures saved as PNG and SVG by :func:`save_figure`;
each figure function of :mod:`.linear_figures`, :mod:`.cubic_figures` and
:mod:`.large_amplitude_figure` takes the run's datasets, its headline numbers, the reference
values and the output folder, and returns the file stem.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["MAX_POINTS", "PAPER_STYLE", "VARIANT_COLOR", "label_speed_axes", "new_figure",
           "ref_value", "save_figure", "thin"]

VARIANT_COLOR = {"full": "C0", "stiffness": "C1", "none": "C2", "inertia": "C3"}
PAPER_STYLE = dict(color="k", ls=":", lw=1.2)
MAX_POINTS = 8000


def new_figure(w: float = 7.0, h: float = 4.2, rows: int = 1, cols: int = 1,
               **kw: Any) -> tuple[Figure, np.ndarray]:
    """A constrained-layout figure of ``w`` x ``h`` inches and its ``rows`` x ``cols`` axes."""
    fig = Figure(figsize=(w, h), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kw)
    return fig, axes


def save_figure(fig: Figure, out: Path, name: str) -> str:
    """Grid every axes, fix the layout and write ``out/name.png`` and ``.svg``; return ``name``."""
    out.mkdir(parents=True, exist_ok=True)
    for ax in fig.axes:
        ax.grid(True, alpha=0.3)
    fig.draw_without_rendering()  # constrained layout once, then freeze it for both files
    fig.set_layout_engine("none")
    fig.savefig(out / f"{name}.png", dpi=110)
    fig.savefig(out / f"{name}.svg")
    return name


def thin(t: Any, *ys: Any) -> tuple[np.ndarray, ...]:
    """``t`` and the ``ys`` taken every k-th point, so that at most :data:`MAX_POINTS` remain."""
    step = max(1, int(math.ceil(len(t) / MAX_POINTS)))
    return (np.asarray(t)[::step],) + tuple(np.asarray(y)[::step] for y in ys)


def ref_value(refs: dict[str, Any], name: str) -> Any:
    """The value of reference ``name`` (None when there is none)."""
    r = refs.get(name)
    return None if r is None else r.value


def label_speed_axes(ax_a: Any, ax_f: Any) -> None:
    """Label the two panels of an LCO figure against flow speed: the amplitude ``ax_a`` (r.m.s.
    trailing-edge w/L, from zero) and the frequency ``ax_f``; grid both."""
    ax_a.set_ylabel("r.m.s. trailing-edge w/L (nondimensional)")
    ax_f.set_ylabel("LCO frequency (Hz)")
    for ax in (ax_a, ax_f):
        ax.set_xlabel("flow speed U (m/s)")
        ax.grid(True, alpha=0.3)
    ax_a.set_ylim(bottom=0)
