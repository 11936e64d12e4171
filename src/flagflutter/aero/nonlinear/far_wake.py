"""The far wake of the 3D ring lattice lumped into longer rings (issue 14, lever 18).

:func:`lumped_wake` is how ``Wake3DOptions.lumped_beyond`` takes the prescribed wake's velocity
at the body with fewer segments; its convergence on the limit cycle is in
docs/large_amplitude_speed.md. Units: SI (m, m^2/s).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["lumped_wake"]

Array = NDArray[np.float64]


def lumped_wake(stations: Array, gamma: Array, keep: int) -> tuple[Array, Array]:
    """The far wake in longer rings, doubling level by level: its velocity at the body for
    fewer segments (issue 14; ``Wake3DOptions.lumped_beyond``).

    The first ``keep`` rows stay as they are, the next ``keep`` rings are two rows long, the
    next ``keep`` four rows, and so on; the last, semi-infinite, row stays. Two rings of one
    level (i, i + 1), of equal length, become one ring from station i to station i + 2
    carrying their mean strength: its chordwise legs carry the pair's circulation times
    length, and the spanwise vortex at station i + 1 (strength g_i+1 - g_i) is split equally
    between stations i and i + 2. The pair's dipole moment is kept; the error is the
    quadrupole, of relative size ~ |g_i+1 - g_i| / |g| x (ring length / distance), small
    where the shed strengths vary over a wavelength U / f much longer than the rings.

    Parameters
    ----------
    stations : ndarray, shape (W, 2)
        The prescribed wake's stations (x, z), m; station W-1 is the semi-infinite row's.
    gamma : ndarray, shape (W, m)
        Ring strengths, m^2/s.
    keep : int
        Rings kept at each level (>= 1).

    Returns
    -------
    stations, gamma : ndarray, shapes (W', 2) and (W', m)
    """
    start, end = keep, stations.shape[0] - 1  # rings start..end-1: this level's, finite
    while True:
        pairs = max(0, (end - start) // 2)
        if pairs == 0:
            return stations, gamma
        stop = start + 2 * pairs  # stations start, start+2, ..., stop - 2, then stop.. as they are
        stations = np.concatenate([stations[:start], stations[start:stop:2], stations[stop:]])
        gamma = np.concatenate([gamma[:start],
                                0.5 * (gamma[start:stop:2] + gamma[start + 1:stop:2]),
                                gamma[stop:]])
        # the next level pairs the rings just made (an odd one left over stays as it is)
        start, end = start + keep, start + pairs
