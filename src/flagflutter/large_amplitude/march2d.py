"""Large-amplitude aeroelastic time march in 2D: exact plate + nonlinear vortex lattice (issue 8).

A first coupled model beyond the cubic expansion, infinite span: the geometrically exact
inextensible plate (:mod:`flagflutter.structure.elastica.plate`, rotation-angle Ritz model)
behind the rigid support, in the 2D nonlinear vortex lattice that follows the deformed plate and
sheds its wake from the actual trailing edge (:mod:`flagflutter.aero.nonlinear.sheet2d`).

Step t -> t + dt (dt = dx / U, the lattice's step; h = dt / tau):

* structure, one step of :func:`~flagflutter.structure.elastica.march.march_elastica`
  (implicit midpoint in canonical form) with the generalised force held: with p = M(a) adot,
  2 M(a_m) v_m - 2 p + h [K a_m - dT/da(a_m, v_m) + C v_m - Q] = 0, a' = a + h v_m,
  p' = 2 M(a_m) v_m - p, C = diag(2 zeta lambda_i^2) (the package's modal damping);
* aerodynamics: one lattice step to the plate's new nodes and nodal velocities; its panel
  forces (at t + 1/2, Eq. 4 form) give the generalised forces as the virtual work of point
  forces at the panels' quarter points, Q_i = sum_k F_k . dr(s_k)/da_i at a_m;
* strong coupling: the two are iterated to a fixed point of (a', v') within the step, with
  Aitken's dynamic relaxation (Kuettler & Wall 2008), so that light plates (added mass) do not
  go unstable the way a staggered scheme does.

Units: SI in and out; the structure works in the package's nondimensional form (positions in
L, time in tau, forces per unit width in D / L^2).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.nonlinear.sheet2d import PanelPoints, VortexSheet2D, WakeOptions
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import (
    LargeAmplitudeResult,
    LinearStations,
    Stations,
    check_run,
    initial_state,
    one_blas_thread,
)
from flagflutter.structure.elastica.march import march_elastica
from flagflutter.structure.elastica.plate import Elastica, elastica

__all__ = ["march_large_amplitude_2d"]

Array = NDArray[np.float64]


class _Plate:
    """The plate's nodes on the lattice and the maps between structure and aerodynamics."""

    def __init__(self, case: Case, model: Elastica, linear: bool = False) -> None:
        station_type = LinearStations if linear else Stations
        self.model = model
        self.length = case.plate.length
        self.l0 = case.support.length
        n = case.lattice.chordwise
        self.dx = case.chord / n
        x = np.arange(n + 1) * self.dx
        self.on_plate = x > self.l0 + 1e-12 * self.dx
        self.x = x
        self.node_stations = station_type(model, (x[self.on_plate] - self.l0) / self.length)
        # lumped vortices (1/4, where the panel forces act) and collocation points (3/4)
        xq, xc = x[:-1] + 0.25 * self.dx, x[:-1] + 0.75 * self.dx
        self.force_panels = np.nonzero(xq > self.l0)[0]
        self.force_stations = station_type(model, (xq[self.force_panels] - self.l0) / self.length)
        self.coll_panels = np.nonzero(xc > self.l0)[0]
        self.coll_stations = station_type(model, (xc[self.coll_panels] - self.l0) / self.length)
        self.xq, self.xc = xq, xc

    def nodes(self, a: Array) -> Array:
        """Lattice nodes (N+1, 2), m: the support flat, the plate where it is."""
        out = np.zeros((self.x.size, 2))
        out[:, 0] = self.x
        r = self.node_stations.positions(a)
        out[self.on_plate, 0] = self.l0 + self.length * r[0]
        out[self.on_plate, 1] = self.length * r[1]
        return out

    def node_velocity(self, a: Array, v: Array, tau: float) -> Array:
        """Nodal velocities (N+1, 2), m/s, for d a / d(t/tau) = v."""
        out = np.zeros((self.x.size, 2))
        jac = self.node_stations.jacobian(a)
        out[self.on_plate] = (self.length / tau) * np.einsum("idm,i->md", jac, v)
        return out

    def points(self, a: Array, v: Array, tau: float) -> PanelPoints:
        """Vortices and collocation points on the exact surface, with normals and velocities."""
        def place(x_flat, panels, st):
            pos = np.stack([x_flat, np.zeros_like(x_flat)], axis=1)
            nrm = np.tile([0.0, 1.0], (x_flat.size, 1))
            vel = np.zeros_like(pos)
            r = st.positions(a)
            pos[panels, 0] = self.l0 + self.length * r[0]
            pos[panels, 1] = self.length * r[1]
            th = st.angle(a)
            nrm[panels] = np.stack([-np.sin(th), np.cos(th)], axis=1)
            vel[panels] = (self.length / tau) * np.einsum("idm,i->md", st.jacobian(a), v)
            return pos, nrm, vel

        pv, nv, vv = place(self.xq, self.force_panels, self.force_stations)
        pc, nc, vc = place(self.xc, self.coll_panels, self.coll_stations)
        return PanelPoints(vortex=pv, colloc=pc, normal_vortex=nv, normal_colloc=nc,
                           velocity_vortex=vv, velocity_colloc=vc)

    def generalised_force(self, a: Array, forces: Array, stiffness: float) -> Array:
        """Q_i = sum_k F_k . dr(s_k)/da_i, nondimensional (F per unit span in D / L^2)."""
        jac = self.force_stations.jacobian(a)  # (n, 2, k), units of L
        f = forces[self.force_panels] * self.length**2 / stiffness  # (k, 2)
        return np.einsum("idk,kd->i", jac, f)


