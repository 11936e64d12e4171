"""Periodic orbits (limit cycles) of the 3D large-amplitude model by shooting (issue 15).

The 3D march (:class:`~flagflutter.large_amplitude.stepper3d.Stepper3D`: the exact plate in
the vortex-ring lattice that follows it) has a state of fixed size (:meth:`Stepper3D.pack`):
the Ritz coordinates and momenta, the bound ring circulations, the wake's W rows (strengths
and stations), the body's stations and the interface terms of the time-centred loads.
:func:`flow_map_3d` is its flow map ``flow(x, T, N)`` for the generic shooting of
:mod:`flagflutter.large_amplitude.shooting`; :func:`periodic_orbit_3d` finds the cycle at one
speed from a state near it, with its Floquet multipliers.

**What a period remembers.** With the prescribed wake a step overwrites the wake's stations
(station 0 follows the trailing edge, the others move down by k rows) and never reads the
body's stations (it takes them from the plate). So the period map does not depend on the body's
stations at all (zero Jacobian columns), and on the wake's initial stations only through the
velocities they induce during the first W / k steps, before they are shed off the end: a small
dependence (measured at the 20 x 3 lattice's 30 m/s orbit, a random perturbation of 1e-3 of
their scale: the end state changed by 1.0e-5 against 0.13 for the same perturbation of the
other components, and by 0 exactly for the body's stations; :func:`wake_independence`).
The wake's strengths are remembered: each row, on reaching the last, semi-infinite one, is
folded into it by the relaxation G <- G_prev + alpha (G - G_prev), whose memory is
alpha^(N k) (0.53 a period there; holding the other rows fixed stalled a reduced Newton at a
residual of 5.7e-5).

**Newton with a dense Jacobian.** The monodromy matrix is of low rank and far from normal
(measured, 20 x 3 lattice at 30 m/s: 8 singular values above 1e-5, the largest 533, the next
4e-6; eigenvalues 1.0001, 0.743, -0.539 +- 0.088i, 0.531, 0.530, -0.085 +- 0.178i, the rest
below 1e-5), and Newton-Krylov (GMRES on difference products) did not converge on it: it
stalled at 9e-5 (60 products a Newton step) from a settled start, and at 2e-2 on a less
settled one (the lead engineer's prototype). The Jacobian is instead built column by column
(:func:`~flagflutter.large_amplitude.shooting.shoot_dense`, one march over a period per
column, the body's stations' zero columns skipped) and reused while Newton contracts. The
Floquet multipliers are the eigenvalues of the monodromy matrix rebuilt at the orbit, the whole
spectrum; the multiplier nearest 1 (the flow direction) is the check.

**Determinism.** The coupling's memory (:class:`~flagflutter.large_amplitude.stepper3d.Coupling`:
predictor history, carried Jacobian) changes only how fast a step converges to ``tol``; the
flow map starts a fresh one from the state at every call, so the map is a function of x, and
the coupling runs at a tight ``coupling_tol`` (1e-11 relative) so that the difference columns
(step 1e-6 in the scaled norm) carry only ~1e-5 of noise.

Phase condition: the first Ritz momentum p_1 at t = 0 held at its value at the march's step
nearest to p_1 = 0 (upward crossing), as the 2D model holds adot_1.

Units: SI (speed m/s, period s); the plate's coordinates as in the march.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import one_blas_thread
from flagflutter.large_amplitude.newton_picard import newton_picard, projected_multipliers
from flagflutter.large_amplitude.shooting import (
    FlowMap,
    PeriodicOrbit,
    dense_monodromy,
    multipliers_of,
    shoot_dense,
)
from flagflutter.large_amplitude.stepper3d import State3D, Stepper3D

__all__ = ["Orbit3D", "flow_map_3d", "march_tip_history", "periodic_orbit_3d",
           "phase_state_3d", "station_indices", "wake_independence"]

Array = NDArray[np.float64]


def flow_map_3d(stepper: Stepper3D, counter: dict | None = None) -> FlowMap:
    """``flow(x, T, N)``: N steps of dt = T / N of ``stepper``'s model from the packed x, with a
    fresh coupling memory (the map is a function of x alone). ``counter`` (optional) gets
    ``marches``, ``steps`` and ``coupling_iterations`` added up."""
    cache: dict[float, Stepper3D] = {}

    def flow(x: Array, period: float, steps: int) -> Array:
        dt = period / steps
        st = cache.get(dt)
        if st is None:
            if len(cache) > 8:
                cache.clear()
            st = cache[dt] = stepper.with_dt(dt)
        state = st.unpack(x)
        cpl = st.coupling(state)
        for _ in range(steps):
            state = st.step(state, cpl)
        if counter is not None:
            counter["marches"] = counter.get("marches", 0) + 1
            counter["steps"] = counter.get("steps", 0) + steps
            counter["coupling_iterations"] = (counter.get("coupling_iterations", 0)
                                              + cpl.iterations)
        return st.pack(state)

    return flow


def _blocks(stepper: Stepper3D) -> dict[str, slice]:
    """The packed state's blocks (:meth:`Stepper3D.pack`'s order)."""
    n, nc, w, half = stepper.n, stepper.sheet.chordwise, stepper.sheet.wake_rows, stepper.sheet.half
    names = ["a", "p", "gamma", "wake_gamma", "wake_stations", "body_stations", "v_t", "v_y",
             "normal_vortex", "normal_colloc"]
    sizes = [n, n, nc * half, w * half, 2 * w, 2 * (nc + 1), nc * half, nc * half, 2 * nc,
             2 * nc]
    ends = np.cumsum(sizes)
    return {k: slice(int(e - s), int(e)) for k, s, e in zip(names, sizes, ends, strict=True)}


def station_indices(stepper: Stepper3D) -> tuple[Array, Array]:
    """Indices of the packed state's wake stations and body stations (never read by a step:
    the body's are the plate's; the wake's are overwritten within W / k steps)."""
    b = _blocks(stepper)
    return (np.arange(b["wake_stations"].start, b["wake_stations"].stop),
            np.arange(b["body_stations"].start, b["body_stations"].stop))


