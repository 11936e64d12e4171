"""Branches of periodic orbits of a time march, continued in flow speed (issue 15, item 2).

Generic, like :mod:`flagflutter.large_amplitude.shooting`: the march enters only through its
**flow family** ``flow(x, T, N, U)`` (the flat state after N steps of dt = T / N at flow speed
U) and, for the Hopf point, its flat **fixed point** ``fixed_point(U, dt)`` (the plate flat,
no circulation, the wake at rest; it depends on dt through the wake rows' spacing U dt).

* :func:`~flagflutter.large_amplitude.hopf_march.hopf_point` (re-exported here): the fixed
  point's linearised **step map** (``flow(x, dt, 1, U)``, dense
  central differences or Arnoldi) and the speed where its leading eigenvalue mu crosses
  |mu| = 1 (Brent on ln|mu|). Two time-step conventions: ``dt_of_speed(U)`` (the march's own
  step, e.g. dx / U, the one the linear discrete-time flutter analysis uses), or ``steps = N``
  per period of the critical mode, dt = T / N with T = 2 pi dt / arg(mu) solved with it
  (the start of a branch at fixed N).
* :func:`continue_orbits`: orbits at fixed N (dt = T / N varies along the branch with T:
  the map is smooth in (x, T, U); a fixed dt with N changing is not), parametrised by the
  **amplitude** A = x_q - x*_q of one component at the phase section x_p = x*_p (for a plate:
  the first Ritz coordinate where its velocity vanishes). A is monotonic through folds in U,
  so U is an unknown like T: Newton-Krylov on (x, T, U) with the two conditions x_p, x_q held
  (natural-parameter continuation in A, fold-capable in U). Predictor: the Lagrange
  extrapolation in A through the last three points (the Hopf point, A = 0, x*, T_h, U_h,
  counted first: U - U_h ~ A^2 is then followed from the start); on a failed point the step
  in A is halved. Floquet multipliers at every ``floquet_every``-th point
  (:func:`~flagflutter.large_amplitude.shooting.floquet_multipliers`); **folds** where
  dU / dA changes sign (the extremum of a cubic through the four nearest points);
  **criticality** from the first points, U - U_h = c2 A^2 + c4 A^4: supercritical if c2 > 0.

The result, :class:`OrbitBranch`, is frozen; its ``to_dict()`` has the keys of the cubic
model's branches (:class:`flagflutter.cubic.branches.BranchResult`): ``hopf_speed_m_s``,
``hopf_frequency_hz``, ``criticality``, ``speed_coefficient_m_s``, ``fold_speeds_m_s``,
``stop_reason``, ``branch`` [{``speed_m_s``, ``rms_tip_w_over_l``, ``frequency_hz``,
``stable``, ...}], ``notes``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from flagflutter.errors import InputError
from flagflutter.large_amplitude.hopf_march import (
    FlowFamily,
    Hold,
    HopfPoint,
    hopf_point,
    step_eigenvalues,
)
from flagflutter.large_amplitude.newton_picard import newton_picard, projected_multipliers
from flagflutter.large_amplitude.shooting import PeriodicOrbit, floquet_multipliers

__all__ = ["FlowFamily", "HopfPoint", "OrbitBranch", "OrbitPoint", "continue_orbits",
           "criticality_fit", "fold_speeds", "hopf_point", "step_eigenvalues"]

Array = NDArray[np.float64]


def _identity(z: Array) -> Array:
    return z


@dataclass(frozen=True)
class OrbitPoint:
    """One periodic orbit of a branch.

    Attributes
    ----------
    amplitude : float
        The continuation parameter A = x_q - x*_q at t = 0.
    speed_m_s, period_s, frequency_hz : float
    x : ndarray
        The state at t = 0.
    residual : float
        Scaled max-norm of P_T(x) - x.
    newton_steps, flow_evaluations : int
    multipliers : ndarray or None
        Leading Floquet multipliers (largest modulus first), None if not computed.
    stable : bool or None
        Every multiplier but the one nearest 1 inside the unit circle.
    max_multiplier : float or None
        Largest modulus of those.
    measures : dict
        What ``measure`` returned (e.g. ``rms_tip_w_over_l``, ``peak_tip_w_over_l``).
    steps : int or None
        N of this orbit (dt = T / N), where the branch lets it vary (``steps_of``).
    """

    amplitude: float
    speed_m_s: float
    period_s: float
    frequency_hz: float
    x: Array = field(repr=False)
    residual: float = np.nan
    newton_steps: int = 0
    flow_evaluations: int = 0
    multipliers: Array | None = field(default=None, repr=False)
    stable: bool | None = None
    max_multiplier: float | None = None
    measures: dict = field(default_factory=dict)
    steps: int | None = None

    def to_dict(self) -> dict:
        mult = None if self.multipliers is None else [
            [float(m.real), float(m.imag)] for m in self.multipliers]
        return {"speed_m_s": self.speed_m_s, **self.measures,
                "frequency_hz": self.frequency_hz, "stable": self.stable,
                "max_multiplier": self.max_multiplier, "amplitude": self.amplitude,
                "period_s": self.period_s, "residual": self.residual,
                "newton_steps": self.newton_steps, "flow_evaluations": self.flow_evaluations,
                "steps_per_period": self.steps,
                "multipliers": mult}


@dataclass(frozen=True)
class OrbitBranch:
    """A branch of periodic orbits from a Hopf point (continuation order).

    Attributes
    ----------
    hopf : HopfPoint
        The branch's start (dt = T / N at the branch's N).
    steps : int
        N per period along the branch.
    points : list of OrbitPoint
    fold_speeds_m_s : list of float
    criticality : str
        "supercritical", "subcritical" or "undetermined".
    speed_coefficient_m_s : float
        c2 of U - U_h = c2 A^2 + c4 A^4 with A = ``criticality_measure`` (or the parameter).
    criticality_measure : str
    stop_reason : str
    notes : list of str
    wall_s : float
    """

    hopf: HopfPoint
    steps: int
    points: list[OrbitPoint]
    fold_speeds_m_s: list[float]
    criticality: str
    speed_coefficient_m_s: float
    criticality_measure: str
    stop_reason: str
    notes: list[str] = field(default_factory=list)
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        """The cubic branches' keys (``BranchResult.to_dict``) where they apply."""
        return {"hopf_speed_m_s": self.hopf.speed_m_s,
                "hopf_frequency_hz": self.hopf.frequency_hz,
                "criticality": self.criticality,
                "speed_coefficient_m_s": self.speed_coefficient_m_s,
                "criticality_measure": self.criticality_measure,
                "fold_speeds_m_s": list(self.fold_speeds_m_s),
                "steps_per_period": self.steps, "stop_reason": self.stop_reason,
                "branch": [p.to_dict() for p in self.points], "notes": list(self.notes),
                "hopf": self.hopf.to_dict(), "wall_s": self.wall_s}


