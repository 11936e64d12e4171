"""The deformed ring lattice's loads at t + 1/2 in one compiled pass (issue 14).

The formulas are those of :mod:`flagflutter.aero.nonlinear.rings3d` (its module docstring,
Katz & Plotkin Sect. 13.12 in the form of the paper's Eq. 4): per ring (k, j) of the half span

    F_v,kj = rho (V_rel . tau_k) hbar_kj l_j n_v,k                     (front station)
    F_c,kj = rho [(G_kj^{t+1} - G_kj^t) / dt dx l_j
                  + V_y,kj (Gbar_k,j+1 - Gbar_k,j-1) / 2 dx] n_c,k      (collocation point)

summed over the span with each half-span strip's multiplicity; with time-centred loads the
surface terms (V_rel . tau, V_y, the normals) are the means of t and t + 1. The same numbers
as the NumPy expressions it replaced, to round-off (test), without their ~30 array
operations a lattice step.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = ["surface_loads"]

Array = NDArray[np.float64]


@numba.njit(cache=True, nogil=True)
def _surface_loads(gamma, gamma0, v_wake_v, v_wake_c, v_surf, nv, nc, vt0, vy0, nv0, nc0,
                   centred, speed, rho, strip, dx, dt, mult, vt, vy, f_v, f_c):
    n, m = gamma.shape
    half = mult.shape[0]
    for k in range(n):  # the surface's terms at t + 1
        tx, tz = nv[k, 1], -nv[k, 0]  # chordwise tangent at the station
        for h in range(half):
            p = k * half + h
            rx = v_wake_v[p, 0] + speed - v_surf[k, 0]
            rz = v_wake_v[p, 2] - v_surf[k, 1]
            vt[k, h] = rx * tx + rz * tz
            vy[k, h] = v_wake_c[p, 1]
    for k in range(n):
        if centred:
            nvx, nvz = 0.5 * (nv[k, 0] + nv0[k, 0]), 0.5 * (nv[k, 1] + nv0[k, 1])
            ncx, ncz = 0.5 * (nc[k, 0] + nc0[k, 0]), 0.5 * (nc[k, 1] + nc0[k, 1])
        else:
            nvx, nvz, ncx, ncz = nv[k, 0], nv[k, 1], nc[k, 0], nc[k, 1]
        steady = 0.0
        unsteady = 0.0
        for h in range(half):
            if centred:
                vtk, vyk = 0.5 * (vt[k, h] + vt0[k, h]), 0.5 * (vy[k, h] + vy0[k, h])
            else:
                vtk, vyk = vt[k, h], vy[k, h]
            g_avg = 0.5 * (gamma[k, h] + gamma0[k, h])
            g_before = 0.5 * (gamma[k - 1, h] + gamma0[k - 1, h]) if k > 0 else 0.0
            g_plus = 0.5 * (gamma[k, h + 1] + gamma0[k, h + 1]) if h + 1 < m else 0.0
            g_minus = 0.5 * (gamma[k, h - 1] + gamma0[k, h - 1]) if h > 0 else 0.0
            spanwise = rho * vyk * (0.5 * (g_plus - g_minus)) * dx
            steady += rho * vtk * (g_avg - g_before) * strip * mult[h]
            unsteady += (rho * (gamma[k, h] - gamma0[k, h]) / dt * dx * strip
                         + spanwise) * mult[h]
        f_v[k, 0], f_v[k, 1] = steady * nvx, steady * nvz
        f_c[k, 0], f_c[k, 1] = unsteady * ncx, unsteady * ncz


def surface_loads(gamma: Array, gamma0: Array, v_wake_v: Array, v_wake_c: Array,
                  v_surf: Array, nv: Array, nc: Array, previous: tuple | None, *,
                  speed: float, density: float, strip: float, dx: float, dt: float,
                  multiplicity: Array) -> tuple[Array, Array, Array, Array]:
    """The loads over a step of the deformed lattice and the surface's terms at t + 1.

    Parameters
    ----------
    gamma, gamma0 : ndarray, shape (N, m)
        Ring strengths at t + 1 and t, m^2/s.
    v_wake_v, v_wake_c : ndarray, shape (N * half, 3)
        Wake-induced velocity at the ring stations and the collocation points (half span,
        chord-major), m/s.
    v_surf : ndarray, shape (N, 2)
        The surface's velocity at the ring stations (x, z), m/s.
    nv, nc : ndarray, shape (N, 2)
        The surface's normals at the stations and the collocation points at t + 1.
    previous : tuple or None
        The terms of t (v_t, v_y (N, half), nv, nc): time-centred loads; None: at t + 1.
    speed, density, strip, dx, dt : float
        U (m/s), rho (kg/m^3), strip width l (m), element length (m), time step (s).
    multiplicity : ndarray, shape (half,)
        Strips each half-span strip stands for.

    Returns
    -------
    vt, vy : ndarray, shape (N, half)
        Tangential relative velocity at the stations and the wake's spanwise velocity at the
        collocation points at t + 1, m/s (the next step's ``previous``).
    force_vortex, force_colloc : ndarray, shape (N, 2)
        The steady and unsteady parts of the loads, summed over the span, N.
    """
    n = gamma.shape[0]
    half = multiplicity.shape[0]
    vt, vy = np.empty((n, half)), np.empty((n, half))
    f_v, f_c = np.empty((n, 2)), np.empty((n, 2))
    centred = previous is not None
    vt0, vy0, nv0, nc0 = previous if centred else (vt, vy, nv, nc)
    c = np.ascontiguousarray
    _surface_loads(c(gamma), c(gamma0), c(v_wake_v), c(v_wake_c), c(v_surf), c(nv), c(nc),
                   c(vt0), c(vy0), c(nv0), c(nc0), centred, float(speed), float(density),
                   float(strip), float(dx), float(dt), c(multiplicity, dtype=np.float64), vt,
                   vy, f_v, f_c)
    return vt, vy, f_v, f_c
