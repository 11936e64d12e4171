"""What the 2D and 3D large-amplitude marches share (issue 8).

* :class:`LargeAmplitudeResult`, the time history either march returns;
* :class:`Stations` and :class:`LinearStations`, the plate's positions, slope angles and their
  derivatives in the Ritz coordinates at fixed arc-length stations: the geometrically exact
  inextensible plate (:mod:`flagflutter.structure.elastica.plate`, rotation-angle Ritz model)
  or the small-slope kinematics of the paper's linear modal plate;
* :func:`check_run` (speed and duration) and :func:`initial_state` (the state a march starts
  from).

Units: positions in units of L, the structure in the package's nondimensional form.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numba
import numpy as np
from numpy.typing import NDArray

from flagflutter.errors import InputError
from flagflutter.structure.elastica.plate import Elastica

__all__ = ["CumulativeStations", "LargeAmplitudeResult", "LinearStations", "Stations", "check_run",
           "initial_state"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LargeAmplitudeResult:
    """A large-amplitude time history.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Time, s.
    a, adot : ndarray, shape (k, n)
        Ritz coordinates of the rotation angle and their d/d(t/tau).
    tip_w_over_l, tip_x_over_l : ndarray, shape (k,)
        Trailing-edge position relative to the clamp, units of L.
    speed_m_s, dt_s : float
    coupling_iterations : int
        Largest number of fixed-point iterations in one step.
    stopped : str or None
        Why the march stopped early (None: it ran to the end).
    info : dict
        Cost: ``steps`` run, ``wall_s`` and ``cost_per_step_s`` (wall-clock seconds).
    """

    t: Array
    a: Array
    adot: Array
    tip_w_over_l: Array
    tip_x_over_l: Array
    speed_m_s: float
    dt_s: float
    coupling_iterations: int
    stopped: str | None = None
    info: dict = field(default_factory=dict)


class Stations:
    """Exact positions and their a-derivatives at fixed arc-length stations (precomputed rule).

    r(s) = s int_0^1 (cos, sin)(theta(s u)) du by Gauss-Legendre in u, as
    :meth:`Elastica.positions_at`, with the basis values at the points s u computed once;
    dr/da_i = s int_0^1 psi_i(s u) (-sin, cos)(theta(s u)) du exactly.
    """

    def __init__(self, model: Elastica, s: Array, points: int = 48) -> None:
        from flagflutter.structure.elastica.plate import _basis_values

        u, wu = np.polynomial.legendre.leggauss(points)
        self.w = 0.5 * wu
        self.s = np.asarray(s, dtype=float)
        pts = (self.s[:, None] * (0.5 * (u + 1.0))[None, :]).ravel()
        vals = _basis_values(model.basis, model.n_modes, pts)[0]
        self.psi = np.ascontiguousarray(vals.reshape(model.n_modes, self.s.size, points))
        self.psi_s = _basis_values(model.basis, model.n_modes, self.s)[0]  # (n, m)

    def positions(self, a: Array) -> Array:
        """(2, m), units of L."""
        th = np.einsum("i,imp->mp", a, self.psi)
        return self.s[None, :] * np.stack([np.cos(th) @ self.w, np.sin(th) @ self.w])

    def angle(self, a: Array) -> Array:
        """theta at the stations, (m,)."""
        return a @ self.psi_s

    def jacobian(self, a: Array) -> Array:
        """dr/da_i, (n, 2, m), units of L."""
        return self.kinematics(a)[2]

    def kinematics(self, a: Array) -> tuple[Array, Array, Array]:
        """:meth:`positions`, :meth:`angle` and :meth:`jacobian` at once (theta(s u) once;
        compiled, issue 14: ~10 times faster than the NumPy form it replaced)."""
        n, m, _ = self.psi.shape
        pos, jac = np.empty((2, m)), np.empty((n, 2, m))
        _kinematics(np.ascontiguousarray(a, dtype=np.float64), self.psi, self.w, self.s,
                    pos, jac)
        return pos, a @ self.psi_s, jac


@numba.njit(cache=True, nogil=True)
def _kinematics(a, psi, w, s, pos, jac):
    """r(s_k) = s_k sum_q w_q (cos, sin) theta(s_k u_q) and dr/da_i = s_k sum_q w_q psi_i
    (-sin, cos) theta(s_k u_q), theta = sum_i a_i psi_i (the rule of :class:`Stations`)."""
    n, m, p = psi.shape
    for k in range(m):
        cx = 0.0
        cy = 0.0
        for i in range(n):
            jac[i, 0, k] = 0.0
            jac[i, 1, k] = 0.0
        for q in range(p):
            th = 0.0
            for i in range(n):
                th += a[i] * psi[i, k, q]
            c = math.cos(th) * w[q]
            sn = math.sin(th) * w[q]
            cx += c
            cy += sn
            for i in range(n):
                jac[i, 0, k] -= psi[i, k, q] * sn
                jac[i, 1, k] += psi[i, k, q] * c
        pos[0, k] = s[k] * cx
        pos[1, k] = s[k] * cy
        for i in range(n):
            jac[i, 0, k] *= s[k]
            jac[i, 1, k] *= s[k]


class CumulativeStations(Stations):
    """:class:`Stations` by a cumulative rule: many stations along one plate at once.

    r(s_k) = int_0^s_k (cos, sin)(theta) ds as a sum over the gaps between the sorted
    stations (from s = 0), ``points`` Gauss-Legendre points in each gap, accumulated station
    by station; dr/da_i likewise. For the m stations of a lattice (gaps ~ dx / L) this is
    m x points evaluations of theta instead of m x 48 (issue 14: 4 points a gap on the
    paper's lattice, equal to the 48-point rule to round-off; test).
    """

    def __init__(self, model: Elastica, s: Array, points: int = 4) -> None:
        from flagflutter.structure.elastica.plate import _basis_values

        self.s = np.asarray(s, dtype=float)
        if self.s.ndim != 1 or np.any(self.s < 0.0):
            raise InputError("s: must be a 1-D array of arc lengths >= 0")
        self.order = np.ascontiguousarray(np.argsort(self.s, kind="stable"), dtype=np.int64)
        edges = np.concatenate([[0.0], self.s[self.order]])
        u, wu = np.polynomial.legendre.leggauss(points)
        lo, gap = edges[:-1], np.diff(edges)
        pts = (lo[:, None] + gap[:, None] * (0.5 * (u + 1.0))[None, :]).ravel()
        self.gauss_w = np.ascontiguousarray(0.5 * gap[:, None] * wu[None, :])  # (m, points)
        vals = _basis_values(model.basis, model.n_modes, pts)[0]
        self.psi = np.ascontiguousarray(vals.reshape(model.n_modes, self.s.size, points))
        self.psi_s = _basis_values(model.basis, model.n_modes, self.s)[0]  # (n, m)

    def positions(self, a: Array) -> Array:
        """(2, m), units of L."""
        return self.kinematics(a)[0]

    def kinematics(self, a: Array) -> tuple[Array, Array, Array]:
        """:meth:`positions`, :meth:`angle` and :meth:`jacobian` at once (compiled)."""
        n, m, _ = self.psi.shape
        pos, jac = np.empty((2, m)), np.empty((n, 2, m))
        _kinematics_cumulative(np.ascontiguousarray(a, dtype=np.float64), self.psi,
                               self.gauss_w, self.order, pos, jac)
        return pos, a @ self.psi_s, jac


@numba.njit(cache=True, nogil=True)
def _kinematics_cumulative(a, psi, w, order, pos, jac):
    """Gap by gap in arc length (gap g ends at station order[g]): the running integrals of
    (cos, sin) theta and of psi_i (-sin, cos) theta (the rule of :class:`CumulativeStations`)."""
    n, m, p = psi.shape
    cx = 0.0
    cy = 0.0
    jx = np.zeros(n)
    jy = np.zeros(n)
    for g in range(m):
        for q in range(p):
            th = 0.0
            for i in range(n):
                th += a[i] * psi[i, g, q]
            c = math.cos(th) * w[g, q]
            sn = math.sin(th) * w[g, q]
            cx += c
            cy += sn
            for i in range(n):
                jx[i] -= psi[i, g, q] * sn
                jy[i] += psi[i, g, q] * c
        k = order[g]
        pos[0, k] = cx
        pos[1, k] = cy
        for i in range(n):
            jac[i, 0, k] = jx[i]
            jac[i, 1, k] = jy[i]


class LinearStations:
    """Small-slope kinematics at the stations: r = (s, sum a_i phi_i(s)), theta = w'.

    The linear plate of the paper's modal model (no axial shortening), for switching the
    structural nonlinearity off while the lattice stays nonlinear.
    """

    def __init__(self, model: Elastica, s: Array) -> None:
        from flagflutter.structure.modes import mode_shapes

        self.s = np.asarray(s, dtype=float)
        self.phi = mode_shapes(model.n_modes, self.s, 0)  # (n, m)
        self.dphi = mode_shapes(model.n_modes, self.s, 1)

    def positions(self, a: Array) -> Array:
        return np.stack([self.s, a @ self.phi])

    def angle(self, a: Array) -> Array:
        return a @ self.dphi

    def jacobian(self, a: Array) -> Array:
        out = np.zeros((self.phi.shape[0], 2, self.s.size))
        out[:, 1] = self.phi
        return out

    def kinematics(self, a: Array) -> tuple[Array, Array, Array]:
        """:meth:`positions`, :meth:`angle` and :meth:`jacobian` at once."""
        return self.positions(a), self.angle(a), self.jacobian(a)


def one_blas_thread(march: Callable) -> Callable:
    """Run ``march`` with one BLAS thread (threadpoolctl): its solves are small (n x n, the
    3D lattice's N m / 2 square), and a threaded BLAS made the 3D march ~8 times slower on a
    loaded machine (issue 14)."""
    import functools

    @functools.wraps(march)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return march(*args, **kwargs)

    return wrapper


def check_run(speed: float, duration: float) -> None:
    """The arguments every large-amplitude march shares."""
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"speed: must be > 0 m/s (got {speed!r})")
    if not (math.isfinite(duration) and duration > 0):
        raise InputError(f"duration: must be > 0 s (got {duration!r})")


def initial_state(n: int, tip_w: Callable[[Array], float], a0: Array | None,
                   adot0: Array | None, initial_amplitude: float,
                   rest: Array | None = None) -> tuple[Array, Array]:
    """(a, adot) to start from: given, or the rest shape plus ``initial_amplitude``
    trailing-edge w/L in the first Ritz coordinate (``tip_w(a)``: w_tip / L), at rest."""
    if a0 is None:
        a = np.zeros(n) if rest is None else np.array(rest, dtype=float)
        a[0] += initial_amplitude / (tip_w(np.eye(n)[0] * 1e-6) / 1e-6)
    else:
        a = np.asarray(a0, dtype=float).copy()
    v = np.zeros(n) if adot0 is None else np.asarray(adot0, dtype=float).copy()
    if a.shape != (n,) or v.shape != (n,):
        raise InputError(f"a0, adot0: must have shape ({n},) for model.modes = {n} "
                         f"(got {a.shape}, {v.shape})")
    return a, v

