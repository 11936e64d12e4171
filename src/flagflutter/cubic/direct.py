"""The direct time-marching algorithm of the paper (Eq. 24 solved whole at every step).

This is the "standard discrete time algorithm" of Section 4.2.2, kept as the reference that the
fast march (:mod:`.march`, :mod:`.split`) is measured and checked against. At every step the
whole coupled matrix of Eq. 24,

    [[A, -E], [C2, D2 + dM]] x^{t+1} + [[B, 0], [C1, D1]] x^t = [0, -F_N]^{t+1/2},

is assembled (aerodynamic and structural unknowns together, x = (Gamma, theta)) and solved:
first linearly (the nonlinear terms of the step frozen at zero: the predictor), then by Newton's
method on the whole system, each iteration assembling the coupled Jacobian

    J = [[A, -E], [C2, D2 + dg/dtheta']]

(the nonlinear velocity-row terms g and their derivatives from
:meth:`~flagflutter.structure.cubic_terms.NonlinearTerms.step_residual`, model notes 2.7) and
factoring it with a dense LU. Nothing is precomputed or reused between steps or iterations:
the paper notes that "the mass matrix ... is not constant ... and thus one must invert this
matrix at each time step", which is what makes the full model "very costly". The stopping rule
is the fast march's: max |update of theta'| <= tol * max(1, max |theta'|).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flagflutter.linear.system import DiscreteSystem
from flagflutter.structure.cubic_terms import NonlinearTerms

__all__ = ["DirectResult", "direct_march"]


class DirectResult:
    """States of the direct march at every step (plain container).

    Attributes
    ----------
    t : ndarray, shape (k + 1,)
        s.
    q, qdot : ndarray, shape (k + 1, n)
    aero : ndarray, shape (k + 1, na)
        Aerodynamic states.
    newton_iterations : int
        Largest number of Newton iterations in one step.
    """

    def __init__(self, t, q, qdot, aero, newton_iterations):
        self.t, self.q, self.qdot, self.aero = t, q, qdot, aero
        self.newton_iterations = newton_iterations

    def to_dict(self) -> dict:
        return {"steps": len(self.t) - 1, "newton_iterations": self.newton_iterations}


def _coupled(system: DiscreteSystem, jac: NDArray | None) -> NDArray:
    """[[A2, -E2], [C2, D2 (+ jac on the velocity rows)]], assembled afresh."""
    d2 = system.d2.copy()
    if jac is not None:
        n = system.n_struct // 2
        d2[:n] += jac
    return np.block([[system.a2, -system.e2], [system.c2, d2]])


def direct_march(
    system: DiscreteSystem,
    nonlinear: NonlinearTerms | None,
    theta0: NDArray,
    steps: int,
    *,
    time_scale: float,
    aero0: NDArray | None = None,
    tol: float = 1e-11,
    max_iter: int = 25,
) -> DirectResult:
    """March ``steps`` steps by solving the whole coupled system (Eq. 24) at every step.

    Parameters
    ----------
    system : DiscreteSystem
        Linear blocks at one speed (full model or ROM).
    nonlinear : NonlinearTerms or None
    theta0 : ndarray, shape (2n,)
        Initial (qdot, q), nondimensional.
    steps : int
        Number of steps of dt = ``system.dt``.
    time_scale : float
        tau, s.
    aero0 : ndarray, shape (na,), optional
    tol, max_iter
        Newton's stopping rule (as in :func:`flagflutter.cubic.march.march`).

    Returns
    -------
    DirectResult

    Raises
    ------
    FloatingPointError
        If Newton's method does not converge.
    """
    na, n2 = system.n_aero, system.n_struct
    n = n2 // 2
    h = system.dt / time_scale
    l1 = np.block([[system.a1, -system.e1], [system.c1, system.d1]])
    x = np.concatenate([np.zeros(na) if aero0 is None else np.asarray(aero0, float),
                        np.asarray(theta0, float)])
    xs = np.empty((steps + 1, na + n2))
    xs[0] = x
    active = nonlinear is not None and nonlinear.active
    max_it = 0
    for k in range(1, steps + 1):
        rhs = -l1 @ x
        xn = np.linalg.solve(_coupled(system, None), rhs)  # linear predictor
        it = 0
        if active:
            theta = x[na:]
            for it in range(1, max_iter + 1):  # noqa: B007 - the count is reported
                g, jac = nonlinear.step_residual(xn[na:], theta, h)
                l2 = _coupled(system, None)
                r = l2 @ xn - rhs
                r[na:na + n] += g
                d = np.linalg.solve(_coupled(system, jac), r)
                xn = xn - d
                if np.max(np.abs(d[na:])) <= tol * max(1.0, np.max(np.abs(xn[na:]))):
                    break
            else:
                raise FloatingPointError(f"Newton's method did not converge at step {k}")
        max_it = max(max_it, it)
        x = xn
        xs[k] = x
    return DirectResult(
        t=np.arange(steps + 1) * system.dt,
        q=xs[:, na + n:],
        qdot=xs[:, na:na + n],
        aero=xs[:, :na],
        newton_iterations=max_it,
    )
