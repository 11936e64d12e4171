"""Newton-Picard shooting: periodic orbits of a march whose monodromy map has a small range
(issue 15).

The period map of the 3D large-amplitude march (:mod:`flagflutter.large_amplitude.periodic3d`)
has a monodromy matrix M of low rank: on the 20 x 3 lattice at 30 m/s, 8 singular values above
1e-5 of 328 (the largest 533, the ninth 4e-6). Whatever the state, a period forgets all but a
few directions: the wake's rows are shed off its end, the lattice's circulations are slaved to
the plate. Newton-Krylov stalls on that map (very far from normal), and a dense Jacobian costs
one march a column (1086 on the paper's lattice). Newton-Picard (Lust, Roose, Spence &
Champneys 1998, SIAM J. Sci. Comput. 19, 1188; Sanchez & Net 2010 for the shooting variant)
uses the low rank instead:

* **The subspace.** V (n x m, orthonormal) spans the range of M, found by a randomised range
  finder (Halko, Martinsson & Tropp 2011, SIAM Rev. 53, Alg. 4.1): Y = M Omega for m random (or
  previous) directions, V = orth(Y); then W = M V (m more products). The range of M is an
  invariant subspace (M maps everything into it), so it holds every multiplier that is not
  zero, and P M = (I - V V^T) M ~ 0 (to sigma_{m+1}, the first singular value left out).
* **The Newton step** for P(z, lam) - z = -r with the conditions z_c = const (c in ``held``;
  as many as the parameters lam, e.g. the phase with T, or the phase and the amplitude with
  (T, U)): write dz = V dy + dq with dq in the complement. Its projection, with P M = 0, gives
  dq = P r + P g dlam exactly (g = dP/dlam, one march a parameter: "Picard" with no iteration
  needed because the complement's map is zero); the projection on V and the conditions give an
  (m + p) system for (dy, dlam), with V^T M dq from 1 + p more products. A Newton step costs
  2 + 2 p marches, independent of n.
* **Reuse.** V and W are kept while Newton contracts by ``refresh`` a step (chord Newton),
  rebuilt otherwise; a basis from a nearby solve (the previous point of a branch) seeds the
  range finder (one subspace iteration).
* **Floquet multipliers**: the eigenvalues of V^T M V (m x m) at the orbit, with W rebuilt
  there: all the multipliers that are not ~0 (the others are below sigma_{m+1}). The check
  that m is large enough: ``info["tail"]``, the smallest singular value of Y relative to the
  largest (the range is captured when it is far below the tolerance).

Everything is in scaled units (z = x / s, lam scaled by a reference); the march enters as
``flow(z, lam) -> z`` after one period.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flagflutter.errors import InputError

__all__ = ["NewtonPicardResult", "ScaledFlow", "newton_picard", "projected_multipliers"]

Array = NDArray[np.float64]
ScaledFlow = Callable[[Array, Array], Array]


@dataclass
class NewtonPicardResult:
    """A solution of P(z, lam) = z with ``held`` components fixed.

    Attributes
    ----------
    z : ndarray, shape (n,)
        The state at t = 0 (scaled).
    lam : ndarray, shape (p,)
        The parameters (scaled).
    residual : float
        max |P(z, lam) - z| (scaled max-norm).
    converged : bool
    history : list of float
        The residual at the start and after each Newton step.
    basis, image : ndarray, shape (n, m), or None
        V and W = M V, the last built (at ``basis_at``; W rebuilt at the solution when
        ``multipliers`` were asked for; None if none was built, or W stale after a rejected
        basis).
    basis_at : str
        "solution" or "iterate".
    marches : int
        Evaluations of the period map.
    builds : int
        Bases built.
    tail : float
        sigma_min / sigma_max of the last range finder's Y (small: the range captured).
    wall_s : float
    """

    z: Array
    lam: Array
    residual: float
    converged: bool
    history: list[float]
    basis: Array | None = field(repr=False)
    image: Array | None = field(repr=False)
    basis_at: str = "iterate"
    marches: int = 0
    builds: int = 0
    tail: float = float("nan")
    wall_s: float = 0.0


def projected_multipliers(basis: Array, image: Array, tangent: Array | None = None) -> dict:
    """Floquet multipliers from the projected monodromy V^T M V (largest modulus first), the
    phase multiplier with its distance from 1, and ``stable`` (all others inside the unit
    circle).

    The phase multiplier is the one whose eigenvector V y is most nearly parallel to
    ``tangent`` (the orbit's direction at t = 0, e.g. one step's change of the state, in the
    basis's scaled units), or, without it, the one nearest 1. Near a Hopf point the amplitude's
    multiplier is within 1e-3 of 1 too, and "nearest 1" can take the wrong one (measured: 0.9988
    and 1.0012 at a_1 = 0.005 on 60 x 5).
    """
    vals, vecs = np.linalg.eig(basis.T @ image)
    order = np.argsort(-np.abs(vals))
    vals, vecs = vals[order], vecs[:, order]
    if tangent is not None and np.linalg.norm(tangent) > 0:
        full = basis @ vecs
        cos = np.abs(np.conj(full).T @ tangent) / (np.linalg.norm(full, axis=0)
                                                   * np.linalg.norm(tangent))
        i1 = int(np.argmax(cos))
        alignment = float(cos[i1])
    else:
        i1 = int(np.argmin(np.abs(vals - 1.0)))
        alignment = float("nan")
    others = np.delete(vals, i1)
    return {"multipliers": vals, "moduli": np.abs(vals),
            "nearest_to_one": (complex(vals[i1]), float(abs(vals[i1] - 1.0))),
            "phase_index": i1, "phase_alignment": alignment,
            "stable": bool(np.all(np.abs(others) < 1.0)),
            "max_multiplier": float(np.max(np.abs(others))) if others.size else 0.0}


def newton_picard(
    flow: ScaledFlow,
    z0: Array,
    lam0: Sequence[float],
    *,
    held: Sequence[int],
    subspace: int = 16,
    zero: Array | None = None,
    basis: Array | None = None,
    tol: float = 1e-8,
    fd_step: float = 1e-6,
    max_newton: int = 10,
    refresh: float = 0.2,
    multipliers: bool = False,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> NewtonPicardResult:
    """Solve P(z, lam) = z, z[held] = z0[held], by Newton-Picard on the range of M.

    Parameters
    ----------
    flow : callable
        ``flow(z, lam)``: the scaled state after one period; raises on failure.
    z0 : ndarray, shape (n,)
        Initial guess, scaled, its ``held`` components at their fixed values.
    lam0 : sequence of float, length p
        Initial parameters, scaled to order 1 (their difference step is ``fd_step``).
    held : sequence of int, length p
        The components held (the phase condition; the amplitude in a continuation).
    subspace : int
        m, the range finder's size (more than M's rank: a few more than the multipliers
        that matter).
    zero : ndarray of bool, optional
        Components the march does not read (their directions are left out of Omega).
    basis : ndarray, shape (n, m'), optional
        A basis from a nearby solve, to seed the range finder.
    tol : float
        On the scaled max-norm of P(z, lam) - z.
    fd_step : float
        Difference step (unit directions; the march's error / fd_step is the products' noise).
    max_newton : int
    refresh : float
        A step that does not reduce the residual by this factor triggers a rebuild.
    multipliers : bool
        Rebuild W at the solution (m marches), so that :func:`projected_multipliers` of
        ``basis`` and ``image`` are the orbit's.
    seed : int
        Of Omega.
    progress : callable, optional
        Gets a line per Newton step.

    Returns
    -------
    NewtonPicardResult
    """
    t0 = time.perf_counter()
    z = np.array(z0, dtype=float)
    lam = np.array(lam0, dtype=float).ravel()
    held = np.asarray(held, dtype=int).ravel()
    n, p = z.size, lam.size
    if held.size != p:
        raise InputError(f"held: needs one held component per parameter ({p}), "
                         f"got {held.size}")
    if not 1 <= subspace < n:
        raise InputError(f"subspace: must be in [1, {n - 1}] (got {subspace})")
    readable = np.ones(n, bool) if zero is None else ~np.asarray(zero, bool)
    rng = np.random.default_rng(seed)
    count = [0]

    def march(zz: Array, ll: Array) -> Array:
        count[0] += 1
        out = flow(zz, ll)
        if not np.all(np.isfinite(out)):
            raise FloatingPointError("the march returned non-finite values")
        return out

    def product(v: Array, base: Array, zz: Array) -> Array:
        """M v by a forward difference along v (any size)."""
        nv = float(np.linalg.norm(v))
        if nv == 0.0:
            return np.zeros(n)
        eps = fd_step / nv
        return (march(zz + eps * v, lam) - base) / eps

    def build(zz: Array, base: Array, seed_basis: Array | None) -> tuple[Array, Array, float]:
        if seed_basis is None:
            omega = rng.standard_normal((n, subspace))
        else:
            extra = subspace - seed_basis.shape[1]
            omega = seed_basis.copy() if extra <= 0 else np.column_stack(
                [seed_basis, rng.standard_normal((n, extra))])
            omega = omega[:, :subspace]
        omega[~readable] = 0.0
        omega, _ = np.linalg.qr(omega)
        y = np.column_stack([product(omega[:, j], base, zz) for j in range(subspace)])
        v, _ = np.linalg.qr(y)
        sv = np.linalg.svd(y, compute_uv=False)
        tail = float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0
        w = np.column_stack([product(v[:, j], base, zz) for j in range(subspace)])
        return v, w, tail

    base = march(z, lam)
    r = base - z
    history = [float(np.max(np.abs(r)))]
    if progress is not None:
        progress(f"newton-picard 0: residual {history[0]:.3e}, lam {lam}")
    v = w = None
    builds, tail = 0, float("nan")
    fresh = False
    basis_at = "iterate"
    for it in range(max_newton):
        if history[-1] <= tol:
            break
        if v is None:
            v, w, tail = build(z, base, basis)
            basis = v
            builds += 1
            fresh = True
        # the parameters' columns g = dP/dlam
        g = np.empty((n, p))
        for j in range(p):
            lp = lam.copy()
            lp[j] += fd_step
            count[0] += 1
            g[:, j] = (flow(z, lp) - base) / fd_step
        q_r = r - v @ (v.T @ r)
        q_g = g - v @ (v.T @ g)
        mq_r = product(q_r, base, z)
        mq_g = np.empty((n, p))
        for j in range(p):
            mq_g[:, j] = product(q_g[:, j], base, z)
        m = v.shape[1]
        a = np.zeros((m + p, m + p))
        rhs = np.zeros(m + p)
        a[:m, :m] = v.T @ w - np.eye(m)
        a[:m, m:] = v.T @ mq_g + v.T @ g
        rhs[:m] = -(v.T @ r) - v.T @ mq_r
        a[m:, :m] = v[held]
        a[m:, m:] = q_g[held]
        rhs[m:] = -q_r[held]
        sol = np.linalg.lstsq(a, rhs, rcond=None)[0]
        dy, dlam = sol[:m], sol[m:]
        dz = v @ dy + q_r + q_g @ dlam
        dz[held] = 0.0
        step = 1.0
        accepted = False
        for _ in range(4):
            zt, lt = z + step * dz, lam + step * dlam
            try:
                bt = march(zt, lt)
            except (ArithmeticError, InputError, RuntimeError, np.linalg.LinAlgError):
                step *= 0.5
                continue
            rt = bt - zt
            res = float(np.max(np.abs(rt)))
            if res < history[-1]:
                accepted = True
                break
            step *= 0.5
        if progress is not None:
            progress(f"newton-picard {it + 1}: residual "
                     f"{res if accepted else float('nan'):.3e} (step {step:g}), "
                     f"marches {count[0]}, bases {builds}")
        if not accepted:
            if fresh:
                break  # no decrease even with a fresh basis: give up
            v = None  # stale basis: rebuild and retry
            continue
        contraction = res / history[-1]
        z, lam, base, r = zt, lt, bt, rt
        history.append(res)
        fresh = False
        if contraction > refresh and history[-1] > tol:
            v = None
    if multipliers:
        if v is None:
            v, w, tail = build(z, base, basis)
            builds += 1
        else:
            w = np.column_stack([product(v[:, j], base, z) for j in range(v.shape[1])])
        basis_at = "solution"
    elif v is None:  # converged at once, or the loop ended on a rebuild request
        v, w = basis, None
    return NewtonPicardResult(z=z, lam=lam, residual=history[-1],
                              converged=history[-1] <= tol, history=history, basis=v,
                              image=w, basis_at=basis_at, marches=count[0], builds=builds,
                              tail=tail, wall_s=time.perf_counter() - t0)
