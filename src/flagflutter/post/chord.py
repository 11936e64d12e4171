"""Chordwise distributions of a modal history: r.m.s. and peak of ``w(x)/L`` (Fig. 16).

``w(x, t)/L = q(t) @ shapes(x)`` at chordwise stations, for the r.m.s. mode shape of the
paper's Fig. 16 and the envelope of the motion.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError

FloatArray = NDArray[np.float64]

_PEAK_CHUNK = 8192  # time steps per block in peak_along_chord (bounds the memory used)


# --- chordwise distributions ----------------------------------------------------------------


def _modal(q: ArrayLike, shapes: ArrayLike) -> tuple[FloatArray, FloatArray]:
    qa = np.asarray(q, dtype=float)
    sa = np.asarray(shapes, dtype=float)
    if qa.ndim != 2 or sa.ndim != 2:
        raise InputError(f"q and shapes must be 2-D (got shapes {qa.shape} and {sa.shape})")
    if qa.shape[1] != sa.shape[0]:
        raise InputError(
            f"q has {qa.shape[1]} modes but shapes has {sa.shape[0]} rows (need q (steps, n), "
            "shapes (n, p))"
        )
    if qa.shape[0] == 0:
        raise InputError("q needs at least one time step")
    return qa, sa


def rms_along_chord(q: ArrayLike, shapes: ArrayLike, *, about_mean: bool = False) -> FloatArray:
    """R.m.s. over time of the deflection ``w(x)/L = q @ shapes`` at chordwise stations (Fig. 16).

    Computed from the modal second moments, ``r_j**2 = phi_j^T (q^T q / N) phi_j``, so the
    ``(steps, p)`` deflection history is never formed.

    Parameters
    ----------
    q : array_like, shape (steps, n)
        Modal coordinates (nondimensional, ``w/L = sum_i q_i phi_i(x/L)``).
    shapes : array_like, shape (n, p)
        Mode shapes ``phi_i(x_j/L)`` at the p stations, e.g.
        :func:`flagflutter.structure.modes.mode_shapes` ``(n, x)``.
    about_mean : bool, optional
        R.m.s. about the time mean at each station (default about zero, as :func:`rms`).

    Returns
    -------
    ndarray, shape (p,)
        R.m.s. of ``w(x_j)/L``, nondimensional.
    """
    qa, sa = _modal(q, shapes)
    if about_mean:
        qa = qa - qa.mean(axis=0)
    second = qa.T @ qa / qa.shape[0]  # (n, n)
    r2 = np.einsum("ip,ij,jp->p", sa, second, sa)
    return np.sqrt(np.maximum(r2, 0.0))


def peak_along_chord(q: ArrayLike, shapes: ArrayLike) -> FloatArray:
    """Peak ``max_t |w(x, t)/L|`` of ``w/L = q @ shapes`` at chordwise stations, about zero.

    Evaluated in blocks of time steps, so memory stays bounded for long histories.

    Parameters
    ----------
    q : array_like, shape (steps, n)
        Modal coordinates (nondimensional).
    shapes : array_like, shape (n, p)
        Mode shapes ``phi_i(x_j/L)`` at the p stations.

    Returns
    -------
    ndarray, shape (p,)
        Peak of ``|w(x_j)/L|``, nondimensional.
    """
    qa, sa = _modal(q, shapes)
    out = np.zeros(sa.shape[1])
    for start in range(0, qa.shape[0], _PEAK_CHUNK):
        block = np.abs(qa[start : start + _PEAK_CHUNK] @ sa)
        np.maximum(out, block.max(axis=0), out=out)
    return out
