"""Nonlinear time marching of the discrete-time aeroelastic system (paper Eqs. 22-25).

One loop serves the full model (Eq. 24), the reduced-order model (Eq. 25), the structure alone
(forced response) and every structural variant: the system supplies the linear blocks, a
:class:`~flagflutter.structure.cubic_terms.NonlinearTerms` object (or None) the nonlinear part,
and an optional ``forcing(t)`` the external generalised force.

Each step solves, for x' = (a', theta'),

    A2 a' + A1 a = E2 theta' + E1 theta                          (aerodynamics)
    C2 a' + C1 a + D2 theta' + D1 theta + [g(theta'); 0] = [h Q_ext^{t+1/2}; 0]   (structure)

with g the nonlinear velocity-row terms at t + 1/2 (model notes 2.7). The aerodynamic states
are eliminated with the constant factors T = A2^{-1} A1, G = A2^{-1} E2, H = A2^{-1} E1,
leaving a structural-size nonlinear system S theta' + [g; 0] = b, S = D2 + C2 G, solved by
Newton's method to ``tol`` (max-norm of the update, relative to the state) from the linear
predictor S^{-1} b. With the nonlinearity off the step is exactly the linear recursion
x' = -L2^{-1} L1 x of the flutter analysis.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.cubic import compiled
from flagflutter.cubic.split_step import split_step
from flagflutter.linear.system import DiscreteSystem
from flagflutter.structure.cubic_terms import NonlinearTerms

__all__ = ["MarchResult", "Divergence", "march", "Stepper"]

Forcing = Callable[[float], NDArray]


@dataclass(frozen=True)
class Divergence:
    """Why and when a march stopped early."""

    time_s: float
    tip_w_over_l: float
    cause: str

    def to_dict(self) -> dict:
        return {"time_s": self.time_s, "tip_w_over_l": self.tip_w_over_l, "cause": self.cause}


@dataclass(frozen=True)
class MarchResult:
    """A time history.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Time, s (recorded samples).
    q, qdot : ndarray, shape (k, n)
        Modal coordinates (units of L) and their derivatives with respect to t / tau.
    tip : ndarray, shape (k,)
        Trailing-edge deflection w(L)/L.
    aero_state : ndarray, shape (na,)
        Final aerodynamic state (to continue a sweep).
    theta : ndarray, shape (2n,)
        Final structural state (qdot, q).
    dt : float
        Time step, s.
    divergence : Divergence or None
    newton_iterations : int
        Largest number of Newton iterations taken in one step.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    tip: NDArray[np.float64]
    aero_state: NDArray[np.float64]
    theta: NDArray[np.float64]
    dt: float
    divergence: Divergence | None = None
    newton_iterations: int = 0
    notes: list[str] = field(default_factory=list)

    @property
    def diverged(self) -> bool:
        return self.divergence is not None


@dataclass
class Stepper:
    """Precomputed factors of one system for repeated steps (not shared between threads).

    Parameters
    ----------
    system : DiscreteSystem
    nonlinear : NonlinearTerms or None
    time_scale : float
        tau, s (to form h = dt / tau).
    """

    system: DiscreteSystem
    nonlinear: NonlinearTerms | None
    time_scale: float
    tol: float = 1e-11
    max_iter: int = 25

    def __post_init__(self) -> None:
        s = self.system
        self.n = s.n_struct // 2
        self.h = s.dt / self.time_scale
        if s.n_aero:
            lu = sla.lu_factor(s.a2)
            self.t_a = sla.lu_solve(lu, s.a1)
            self.g_a = sla.lu_solve(lu, s.e2)
            self.h_a = sla.lu_solve(lu, s.e1)
            smat = s.d2 + s.c2 @ self.g_a
            self.k_a = s.c2 @ self.t_a - s.c1
            self.k_t = -s.d1 - s.c2 @ self.h_a
        else:
            smat = s.d2
            self.k_t = -s.d1
        self.s_mat = smat
        self.s_inv = np.linalg.inv(smat)  # 2n x 2n: a product is cheaper than a solve here
        self.active = self.nonlinear is not None and self.nonlinear.active

    def step(
        self, a: NDArray, theta: NDArray, q_ext: NDArray | None = None
    ) -> tuple[NDArray, NDArray, int]:
        """Advance one step; returns (a', theta', Newton iterations).

        Raises
        ------
        FloatingPointError
            If Newton's method does not converge or the state is not finite.
        """
        n = self.n
        b = self.k_t @ theta
        if self.system.n_aero:
            b = b + self.k_a @ a
        if q_ext is not None:
            b[:n] += self.h * q_ext
        th = self.s_inv @ b
        it = 0
        if self.active:
            converged = False
            while it < self.max_iter:
                it += 1
                g, jac = self.nonlinear.step_residual(th, theta, self.h)
                r = self.s_mat @ th - b
                r[:n] += g
                j = self.s_mat.copy()
                j[:n] += jac
                d = np.linalg.solve(j, r)
                th = th - d
                if not np.all(np.isfinite(th)):
                    raise FloatingPointError("non-finite state in Newton's method")
                if np.max(np.abs(d)) <= self.tol * max(1.0, np.max(np.abs(th))):
                    converged = True
                    break
            if not converged:
                raise FloatingPointError(
                    f"Newton's method did not converge in {self.max_iter} iterations"
                )
        if self.system.n_aero:
            a = -self.t_a @ a + self.g_a @ th + self.h_a @ theta
        return a, th, it


