"""The figures of the report (matplotlib, Agg backend), each as PNG and SVG: the list.

Every function takes the run's datasets (``data``: name -> xarray.Dataset), its headline numbers
(``nums``), the reference values (``refs``) and the output folder, draws one figure from the
run's own data (reference values only as marks) and returns the file stem. Axes carry units;
``w/L`` and ratios are nondimensional and labelled so.
"""


from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from flagflutter.report.animation_figures import fig_flutter_animation, fig_lco_animation
from flagflutter.report.cubic_figures import (
    fig_amplitude_speed,
    fig_branches,
    fig_chord_rms,
    fig_forced,
    fig_forced_history,
    fig_frequency_speed,
    fig_lco_fft,
    fig_lco_history,
    fig_nx_lco,
    fig_runaway,
    fig_stiffness_history,
)
from flagflutter.report.flag_figures import fig_flag_lco, fig_flag_thresholds
from flagflutter.report.large_amplitude_branch_figure import fig_branches_large_amplitude
from flagflutter.report.large_amplitude_figure import fig_large_amplitude
from flagflutter.report.linear_figures import (
    fig_2d3d,
    fig_convergence,
    fig_damping,
    fig_flutter_mode,
    fig_lattice,
    fig_modes,
    fig_nx,
)

__all__ = ["FIGURES", "draw_all"]

FIGURES: list[tuple[str, Callable[..., str]]] = [
    ("modes", fig_modes),
    ("lattice", fig_lattice),
    ("fig03a", fig_forced),
    ("fig03b", fig_forced_history),
    ("fig04", fig_damping),
    ("fig05", fig_nx),
    ("flutter_mode", fig_flutter_mode),
    ("flutter_mode_gif", fig_flutter_animation),
    ("convergence", fig_convergence),
    ("aero2d", fig_2d3d),
    ("fig15a", fig_lco_history),
    ("fig15b", fig_lco_fft),
    ("fig16", fig_chord_rms),
    ("lco_gif", fig_lco_animation),
    ("fig17", fig_nx_lco),
    ("fig18", fig_stiffness_history),
    ("fig19", fig_amplitude_speed),
    ("fig20", fig_frequency_speed),
    ("runaway", fig_runaway),
    ("branches", fig_branches),
    ("branches_large_amplitude", fig_branches_large_amplitude),
    ("large_amplitude", fig_large_amplitude),
    ("flag_thresholds", fig_flag_thresholds),
    ("flag_lco", fig_flag_lco),
]


def draw_all(data: dict[str, Any], nums: dict[str, Any], refs: dict[str, Any],
             out: Path, keys: list[str] | None = None) -> tuple[dict[str, str], dict[str, str]]:
    """Draw the figures (all, or those of ``keys``).

    Returns ({key: file stem}, {key: error message of a figure that could not be drawn}).
    """
    done, failed = {}, {}
    for key, func in FIGURES:
        if keys is not None and key not in keys:
            continue
        try:
            stem = func(data, nums, refs, Path(out))
            if stem is not None:  # None: nothing to draw (an optional section)
                done[key] = stem
        except Exception as exc:  # a missing stage must not lose the other figures
            failed[key] = f"{type(exc).__name__}: {exc}"
    return done, failed