def _check_period(stepper: Stepper3D, steps: int) -> None:
    if stepper.sheet.wake.free:
        raise InputError("wake.free: the 3D orbits need the prescribed wake (got True)")
    k, w = stepper.sheet.rows_per_step, stepper.sheet.wake_rows
    if steps * k < w:
        raise InputError(f"steps: a period must shed the whole wake, steps * k >= {w} "
                         f"(got {steps} * {k})")


def wake_independence(stepper: Stepper3D, x: Array, period: float, steps: int, *,
                      size: float = 1e-3, seed: int = 0) -> dict:
    """How much the period map depends on the stations: the body's, the wake's and (for
    comparison) all other components perturbed at random by ``size`` times their scale, each
    group alone; the largest change of the end state (scaled max-norm) for each."""
    _check_period(stepper, steps)
    flow = flow_map_3d(stepper)
    s = stepper.scale()
    wake, body = station_indices(stepper)
    rest = np.setdiff1d(np.arange(x.size), np.concatenate([wake, body]))
    rng = np.random.default_rng(seed)
    base = flow(x, period, steps)
    out: dict = {"perturbation": size}
    for name, idx in (("body_stations", body), ("wake_stations", wake), ("others", rest)):
        xp = np.array(x, dtype=float)
        xp[idx] += size * s[idx] * rng.standard_normal(idx.size)
        out[name] = float(np.max(np.abs(flow(xp, period, steps) - base) / s))
    return out


