"""Periodic orbits of a time march by shooting, and their Floquet multipliers (issue 15).

Generic: the march enters only through its **flow map** ``flow(x, T, N)``, the flat state
after N steps of dt = T / N from the flat state x (any fixed-size state: plate, circulation,
wake). A periodic orbit is a fixed point of the period map, P_T(x) = x, with the period T an
unknown; one component of x is held (the phase condition x_p = c, a Poincare section; for a
flapping plate, a Ritz velocity zero at t = 0).

Why a fixed number of steps N with dt = T / N (and not a fixed dt with an interpolated end):
the map is then smooth in T, and after one period the discrete state (every wake row shed at
a step) lines up with the initial one exactly, so the orbit is an exact periodic solution of
the discrete march; an interpolated end would break the wake's row-by-row correspondence.
The step is then T / N, within 1 / (2 N) of the march's own.

Newton-Krylov (Kelley 2003, *Solving Nonlinear Equations with Newton's Method*, Ch. 3;
Sanchez & Net 2010, for shooting with Krylov solvers): unknowns y = (x / s without x_p, T / T0)
(s a typical size of each component), F(y) = (P_T(x) - x) / s; each Newton step solves
J dy = -F by GMRES, J v by a forward difference of the flow map (one march over a period per
product). Floquet multipliers: the leading eigenvalues of the monodromy map dP_T/dx at the
orbit by Arnoldi (ARPACK, ``scipy.sparse.linalg.eigs``), its products again by differences; the
multiplier 1 (the flow direction) is the check: ``phase_multiplier_error`` is
|M f - f| / |f| with f = dP_T(x)/dT, the orbit's velocity (T times the vector field) for an
ODE integrated with dt = T / N; for a march whose state holds the wake row by row, changing T
changes every row's spacing and f is no flow direction (0.35 measured on the 2D model): there
the check is the Arnoldi multiplier nearest 1.

**Invariants.** A march that conserves a quantity (the vortex lattice conserves the total
circulation, Kelvin's theorem) has a family of cycles, one for each value of it, and
P_T - I is singular along it (GMRES stagnates: measured on the 2D model, the residual fell
only to 0.74 in 16 iterations). ``constrain`` and ``slaved`` remove it: the components
``slaved`` are no unknowns and no equations, and ``constrain(x)`` sets them from the others
(for the lattice: the far wake's circulation from Kelvin's theorem), in the shooting and in
the monodromy map's products alike (so that its multiplier 1 of the invariant is not counted).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

__all__ = ["FlowMap", "PeriodicOrbit", "ShootingError", "dense_monodromy",
           "floquet_multipliers", "multipliers_of", "shift_preconditioner", "shoot",
           "shoot_dense"]

Array = NDArray[np.float64]
FlowMap = Callable[[Array, float, int], Array]


class ShootingError(RuntimeError):
    """The flow map failed everywhere Newton looked, or Newton did not converge."""


@dataclass
class PeriodicOrbit:
    """A periodic orbit of a flow map.

    Attributes
    ----------
    x : ndarray
        The state at t = 0 (x[phase_index] = the phase value).
    period : float
        T, in the flow map's time unit (s for the marches of this package).
    steps : int
        N steps per period (dt = T / N).
    residual : float
        max |P_T(x) - x| / s at the returned x (scaled max-norm).
    converged : bool
        residual <= tol.
    history : list of float
        The residual after each Newton step (the first: at the initial guess).
    flow_evaluations : int
        Marches over one period spent (each costs N steps).
    wall_s : float
    info : dict
    """

    x: Array
    period: float
    steps: int
    residual: float
    converged: bool
    history: list[float] = field(default_factory=list)
    flow_evaluations: int = 0
    wall_s: float = 0.0
    info: dict = field(default_factory=dict)


def shoot(
    flow: FlowMap,
    x0: Array,
    period0: float,
    steps: int,
    *,
    scale: Array,
    phase_index: int,
    tol: float = 1e-8,
    max_newton: int = 12,
    fd_step: float = 1e-6,
    krylov_rtol: float = 1e-3,
    max_krylov: int = 40,
    progress: Callable[[str], None] | None = None,
    constrain: Callable[[Array], Array] | None = None,
    slaved: list[int] | None = None,
    precondition: Callable[[Array], Array] | None = None,
) -> PeriodicOrbit:
    """Solve P_T(x) = x, x[phase_index] = x0[phase_index], for (x, T) by Newton-Krylov.

    Parameters
    ----------
    flow : callable
        ``flow(x, T, N)``: the state after N steps of dt = T / N; raises on failure.
    x0 : ndarray
        Initial guess (a state near the cycle: the end of a march that has settled), with its
        phase component at the section's value.
    period0 : float
        Initial guess of T.
    steps : int
        N, steps per period.
    scale : ndarray
        Typical size of each component (> 0): the norms and differences are in x / scale.
    phase_index : int
        The component held (the phase condition).
    tol : float
        On the scaled max-norm of P_T(x) - x.
    max_newton : int
    fd_step : float
        Difference step, in the scaled norm (the march's own tolerance must be far below it
        squared's root: its error / fd_step is the products' error).
    krylov_rtol : float
        GMRES's relative tolerance (inexact Newton).
    max_krylov : int
        GMRES iterations per Newton step (one flow evaluation each).
    progress : callable, optional
        Gets one line per Newton step.
    constrain : callable, optional
        ``constrain(x)``: x with the ``slaved`` components set from the others (an invariant
        of the march held; see the module docstring).
    slaved : list of int, optional
        Components set by ``constrain``: neither unknowns nor equations.
    precondition : callable, optional
        ``precondition(r)``: an approximate inverse of (M - I) on a full-size scaled vector
        (e.g. the wake's exact shift over a period, :func:`shift_preconditioner`); GMRES's
        preconditioner, with the phase equation's row mapped to the period's unknown.

    Returns
    -------
    PeriodicOrbit
    """
    t_start = time.perf_counter()
    s = np.asarray(scale, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    if s.shape != x0.shape or not np.all(s > 0):
        raise ValueError("scale: must be > 0 with the state's shape")
    eqs = np.ones(x0.size, dtype=bool)
    eqs[list(slaved or [])] = False
    free = eqs.copy()
    free[phase_index] = False
    hold = constrain if constrain is not None else (lambda z: z)
    x0 = hold(x0.copy())
    count = [0]

    def to_x(y: Array) -> tuple[Array, float]:
        x = x0.copy()
        x[free] = y[:-1] * s[free]
        return hold(x), y[-1] * period0

    def residual(y: Array) -> Array:
        x, period = to_x(y)
        count[0] += 1
        return ((flow(x, period, steps) - x) / s)[eqs]

    y = np.concatenate([x0[free] / s[free], [1.0]])
    f = residual(y)
    history = [float(np.max(np.abs(f)))]
    if progress is not None:
        progress(f"newton 0: residual {history[0]:.3e}, T {period0:.8g}")
    krylov_total = 0
    for it in range(max_newton):
        if history[-1] <= tol:
            break
        f_y = f

        def jvp(v: Array, y=y, f_y=f_y) -> Array:
            nv = float(np.linalg.norm(v))
            if nv == 0.0:
                return np.zeros_like(v)
            eps = fd_step / nv
            return (residual(y + eps * v) - f_y) / eps

        op = spla.LinearOperator((y.size, y.size), matvec=jvp, dtype=float)
        pre = None
        if precondition is not None:
            def pmv(r: Array) -> Array:
                full = np.zeros(x0.size)
                full[eqs] = r
                z = precondition(full)
                return np.concatenate([z[free], [-full[phase_index]]])

            pre = spla.LinearOperator((y.size, y.size), matvec=pmv, dtype=float)
        before = count[0]
        dy, _ = spla.gmres(op, -f, rtol=krylov_rtol, atol=0.0, restart=max_krylov, maxiter=1,
                           M=pre)
        krylov_total += count[0] - before
        lam, accepted = 1.0, False
        for _ in range(4):  # backtracking on the max-norm of the residual
            try:
                f_new = residual(y + lam * dy)
            except Exception:  # noqa: BLE001 - a march refused the step: shorten it
                lam *= 0.5
                continue
            if np.max(np.abs(f_new)) < history[-1] or lam < 0.2:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            raise ShootingError(f"Newton step {it + 1}: the flow map failed along the step")
        y, f = y + lam * dy, f_new
        history.append(float(np.max(np.abs(f))))
        if progress is not None:
            progress(f"newton {it + 1}: residual {history[-1]:.3e}, step {lam:g}, "
                     f"T {y[-1] * period0:.8g}, flow evaluations {count[0]}")
    x, period = to_x(y)
    return PeriodicOrbit(x=x, period=period, steps=steps, residual=history[-1],
                         converged=history[-1] <= tol, history=history,
                         flow_evaluations=count[0], wall_s=time.perf_counter() - t_start,
                         info={"krylov_products": krylov_total, "newton_steps": len(history) - 1})


def dense_monodromy(flow: FlowMap, x: Array, period: float, steps: int, *, scale: Array,
                    fd_step: float = 1e-6, zero: Array | None = None,
                    base: Array | None = None) -> tuple[Array, Array, Array]:
    """The monodromy matrix dP_T/dx at x in x / scale, column by column (forward differences,
    one march over a period each), and the column dP_T/dT T / scale.

    Parameters
    ----------
    zero : ndarray of bool, optional
        Components the march does not read: their columns are zero and are not marched.
    base : ndarray, optional
        P_T(x), if known (saves one march).

    Returns
    -------
    (M, dP/dT T / s, P_T(x))
    """
    s = np.asarray(scale, dtype=float)
    p0 = flow(x, period, steps) if base is None else base
    m = np.zeros((x.size, x.size))
    skip = np.zeros(x.size, bool) if zero is None else np.asarray(zero, bool)
    for j in np.flatnonzero(~skip):
        xp = np.array(x, dtype=float)
        xp[j] += fd_step * s[j]
        m[:, j] = (flow(xp, period, steps) - p0) / s / fd_step
    col_t = (flow(x, period * (1.0 + fd_step), steps) - p0) / s / fd_step
    return m, col_t, p0


def multipliers_of(monodromy: Array, k: int | None = None) -> dict:
    """Floquet multipliers from a dense monodromy matrix: all (or the ``k`` largest in
    modulus), ``nearest_to_one`` (the phase multiplier and its distance from 1), ``stable``
    (all others inside the unit circle)."""
    vals = np.linalg.eigvals(monodromy)
    vals = vals[np.argsort(-np.abs(vals))]
    i1 = int(np.argmin(np.abs(vals - 1.0)))
    others = np.delete(vals, i1)
    out = vals if k is None else vals[:k]
    return {"multipliers": out, "moduli": np.abs(out),
            "nearest_to_one": (complex(vals[i1]), float(abs(vals[i1] - 1.0))),
            "stable": bool(np.all(np.abs(others) < 1.0))}


def shoot_dense(
    flow: FlowMap,
    x0: Array,
    period0: float,
    steps: int,
    *,
    scale: Array,
    phase_index: int,
    tol: float = 1e-8,
    max_newton: int = 8,
    fd_step: float = 1e-6,
    zero: Array | None = None,
    refresh: float = 0.1,
    progress: Callable[[str], None] | None = None,
) -> PeriodicOrbit:
    """Solve P_T(x) = x, x[phase_index] held, by Newton with a dense difference Jacobian.

    For a march whose monodromy map GMRES cannot resolve within its products' accuracy (the
    3D lattice: a few large columns and a residual stalled, see periodic3d), the Jacobian
    column by column (one march over a period each, the ``zero`` columns skipped), reused
    (chord Newton) while the residual falls by more than 1 / ``refresh`` a step and rebuilt
    otherwise. The last Jacobian is returned in ``info["monodromy"]`` (at ``info["jacobian_x"]``,
    in x / scale) for the multipliers.

    Parameters
    ----------
    As :func:`shoot`; ``zero`` as :func:`dense_monodromy`; ``refresh`` the contraction a
    reused Jacobian must reach.

    Returns
    -------
    PeriodicOrbit
    """
    t_start = time.perf_counter()
    s = np.asarray(scale, dtype=float)
    x = np.array(x0, dtype=float)
    if s.shape != x.shape or not np.all(s > 0):
        raise ValueError("scale: must be > 0 with the state's shape")
    free = np.ones(x.size, dtype=bool)
    free[phase_index] = False
    count = [0]

    def counted(z: Array, period: float, n: int) -> Array:
        count[0] += 1
        return flow(z, period, n)

    period = float(period0)
    px = counted(x, period, steps)
    f = (px - x) / s
    history = [float(np.max(np.abs(f)))]
    if progress is not None:
        progress(f"newton 0: residual {history[0]:.3e}, T {period:.8g}")
    jac = None
    jac_x = x
    monodromy = None
    builds = 0
    for it in range(max_newton):
        if history[-1] <= tol:
            break
        if jac is None:
            monodromy, col_t, _ = dense_monodromy(counted, x, period, steps, scale=s,
                                                  fd_step=fd_step, zero=zero, base=px)
            jac = np.column_stack([(monodromy - np.eye(x.size))[:, free], col_t])
            jac_x, builds = x.copy(), builds + 1
        dy = np.linalg.solve(jac, -f)
        x_new = x.copy()
        x_new[free] += dy[:-1] * s[free]
        period_new = period * (1.0 + dy[-1])
        px_new = counted(x_new, period_new, steps)
        f_new = (px_new - x_new) / s
        res = float(np.max(np.abs(f_new)))
        if res > refresh * history[-1]:
            jac = None  # too slow a contraction: a fresh Jacobian next step
        if res >= history[-1] and builds and np.allclose(jac_x, x):
            raise ShootingError(f"Newton step {it + 1}: no decrease with a fresh Jacobian")
        if res < history[-1]:
            x, period, px, f = x_new, period_new, px_new, f_new
        history.append(min(res, history[-1]))
        if progress is not None:
            progress(f"newton {it + 1}: residual {res:.3e}, T {period:.8g}, "
                     f"flow evaluations {count[0]}, jacobians {builds}")
    return PeriodicOrbit(x=x, period=period, steps=steps, residual=history[-1],
                         converged=history[-1] <= tol, history=history,
                         flow_evaluations=count[0], wall_s=time.perf_counter() - t_start,
                         info={"newton_steps": len(history) - 1, "jacobians": builds,
                               "monodromy": monodromy, "jacobian_x": jac_x / s})


def shift_preconditioner(blocks: list[slice], shift: int) -> Callable[[Array], Array]:
    """(M - I)^{-1} of a state whose ``blocks`` (oldest first) are shifted by ``shift``
    entries over a period and M ~ 0 elsewhere: z = -(r + S r + S^2 r + ...) on the blocks,
    -r elsewhere. For a wake of K rows and N steps per period (shift N): the rows older than
    one period at T are the rows of t = 0, moved (the Jordan chains of length K / N that
    otherwise cost GMRES that many iterations each)."""

    def apply(r: Array) -> Array:
        z = -np.array(r, dtype=float)
        for b in blocks:
            seg = np.array(r[b], dtype=float)
            acc = seg.copy()
            cur = seg
            while True:
                nxt = np.zeros_like(cur)
                nxt[:-shift] = cur[shift:]
                if not np.any(nxt):
                    break
                acc += nxt
                cur = nxt
            z[b] = -acc
        return z

    return apply


def floquet_multipliers(
    flow: FlowMap,
    orbit: PeriodicOrbit,
    *,
    scale: Array,
    k: int = 6,
    fd_step: float = 1e-6,
    ncv: int | None = None,
    eig_tol: float = 1e-6,
    constrain: Callable[[Array], Array] | None = None,
) -> dict:
    """The leading Floquet multipliers of a periodic orbit by Arnoldi on the monodromy map.

    Parameters
    ----------
    flow : callable
        As in :func:`shoot`.
    orbit : PeriodicOrbit
    scale : ndarray
        As in :func:`shoot` (the monodromy map is taken in x / scale: the same eigenvalues).
    k : int
        How many (largest modulus).
    fd_step : float
        Difference step in the scaled norm.
    ncv : int, optional
        Arnoldi basis size (default max(2 k + 1, 12)).
    eig_tol : float
        ARPACK's relative tolerance.
    constrain : callable, optional
        As in :func:`shoot`: every perturbed state is constrained before it is marched.

    Returns
    -------
    dict
        ``multipliers`` (complex, largest modulus first), ``moduli``, ``phase_multiplier_error``
        (|M f - f| / |f| for the orbit's velocity f), ``nearest_to_one`` (the multiplier
        closest to 1 and its distance), ``stable`` (every multiplier but the one nearest 1
        inside the unit circle), ``flow_evaluations``, ``wall_s``.
    """
    t_start = time.perf_counter()
    s = np.asarray(scale, dtype=float)
    x, period, n_steps = orbit.x, orbit.period, orbit.steps
    count = [0]

    hold = constrain if constrain is not None else (lambda z: z)

    def p(z: Array) -> Array:
        count[0] += 1
        return flow(hold(z * s), period, n_steps) / s

    z0 = x / s
    pz0 = p(z0)

    def mv(v: Array) -> Array:
        v = np.real(v)
        nv = float(np.linalg.norm(v))
        if nv == 0.0:
            return np.zeros_like(v)
        eps = fd_step / nv
        return (p(z0 + eps * v) - pz0) / eps

    ncv = min(ncv or max(2 * k + 1, 12), z0.size - 1)
    if z0.size <= 2 * k + 2 or ncv <= k + 1:  # too small for ARPACK: the whole matrix
        dense = np.column_stack([mv(e) for e in np.eye(z0.size)])
        vals = np.linalg.eigvals(dense)
    else:
        op = spla.LinearOperator((z0.size, z0.size), matvec=mv, dtype=float)
        vals = spla.eigs(op, k=k, which="LM", ncv=ncv, tol=eig_tol, return_eigenvectors=False)
    vals = vals[np.argsort(-np.abs(vals))][:k]
    # the phase multiplier: M f = f for the orbit's velocity f = d P_T(x) / dT
    dtau = fd_step * period
    count[0] += 1
    f_dir = (flow(x, period + dtau, n_steps) / s - pz0) / dtau * period
    m_f = mv(f_dir / np.linalg.norm(f_dir)) * np.linalg.norm(f_dir)
    phase_err = float(np.linalg.norm(m_f - f_dir) / np.linalg.norm(f_dir))
    i1 = int(np.argmin(np.abs(vals - 1.0)))
    others = np.delete(vals, i1)
    return {
        "multipliers": vals,
        "moduli": np.abs(vals),
        "phase_multiplier_error": phase_err,
        "nearest_to_one": (complex(vals[i1]), float(abs(vals[i1] - 1.0))),
        "stable": bool(np.all(np.abs(others) < 1.0)),
        "flow_evaluations": count[0],
        "wall_s": time.perf_counter() - t_start,
    }
