"""Three-dimensional nonlinear unsteady vortex lattice on a deforming plate (issue 8).

The finite-span counterpart of :mod:`flagflutter.aero.nonlinear.sheet2d`: vortex rings on the
deformed, spanwise-uniform surface of support + plate, the wake shed from the trailing edge
where it actually is, convected with the free stream (prescribed) or with the local flow (free
wake, with a Vatistas core), and the loads from the unsteady Bernoulli equation on the deformed
panels (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., Sect. 13.12).

Lattice. Element k of the chord (k = 0..N-1, arc length xi in [k dx, (k+1) dx], support then
plate) carries ring k, whose front (spanwise) segment lies at the element's quarter point
xi_k = (k + 1/4) dx on the surface and whose rear segment lies at xi_{k+1}; its collocation
point is the element's three-quarter point on the surface, with the surface's own normal and
velocity. Station N (the last ring's rear segment) is the trailing edge plus dx/4 along +x,
where the linear lattice puts its first wake vortex. The span b is cut into m equal strips; a
ring spans one strip. Wake: W elements per strip, ring i between wake stations i and i+1,
station 0 attached to the body (station N), the last element a horseshoe to +infinity (the
linear lattice's far-wake element, :mod:`flagflutter.aero.uvlm`).

Equivalence with the paper's lattice. On a planar lattice a ring of strength G_k is the
superposition of the horseshoes of strengths h_k = G_k - G_{k-1} (G_{-1} = 0) at its front and
minus that at its rear, so Gamma_horseshoe = h and G = cumsum(h): Eq. 1 is the same equation.
The linear wake rules (Kelvin shedding, convection, relaxation alpha of the last row; Eq. 3)
become, for ring strengths,

    G_w0^{t+1} = G_{N-1}^t,   G_wi^{t+1} = G_w(i-1)^t,
    G_w(W-1)^{t+1} = G_w(W-2)^t + alpha (G_w(W-1)^t - G_w(W-2)^t),

the Katz-Plotkin ring wake (the shed ring has the trailing-edge ring's previous strength), and
Eq. 4's pressure is the ring form below with the free stream alone. So at small amplitude this
lattice *is* the linear discrete-time model (tested to round-off), and every difference at
large amplitude comes from the geometry: where the rings, the collocation points and the wake
are, and which way the normals point. Kelvin's theorem holds by construction: every ring is
closed, and the circulation shed into the wake is the change of the trailing-edge ring's.

Per step, t -> t + dt (dt = k dx / U, k = ``rows_per_step``, 1 by default):

* the wake moves: station i+1 takes station i's old position plus dt times U (prescribed) or
  times the local velocity at time t (free wake, explicit Euler, wake core r_c), station 0
  follows the trailing edge; the ring strengths shift as above;
* with k > 1 (a time step k times longer, prescribed wake; issue 14) the wake keeps rows one
  element long: each step sheds k rows and shifts the old ones by k (the rules above applied k
  times). New row j (j = 0 next to the trailing edge) is the vorticity shed at
  t + dt - (j + 1) dx / U: its front station lies on the straight line between the trailing
  edge's positions at t + dt and t, j dx behind it, and its strength is the trailing-edge
  ring's, interpolated linearly in time, (1 - c_j) G_{N-1}^t + c_j G_{N-1}^{t+1} with
  c_j = (k - 1 - j) / k. The G^{t+1} part is implicit: those rows' influence joins the
  trailing-edge rings' columns of the influence matrix. k = 1 is the scheme above exactly;
* non-penetration at the collocation points, relative to the surface's motion:
  sum_j A_ij G_j = -[V_wake . n_i + (U e_x - V_s,i) . n_i] (A_ij the lattice's normal
  velocity per unit G_j), solved for the body's G (half span: the motion is spanwise
  symmetric, so mirrored rings carry the same strength);
* loads at t + 1/2 on ring (k, j), in the Katz-Plotkin form of Eq. 4:

      F_kj = rho (V_rel . tau_k) hbar_kj l_j n_k                (at the front segment)
           + rho [(G_kj^{t+1} - G_kj^t) / dt dx l_j
                  + (V_rel,y) (Gbar_k,j+1 - Gbar_k,j-1) / 2 dx] n_c,k   (at the colloc. point)

  hbar, Gbar the averages over the step, l_j the strip width, V_rel = U e_x + V_wake - V_s
  (the wake-induced velocity at the segment or the collocation point minus the surface's),
  tau_k the chordwise unit tangent; the spanwise term (central difference, zero outside the
  tips) is second order in the amplitude. The first part is Eq. 4's Kutta-Joukowski term,
  which acts at the vortex, the second its unsteady term, uniform over the ring, whose centre
  is the collocation point: the package's "split" force sampling.

``planar=True`` keeps the lattice and its wake in the plane z = 0 (constant influence
matrices, factored once) while the boundary condition still uses the exact surface normal and
velocity and the loads act along the exact normals: the aerodynamic nonlinearity switched off
for a geometrically exact plate; with V_rel = U e_x in the loads, as Eq. 4.

Units: SI (m, m/s, N). Circulations in m^2/s.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.aero.nonlinear.far_wake import lumped_wake
from flagflutter.aero.nonlinear.ring_kernel import (
    UniformGrid,
    ring_velocities,
    ring_velocities_uniform,
    weighted_fold,
)
from flagflutter.aero.nonlinear.ring_loads import surface_loads
from flagflutter.aero.nonlinear.ring_state import (
    BodyPoints,
    LatticeOperators,
    Loads3D,
    RingState,
    Wake3DOptions,
)
from flagflutter.errors import InputError

__all__ = ["BodyPoints", "LatticeOperators", "Loads3D", "RingSheet3D", "RingState", "Wake3DOptions",
           "lumped_wake"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RingSheet3D:
    """Support + plate of N x m vortex rings with W wake elements per strip.

    Parameters
    ----------
    chordwise : int
        N.
    span : float
        b, m.
    spanwise : int
        m strips.
    wake_rows : int
        W (>= 2).
    relaxation : float
        alpha of the last wake element, (0, 1].
    dx : float
        Element length, m.
    speed, density : float
        U (m/s), rho (kg/m^3).
    wake : Wake3DOptions
    planar : bool
        Keep the lattice and wake in z = 0 (aerodynamic nonlinearity off; see module doc).
    rows_per_step : int
        k >= 1: the time step is k dx / U and every step sheds k wake rows one element long,
        their strengths interpolated in time (module docstring; issue 14: an approximation
        with its convergence study in docs/large_amplitude_speed.md). 1 is the paper's lattice.
        Prescribed wake only; needs ``wake_rows`` > k.
    centred : bool
        Form the loads at t + 1/2 with the average of the surface's terms at t and t + 1
        (tangential relative velocity, spanwise wake velocity, normals): second order in dt.
        False takes them at t + 1, a lag of dt / 2 that makes the limit cycle's amplitude
        first order in dt (0.6 % low on the paper's lattice at dt = dx / U; issue 14,
        docs/large_amplitude_speed.md). At small amplitude both are the paper's lattice: the
        terms differ at second order in the motion.
    concurrent : bool
        Share a deformed lattice's step between this thread and one helper thread (the wake's
        velocities and the first rows of the body matrix there, the other rows here; the
        same arithmetic, so the same numbers to the last bit). When the helper has not
        started by the time this thread is done, this thread does its share too (issue 14).
        Off by default: measured on the paper's lattice on a quiet machine it was 10-20 %
        slower than serial (CPU time equal to the wall time: the helper seldom started in
        time), docs/large_amplitude_speed.md.
    time_step : float, optional
        dt, s, instead of k dx / U: the wake's rows are then U dt / k long instead of dx (the
        body's elements stay dx). For a periodic orbit of N steps whose period is not N k dx
        / U (issue 15): dt = T / N, a few per cent from k dx / U. Prescribed wake only.
    """

    chordwise: int
    span: float
    spanwise: int
    wake_rows: int
    relaxation: float
    dx: float
    speed: float
    density: float
    wake: Wake3DOptions = field(default_factory=Wake3DOptions)
    planar: bool = False
    rows_per_step: int = 1
    concurrent: bool = False
    centred: bool = True
    time_step: float | None = None

    def __post_init__(self) -> None:
        for name in ("chordwise", "spanwise"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise InputError(f"{name}: must be an integer >= 1 (got {v!r})")
        if not (isinstance(self.wake_rows, int) and self.wake_rows >= 2):
            raise InputError(f"wake_rows: must be an integer >= 2 (got {self.wake_rows!r})")
        if not 0 < self.relaxation <= 1:
            raise InputError(f"relaxation: must be in (0, 1] (got {self.relaxation!r})")
        for name in ("span", "dx", "speed", "density"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"{name}: must be > 0 (got {v!r})")
        k = self.rows_per_step
        if not (isinstance(k, int) and not isinstance(k, bool) and 1 <= k < self.wake_rows):
            raise InputError(f"rows_per_step: must be an integer in [1, wake_rows - 1 = "
                             f"{self.wake_rows - 1}] (got {k!r})")
        if k > 1 and self.wake.free:
            raise InputError("rows_per_step: a free wake needs rows_per_step = 1")
        if self.planar and self.wake.free:
            raise InputError("wake.free: a planar lattice has a prescribed wake")
        if self.time_step is not None:
            if not (math.isfinite(self.time_step) and self.time_step > 0):
                raise InputError(f"time_step: must be > 0 s (got {self.time_step!r})")
            if self.wake.free:
                raise InputError("time_step: a free wake steps by dx / U")

    # -- geometry ---------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Time step k dx / U, s (k = ``rows_per_step``), or ``time_step``."""
        if self.time_step is not None:
            return self.time_step
        return self.rows_per_step * self.dx / self.speed

    @property
    def row(self) -> float:
        """Length of a wake row, m: dx, or U dt / k with ``time_step``."""
        if self.time_step is None:
            return self.dx
        return self.speed * self.time_step / self.rows_per_step

    @cached_property
    def y_edges(self) -> Array:
        return np.linspace(-0.5 * self.span, 0.5 * self.span, self.spanwise + 1)

    @cached_property
    def half(self) -> int:
        """Strips solved for (the others mirror them)."""
        return (self.spanwise + 1) // 2

    @cached_property
    def fold(self) -> NDArray[np.intp]:
        """Half-span index of every strip, (m,)."""
        j = np.arange(self.spanwise)
        return np.minimum(j, self.spanwise - 1 - j)

    @cached_property
    def multiplicity(self) -> Array:
        """Strips represented by each half-span strip, (half,)."""
        return np.bincount(self.fold, minlength=self.half).astype(float)

    @cached_property
    def _y_centres(self) -> Array:
        return 0.5 * (self.y_edges[:-1] + self.y_edges[1:])[: self.half]

    def _corners(self, xz: Array) -> Array:
        """(k, m+1, 3) corners of spanwise-uniform stations xz (k, 2)."""
        out = np.empty((xz.shape[0], self.spanwise + 1, 3))
        out[:, :, 0] = xz[:, 0, None]
        out[:, :, 1] = self.y_edges[None, :]
        out[:, :, 2] = xz[:, 1, None]
        return out

    def _points(self, xz: Array) -> Array:
        """Points (k * half, 3) at the half-span strip centres, chord-major."""
        k = xz.shape[0]
        out = np.empty((k, self.half, 3))
        out[:, :, 0] = xz[:, 0, None]
        out[:, :, 1] = self._y_centres[None, :]
        out[:, :, 2] = xz[:, 1, None]
        return out.reshape(-1, 3)

    @cached_property
    def _grid(self) -> UniformGrid:
        """The spanwise-uniform kernels on this span, seen from the half-span strip centres."""
        return UniformGrid(self.y_edges, self.half)

    @cached_property
    def _fold64(self) -> NDArray[np.int64]:
        return np.ascontiguousarray(self.fold, dtype=np.int64)

    def _wake_velocity(self, point_sets: tuple[Array, ...], corners: Array,
                       gamma: Array) -> list[Array]:
        """Wake-induced velocities (k * half, 3) at the half-span strip centres of each set of
        stations xz (k, 2): by the spanwise-uniform kernel for a prescribed wake (issue 14;
        its sources, lumped or not, taken once for all sets), else the general one (a free
        wake's corners are not spanwise uniform)."""
        if self.wake.free:
            return [np.einsum("pkjd,kj->pd", ring_velocities(self._points(xz), corners,
                                                             semi_infinite=True,
                                                             core=self.wake.core), gamma)
                    for xz in point_sets]
        stations, gamma = self._wake_sources(corners, gamma)
        return [self._grid.induced(stations, np.ascontiguousarray(xz), gamma,
                                   semi_infinite=True, core=self.wake.core)
                for xz in point_sets]

    def _wake_sources(self, corners: Array, gamma: Array) -> tuple[Array, Array]:
        """The prescribed wake's stations (W', 2) and strengths (W', m) as its velocity is
        taken: lumped beyond ``wake.lumped_beyond`` rows (:func:`lumped_wake`), contiguous."""
        stations = corners[:, 0, ::2]
        if self.wake.lumped_beyond:
            stations, gamma = lumped_wake(stations, gamma, self.wake.lumped_beyond)
        return np.ascontiguousarray(stations), np.ascontiguousarray(gamma)

    @cached_property
    def _split(self) -> int:
        """Chordwise collocation rows of the body matrix given to the helper thread with the
        wake: the two shares about equal in segment evaluations (a body-matrix row costs
        ~1.5 times its N + 1 stations for the projection and fold; the wake 2 W per row)."""
        n, w = self.chordwise, self.wake_rows
        row = 1.5 * (n + 1)
        total = n * row + 2 * n * w
        return int(min(n, max(0, round((0.5 * total - 2 * n * w) / row))))

    @cached_property
    def _fold_matrix(self) -> Array:
        """(m, half): full-span strip j -> its half-span unknown."""
        out = np.zeros((self.spanwise, self.half))
        out[np.arange(self.spanwise), self.fold] = 1.0
        return out

    def _normal_influence(self, v: Array, normal: Array) -> Array:
        """(P, N, m, 3) ring velocities, (P, 3) normals -> (P, N * half) influence matrix."""
        vn = np.einsum("pkjd,pd->pkj", v, normal)
        return (vn @ self._fold_matrix).reshape(v.shape[0], -1)

    @cached_property
    def reference(self) -> BodyPoints:
        """The flat surface at rest."""
        n, dx = self.chordwise, self.dx
        st = np.stack([(np.arange(n + 1) + 0.25) * dx, np.zeros(n + 1)], axis=1)
        co = np.stack([(np.arange(n) + 0.75) * dx, np.zeros(n)], axis=1)
        nrm = np.tile([0.0, 1.0], (n, 1))
        zero = np.zeros((n, 2))
        return BodyPoints(st, co, nrm, nrm, zero, zero)

    def _flat_wake(self, te_station: Array) -> Array:
        xz = te_station[None, :] + np.outer(np.arange(self.wake_rows), [self.row, 0.0])
        return self._corners(xz)

    @cached_property
    def _planar_operators(self) -> tuple:
        """Constant influence operators of the planar lattice (LU, wake matrix, wake-at-vortex)."""
        ref = self.reference
        pts = self._points(ref.colloc)
        ez = np.tile([0.0, 0.0, 1.0], (pts.shape[0], 1))
        body = self._normal_influence(ring_velocities(pts, self._corners(ref.stations)), ez)
        wake = ring_velocities(pts, self._flat_wake(ref.stations[-1]), semi_infinite=True,
                               core=self.wake.core)  # (P, W, m, 3)
        k = self.rows_per_step
        if k > 1:  # the implicit part of the rows shed in the step
            rows = np.einsum("pjs,j->ps", wake[:, : k - 1, :, 2], self._shed_weights)
            body[:, (self.chordwise - 1) * self.half:] += rows @ self._fold_matrix
        return sla.lu_factor(body), wake

    @cached_property
    def _shed_weights(self) -> Array:
        """c_j = (k - 1 - j) / k of the rows j = 0..k-2 shed in a step: the weight of the
        trailing-edge ring's new strength in theirs (module docstring)."""
        k = self.rows_per_step
        return (k - 1 - np.arange(k - 1)) / k

    # -- time stepping ----------------------------------------------------------------------
    def start(self, body: BodyPoints) -> RingState:
        """At rest: no circulation; the wake's W stations laid along +x behind station N."""
        n, m = self.chordwise, self.spanwise
        st = self.reference.stations if self.planar else np.asarray(body.stations, float)
        if st.shape != (n + 1, 2):
            raise InputError(f"stations: must have shape ({n + 1}, 2) (got {st.shape})")
        return RingState(np.zeros((n, m)), np.zeros((self.wake_rows, m)),
                         self._flat_wake(st[-1]), self._corners(st), self._rest_interface(body))

    def _rest_interface(self, body: BodyPoints) -> tuple:
        """The loads' surface terms of ``body`` in still air (no wake velocity yet)."""
        n, half = self.chordwise, self.half
        nv = np.asarray(body.normal_vortex, float)
        if self.planar:
            vt = np.full((n, half), self.speed)
        else:
            rel = np.array([self.speed, 0.0])[None, :] - np.asarray(body.velocity_vortex, float)
            vt = np.repeat((rel[:, 0] * nv[:, 1] - rel[:, 1] * nv[:, 0])[:, None], half, axis=1)
        return vt, np.zeros((n, half)), nv, np.asarray(body.normal_colloc, float)

    def _convect(self, state: RingState, te: Array) -> Array:
        """New wake corners: station i+1 <- old station i moved by dt V; station 0 <- te."""
        old = state.wake_corners
        new = np.empty_like(old)
        k = self.rows_per_step
        if k > 1:  # prescribed: old rows k dx downstream, the new ones between te and old[0]
            new[k:] = old[:-k]
            new[k:, :, 0] += k * self.row
            frac = (np.arange(k) / k)[:, None, None]
            new[:k] = te[None] + frac * (old[0][None] - te[None])
            new[:k, :, 0] += self.row * np.arange(k)[:, None]
            return new
        new[0] = te
        move = old[:-1]
        if self.wake.free:
            pts = move.reshape(-1, 3)
            vel = np.einsum("pkjd,kj->pd", ring_velocities(pts, state.body_corners),
                            state.gamma)
            vel += np.einsum("pkjd,kj->pd", ring_velocities(pts, old, semi_infinite=True,
                                                            core=self.wake.core),
                             state.wake_gamma)
            vel[:, 0] += self.speed
            new[1:] = move + self.dt * vel.reshape(move.shape)
        else:
            new[1:] = move
            new[1:, :, 0] += self.speed * self.dt
        return new

    def _shift_wake(self, state: RingState) -> Array:
        """Wake strengths after the step's k shifts (Eq. 3 as ring strengths), the rows shed
        in the step carrying (1 - c_j) G_{N-1}^t, their explicit part."""
        old, k = state.wake_gamma, self.rows_per_step
        w = old.shape[0]
        # k shifts at once: rows 0..k-1 the trailing-edge ring's, rows k..W-2 the old 0..W-2-k;
        # the last (semi-infinite) row relaxed k times towards the row before it, which at
        # shift s is the old row W-2-s (the same operations as k single shifts: bitwise)
        g = np.empty_like(old)
        g[:k] = state.gamma[-1]
        g[k:-1] = old[:w - 1 - k]
        last = old[-1]
        for s in range(k):
            before = old[w - 2 - s]
            last = before + self.relaxation * (last - before)
        g[-1] = last
        if self.rows_per_step > 1:
            g[: self.rows_per_step - 1] *= (1.0 - self._shed_weights)[:, None]
        return g

    def _geometry(self, state: RingState, body: BodyPoints) -> tuple:
        """The deformed lattice at t + dt: (stations, body corners, wake corners, collocation
        points, lattice normals (P, 3)) of the surface ``body`` and the wake convected."""
        n, half = self.chordwise, self.half
        nc = np.asarray(body.normal_colloc, float)
        stations = np.ascontiguousarray(body.stations, dtype=float)
        corners = self._corners(stations)
        wake_corners = self._convect(state, corners[-1])
        colloc = np.ascontiguousarray(body.colloc, dtype=float)
        n3 = np.zeros((n, half, 3))
        n3[:, :, 0], n3[:, :, 2] = nc[:, 0, None], nc[:, 1, None]
        return stations, corners, wake_corners, colloc, n3.reshape(-1, 3)

    def _influence(self, geometry: tuple, wake_gamma: Array,
                   shed: bool = True) -> tuple[Array, Array, Array]:
        """The deformed lattice's influence matrix (P, N half) and the explicit wake's
        velocities at the collocation points and the ring stations, (P, 3) each; ``shed``:
        with the implicit part of the rows shed in the step in the matrix."""
        n, half = self.chordwise, self.half
        stations, _, wake_corners, colloc, lattice_normal = geometry

        def aic_rows(rows: slice) -> Array:
            # the body's spanwise-uniform grid: each strip offset once (issue 14)
            return self._grid.normal_influence(
                stations, np.ascontiguousarray(colloc[rows]),
                np.ascontiguousarray(lattice_normal.reshape(n, half, 3)[rows].reshape(-1, 3)),
                self._fold64, half).reshape(-1, n * half)

        def wake_part(rows: slice) -> tuple[Array, Array, Array]:
            v_c, v_v = self._wake_velocity((colloc, stations[:-1]), wake_corners, wake_gamma)
            return v_c, v_v, aic_rows(rows)

        split = self._split
        (v_wake_c, v_wake_v, aic_head), aic_tail = _concurrently(
            wake_part, slice(0, split), aic_rows, slice(split, n), self.concurrent)
        aic = np.vstack([aic_head, aic_tail])
        k = self.rows_per_step
        if k > 1 and shed:  # the implicit part of the rows shed in the step (module docstring)
            rows = self._grid.normal_influence(np.ascontiguousarray(wake_corners[:k, 0, ::2]),
                                               colloc, lattice_normal, self._fold64,
                                               half)  # (P, k-1, half)
            aic[:, (n - 1) * half:] += np.einsum("pju,j->pu", rows, self._shed_weights)
        return aic, v_wake_c, v_wake_v

    def _shed_tables(self, geometry: tuple) -> tuple[Array, Array]:
        """Velocity at the collocation points and at the ring stations per unit half-span
        strength of the trailing-edge ring, through the implicit part of the rows shed in the
        step: (P, 3, half) each (k > 1)."""
        stations, _, wake_corners, colloc, _ = geometry
        shed = wake_corners[: self.rows_per_step, 0, ::2]
        out = []
        for pts in (colloc, stations[:-1]):
            v = ring_velocities_uniform(shed, self.y_edges, pts, self.half)  # (P, k-1, m, 3)
            out.append(weighted_fold(v, self._shed_weights, self._fold64, self.half))
        return out[0], out[1]

    def operators(self, state: RingState, body: BodyPoints) -> LatticeOperators:
        """The step's geometry-dependent operators at the surface ``body``, for
        :meth:`step` to reuse at nearby surfaces (the coupling's corrections; issue 14)."""
        if self.planar:
            raise InputError("operators: a planar lattice's operators are constant")
        geometry, wake_gamma = self._geometry(state, body), self._shift_wake(state)
        aic, v_c, v_v = self._influence(geometry, wake_gamma, shed=False)
        tables = None
        if self.rows_per_step > 1:  # the shed rows' implicit part: one table for both uses
            tables = self._shed_tables(geometry)
            aic[:, (self.chordwise - 1) * self.half:] += np.einsum(
                "pdu,pd->pu", tables[0], geometry[4])
        return LatticeOperators(sla.lu_factor(aic, check_finite=False), v_c, v_v, wake_gamma,
                                body, geometry, tables)

    def step(self, state: RingState, body: BodyPoints,
             operators: LatticeOperators | None = None) -> tuple[RingState, Loads3D]:
        """Advance to the surface ``body`` at t + dt; returns the new state and the loads.

        ``operators`` (from :meth:`operators`, at a surface near ``body``) replaces the
        deformed lattice's influence matrix and the wake's velocities at the body by those
        of that surface: an approximation, of the order of the two surfaces' distance over
        the element length (docs/large_amplitude_speed.md, lever 19). The body's and the
        wake's geometry, the boundary condition and the loads are those of ``body``.
        """
        n, half, rho = self.chordwise, self.half, self.density
        u_inf = np.array([self.speed, 0.0, 0.0])
        wake_gamma = (self._shift_wake(state) if operators is None or self.planar
                      else operators.wake_gamma)
        nc = np.asarray(body.normal_colloc, float)
        nv = np.asarray(body.normal_vortex, float)
        vsc = np.asarray(body.velocity_colloc, float)
        vsv = np.asarray(body.velocity_vortex, float)
        if self.planar:
            lu, wake_op = self._planar_operators
            corners = state.body_corners
            wake_corners = state.wake_corners
            v_wake_c = np.einsum("pkjd,kj->pd", wake_op, wake_gamma)  # (P, 3)
            lattice_normal = np.tile([0.0, 0.0, 1.0], (n * half, 1))
        else:
            geometry = (operators.geometry if operators is not None and operators.body is body
                        else self._geometry(state, body))
            stations, corners, wake_corners, colloc, lattice_normal = geometry
            if operators is None:
                aic, v_wake_c, v_wake_v = self._influence(geometry, wake_gamma)
                # the rows shed in the step, for their implicit velocities below
                shed = np.ascontiguousarray(wake_corners[: self.rows_per_step, 0, ::2])
            else:  # their velocities come from the operators' tables
                lu = operators.lu
                v_wake_c = operators.wake_velocity_colloc
                v_wake_v = operators.wake_velocity_vortex
        # exact relative normal velocity of the surface, at the half-span collocation points
        rel = np.repeat(u_inf[[0, 2]][None, :] - vsc, half, axis=0)  # (P, 2) in (x, z)
        nce = np.repeat(nc, half, axis=0)
        rhs = -(np.einsum("pd,pd->p", v_wake_c, lattice_normal)
                + np.einsum("pd,pd->p", rel, nce))
        g_half = (sla.lu_solve(lu, rhs, check_finite=False) if self.planar or operators is not None
                  else np.linalg.solve(aic, rhs)).reshape(n, half)
        gamma = g_half[:, self.fold]  # (N, m)
        k = self.rows_per_step
        if k > 1:  # the rows shed in the step get their implicit part
            implicit = np.outer(self._shed_weights, gamma[-1])  # (k-1, m)
            wake_gamma = wake_gamma.copy()
            wake_gamma[: k - 1] += implicit
            if operators is not None:  # through the tables of the operators' surface
                v_wake_c = v_wake_c + operators.shed_tables[0] @ g_half[-1]
                v_wake_v = v_wake_v + operators.shed_tables[1] @ g_half[-1]
            elif not self.planar:  # and it induces velocities at the load points
                v_wake_c = v_wake_c + self._grid.induced(shed, colloc, implicit)
                v_wake_v = v_wake_v + self._grid.induced(
                    shed, np.ascontiguousarray(stations[:-1]), implicit)
        # loads at t + 1/2
        strip = self.span / self.spanwise
        if self.planar:
            vt = np.full((n, half), self.speed)
            vy = np.zeros((n, half))
            new_state = RingState(gamma, wake_gamma, wake_corners, corners, (vt, vy, nv, nc))
            if self.centred and state.interface is not None:  # the terms at t + 1/2
                # the mean of the normals (not renormalised: shorter by cos(d theta / 2),
                # second order in dt; and the paper's unnormalised (-dw/ds, 1) stays linear)
                nv, nc = 0.5 * (nv + state.interface[2]), 0.5 * (nc + state.interface[3])
            g_avg = 0.5 * (gamma + state.gamma)[:, :half]
            h_avg = np.diff(np.vstack([np.zeros((1, half)), g_avg]), axis=0)
            steady = rho * vt * h_avg * strip  # (N, half), N
            unsteady = rho * (gamma - state.gamma)[:, :half] / self.dt * self.dx * strip
            f_v = (steady @ self.multiplicity)[:, None] * nv
            f_c = (unsteady @ self.multiplicity)[:, None] * nc
        else:  # compiled (ring_loads; the same formulas with the wake's velocities)
            previous = state.interface if self.centred else None
            vt, vy, f_v, f_c = surface_loads(
                gamma, state.gamma, v_wake_v, v_wake_c, vsv, nv, nc, previous,
                speed=self.speed, density=rho, strip=strip, dx=self.dx, dt=self.dt,
                multiplicity=self.multiplicity)
            new_state = RingState(gamma, wake_gamma, wake_corners, corners, (vt, vy, nv, nc))
        total = f_v.sum(axis=0) + f_c.sum(axis=0)
        loads = Loads3D(force_vortex=f_v, force_colloc=f_c, lift=float(total[1]),
                        drag=float(total[0]))
        return new_state, loads


_HELPER: dict[int, ThreadPoolExecutor] = {}  # one idle thread per process, made on first use


def _concurrently(first, first_arg, second, second_arg, concurrent: bool):
    """(first(first_arg), second(second_arg)): ``first`` on the helper thread, ``second`` here;
    ``first`` here too if the helper has not started it when ``second`` is done."""
    if not concurrent or (os.cpu_count() or 1) < 2:
        return first(first_arg), second(second_arg)
    pid = os.getpid()  # a forked child has the parent's executor but not its thread
    if pid not in _HELPER:
        _HELPER.clear()
        _HELPER[pid] = ThreadPoolExecutor(max_workers=1, thread_name_prefix="flagflutter")
    future = _HELPER[pid].submit(first, first_arg)
    here = second(second_arg)
    if future.cancel():  # not started: the helper's core is busy
        return first(first_arg), here
    return future.result(), here