def phase_state_3d(stepper: Stepper3D, state: State3D, max_steps: int = 2000
                   ) -> tuple[State3D, int]:
    """March ``state`` on until p_1 crosses zero upwards; return the level of the two nearer
    to p_1 = 0 (the section) and the steps marched."""
    cpl = stepper.coupling(state)
    prev = state
    for k in range(1, max_steps + 1):
        nxt = stepper.step(prev, cpl)
        if prev.p[0] < 0.0 <= nxt.p[0]:
            return (nxt, k) if abs(nxt.p[0]) < abs(prev.p[0]) else (prev, k - 1)
        prev = nxt
    raise InputError(f"state: p_1 did not cross zero upwards in {max_steps} steps")


def march_tip_history(stepper: Stepper3D, state: State3D, steps: int
                      ) -> tuple[Array, State3D]:
    """Trailing-edge w / L at the ``steps`` + 1 levels of a march from ``state`` (one coupling
    memory throughout, as the march), and the end state."""
    cpl = stepper.coupling(state)
    out = [float(stepper.tip(state.a)[1])]
    for _ in range(steps):
        state = stepper.step(state, cpl)
        out.append(float(stepper.tip(state.a)[1]))
    return np.array(out), state


@dataclass
class Orbit3D:
    """A limit cycle of the 3D large-amplitude model.

    Attributes
    ----------
    speed_m_s, period_s, frequency_hz : float
    steps : int
        Steps per period (dt = period / steps).
    rms_tip_w_over_l, peak_tip_w_over_l : float
        Trailing-edge w / L over the period (N uniform samples).
    residual : float
        Scaled max-norm of P_T(x) - x (the whole packed state).
    converged : bool
    multipliers : ndarray of complex or None
        The leading Floquet multipliers (largest modulus first).
    stable : bool or None
    x : ndarray
        The packed state at t = 0.
    orbit : PeriodicOrbit
    floquet : dict or None
        :func:`~flagflutter.large_amplitude.shooting.multipliers_of` of the monodromy matrix
        (and ``monodromy``, ``flow_evaluations``, ``wall_s``).
    info : dict
        Cost and the Newton history.
    """

    speed_m_s: float
    period_s: float
    frequency_hz: float
    steps: int
    rms_tip_w_over_l: float
    peak_tip_w_over_l: float
    residual: float
    converged: bool
    multipliers: Array | None
    stable: bool | None
    x: Array
    orbit: PeriodicOrbit
    floquet: dict | None = None
    info: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready summary (the cubic branches' keys where they apply)."""
        mult = None if self.multipliers is None else [
            [float(m.real), float(m.imag)] for m in self.multipliers]
        near = None if self.floquet is None else self.floquet["nearest_to_one"][1]
        at = None if self.floquet is None else self.floquet["at"]
        return {"speed_m_s": self.speed_m_s, "period_s": self.period_s,
                "frequency_hz": self.frequency_hz, "steps_per_period": self.steps,
                "dt_s": self.period_s / self.steps,
                "rms_tip_w_over_l": self.rms_tip_w_over_l,
                "peak_tip_w_over_l": self.peak_tip_w_over_l, "residual": self.residual,
                "converged": self.converged, "multipliers": mult, "stable": self.stable,
                "phase_multiplier_distance": near, "multipliers_at": at, **self.info}


def _shoot_picard(flow: FlowMap, x0: Array, period0: float, steps: int, *, scale: Array,
                  phase_index: int, tol: float, max_newton: int, fd_step: float, zero: Array,
                  subspace: int, multipliers: bool,
                  progress: Callable[[str], None] | None) -> PeriodicOrbit:
    """:func:`~flagflutter.large_amplitude.newton_picard.newton_picard` on (x / s, T / T0),
    as a :class:`PeriodicOrbit` (its basis and image in ``info``)."""
    s = np.asarray(scale, float)

    def scaled(z: Array, lam: Array) -> Array:
        return flow(z * s, float(lam[0]) * period0, steps) / s

    res = newton_picard(scaled, np.asarray(x0, float) / s, [1.0], held=[phase_index],
                        subspace=subspace, zero=zero, tol=tol, fd_step=fd_step,
                        max_newton=max_newton, multipliers=multipliers, progress=progress)
    n_mult = subspace if multipliers else 0
    return PeriodicOrbit(x=res.z * s, period=float(res.lam[0]) * period0, steps=steps,
                         residual=res.residual, converged=res.converged,
                         history=res.history, flow_evaluations=res.marches,
                         wall_s=res.wall_s,
                         info={"newton_steps": len(res.history) - 1, "jacobians": res.builds,
                               "basis": res.basis, "image": res.image, "tail": res.tail,
                               "multiplier_marches": n_mult})


@one_blas_thread
def periodic_orbit_3d(
    case: Case,
    speed: float,
    state: State3D,
    period: float,
    *,
    steps: int | None = None,
    time_step_ratio: int = 1,
    coupling_tol: float = 1e-11,
    tol: float = 1e-8,
    fd_step: float = 1e-6,
    max_newton: int = 8,
    multipliers: str = "orbit",
    method: str = "newton-picard",
    subspace: int = 20,
    progress: Callable[[str], None] | None = None,
    **stepper_options,
) -> Orbit3D:
    """The limit cycle of the 3D model at ``speed`` by shooting, from a state near it.

    Parameters
    ----------
    case : Case
    speed : float
        U, m/s.
    state : State3D
        A state near the cycle (the end of a march that has settled on it).
    period : float
        Initial guess of the period, s.
    steps : int, optional
        Steps per period (default round(period / (k dx / U)); dt = T / N).
    time_step_ratio : int
        k = U dt / dx of the lattice's step (k wake rows shed a step).
    coupling_tol : float
        The march's coupling tolerance (far below ``fd_step``: the difference columns' error
        is about coupling_tol / fd_step).
    tol : float
        On the scaled max-norm of P_T(x) - x.
    fd_step : float
        Difference step, scaled.
    max_newton : int
    multipliers : {"orbit", "newton", "none"}
        The Floquet multipliers from the monodromy map at the orbit (dense: one more march a
        column; Newton-Picard: the projected V^T M V with M V rebuilt there, ``subspace``
        marches), from the last Newton Jacobian's (at the iterate where it was built: no
        marches, an error of the order of that iterate's residual), or none.
    method : {"newton-picard", "dense"}
        Newton-Picard on the monodromy map's range (:mod:`~flagflutter.large_amplitude.
        newton_picard`: about 2 ``subspace`` + 4 a Newton step marches), or Newton with the
        dense difference Jacobian (one march a column: 286 on 20 x 3, 1086 on 60 x 5).
    subspace : int
        Newton-Picard's range finder size (the map's rank is about 8 on 20 x 3).
    progress : callable, optional
    **stepper_options
        Passed to :class:`Stepper3D` (``aerodynamics``, ``structure``, ``interface``, ...).

    Returns
    -------
    Orbit3D
    """
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    if not (np.isfinite(period) and period > 0):
        raise InputError(f"period: must be > 0 s (got {period!r})")
    if multipliers not in ("orbit", "newton", "none"):
        raise InputError("multipliers: must be one of 'orbit', 'newton', 'none' "
                         f"(got {multipliers!r})")
    if method not in ("newton-picard", "dense"):
        raise InputError(f"method: must be one of 'newton-picard', 'dense' (got {method!r})")
    stepper = Stepper3D(case, speed, time_step_ratio=time_step_ratio, tol=coupling_tol,
                        **stepper_options)
    n_steps = int(steps) if steps is not None else max(4, int(round(period / stepper.dt)))
    _check_period(stepper, n_steps)
    st = stepper.with_dt(period / n_steps)
    # two periods at dt = T / N (the wake re-spaced at the new dt), then to the section
    _, state = march_tip_history(st, state, 2 * n_steps)
    start, _ = phase_state_3d(st, state)
    counter: dict = {}
    flow = flow_map_3d(stepper, counter)
    scale = stepper.scale()
    _, body = station_indices(stepper)
    skip = np.zeros(stepper.size, dtype=bool)
    skip[body] = True  # never read: zero columns
    phase_index = stepper.n  # p_1
    if method == "dense":
        orbit = shoot_dense(flow, st.pack(start), period, n_steps, scale=scale,
                            phase_index=phase_index, tol=tol, max_newton=max_newton,
                            fd_step=fd_step, zero=skip, progress=progress)
    else:
        orbit = _shoot_picard(flow, st.pack(start), period, n_steps, scale=scale,
                              phase_index=phase_index, tol=tol, max_newton=max_newton,
                              fd_step=fd_step, zero=skip, subspace=subspace,
                              multipliers=multipliers != "none", progress=progress)
    shooting = dict(counter)
    w, _ = march_tip_history(stepper.with_dt(orbit.period / n_steps), st.unpack(orbit.x),
                             n_steps)
    w = w[:-1]
    flo = None
    if method == "newton-picard" and multipliers != "none":
        tangent = (flow(orbit.x, orbit.period / n_steps, 1) - orbit.x) / scale
        flo = projected_multipliers(orbit.info["basis"], orbit.info["image"], tangent)
        flo.update(flow_evaluations=orbit.info["multiplier_marches"], wall_s=0.0,
                   at=f"orbit (projected on the range, m = {subspace})")
    elif multipliers == "newton":
        flo = multipliers_of(orbit.info["monodromy"], k=8)
        flo.update(flow_evaluations=0, wall_s=0.0, monodromy=orbit.info["monodromy"],
                   at="last Newton Jacobian")
    elif multipliers == "orbit":
        t1 = time.perf_counter()
        before = counter.get("marches", 0)
        mono, _, _ = dense_monodromy(flow, orbit.x, orbit.period, n_steps, scale=scale,
                                     fd_step=fd_step, zero=skip)
        flo = multipliers_of(mono, k=8)
        flo["flow_evaluations"] = counter.get("marches", 0) - before
        flo["wall_s"] = time.perf_counter() - t1
        flo["monodromy"] = mono
        flo["at"] = "orbit"
    wall = time.perf_counter() - t0
    info = {"method": method, "newton_history": orbit.history,
            "newton_steps": orbit.info["newton_steps"], "jacobians": orbit.info["jacobians"],
            "shooting_marches": shooting.get("marches", 0)
            - orbit.info.get("multiplier_marches", 0),
            "floquet_marches": 0 if flo is None else flo["flow_evaluations"],
            "marches": counter.get("marches", 0), "steps_marched": counter.get("steps", 0),
            "coupling_iterations_per_step": counter.get("coupling_iterations", 0)
            / max(1, counter.get("steps", 0)),
            "shooting_wall_s": orbit.wall_s,
            "floquet_wall_s": None if flo is None else flo["wall_s"], "wall_s": wall,
            "state_size": stepper.size,
            "columns_marched": int(np.sum(~skip)) if method == "dense" else None,
            "subspace": subspace if method == "newton-picard" else None,
            "range_tail": orbit.info.get("tail"),
            "coupling_tol": coupling_tol, "time_step_ratio": time_step_ratio,
            "load_average": [load0, os.getloadavg()[0]]}
    return Orbit3D(
        speed_m_s=float(speed), period_s=orbit.period, frequency_hz=1.0 / orbit.period,
        steps=n_steps, rms_tip_w_over_l=float(np.sqrt(np.mean(w**2))),
        peak_tip_w_over_l=float(np.max(np.abs(w))), residual=orbit.residual,
        converged=orbit.converged, multipliers=None if flo is None else flo["multipliers"],
        stable=None if flo is None else flo["stable"], x=orbit.x, orbit=orbit, floquet=flo,
        info=info)