def criticality_fit(amplitudes: Array, speeds: Array, hopf_speed: float
                    ) -> tuple[str, float, float]:
    """U - U_h = c2 A^2 (+ c4 A^4 with three points or more), least squares.

    Returns (criticality, c2, c4): "supercritical" if c2 > 0 (the cycles exist above U_h),
    "subcritical" if c2 < 0.
    """
    a2 = np.asarray(amplitudes, float) ** 2
    du = np.asarray(speeds, float) - hopf_speed
    if a2.size == 0:
        return "undetermined", float("nan"), float("nan")
    cols = [a2] if a2.size < 3 else [a2, a2**2]
    coef = np.linalg.lstsq(np.column_stack(cols), du, rcond=None)[0]
    c2 = float(coef[0])
    c4 = float(coef[1]) if coef.size > 1 else 0.0
    crit = "supercritical" if c2 > 0 else "subcritical" if c2 < 0 else "undetermined"
    return crit, c2, c4


def fold_speeds(amplitudes: Array, speeds: Array) -> list[float]:
    """Speeds where U(A) turns (dU / dA changes sign): the extremum of the cubic through
    the four points nearest each sign change (the quadratic with only three points)."""
    a, u = np.asarray(amplitudes, float), np.asarray(speeds, float)
    du = np.diff(u)
    out = []
    for i in np.nonzero(np.sign(du[1:]) * np.sign(du[:-1]) < 0)[0]:
        j = i + 1  # the turning point's neighbourhood: points j - 1, j, j + 1
        idx = np.arange(max(0, j - 2), min(a.size, j + 2))
        if idx.size < 4:
            idx = np.arange(max(0, j - 1), min(a.size, j + 2))
        c = a[j]  # centred: U(A) = sum p_k (A - A_j)^k, p = (p0, p1, p2[, p3])
        p = np.polyfit(a[idx] - c, u[idx], idx.size - 1)[::-1]
        b0, b1, b2 = p[1], 2.0 * p[2], 3.0 * p[3] if p.size > 3 else 0.0
        disc = b1 * b1 - 4.0 * b2 * b0
        if disc < 0:
            out.append(float(u[j]))
            continue
        q = -0.5 * (b1 + np.copysign(np.sqrt(disc), b1))  # the stable quadratic formula
        roots = np.array([b0 / q] + ([q / b2] if b2 != 0 else []))
        x = roots[np.argmin(np.abs(roots))]
        out.append(float(np.polynomial.polynomial.polyval(x, p)))
    return out


