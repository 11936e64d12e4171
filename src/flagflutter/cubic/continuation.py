"""Periodic solutions of the harmonic-balance equations by Newton's method, and the
pseudo-arclength continuation of a limit-cycle branch in flow speed (beyond the paper).

* Equations: :class:`~flagflutter.cubic.harmonic_balance.HarmonicBalance` (exact discrete
  aerodynamics of the full model or the ROM at z_j = exp(i j omega dt), H harmonics), plus the
  phase condition s_1(q_k) = 0 (no sine part in the first harmonic of the mode k that dominates
  the flutter eigenvector) and one more condition on the unknowns
  y = (coefficients, omega / omega_h, U / U_h) (:class:`AugmentedProblem`,
  :func:`augmented_newton`): a fixed amplitude, a fixed speed, or the pseudo-arclength
  condition t . (y - y_pred) = 0 (:func:`continue_branch`); folds are where the speed along
  the branch turns.
* :func:`solve_periodic`: a periodic solution at fixed speed and fixed amplitude with the
  frequency free (conservative structural checks, backbones).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from flagflutter.cubic.harmonic_balance import HarmonicBalance
from flagflutter.linear.system import DiscreteSystem

__all__ = ["AugmentedProblem", "augmented_newton", "continue_branch", "solve_periodic"]

Array = NDArray[np.float64]


class _Point(Protocol):
    """What the continuation reads of a branch point."""

    @property
    def speed_m_s(self) -> float: ...

    @property
    def rms_tip_w_over_l(self) -> float: ...


P = TypeVar("P", bound=_Point)


class _Structural:
    """F(z) of a DiscreteSystem with no aerodynamic states (structure alone)."""

    def __init__(self, system: DiscreteSystem) -> None:
        self.system = system
        self.dt = system.dt

    def structural_matrix(self, z: complex) -> NDArray[np.complex128]:
        s = self.system
        if s.n_aero == 0:
            return z * s.d2 + s.d1
        return s.structural_matrix(z)


@dataclass
class AugmentedProblem:
    """Augmented HB problem at variable (omega, U) for one model and variant."""

    hb: HarmonicBalance
    system_at: Callable[[float], object]
    phase_index: tuple[int, int]  # (row of theta, coefficient) fixed to zero
    speed_ref: float
    omega_ref: float
    fd_step: float = 1e-6
    _cache: dict = field(default_factory=dict)

    def system(self, speed: float):
        key = float(speed)
        if key not in self._cache:
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[key] = self.system_at(key)
        return self._cache[key]

    def split(self, y: Array) -> tuple[Array, float, float]:
        hb = self.hb
        c = y[: hb.size].reshape(2 * hb.n, hb.basis.size)
        return c, y[hb.size] * self.omega_ref, y[hb.size + 1] * self.speed_ref

    def residual(self, y: Array, jacobian: bool = True) -> tuple[Array, Array | None]:
        """HB residual (size S) and d/dy (S x (S + 2)), omega/U columns by central differences."""
        c, omega, speed = self.split(y)
        r, jc = self.hb.residual(c, omega, self.system(speed), jacobian=jacobian)
        r = r.ravel()
        if not jacobian:
            return r, None
        cols = []
        for k in (0, 1):
            d = self.fd_step * max(1.0, abs(y[self.hb.size + k]))
            yp, ym = y.copy(), y.copy()
            yp[self.hb.size + k] += d
            ym[self.hb.size + k] -= d
            cp, op, sp = self.split(yp)
            cm, om, sm = self.split(ym)
            rp = self.hb.residual(cp, op, self.system(sp), jacobian=False)[0].ravel()
            rm = self.hb.residual(cm, om, self.system(sm), jacobian=False)[0].ravel()
            cols.append((rp - rm) / (2 * d))
        return r, np.column_stack([jc] + cols)

    def phase_row(self) -> Array:
        row = np.zeros(self.hb.size + 2)
        i, a = self.phase_index
        row[i * self.hb.basis.size + a] = 1.0
        return row


def augmented_newton(
    prob: AugmentedProblem, y0: Array, extra_row: Array, extra_value: float, tol: float,
    max_iter: int,
) -> tuple[Array, int, bool]:
    """Newton on [R; phase; extra . y - value] = 0."""
    y = y0.copy()
    prow = prob.phase_row()
    for it in range(1, max_iter + 1):
        r, j = prob.residual(y)
        full_r = np.concatenate([r, [prow @ y, extra_row @ y - extra_value]])
        full_j = np.vstack([j, prow, extra_row])
        try:
            d = np.linalg.solve(full_j, -full_r)
        except np.linalg.LinAlgError:
            return y, it, False
        y = y + d
        if not np.all(np.isfinite(y)):
            return y, it, False
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(y))):
            return y, it, True
    return y, max_iter, False


def _tangent(prob: AugmentedProblem, y: Array, previous: Array) -> Array:
    """Unit tangent of the branch at y, oriented along ``previous``."""
    _, j = prob.residual(y)
    a = np.vstack([j, prob.phase_row(), previous])
    rhs = np.zeros(a.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(a, rhs)
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t


def solve_periodic(
    hb: HarmonicBalance,
    system,
    coeffs0: Array,
    omega0: float,
    *,
    amplitude_index: tuple[int, int],
    tol: float = 1e-11,
    max_iter: int = 30,
) -> tuple[Array, float]:
    """Periodic solution at fixed speed and fixed amplitude coefficient (free frequency).

    For conservative or forced-free structural checks (backbones): the coefficient
    ``coeffs[amplitude_index]`` is held at its initial value, the sine coefficient of the
    same signal's first harmonic is zero (phase), and omega is solved for.

    Returns
    -------
    coeffs : ndarray, shape (2n, 2H+1)
    omega : float
        rad/s.
    """
    op = _Structural(system) if isinstance(system, DiscreteSystem) else system
    i, a = amplitude_index
    size = hb.basis.size
    value = coeffs0[i, a]
    x = np.concatenate([coeffs0.ravel(), [omega0]])
    for _ in range(max_iter):
        c, om = x[:-1].reshape(coeffs0.shape), x[-1]
        r, jc = hb.residual(c, om, op)
        d_om = 1e-7 * max(1.0, abs(om))
        rp = hb.residual(c, om + d_om, op, jacobian=False)[0]
        rm = hb.residual(c, om - d_om, op, jacobian=False)[0]
        jw = ((rp - rm) / (2 * d_om)).ravel()
        amp_row = np.zeros(x.size)
        amp_row[i * size + a] = 1.0
        ph_row = np.zeros(x.size)
        ph_row[i * size + a + 1] = 1.0
        full_j = np.vstack([np.column_stack([jc, jw]), amp_row, ph_row])
        full_r = np.concatenate([r.ravel(), [x[i * size + a] - value, x[i * size + a + 1]]])
        # (2n(2H+1) + 2) equations for 2n(2H+1) + 1 unknowns: the energy of a conservative
        # system makes one equation redundant; least squares on the consistent system
        d = np.linalg.lstsq(full_j, -full_r, rcond=None)[0]
        x = x + d
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(x))):
            return x[:-1].reshape(coeffs0.shape), float(x[-1])
    raise RuntimeError("harmonic balance did not converge")



def continue_branch(
    prob: AugmentedProblem,
    first: Array,
    second: Array,
    weights: Array,
    make_point: Callable[[Array], P],
    *,
    step: float,
    step_max: float,
    tol: float,
    max_points: int,
    speed_min: float,
    speed_max: float,
    amplitude_max: float,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[P], list[float], str, list[str]]:
    """Follow a branch by pseudo-arclength continuation from two solutions on it.

    Predictor along the unit tangent in the scaled unknowns (y * ``weights``), corrector by
    :func:`augmented_newton` with the pseudo-arclength condition t . (y - y_pred) = 0; the
    step is halved on failure, grown by 1.5 (up to ``step_max``) after an easy correction.

    Parameters
    ----------
    prob : AugmentedProblem
    first, second : ndarray
        Two solutions y, the branch's direction from the first to the second.
    weights : ndarray
        Scale of each unknown in the arclength.
    make_point : callable
        y -> branch point (with ``speed_m_s`` and ``rms_tip_w_over_l``), called once per
        solution in branch order.
    step, step_max : float
        Initial and largest arclength step in the scaled unknowns.
    tol : float
        Newton tolerance on the update (max-norm, relative).
    max_points : int
        Branch points at most (the two given included).
    speed_min, speed_max : float
        Stop outside [speed_min, speed_max], m/s.
    amplitude_max : float
        Stop when the r.m.s. trailing-edge deflection w/L exceeds this.
    progress : callable, optional
        ``progress(done, max_points)``.

    Returns
    -------
    points : list
        In continuation order.
    folds : list of float
        Speeds where the branch turns, m/s.
    stop : str
        "max_points", "step_too_small", "speed_range" or "amplitude_max".
    notes : list of str
    """
    wv = weights
    pts_y = [first, second]
    notes: list[str] = []
    points = [make_point(y) for y in pts_y]
    t_prev = (pts_y[1] - pts_y[0]) * wv
    t_prev /= np.linalg.norm(t_prev)
    ds = step
    y = pts_y[1]
    stop = "max_points"
    folds: list[float] = []
    while len(points) < max_points:
        t = _tangent(prob, y, t_prev / wv) * 1.0
        tw = t * wv
        tw /= np.linalg.norm(tw)
        if tw @ t_prev < 0:
            tw = -tw
        t_scaled = tw / wv  # step in unknowns for unit scaled arclength
        accepted = False
        while ds >= 1e-5:
            y_pred = y + ds * t_scaled
            row = tw * wv
            y_new, it, ok = augmented_newton(prob, y_pred, row, row @ y_pred, tol, 12)
            if ok and y_new[prob.hb.size + 1] > 0:
                accepted = True
                break
            ds *= 0.5
        if not accepted:
            stop = "step_too_small"
            notes.append(f"continuation stopped: no convergence with step {ds:.1e}")
            break
        dy = (y_new - y) * wv
        t_new = dy / np.linalg.norm(dy)
        y, t_prev = y_new, t_new
        pt = make_point(y)
        points.append(pt)
        if len(points) >= 3:
            fold = _fold_between(points[-3:])
            if fold is not None:
                folds.append(fold)
        if progress is not None:
            progress(len(points), max_points)
        if it <= 4:
            ds = min(step_max, 1.5 * ds)
        elif it > 8:
            ds *= 0.5
        if pt.speed_m_s > speed_max or pt.speed_m_s < speed_min:
            stop = "speed_range"
            break
        if pt.rms_tip_w_over_l > amplitude_max:
            stop = "amplitude_max"
            break
    return points, folds, stop, notes


def _fold_between(last: list[_Point]) -> float | None:
    """Fold speed if the speed turns at the middle of three branch points, else None.

    The vertex of the parabola through (amplitude, speed) of the three points (the amplitude
    is monotonic through a fold in speed).
    """
    u = [p.speed_m_s for p in last]
    a = [p.rms_tip_w_over_l for p in last]
    if (u[1] - u[0]) * (u[2] - u[1]) >= 0:
        return None
    coef = np.polyfit(a, u, 2)
    if coef[0] == 0 or len(set(a)) < 3:
        return float(u[1])
    a_v = -coef[1] / (2 * coef[0])
    if not min(a) <= a_v <= max(a):
        return float(u[1])
    return float(np.polyval(coef, a_v))
