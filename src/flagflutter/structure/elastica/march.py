"""Implicit midpoint time integration of the exact elastica in canonical variables.

The Hamiltonian of :class:`flagflutter.structure.elastica.plate.Elastica` is
``H(a, p) = 1/2 p^T M(a)^-1 p + 1/2 a^T K a`` with ``p = M(a) adot``. The implicit midpoint rule
in ``(a, p)`` (Hairer, Lubich & Wanner 2006, *Geometric Numerical Integration*, Sec. VI.3),

    a1 = a0 + h v_m,                          v_m = M(a_m)^-1 p_m,
    p1 = p0 - h [K a_m - dT/da(a_m, v_m) + C v_m - Q(t_m, a_m, v_m)],
    a_m = (a0 + a1) / 2,   p_m = (p0 + p1) / 2,

is symplectic and symmetric: undamped and unforced, the energy error stays bounded, of order
``h^2``, with no drift (a quadratic Hamiltonian would be conserved exactly; this one is not
quadratic, the kinetic metric depends on ``a``). Eliminating ``a1`` and ``p1`` leaves ``n``
equations in the midpoint velocity ``v_m``,

    R(v_m) = 2 M(a_m) v_m - 2 p0 + h [K a_m - dT/da(a_m, v_m) + C v_m - Q] = 0,
    a_m = a0 + h v_m / 2,

solved by Newton's method with a finite-difference Jacobian ``dR/dv_m`` formed once per step
(chord iterations; measured 3-3.5 iterations per step at w_tip = 0.5 L, h = 0.005 -- keeping
the Jacobian over several steps costs more iterations than it saves).
``dT/da`` at fixed velocity is :meth:`Elastica.kinetic_gradient`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError
from flagflutter.structure.elastica.plate import Elastica

__all__ = ["ElasticaMarch", "march_elastica"]

FloatArray = NDArray[np.float64]
Force = Callable[[float, FloatArray, FloatArray], FloatArray]


@dataclass(frozen=True, eq=False)
class ElasticaMarch:
    """Time history of the elastica (nondimensional).

    Attributes
    ----------
    t : ndarray, shape (K + 1,)
        Times, in ``tau = sqrt(m_p L^4 / D)``.
    a, adot : ndarray, shape (K + 1, n)
        Coordinates and velocities.
    energy : ndarray, shape (K + 1,)
        ``T + V`` in ``D / L`` per unit width.
    iterations : int
        Newton iterations over all steps.
    """

    t: FloatArray
    a: FloatArray
    adot: FloatArray
    energy: FloatArray
    iterations: int

    def to_dict(self) -> dict:
        """Plain ``dict`` of lists (JSON-ready)."""
        return {
            "t": self.t.tolist(),
            "a": self.a.tolist(),
            "adot": self.adot.tolist(),
            "energy": self.energy.tolist(),
            "iterations": self.iterations,
        }


def march_elastica(
    model: Elastica,
    a0: ArrayLike,
    adot0: ArrayLike,
    dt: float,
    steps: int,
    *,
    damping: ArrayLike | None = None,
    force: Force | None = None,
    tol: float = 1e-13,
    max_iter: int = 30,
) -> ElasticaMarch:
    """Integrate ``M(a) addot + h(a, adot) + C adot + K a = Q`` by the implicit midpoint rule.

    Parameters
    ----------
    model : Elastica
    a0, adot0 : array_like, shape (n,)
        Initial coordinates and velocities.
    dt : float
        Nondimensional step ``h = dt_dim / tau`` (> 0).
    steps : int
        Number of steps (>= 1).
    damping : array_like, shape (n, n), optional
        Linear damping matrix ``C`` (nondimensional), e.g. ``diag(2 zeta_i omega_i)``.
    force : callable, optional
        ``force(t, a, adot) -> Q``, shape (n,), evaluated at the midpoint (e.g. from
        :meth:`Elastica.generalised_force`).
    tol : float
        Newton tolerance on ``|dv_m|`` relative to ``max(1, |v_m|)``.
    max_iter : int
        Newton iterations per step before the step is refused.

    Returns
    -------
    ElasticaMarch
    """
    if not (math.isfinite(dt) and dt > 0.0):
        raise InputError(f"dt: must be a finite number > 0 (got {dt})", field="dt")
    if int(steps) < 1:
        raise InputError(f"steps: must be >= 1 (got {steps})", field="steps")
    n = model.n_modes
    a = np.array(model._check(a0), dtype=float)
    v = np.array(model._check(adot0, "adot0"), dtype=float)
    cmat = np.zeros((n, n)) if damping is None else np.asarray(damping, dtype=float)
    if cmat.shape != (n, n):
        raise InputError(f"damping: shape must be ({n}, {n}) (got {cmat.shape})", "damping")
    h = float(dt)
    kmat = model.stiffness

    def residual(vm: FloatArray, a_start: FloatArray, p_start: FloatArray, t_mid: float):
        am = a_start + 0.5 * h * vm
        res = 2.0 * model.mass_matrix(am) @ vm - 2.0 * p_start
        res += h * (kmat @ am - model.kinetic_gradient(am, vm) + cmat @ vm)
        if force is not None:
            res -= h * np.asarray(force(t_mid, am, vm), dtype=float)
        return res

    def energy(aa: FloatArray, vv: FloatArray) -> float:
        kin, pot = model.energy(aa, vv)
        return kin + pot

    ts = np.arange(int(steps) + 1) * h
    out_a = np.empty((ts.size, n))
    out_v = np.empty((ts.size, n))
    out_e = np.empty(ts.size)
    out_a[0], out_v[0], out_e[0] = a, v, energy(a, v)
    p = model.mass_matrix(a) @ v
    vm_prev = v.copy()
    iters = 0

    def fd_jacobian(vm: FloatArray, r0: FloatArray, t_mid: float) -> FloatArray:
        out = np.empty((n, n))
        for j in range(n):
            dv = 1e-7 * max(1.0, abs(vm[j]))
            vp = vm.copy()
            vp[j] += dv
            out[:, j] = (residual(vp, a, p, t_mid) - r0) / dv
        return out

    for k in range(int(steps)):
        t_mid = ts[k] + 0.5 * h
        vm = 2.0 * v - vm_prev if k > 0 else v.copy()  # extrapolated guess
        res = residual(vm, a, p, t_mid)
        jac = fd_jacobian(vm, res, t_mid)
        count = 0
        while True:
            step = np.linalg.solve(jac, -res)
            vm = vm + step
            iters += 1
            count += 1
            if np.linalg.norm(step) <= tol * max(1.0, np.linalg.norm(vm)):
                break
            res = residual(vm, a, p, t_mid)
            if count >= max_iter:
                raise RuntimeError(f"march_elastica: Newton failed at t = {ts[k]:.6g}; reduce dt")
        a_mid = a + 0.5 * h * vm
        p_mid = model.mass_matrix(a_mid) @ vm
        a = a + h * vm
        p = 2.0 * p_mid - p
        vm_prev = vm
        v = np.linalg.solve(model.mass_matrix(a), p)
        out_a[k + 1], out_v[k + 1], out_e[k + 1] = a, v, energy(a, v)
    return ElasticaMarch(ts, out_a, out_v, out_e, iters)