def _newton(residual: Callable[[Array], Array], y: Array, *, tol: float, max_newton: int,
            fd_step: float, krylov_rtol: float, max_krylov: int,
            precondition: Callable[[Array], Array] | None,
            progress: Callable[[str], None] | None) -> tuple[Array, list[float]]:
    """Inexact Newton-GMRES with difference products and max-norm backtracking."""
    f = residual(y)
    history = [float(np.max(np.abs(f)))]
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
        pre = None if precondition is None else spla.LinearOperator(
            (y.size, y.size), matvec=precondition, dtype=float)
        dy, _ = spla.gmres(op, -f, rtol=krylov_rtol, atol=0.0, restart=max_krylov,
                           maxiter=1, M=pre)
        lam = 1.0
        for _ in range(4):
            try:
                f_new = residual(y + lam * dy)
            except Exception:  # noqa: BLE001 - the march refused: shorten the step
                lam *= 0.5
                f_new = None
                continue
            if np.max(np.abs(f_new)) < history[-1] or lam < 0.2:
                break
            lam *= 0.5
        if f_new is None:
            break
        y, f = y + lam * dy, f_new
        history.append(float(np.max(np.abs(f))))
        if progress is not None:
            progress(f"  newton {it + 1}: residual {history[-1]:.3e} (step {lam:g})")
    return y, history