def _records(theta: NDArray, steps: int, record_every: int) -> tuple[NDArray, NDArray]:
    """Record arrays (q, qdot) of the kept steps, the initial state in row 0."""
    n = theta.shape[0] // 2
    k_rec = steps // record_every + 1
    out_q, out_v = np.empty((k_rec, n)), np.empty((k_rec, n))
    out_q[0], out_v[0] = theta[n:], theta[:n]
    return out_q, out_v


def _nonlinear_arrays(nonlinear: NonlinearTerms | None, n: int) -> tuple:
    """(k2, ma, mb, mt, stiffness on, inertia on) for the kernels (zeros when linear)."""
    if nonlinear is not None:
        return nonlinear.flat()
    zero = np.zeros((n * n, n * n))
    return zero, zero, zero, zero, False, False


def _harmonic_arrays(harmonic: tuple | None, n: int) -> tuple[NDArray, float, float]:
    """(vector, omega, phase) of harmonic forcing for the kernels (zero vector if none)."""
    if harmonic is None:
        return np.zeros(n), 0.0, 0.0
    phase = float(harmonic[2]) if len(harmonic) > 2 else 0.0
    return np.asarray(harmonic[0], dtype=float), float(harmonic[1]), phase


def _chunk(steps: int, record_every: int) -> int:
    """Steps per kernel call: about a hundredth of the march, a multiple of ``record_every``."""
    return max(record_every, (steps // 100) // record_every * record_every or record_every)


def _kernel_cause(status: int, max_iter: int, max_tip: float) -> str:
    """Why a compiled kernel stopped (``status`` not ``compiled.OK``)."""
    return {
        compiled.NEWTON_FAILED: f"Newton's method did not converge in {max_iter} "
        "iterations",
        compiled.NON_FINITE: "non-finite state in Newton's method",
        compiled.TOO_LARGE: f"trailing-edge |w/L| exceeded {max_tip:g}",
    }[status]


def _result(out_q: NDArray, out_v: NDArray, rec: int, t0: float, dt: float, record_every: int,
            tip_values: NDArray, aero_state: NDArray, theta: NDArray,
            divergence: Divergence | None, newton_iterations: int) -> MarchResult:
    """The :class:`MarchResult` of the first ``rec`` records."""
    tq, tv = out_q[:rec], out_v[:rec]
    return MarchResult(
        t=t0 + np.arange(rec) * dt * record_every,
        q=tq,
        qdot=tv,
        tip=tq @ tip_values,
        aero_state=aero_state,
        theta=theta,
        dt=dt,
        divergence=divergence,
        newton_iterations=newton_iterations,
    )


def _march_compiled(
    stepper: Stepper,
    theta0: NDArray,
    duration: float,
    tip_values: NDArray,
    aero0: NDArray | None,
    harmonic: tuple | None,
    record_every: int,
    max_tip: float,
    t0: float,
    progress: Callable[[float], None] | None,
    kernel: Callable | None = None,
) -> MarchResult:
    """The march through the compiled kernel, in chunks (progress, interruptibility)."""
    system = stepper.system
    loop = compiled.march_loop if kernel is None else kernel
    dt = system.dt
    steps = int(round(duration / dt))
    n = stepper.n
    na = system.n_aero
    a = np.zeros(na) if aero0 is None else np.array(aero0, dtype=float)
    theta = np.array(theta0, dtype=float)
    out_q, out_v = _records(theta, steps, record_every)
    k2, ma, mb, mt, use_k, use_m = _nonlinear_arrays(stepper.nonlinear, n)
    f_vec, f_omega, f_phase = _harmonic_arrays(harmonic, n)
    if na:
        t_a, g_a, h_a, k_a = stepper.t_a, stepper.g_a, stepper.h_a, stepper.k_a
    else:
        t_a, g_a, h_a = np.zeros((0, 0)), np.zeros((0, 2 * n)), np.zeros((0, 2 * n))
        k_a = np.zeros((2 * n, 0))
    chunk = _chunk(steps, record_every)
    done, rec, max_it, status = 0, 1, 0, compiled.OK
    while done < steps:
        todo = min(chunk, steps - done)
        a, theta, rec, status, k, it = loop(
            a, theta, todo, record_every, rec, out_q, out_v,
            t_a, g_a, h_a, k_a, stepper.k_t, stepper.s_mat, stepper.s_inv, stepper.h,
            k2, ma, mb, mt, use_k, use_m, stepper.tol, stepper.max_iter,
            np.asarray(tip_values, dtype=float), max_tip, f_vec, f_omega, f_phase, t0 + done * dt,
            dt,
        )
        max_it = max(max_it, it)
        if status != compiled.OK:
            done += k
            break
        done += todo
        if progress is not None:
            progress(done / steps)
    divergence = None
    if status != compiled.OK:
        tip = float(np.asarray(tip_values) @ theta[n:])
        divergence = Divergence(t0 + done * dt, tip,
                                _kernel_cause(status, stepper.max_iter, max_tip))
    return _result(out_q, out_v, rec, t0, dt, record_every, np.asarray(tip_values, dtype=float),
                   a, theta, divergence, max_it)


def _reduced_newton(s_mat: NDArray, n: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """(P, Q_i, S_red, S_vq Q_i) of Newton on the velocity unknowns (see :mod:`.compiled`)."""
    svv, svq = s_mat[:n, :n], s_mat[:n, n:]
    sqv, sqq = s_mat[n:, :n], s_mat[n:, n:]
    q_inv = np.linalg.inv(sqq)
    p_mat = q_inv @ sqv
    return p_mat, q_inv, svv - svq @ p_mat, svq @ q_inv


def _march_split(
    system: DiscreteSystem,
    nonlinear: NonlinearTerms | None,
    theta0: NDArray,
    duration: float,
    time_scale: float,
    tip_values: NDArray,
    aero0: NDArray | None,
    harmonic: tuple | None,
    record_every: int,
    max_tip: float,
    t0: float,
    progress: Callable[[float], None] | None,
    tol: float = 1e-11,
    max_iter: int = 25,
    kernel: Callable | None = None,
) -> MarchResult:
    """The march through the split kernel (:mod:`.split`), in chunks."""
    sp = split_step(system)
    dt = system.dt
    h = dt / time_scale
    steps = int(round(duration / dt))
    n = system.n_struct // 2
    loop = compiled.split_loop_for(n) if kernel is None else kernel
    na = system.n_aero
    a_start = np.zeros(na) if aero0 is None else np.array(aero0, dtype=float)
    y, ad = sp.reduce(a_start)
    theta = np.array(theta0, dtype=float)
    y_prev, ad_prev, theta_prev = y.copy(), ad.copy(), theta.copy()
    g_last = np.zeros(n)
    out_q, out_v = _records(theta, steps, record_every)
    k2, ma, mb, mt, use_k, use_m = _nonlinear_arrays(nonlinear, n)
    f_vec, f_omega, f_phase = _harmonic_arrays(harmonic, n)
    p_mat, q_inv, s_red, svq_qi = _reduced_newton(sp.s_mat, n)
    tip = np.asarray(tip_values, dtype=float)
    # chunks only to report progress: each kernel call costs ~10 us of argument dispatch
    chunk = _chunk(steps, record_every)
    if progress is None:
        chunk = max(steps, 1)
    done, rec, max_it, status = 0, 1, 0, compiled.OK
    while done < steps:
        todo = min(chunk, steps - done)
        rec, status, k, it = loop(
            y, ad, theta, y_prev, ad_prev, theta_prev, g_last,
            todo, record_every, rec, out_q, out_v,
            sp.d_indptr, sp.d_indices, sp.d_data, sp.z_mat, sp.z_active, sp.w_mat,
            sp.wy_indptr, sp.wy_indices, sp.wy_data, sp.y_g, sp.y_h,
            sp.uses_old_delay, sp.k_t, sp.s_inv, p_mat, q_inv, s_red, svq_qi,
            h, k2, ma, mb, mt, use_k, use_m, tol, max_iter,
            tip, max_tip, f_vec, f_omega, f_phase, t0 + done * dt, dt, n,
        )
        max_it = max(max_it, it)
        if status != compiled.OK:
            done += k if status == compiled.TOO_LARGE else k - 1
            break
        done += todo
        if progress is not None:
            progress(done / steps)
    divergence = None
    if status != compiled.OK:
        t_stop = done if status == compiled.TOO_LARGE else done + 1
        divergence = Divergence(t0 + t_stop * dt, float(tip @ theta[n:]),
                                _kernel_cause(status, max_iter, max_tip))
    a = a_start if done == 0 else sp.expand(y_prev, ad_prev, theta_prev, ad, theta)
    return _result(out_q, out_v, rec, t0, dt, record_every, tip, a, theta, divergence, max_it)


def march(
    system: DiscreteSystem,
    nonlinear: NonlinearTerms | None,
    theta0: NDArray,
    duration: float,
    *,
    time_scale: float,
    tip_values: NDArray,
    aero0: NDArray | None = None,
    forcing: Forcing | None = None,
    harmonic: tuple | None = None,
    record_every: int = 1,
    max_tip: float = 1.0,
    t0: float = 0.0,
    progress: Callable[[float], None] | None = None,
) -> MarchResult:
    """March the system from (aero0, theta0) for ``duration`` seconds.

    Parameters
    ----------
    system : DiscreteSystem
        Linear blocks at one speed (``model.full(U)``, ``model.rom(U, Ra, dt=...)``, or a
        structure-only system).
    nonlinear : NonlinearTerms or None
        The structural variant; None (or ``Nonlinearity.NONE``) is linear.
    theta0 : ndarray, shape (2n,)
        Initial (qdot, q), nondimensional.
    duration : float
        s.
    time_scale : float
        tau, s.
    tip_values : ndarray, shape (n,)
        phi_i(1), to record the trailing-edge deflection.
    aero0 : ndarray, shape (na,), optional
        Initial aerodynamic state (zero: no circulation).
    forcing : callable, optional
        ``forcing(t)`` -> nondimensional modal force Q_ext at time t (s), sampled at t + dt/2.
        A general callable runs the Python loop; prefer ``harmonic``.
    harmonic : (ndarray (n,), float[, float]), optional
        Harmonic forcing Q_ext = vector cos(omega t + phase), omega in rad/s, phase in rad
        (default 0), t the absolute time (compiled loop).
    record_every : int
        Keep every k-th step.
    max_tip : float
        Stop with a :class:`Divergence` if |w_tip / L| exceeds this (the cubic model means
        nothing near w/L ~ 1; inextensibility bounds it by 1).
    t0 : float
        Time of the initial state, s.
    progress : callable, optional
        Called with the fraction done (0..1) about a hundred times.

    Returns
    -------
    MarchResult
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration: must be > 0 s (got {duration!r})")
    if forcing is not None and harmonic is not None:
        raise ValueError("give forcing or harmonic, not both")
    if forcing is None:
        return _march_split(system, nonlinear, theta0, duration, time_scale, tip_values, aero0,
                            harmonic, record_every, max_tip, t0, progress)
    stepper = Stepper(system, nonlinear, time_scale)
    dt = system.dt
    steps = int(round(duration / dt))
    n = stepper.n
    a = np.zeros(system.n_aero) if aero0 is None else np.asarray(aero0, dtype=float).copy()
    theta = np.asarray(theta0, dtype=float).copy()
    tq, tv = _records(theta, steps, record_every)
    rec = 1
    max_it = 0
    divergence = None
    tick = max(1, steps // 100)
    for k in range(1, steps + 1):
        q_ext = None if forcing is None else forcing(t0 + (k - 0.5) * dt)
        try:
            a, theta, it = stepper.step(a, theta, q_ext)
        except (FloatingPointError, np.linalg.LinAlgError) as exc:
            divergence = Divergence(t0 + k * dt, float(tip_values @ theta[n:]), str(exc))
            break
        max_it = max(max_it, it)
        tip = float(tip_values @ theta[n:])
        if not abs(tip) <= max_tip:
            divergence = Divergence(
                t0 + k * dt, tip, f"trailing-edge |w/L| exceeded {max_tip:g}"
            )
            break
        if k % record_every == 0:
            tq[rec], tv[rec] = theta[n:], theta[:n]
            rec += 1
        if progress is not None and k % tick == 0:
            progress(k / steps)
    return _result(tq, tv, rec, t0, dt, record_every, tip_values, a, theta, divergence, max_it)
