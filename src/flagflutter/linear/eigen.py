"""Aeroelastic eigenvalues of the structural branches, tracked in flow speed.

The coupled discrete-time system (z L2 + L1) x = 0 has one eigenvalue per aerodynamic state plus
2 n structural ones. Eliminating the aerodynamic states gives the exact nonlinear eigenproblem
of structural size (see :meth:`~flagflutter.linear.system.DiscreteSystem.structural_matrix`)

    F(z) theta = 0,   F(z) = z D2 + D1 + (z C2 + C1) (z A2 + A1)^{-1} (z E2 + E1),

whose roots are exactly the coupled eigenvalues that are not aerodynamic poles. Each
structural branch is followed from its in-vacuo value by Newton's method on det F(z), with the
step -1 / trace(F^{-1} dF/dz) (no determinant is formed), and continued in speed with linear
extrapolation. Dense eigen-solves of the whole pencil are kept for verification
(:func:`dense_growth_rate`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.linear.system import DiscreteSystem

__all__ = ["BranchRoot", "newton_root", "in_vacuo_guesses", "track_branches", "dense_growth_rate"]

SystemAt = Callable[[float], DiscreteSystem]


@dataclass(frozen=True)
class BranchRoot:
    """A converged structural root of F(z) theta = 0.

    Attributes
    ----------
    z : complex
        Discrete-time eigenvalue.
    s : complex
        Continuous-time eigenvalue ln(z) / dt, 1/s.
    theta : ndarray, complex, shape (2n,)
        Right null vector (qdot, q) of F(z), unit 2-norm.
    iterations : int
    """

    z: complex
    s: complex
    theta: NDArray[np.complex128]
    iterations: int


def newton_root(
    system: DiscreteSystem, z0: complex, *, tol: float = 1e-11, max_iter: int = 50
) -> BranchRoot:
    """Converge a root of det F(z) from the guess ``z0`` by Newton's method.

    Parameters
    ----------
    system : DiscreteSystem
    z0 : complex
        Initial guess of the discrete-time eigenvalue.
    tol : float
        Stop when |dz| < tol * |z|.
    max_iter : int

    Returns
    -------
    BranchRoot

    Raises
    ------
    RuntimeError
        If Newton's method does not converge.
    """
    z = complex(z0)
    for it in range(1, max_iter + 1):
        f, df = system.structural_matrix_and_derivative(z)
        try:
            tr = np.trace(np.linalg.solve(f, df))
        except np.linalg.LinAlgError:  # F(z) exactly singular: z is a root to round-off
            tr = np.inf
        if tr == 0 or np.isnan(tr):
            raise RuntimeError(f"Newton on det F(z) broke down at z = {z}")
        dz = -1.0 / tr
        # damp steps larger than a tenth of the distance to the origin (keeps ln z defined)
        lim = 0.1 * abs(z)
        if abs(dz) > lim:
            dz *= lim / abs(dz)
        z += dz
        if abs(dz) < tol * abs(z):
            f = system.structural_matrix(z)
            _, _, vh = np.linalg.svd(f)
            theta = np.conj(vh[-1])
            return BranchRoot(z=z, s=complex(np.log(z) / system.dt), theta=theta, iterations=it)
    raise RuntimeError(f"Newton on det F(z) did not converge from z0 = {z0}")


def in_vacuo_guesses(omega: NDArray, zeta: float, time_scale: float, dt: float) -> NDArray:
    """Discrete-time (Tustin) eigenvalues of the damped structure alone, upper half-plane.

    s_k = omega_k / tau (-zeta + i sqrt(1 - zeta^2)); z_k = (1 + s dt / 2) / (1 - s dt / 2).
    """
    s = np.asarray(omega) / time_scale * (-zeta + 1j * math.sqrt(1.0 - zeta**2))
    return (1.0 + 0.5 * s * dt) / (1.0 - 0.5 * s * dt)


def _upper(root: BranchRoot) -> BranchRoot:
    """The member of the conjugate pair in the upper half-plane (the system is real)."""
    if root.s.imag >= 0.0:
        return root
    return BranchRoot(z=np.conj(root.z), s=np.conj(root.s), theta=np.conj(root.theta),
                      iterations=root.iterations)


def _distinct(new: NDArray) -> bool:
    """No two branches converged to the same root."""
    if len(new) < 2:
        return True
    gap = np.abs(new[:, None] - new[None, :])
    np.fill_diagonal(gap, np.inf)
    return bool(np.all(gap >= 1e-7 * np.maximum(np.abs(new), 1e-12)[:, None]))


def _small_move(prev: NDArray, new: NDArray, rel_step: float) -> bool:
    """Every branch moved by less than ``rel_step`` of its size."""
    return bool(np.all(np.abs(new - prev) <= rel_step * np.maximum(np.abs(prev), 1e-12)))


def track_branches(
    system_at: SystemAt,
    speeds: NDArray,
    z_start: NDArray,
    *,
    tol: float = 1e-11,
    rel_step: float = 0.08,
    max_halvings: int = 10,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[NDArray[np.complex128], list[list[BranchRoot]]]:
    """Follow structural branches over increasing speeds, with step control.

    Between two reporting speeds the continuation takes substeps, halved until every branch
    moves by less than ``rel_step`` of its magnitude from the previous root (predicted by
    secant extrapolation in s) and no two branches collapse onto one root. Roots are kept in
    the upper half-plane. Where a complex pair meets the real axis the roots move like a
    square root of the speed; after ``max_halvings`` refinements a step is accepted if only the
    move is large. If the branches cannot be kept apart, the tracking stops and the remaining
    rows are NaN (the caller reports it).

    Parameters
    ----------
    system_at : callable
        ``system_at(U)`` returns the system at speed U (anything with ``dt`` and
        ``structural_matrix_and_derivative``).
    speeds : ndarray, shape (k,)
        Increasing speeds at which the branches are reported, m/s.
    z_start : ndarray, shape (b,)
        Guesses of the discrete-time eigenvalues at ``speeds[0]``.
    rel_step : float
        Largest accepted relative change of a root over one substep.
    max_halvings : int
        Substep refinements allowed per interval before giving up.
    progress : callable, optional
        Called as ``progress(done, total)`` after each reporting speed.

    Returns
    -------
    s : ndarray, complex, shape (k, b)
        Continuous-time eigenvalues, 1/s.
    roots : list of list of BranchRoot
        ``roots[i][j]``: branch j at speed i.

    """
    speeds = np.asarray(speeds, dtype=float)
    sys0 = system_at(float(speeds[0]))
    row = [_upper(newton_root(sys0, g, tol=tol)) for g in np.asarray(z_start, dtype=complex)]
    s_prev = np.array([r.s for r in row])
    hist_u, hist_s = [float(speeds[0])], [s_prev]
    s_out = np.zeros((len(speeds), len(row)), dtype=complex)
    s_out[0] = s_prev
    roots: list[list[BranchRoot]] = [row]
    if progress is not None:
        progress(1, len(speeds))
    lost = False
    for i in range(1, len(speeds)):
        u_target = float(speeds[i])
        u = hist_u[-1]
        h = u_target - u
        halvings = 0
        while u < u_target and not lost:
            step = min(h, u_target - u)
            u_new = u + step
            if len(hist_u) >= 2:  # secant predictor in s
                w = step / (hist_u[-1] - hist_u[-2])
                pred = hist_s[-1] + w * (hist_s[-1] - hist_s[-2])
            else:
                pred = hist_s[-1]
            sysu = system_at(u_new)
            try:
                cand = [_upper(newton_root(sysu, np.exp(p * sysu.dt), tol=tol)) for p in pred]
                s_new = np.array([r.s for r in cand])
                distinct = _distinct(s_new)
                ok = distinct and _small_move(hist_s[-1], s_new, rel_step)
            except RuntimeError:
                distinct = ok = False
            if not ok:
                halvings += 1
                if halvings <= max_halvings:
                    h = step / 2.0
                    continue
                if not distinct:
                    lost = True
                    break
            halvings = max(halvings - 1, 0)
            h = 2.0 * step  # let the substep grow back after a hard spot
            u = u_new
            hist_u.append(u)
            hist_s.append(s_new)
            row = cand
        if lost:
            s_out[i:] = np.nan
            break
        s_out[i] = hist_s[-1]
        roots.append(row)
        if progress is not None:
            progress(i + 1, len(speeds))
    return s_out, roots


def dense_growth_rate(system: DiscreteSystem) -> tuple[float, complex]:
    """Largest real part over *all* eigenvalues of the pencil, by a dense eigen-solve.

    Returns
    -------
    growth : float
        max Re(s), 1/s.
    s : complex
        The eigenvalue that attains it.
    """
    s = system.continuous(system.eigenvalues())
    s = s[np.isfinite(s)]
    k = int(np.argmax(s.real))
    return float(s[k].real), complex(s[k])
