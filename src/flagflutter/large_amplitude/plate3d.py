"""The exact plate's surface in the 3D vortex-ring lattice (issue 8; split from march3d, issue 15).

:class:`Plate3D` maps the plate's Ritz coordinates to the lattice's stations (ring stations,
collocation points, trailing edge) in the x-z plane -- positions, unit normals, velocities -- on
the rigid support (flat, at rest) and on the plate (exact or small-slope kinematics), and the
lattice's panel forces back to generalised forces by virtual work. ``interface`` chooses how
the lattice sees the plate (:data:`INTERFACES`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.nonlinear.rings3d import BodyPoints
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import CumulativeStations, LinearStations, Stations
from flagflutter.structure.elastica.plate import Elastica

__all__ = ["INTERFACES", "Plate3D"]

Array = NDArray[np.float64]

INTERFACES = ("exact", "paper", "paper-loads", "paper-downwash")
"""How the lattice sees the plate: "exact" (the deformed surface's normal and velocity, loads
along the deformed normal), "paper" (Eqs. 5 and 23 on the exact plate), "paper-loads",
"paper-downwash" (one half of it)."""


class Plate3D:
    """Map between the plate's Ritz coordinates and the 3D lattice's stations (x-z plane).

    Ring stations at arc length xi_k = (k + 1/4) dx (k < N), collocation points at
    (k + 3/4) dx, on the support (flat, at rest) or on the plate (exact or small-slope
    kinematics); station N is the trailing edge + dx / 4 along +x.
    """

    def __init__(self, case: Case, model: Elastica, linear: bool = False,
                 interface: str = "exact") -> None:
        kind = LinearStations if linear else Stations
        if interface not in INTERFACES:
            raise InputError(f"interface: must be one of {', '.join(map(repr, INTERFACES))} "
                             f"(got {interface!r})")
        self.linear = linear
        self.paper_downwash = interface in ("paper", "paper-downwash")
        self.paper_loads = interface in ("paper", "paper-loads")
        self.model = model
        self.length = case.plate.length
        self.l0 = case.support.length
        self.width = case.plate.width
        n = case.lattice.chordwise
        self.dx = case.chord / n
        self.xi_v = (np.arange(n) + 0.25) * self.dx
        self.xi_c = (np.arange(n) + 0.75) * self.dx
        self.on_v = self.xi_v > self.l0
        self.on_c = self.xi_c > self.l0
        self.st_v = kind(model, (self.xi_v[self.on_v] - self.l0) / self.length)
        self.st_c = kind(model, (self.xi_c[self.on_c] - self.l0) / self.length)
        self.st_te = kind(model, np.array([1.0]))
        # all of them in one set (ring stations, collocation points, trailing edge): the
        # kinematics of a state evaluated once per call (issue 14)
        self.st_all = (LinearStations if linear else CumulativeStations)(
            model, np.concatenate([self.st_v.s, self.st_c.s, [1.0]]))
        nv, nc = int(self.on_v.sum()), int(self.on_c.sum())
        self._cut_v, self._cut_c = slice(0, nv), slice(nv, nv + nc)
        # the flat surface at rest (positions, normals) at the ring stations and the
        # collocation points; the plate's part is overwritten by :meth:`body`
        self._rest_v = (np.stack([self.xi_v, np.zeros(n)], axis=1), np.tile([0.0, 1.0], (n, 1)))
        self._rest_c = (np.stack([self.xi_c, np.zeros(n)], axis=1), np.tile([0.0, 1.0], (n, 1)))

    def body(self, a: Array, v: Array, tau: float) -> BodyPoints:
        """The surface at coordinates a moving at d a / d(t/tau) = v."""
        r, th, jac = self.st_all.kinematics(a)
        # every station of the plate at once (ring stations, collocation points, trailing
        # edge), then placed among the support's fixed ones (issue 14: fewer NumPy calls)
        pos = np.empty((th.size, 2))
        pos[:, 0] = self.l0 + self.length * r[0]
        pos[:, 1] = self.length * r[1]
        vel = (self.length / tau) * np.tensordot(v, jac, axes=(0, 0)).T  # (M, 2)
        nrm = np.empty_like(pos)
        if self.paper_downwash:  # Eq. 23: U dw/ds + dw/dt, vertical motion only
            nrm[:, 0] = -(th if self.linear else np.sin(th))  # the plate's own dw/ds
            nrm[:, 1] = 1.0
            vel[:, 0] = 0.0
        else:
            nrm[:, 0] = -np.sin(th)
            nrm[:, 1] = np.cos(th)
        out = []
        for base, on, cut in ((self._rest_v, self.on_v, self._cut_v),
                              (self._rest_c, self.on_c, self._cut_c)):
            p_, n_, v_ = base[0].copy(), base[1].copy(), np.zeros_like(base[0])
            p_[on], n_[on], v_[on] = pos[cut], nrm[cut], vel[cut]
            out.append((p_, n_, v_))
        (pv, nv, vv), (pc, nc, vc) = out
        stations = np.empty((pv.shape[0] + 1, 2))
        stations[:-1] = pv
        stations[-1] = pos[-1, 0] + 0.25 * self.dx, pos[-1, 1]
        return BodyPoints(stations, pc, nc, nv, vc, vv)

    def generalised_force(self, a: Array, force_vortex: Array, force_colloc: Array,
                          stiffness: float) -> Array:
        """Q_i = sum_k F_k . dr(s_k)/da_i at a, nondimensional (F / b in D / L^2)."""
        scale = self.length**2 / (stiffness * self.width)
        fv, fc = force_vortex[self.on_v], force_colloc[self.on_c]
        if self.paper_loads:  # Eq. 5: the pressure load acts vertically
            fv, fc = fv * [0.0, 1.0], fc * [0.0, 1.0]
        jac = self.st_all.jacobian(a)
        q = np.einsum("idk,kd->i", jac[:, :, self._cut_v], fv)
        q += np.einsum("idk,kd->i", jac[:, :, self._cut_c], fc)
        return scale * q

    def tip(self, a: Array) -> Array:
        """Trailing-edge (x, w) relative to the clamp, units of L."""
        return self.st_te.positions(a)[:, 0]
