"""What the report's stages share: xarray variables with units, finite numbers, flutter points.

The stages (:mod:`.linear_stages`, :mod:`.cubic_stages`, :mod:`.large_amplitude_stage`) are
pure functions of (case, options) returning a :class:`~flagflutter.report.cache.StageOutput`;
these are their common pieces.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flagflutter.case import Case

__all__ = ["FLUTTER_RANGE", "finite", "flutter_point", "var", "xarray"]

FLUTTER_RANGE = (5.0, 60.0)
"""Speeds (m/s) searched for the flutter speed a stage needs (refined to 1e-3 m/s)."""


def xarray() -> Any:
    """The ``xarray`` module (imported when a stage runs: it is an optional dependency)."""
    import xarray as xr

    return xr


def var(dims: str | tuple[str, ...], values: Any, units: str,
        long_name: str) -> tuple[Any, np.ndarray, dict[str, str]]:
    """A Dataset variable ``(dims, values, attrs)`` with its ``units`` and ``long_name``."""
    return (dims, np.asarray(values), {"units": units, "long_name": long_name})


def flutter_point(case: Case, model: Any, aero: str, rom_modes: int = 11,
                  points: int = 23) -> Any:
    """The flutter result of ``model`` (``aero``: "full" or "rom") searched in
    :data:`FLUTTER_RANGE` (:func:`flagflutter.linear.flutter.run_flutter`)."""
    from flagflutter.linear.flutter import run_flutter

    return run_flutter(case, aero=aero, rom_modes=rom_modes, model=model,
                       speed_range=FLUTTER_RANGE, points=points)


def finite(x: Any) -> float | None:
    """``x`` as a float, or None when it is None or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None
