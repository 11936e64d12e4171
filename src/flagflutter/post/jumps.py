"""Jumps of a swept response curve (the forced-response sweeps of Section 4.1.1, Fig. 3)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError

FloatArray = NDArray[np.float64]

# --- swept responses ------------------------------------------------------------------------


def jump_indices(
    x: ArrayLike, y: ArrayLike, threshold: float = 10.0, *, half_width: int = 5
) -> NDArray[np.intp]:
    """Indices of the jumps of a swept response curve ``y(x)`` (paper Fig. 3).

    A step ``d_k = y[k+1] - y[k]`` is a jump when ``|d_k| > threshold * median(|d_j|)``, the
    median taken over the local steps ``k - half_width <= j <= k + half_width`` (clipped at the
    ends; the step itself is included, which the median tolerates). A median of zero (a flat
    curve) is replaced by ``1e-12 * max|y|`` so that only real changes count. Runs of
    consecutive jump steps (a jump spread over several samples) are reported once, by the
    largest step of the run.

    Parameters
    ----------
    x : array_like, shape (N,)
        Sweep variable in sweep order (e.g. excitation frequency, Hz, or flow speed, m/s);
        up- and down-sweeps alike.
    y : array_like, shape (N,)
        Response at each ``x`` (e.g. steady-state amplitude of ``w_tip/L``).
    threshold : float, optional
        Ratio to the local median step that makes a jump (> 1).
    half_width : int, optional
        Steps on each side in the local median (>= 1).

    Returns
    -------
    ndarray of int, shape (J,)
        ``k`` such that the jump lies between samples ``k`` and ``k + 1``, ascending.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.ndim != 1 or xa.shape != ya.shape:
        raise InputError(f"x and y must be 1-D of one length (got {xa.shape} and {ya.shape})")
    if xa.size < 3:
        raise InputError(f"need at least 3 samples (got {xa.size})")
    if not threshold > 1.0:
        raise InputError(f"threshold must be > 1 (got {threshold})")
    if half_width < 1:
        raise InputError(f"half_width must be >= 1 (got {half_width})")
    step = np.abs(np.diff(ya))
    n = step.size
    local = np.array(
        [np.median(step[max(0, k - half_width) : k + half_width + 1]) for k in range(n)]
    )
    scale = np.maximum(local, 1e-12 * float(np.max(np.abs(ya))))
    flagged = np.flatnonzero(step > threshold * scale)
    if flagged.size == 0:
        return flagged
    runs = np.split(flagged, np.flatnonzero(np.diff(flagged) > 1) + 1)
    return np.array([run[np.argmax(step[run])] for run in runs], dtype=np.intp)


def jumps(
    x: ArrayLike, y: ArrayLike, threshold: float = 10.0, *, half_width: int = 5
) -> FloatArray:
    """Sweep values at the jumps of a swept response curve ``y(x)`` (paper Fig. 3).

    The jumps are found by :func:`jump_indices`; each is reported at the midpoint
    ``(x[k] + x[k+1]) / 2`` of its step.

    Parameters
    ----------
    x : array_like, shape (N,)
        Sweep variable in sweep order (e.g. excitation frequency, Hz).
    y : array_like, shape (N,)
        Response at each ``x``.
    threshold : float, optional
        Ratio to the local median step that makes a jump (> 1).
    half_width : int, optional
        Steps on each side in the local median (>= 1).

    Returns
    -------
    ndarray, shape (J,)
        ``x`` midpoints of the jumps, units of ``x``, in sweep order.
    """
    k = jump_indices(x, y, threshold, half_width=half_width)
    xa = np.asarray(x, dtype=float)
    return 0.5 * (xa[k] + xa[k + 1])