def _structural_step(model: Elastica, a: Array, v: Array, h: float, cmat: Array, q: Array
                     ) -> tuple[Array, Array]:
    """One canonical implicit-midpoint step with a frozen generalised force: (a', v')."""
    try:
        step = march_elastica(model, a, v, h, 1, damping=cmat, force=lambda *_: q)
    except RuntimeError as exc:  # Newton refused the step
        raise FloatingPointError(str(exc)) from None
    return step.a[1], step.adot[1]


def _linear_step(model: Elastica, a: Array, v: Array, h: float, cmat: Array, q: Array
                 ) -> tuple[Array, Array]:
    """The same midpoint step for the linear plate (M = I, no velocity-quadratic terms)."""
    k = model.stiffness
    lhs = 2.0 * np.eye(a.size) + 0.5 * h * h * k + h * cmat
    vm = np.linalg.solve(lhs, 2.0 * v - h * (k @ a) + h * q)
    return a + h * vm, 2.0 * vm - v


@one_blas_thread
def march_large_amplitude_2d(
    case: Case,
    speed: float,
    duration: float,
    *,
    a0: Array | None = None,
    adot0: Array | None = None,
    initial_amplitude: float = 0.01,
    wake: WakeOptions | None = None,
    structure: str = "exact",
    tol: float = 1e-10,
    max_coupling: int = 50,
    max_tip: float = 1.5,
    record_every: int = 1,
    progress: Callable[[float], None] | None = None,
) -> LargeAmplitudeResult:
    """March the 2D large-amplitude model from rest in a deflected shape.

    Parameters
    ----------
    case : Case
        Plate, support, flow and lattice (``lattice.chordwise`` panels over L0 + L; the span
        is infinite whatever ``plate.width``); ``model.modes`` Ritz functions.
    speed : float
        U, m/s.
    duration : float
        s.
    a0 : ndarray, shape (n,), optional
        Initial Ritz coordinates (default: ``initial_amplitude`` trailing-edge w/L in the
        first mode).
    adot0 : ndarray, shape (n,), optional
        Initial d a / d(t / tau) (default: at rest).
    wake : WakeOptions, optional
        Default: prescribed wake, far wake merged beyond 10 chords.
    structure : {"exact", "linear"}
        The geometrically exact plate, or the linear modal plate (small-slope kinematics,
        M = I): the structural nonlinearity switched off, the lattice still nonlinear.
    tol : float
        Fixed-point tolerance of the coupling (max-norm of the change of a and adot).
    max_coupling : int
        Coupling iterations per step before the march stops.
    max_tip : float
        Stop when |w_tip / L| exceeds this.
    record_every : int
    progress : callable, optional
        Fraction done, 0..1.

    Returns
    -------
    LargeAmplitudeResult
    """
    check_run(speed, duration)
    if structure not in ("exact", "linear"):
        raise InputError(f"structure: must be one of 'exact', 'linear' (got {structure!r})")
    model = elastica(case.model.modes)
    plate = _Plate(case, model, linear=structure == "linear")
    solve = _structural_step if structure == "exact" else _linear_step
    tau = case.plate.time_scale
    dt = plate.dx / speed
    h = dt / tau
    wake = wake if wake is not None else WakeOptions(wake_length=10.0 * case.chord)
    sheet = VortexSheet2D(case.lattice.chordwise, speed, case.flow.density, dt, wake)
    n = model.n_modes
    lam2 = model.linear_frequencies()
    cmat = np.diag(2.0 * case.plate.damping_ratio * lam2)
    d = case.plate.bending_stiffness
    a, v = initial_state(n, lambda x: float(model.tip(x)[1]), a0, adot0, initial_amplitude)
    state = sheet.start(plate.nodes(a))
    steps = int(round(duration / dt))
    rec = [(0.0, a.copy(), v.copy())]
    worst = 0
    stopped = None
    tick = max(1, steps // 100)
    for k in range(1, steps + 1):
        x = np.concatenate([a + h * v, v])  # predictor
        omega, r_prev = 1.0, None
        for it in range(1, max_coupling + 1):
            a_new, v_new = x[:n], x[n:]
            new_state, loads = sheet.step(state, plate.nodes(a_new),
                                          plate.node_velocity(a_new, v_new, tau),
                                          plate.points(a_new, v_new, tau))
            am = 0.5 * (a + a_new)
            q = plate.generalised_force(am, loads.forces, d)
            try:
                a_s, v_s = solve(model, a, v, h, cmat, q)
            except FloatingPointError as exc:
                stopped = f"{exc} at t = {k * dt:.6g} s"
                break
            r = np.concatenate([a_s, v_s]) - x
            if np.max(np.abs(r)) <= tol * max(1.0, np.max(np.abs(x))):
                a, v, state = a_s, v_s, new_state
                worst = max(worst, it)
                break
            if r_prev is not None:  # Aitken's dynamic relaxation
                dr = r - r_prev
                omega = -omega * float(r_prev @ dr) / float(dr @ dr)
            x = x + omega * r
            r_prev = r
        else:
            stopped = (f"coupling did not converge in {max_coupling} iterations at "
                       f"t = {k * dt:.6g} s")
        if stopped:
            break
        tip_w = float(plate.node_stations.positions(a)[1, -1])
        if not abs(tip_w) <= max_tip:
            stopped = f"trailing-edge |w/L| exceeded {max_tip:g} at t = {k * dt:.6g} s"
            break
        if k % record_every == 0:
            rec.append((k * dt, a.copy(), v.copy()))
        if progress is not None and k % tick == 0:
            progress(k / steps)
    t = np.array([r[0] for r in rec])
    aa = np.array([r[1] for r in rec])
    vv = np.array([r[2] for r in rec])
    tips = np.array([plate.node_stations.positions(x)[:, -1] for x in aa])
    return LargeAmplitudeResult(t=t, a=aa, adot=vv, tip_w_over_l=tips[:, 1],
                                tip_x_over_l=tips[:, 0], speed_m_s=float(speed), dt_s=dt,
                                coupling_iterations=worst, stopped=stopped)
