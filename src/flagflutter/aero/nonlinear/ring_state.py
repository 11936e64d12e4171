"""The data of the 3D ring lattice (:mod:`flagflutter.aero.nonlinear.rings3d`): its wake
options, the surface it is placed on, its state at one time level, a step's loads and the
geometry-dependent operators a step can reuse (issue 14). Immutable; SI units (m, m/s, N,
m^2/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from flagflutter.errors import InputError

__all__ = ["BodyPoints", "LatticeOperators", "Loads3D", "RingState", "Wake3DOptions"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Wake3DOptions:
    """Wake model of the 3D lattice.

    Attributes
    ----------
    free : bool
        Convect the wake with the local flow (True) or with the free stream (prescribed).
    core : float
        Vatistas core radius r_c of the wake's segments, m (0: bare Biot-Savart).
    """

    free: bool = False
    core: float = 0.0
    lumped_beyond: int = 0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.core) and self.core >= 0):
            raise InputError(f"wake.core: must be >= 0 m (got {self.core!r})")
        lump = self.lumped_beyond
        if not (isinstance(lump, int) and not isinstance(lump, bool) and lump >= 0):
            raise InputError(f"wake.lumped_beyond: must be an integer >= 0 (wake rows, 0 for "
                             f"none lumped; got {lump!r})")
        if lump and self.free:
            raise InputError("wake.lumped_beyond: needs a prescribed wake (free = false)")


@dataclass(frozen=True)
class BodyPoints:
    """The deformed, spanwise-uniform surface at one time level (in the x-z plane).

    Attributes
    ----------
    stations : ndarray, shape (N + 1, 2)
        Ring stations xi_k = (k + 1/4) dx on the surface (x, z), m; the last is the trailing
        edge + dx/4 along +x.
    colloc : ndarray, shape (N, 2)
        Collocation points (three-quarter points of the elements), m.
    normal_colloc, normal_vortex : ndarray, shape (N, 2)
        Unit surface normals (x, z) at the collocation points and at stations 0..N-1.
    velocity_colloc, velocity_vortex : ndarray, shape (N, 2)
        Surface velocities there, m/s.
    """

    stations: Array
    colloc: Array
    normal_colloc: Array
    normal_vortex: Array
    velocity_colloc: Array
    velocity_vortex: Array


@dataclass(frozen=True)
class RingState:
    """Circulations and wake at one time level (immutable).

    Attributes
    ----------
    gamma : ndarray, shape (N, m)
        Body ring strengths, m^2/s.
    wake_gamma : ndarray, shape (W, m)
        Wake ring strengths (element 0 next to the trailing edge; W-1 the semi-infinite one).
    wake_corners : ndarray, shape (W, m + 1, 3)
        Wake stations 0..W-1 at the strip edges, m (station 0 = body station N).
    body_corners : ndarray, shape (N + 1, m + 1, 3)
        Body ring corners, m.
    interface : tuple of ndarray, optional
        The surface's terms of the loads at this time level -- tangential relative velocity
        at the ring stations (N, half) m/s, wake-induced spanwise velocity at the collocation
        points (N, half) m/s, the normals at the stations and at the collocation points as
        the surface gives them (N, 2) -- for the next step's time-centred loads
        (``RingSheet3D.centred``).
    """

    gamma: Array
    wake_gamma: Array
    wake_corners: Array
    body_corners: Array
    interface: tuple | None = None

    @property
    def far_wake_circulation(self) -> Array:
        """Strength of the last, semi-infinite wake element per strip, (m,).

        In horseshoe terms it is the sum of all the spanwise vorticity of the strip, body and
        wake: by Kelvin's theorem zero for a start from rest when nothing leaks
        (alpha = 1); the relaxation alpha < 1 lets it tend to the trailing-edge ring's
        strength (a steady wake to infinity).
        """
        return self.wake_gamma[-1]


class LatticeOperators(NamedTuple):
    """The geometry-dependent operators of one deformed-lattice step (issue 14, lever 19).

    Attributes
    ----------
    lu : tuple
        ``scipy.linalg.lu_factor`` of the influence matrix, (P, N half), P = N half.
    wake_velocity_colloc, wake_velocity_vortex : ndarray, shape (P, 3)
        The explicit wake's velocities at the collocation points and at the ring stations,
        m/s.
    wake_gamma : ndarray, shape (W, m)
        The wake's strengths shifted for the step, before the implicit part (m^2/s).
    body : BodyPoints
        The surface they were made at, and its lattice geometry (``RingSheet3D._geometry``).
    geometry : tuple
    shed_tables : tuple of ndarray (P, 3, half), or None
        Velocity at the collocation points and the ring stations per unit half-span strength
        of the trailing-edge ring through the rows shed in the step (k > 1).
    """

    lu: tuple
    wake_velocity_colloc: Array
    wake_velocity_vortex: Array
    wake_gamma: Array
    body: BodyPoints
    geometry: tuple
    shed_tables: tuple | None = None


@dataclass(frozen=True)
class Loads3D:
    """Loads on the plate over one step (at t + 1/2), summed over the span.

    Attributes
    ----------
    force_vortex : ndarray, shape (N, 2)
        Steady (Kutta-Joukowski) part at the ring front stations 0..N-1, (x, z), N.
    force_colloc : ndarray, shape (N, 2)
        Unsteady and spanwise parts at the collocation points, N.
    lift, drag : float
        Total z and x components, N.
    """

    force_vortex: Array
    force_colloc: Array
    lift: float
    drag: float
