"""The first flutter onset of a case in U*, without branch tracking (the bare-flag thresholds).

The method of ``scripts/flag_thresholds.py`` (docs/flag_literature.md), as functions of the
package so that the report can run it live:

1. :func:`max_growth` -- the largest growth rate Re s* = Re s tau over *all* eigenvalues of the
   full discrete pencil at U* (dense; the wake's neutral pole z = 1 left out);
2. :func:`first_crossing` -- :func:`max_growth` over a geometric U* grid up to its first sign
   change, refined by Brent's method: the first onset whichever branch it is on;
3. :func:`refine_onset` -- that point continued by the secant refinement
   (:func:`~flagflutter.linear.flutter.refine_flutter`) on the wake-condensed exact model of
   another (finer) lattice;
4. :func:`participation` -- the cantilever modes' shares of the flutter eigenvector.

U* = U L sqrt(m_p / D) (:func:`flagflutter.case.numbers.speed_scale`), s* = s tau.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from flagflutter.case import Case
from flagflutter.case.numbers import speed_scale
from flagflutter.linear.eigen import newton_root
from flagflutter.linear.flutter import refine_flutter
from flagflutter.linear.system import AeroelasticModel, build_model

__all__ = ["first_crossing", "max_growth", "participation", "refine_onset", "ustar_grid"]


def ustar_grid(lo: float = 2.0, hi: float = 250.0, ratio: float = 1.0455) -> np.ndarray:
    """Geometric U* grid from ``lo`` to ``hi``, neighbours ``ratio`` apart (default: the 110
    points of ``scripts/flag_thresholds.py``, 4.5 % apart)."""
    n = int(round(math.log(hi / lo) / math.log(ratio))) + 1
    return np.geomspace(lo, hi, max(2, n))


def max_growth(model: AeroelasticModel, ustar: float) -> tuple[float, complex]:
    """Largest Re s* over all eigenvalues of the full pencil at U* (wake pole z = 1 left out).

    Returns
    -------
    (float, complex)
        Re s* of the least stable root and that root s* (nondimensional: s tau).
    """
    sysu = model.full(ustar / speed_scale(model.case))
    z = sysu.eigenvalues()
    z = z[(np.abs(z - 1.0) > 1e-9) & (np.abs(z) > 0.0)]
    s = np.log(z) / sysu.dt * model.time_scale
    k = int(np.argmax(s.real))
    return float(s[k].real), complex(s[k])


def first_crossing(case: Case, grid: np.ndarray) -> tuple[float, complex] | None:
    """The first onset of ``case`` on ``grid`` (U*, ascending), refined to 1e-6 in U*.

    Returns
    -------
    (U*_c, s*_c) or None
        None when the case is stable up to the last grid speed.

    Raises
    ------
    RuntimeError
        If the case is already unstable at the first grid speed.
    """
    model = build_model(case)
    previous = None
    for u in grid:
        g = max_growth(model, float(u))[0]
        if previous is None and g > 0.0:
            raise RuntimeError(f"unstable at the first survey speed U* = {float(u):g}")
        if previous is not None and previous[1] < 0.0 < g:
            uc = brentq(lambda v: max_growth(model, v)[0], float(previous[0]), float(u),
                        xtol=1e-6)
            return float(uc), max_growth(model, uc)[1]
        previous = (float(u), g)
    return None


def refine_onset(case: Case, ustar: float, s_star: complex) -> tuple[float, complex]:
    """Secant correction of an onset (U*, s*) on the wake-condensed exact model of ``case``.

    Returns (nan, nan) if the continuation fails (the branch left the guess's neighbourhood).
    """
    model = build_model(case)
    f, tau = speed_scale(case), model.time_scale
    try:
        u, s = refine_flutter(model.condensed, ustar / f, s_star / tau,
                              tolerance=1e-6 * ustar / f)
    except RuntimeError:
        return math.nan, complex(math.nan, math.nan)
    return float(u * f), complex(s * tau)


def participation(case: Case, ustar: float, s_star: complex) -> np.ndarray:
    """|q_i| / ||q|| of the flutter eigenvector at (U*, s*) (orthonormal cantilever modes)."""
    model = build_model(case)
    sysu = model.condensed(ustar / speed_scale(case))
    root = newton_root(sysu, complex(np.exp(s_star / model.time_scale * sysu.dt)))
    q = root.theta[model.n_modes:]
    return np.abs(q) / np.linalg.norm(q)