def continue_orbits(
    flow: FlowFamily,
    hopf: HopfPoint,
    amplitudes: Sequence[float],
    *,
    scale: Array,
    phase_index: int,
    amplitude_index: int,
    constrain: Hold | None = None,
    slaved: Sequence[int] = (),
    precondition: Callable[[Array], Array] | None = None,
    measure: Callable[[Array, float, int, float], dict] | None = None,
    criticality_measure: str | None = None,
    criticality_points: int = 3,
    max_speed: float | None = None,
    stop: Callable[[OrbitPoint], str | None] | None = None,
    floquet_every: int = 1,
    multipliers: int = 4,
    tol: float = 1e-8,
    fd_step: float = 1e-6,
    max_newton: int = 8,
    krylov_rtol: float = 1e-3,
    max_krylov: int = 40,
    halvings: int = 3,
    solver: str = "krylov",
    subspace: int = 20,
    steps_of: Callable[[float, float], int] | None = None,
    zero: Array | None = None,
    progress: Callable[[str], None] | None = None,
    on_point: Callable[[OrbitPoint], None] | None = None,
) -> OrbitBranch:
    """Continue the orbits born at ``hopf`` in the amplitude A at N = ``hopf.steps``.

    Parameters
    ----------
    flow : callable
        ``flow(x, T, N, U)``.
    hopf : HopfPoint
        From :func:`hopf_point` with ``steps`` = N (its x*, T_h = N dt_h, U_h, direction).
    amplitudes : sequence of float
        The values of A = x_q - x*_q to reach, increasing (a failed point is retried at
        half the step, at most ``halvings`` times).
    scale : ndarray
        A typical size per component (norms, differences).
    phase_index, amplitude_index : int
        p and q: x_p = x*_p (the section) and x_q = x*_q + A at t = 0.
    constrain, slaved, precondition
        As in :func:`~flagflutter.large_amplitude.shooting.shoot` (``precondition`` on a
        full-size scaled vector).
    measure : callable, optional
        ``measure(x, T, N, U) -> dict`` of numbers stored with each point.
    criticality_measure : str, optional
        A key of ``measure``'s dict for the amplitude of the criticality fit (default A).
    criticality_points : int
        Points (from the Hopf point) in that fit.
    max_speed : float, optional
        Stop after the first point above it.
    stop : callable, optional
        ``stop(point)`` -> a reason to stop, or None.
    floquet_every : int
        Floquet multipliers at every this many points (0: never) and at the last amplitude.
    multipliers : int
        How many.
    tol, fd_step, max_newton, krylov_rtol, max_krylov
        As in :func:`~flagflutter.large_amplitude.shooting.shoot`.
    halvings : int
    solver : {"krylov", "newton-picard"}
        Newton-GMRES on difference products (the 2D march), or Newton-Picard on the
        monodromy map's range (:func:`~flagflutter.large_amplitude.newton_picard.
        newton_picard`: for a map of small rank far from normal, the 3D march); with it the
        multipliers are the projected ones at each orbit (``multipliers`` and
        ``floquet_every`` then only say whether and how many are kept), the basis is carried
        from point to point, and ``constrain``, ``slaved`` and ``precondition`` must be
        left out.
    subspace : int
        Newton-Picard's range size.
    steps_of : callable, optional
        ``steps_of(T, U)`` -> N for each orbit (Newton-Picard only): e.g. round(T U / dx), so
        that every orbit is the march at its lattice's own step to 1 / (2 N) (at a fixed N the
        step T / N drifts from it along the branch, and with it the wake rows' length). The
        orbit is solved at the N of its prediction, and again at the N of the solution if it
        differs. Default: N = ``hopf.steps`` throughout.
    zero : ndarray of bool, optional
        Components the march does not read (Newton-Picard leaves them out of its random
        directions).
    progress : callable, optional
        Gets one line per Newton step and per point.
    on_point : callable, optional
        Gets each point as it is found (e.g. to save it).

    Returns
    -------
    OrbitBranch
    """
    if hopf.steps is None:
        raise InputError("hopf: a branch needs the Hopf point at fixed steps per period "
                         "(hopf_point(..., steps=N))")
    if solver not in ("krylov", "newton-picard"):
        raise InputError(f"solver: must be one of 'krylov', 'newton-picard' (got {solver!r})")
    if steps_of is not None and solver != "newton-picard":
        raise InputError("steps_of: only with solver='newton-picard'")
    if solver == "newton-picard" and (constrain is not None or len(slaved) or
                                      precondition is not None):
        raise InputError("solver: 'newton-picard' takes no constrain, slaved or "
                         "precondition (a map with an invariant needs 'krylov')")
    t0 = time.perf_counter()
    n_steps = int(hopf.steps)
    carried: dict = {"basis": None}
    s = np.asarray(scale, float)
    hold = constrain or _identity
    xs = hopf.x_star
    eqs = np.ones(xs.size, bool)
    eqs[list(slaved)] = False
    free = eqs.copy()
    free[[phase_index, amplitude_index]] = False
    t_ref, u_ref = n_steps * hopf.dt_s, hopf.speed_m_s
    known = [(0.0, xs.copy(), t_ref, u_ref)]  # (A, x, T, U), the Hopf point first
    points: list[OrbitPoint] = []
    notes: list[str] = []
    stop_reason = "amplitudes done"
    targets = [float(a) for a in amplitudes]
    count = [0]

    def predict(a: float) -> tuple[Array, float, float]:
        if len(known) == 1:
            return hold(xs + a * hopf.direction), t_ref, u_ref
        pts = known[-3:]
        ws = []
        for i, (ai, *_rest) in enumerate(pts):
            w = 1.0
            for j, (aj, *_r) in enumerate(pts):
                if j != i:
                    w *= (a - aj) / (ai - aj)
            ws.append(w)
        x = sum(w * p[1] for w, p in zip(ws, pts, strict=True))
        return (hold(x), float(sum(w * p[2] for w, p in zip(ws, pts, strict=True))),
                float(sum(w * p[3] for w, p in zip(ws, pts, strict=True))))

    def solve(a: float) -> OrbitPoint | None:
        x0, t_guess, u_guess = predict(a)
        x0[phase_index] = xs[phase_index]
        x0[amplitude_index] = xs[amplitude_index] + a
        x0 = hold(x0)
        before = count[0]

        def to_state(y: Array) -> tuple[Array, float, float]:
            x = x0.copy()
            x[free] = y[:-2] * s[free]
            return hold(x), y[-2] * t_ref, y[-1] * u_ref

        def residual(y: Array) -> Array:
            x, period, u = to_state(y)
            count[0] += 1
            return ((flow(x, period, n_steps, u) - x) / s)[eqs]

        pre = None
        if precondition is not None:
            def pre(r: Array) -> Array:
                full = np.zeros(xs.size)
                full[eqs] = r
                z = precondition(full)
                return np.concatenate([z[free], [-full[phase_index], -full[amplitude_index]]])

        if solver == "newton-picard":
            return solve_picard(a, x0, t_guess, u_guess)
        y0 = np.concatenate([x0[free] / s[free], [t_guess / t_ref, u_guess / u_ref]])
        try:
            y, hist = _newton(residual, y0, tol=tol, max_newton=max_newton, fd_step=fd_step,
                              krylov_rtol=krylov_rtol, max_krylov=max_krylov,
                              precondition=pre, progress=progress)
        except Exception as exc:  # noqa: BLE001 - the march failed at the first residual
            if progress is not None:
                progress(f"  A {a:.6g}: the march failed ({exc})")
            return None
        if hist[-1] > tol:
            return None
        x, period, u = to_state(y)
        return OrbitPoint(amplitude=a, speed_m_s=float(u), period_s=float(period),
                          frequency_hz=1.0 / float(period), x=x, residual=hist[-1],
                          newton_steps=len(hist) - 1, flow_evaluations=count[0] - before,
                          measures={} if measure is None else measure(x, period, n_steps, u))

    def solve_picard(a: float, x0: Array, t_guess: float, u_guess: float
                     ) -> OrbitPoint | None:
        before = count[0]
        n = n_steps if steps_of is None else int(steps_of(t_guess, u_guess))
        want = bool(floquet_every)
        for _ in range(3):  # N from the prediction, again from the orbit if it differs
            def scaled(z: Array, lam: Array, n=n) -> Array:
                count[0] += 1
                return flow(z * s, float(lam[0]) * t_ref, n, float(lam[1]) * u_ref) / s

            try:
                res = newton_picard(scaled, x0 / s, [t_guess / t_ref, u_guess / u_ref],
                                    held=[phase_index, amplitude_index], subspace=subspace,
                                    zero=zero, basis=carried["basis"], tol=tol,
                                    fd_step=fd_step, max_newton=max_newton, multipliers=want,
                                    progress=progress)
            except Exception as exc:  # noqa: BLE001 - the march failed at the first residual
                if progress is not None:
                    progress(f"  A {a:.6g}: the march failed ({exc})")
                return None
            if not res.converged:
                return None
            carried["basis"] = res.basis
            x0 = res.z * s
            t_guess, u_guess = float(res.lam[0]) * t_ref, float(res.lam[1]) * u_ref
            n_new = n if steps_of is None else int(steps_of(t_guess, u_guess))
            if n_new == n:
                break
            if progress is not None:
                progress(f"  A {a:.6g}: steps per period {n} -> {n_new}, solved again")
            n = n_new
        x, period, u = x0, t_guess, u_guess
        extra: dict = {}
        if want:
            # the orbit's direction at t = 0: one step's change (picks the phase multiplier)
            tangent = (flow(x, period / n, 1, u) - x) / s
            flo = projected_multipliers(res.basis, res.image, tangent)
            extra = {"multipliers": flo["multipliers"][:multipliers], "stable": flo["stable"],
                     "max_multiplier": flo["max_multiplier"]}
        return OrbitPoint(amplitude=a, speed_m_s=u, period_s=period,
                          frequency_hz=1.0 / period, x=x, residual=res.residual,
                          newton_steps=len(res.history) - 1,
                          flow_evaluations=count[0] - before, steps=n,
                          measures={} if measure is None else measure(x, period, n, u),
                          **extra)

    a_prev = 0.0
    queue = list(targets)
    while queue:
        a = queue[0]
        point, trial, tries = None, a, 0
        while point is None and tries <= halvings:
            if progress is not None:
                progress(f"point {len(points) + 1}: A {trial:.6g}")
            point = solve(trial)
            if point is None:
                tries += 1
                trial = a_prev + 0.5 * (trial - a_prev)
        if point is None:
            stop_reason = f"no orbit found beyond A = {a_prev:.6g} (step halved {halvings} times)"
            break
        if trial != a:
            notes.append(f"step halved to A = {trial:.6g} before {a:.6g}")
        else:
            queue.pop(0)
        k = len(points)
        if solver == "krylov" and floquet_every and (k % floquet_every == 0 or not queue):
            orb = PeriodicOrbit(x=point.x, period=point.period_s, steps=n_steps,
                                residual=point.residual, converged=True)
            u_pt = point.speed_m_s
            flo = floquet_multipliers(lambda z, t, n, u=u_pt: flow(z, t, n, u), orb, scale=s,
                                      k=multipliers, fd_step=fd_step, constrain=constrain)
            vals = flo["multipliers"]
            others = np.delete(vals, int(np.argmin(np.abs(vals - 1.0))))
            point = replace(point, multipliers=vals, stable=flo["stable"],
                            max_multiplier=float(np.max(np.abs(others))),
                            flow_evaluations=point.flow_evaluations + flo["flow_evaluations"])
        points.append(point)
        if on_point is not None:
            on_point(point)
        known.append((point.amplitude, point.x, point.period_s, point.speed_m_s))
        a_prev = point.amplitude
        if progress is not None:
            progress(f"point {len(points)}: A {point.amplitude:.6g}, U {point.speed_m_s:.8g}, "
                     f"f {point.frequency_hz:.8g}, stable {point.stable}, "
                     f"max multiplier {point.max_multiplier}, {point.measures}")
        if max_speed is not None and point.speed_m_s > max_speed:
            stop_reason = f"speed above {max_speed:g} m/s"
            break
        reason = stop(point) if stop is not None else None
        if reason:
            stop_reason = reason
            break
    amps = np.array([p.amplitude for p in points])
    speeds = np.array([p.speed_m_s for p in points])
    m = min(criticality_points, len(points))
    if criticality_measure is not None:
        fit_a = np.array([p.measures[criticality_measure] for p in points[:m]])
    else:
        fit_a = amps[:m]
    crit, c2, _ = criticality_fit(fit_a, speeds[:m], hopf.speed_m_s)
    return OrbitBranch(hopf=hopf, steps=n_steps, points=points,
                       fold_speeds_m_s=fold_speeds(np.concatenate([[0.0], amps]),
                                                   np.concatenate([[hopf.speed_m_s], speeds])),
                       criticality=crit, speed_coefficient_m_s=c2,
                       criticality_measure=criticality_measure or "amplitude",
                       stop_reason=stop_reason, notes=notes,
                       wall_s=time.perf_counter() - t0)
