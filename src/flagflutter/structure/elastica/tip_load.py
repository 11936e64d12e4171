"""Classical elastica of a cantilever under a dead transverse tip load (reference solutions).

Moment balance of the inextensible, unshearable cantilever (Euler; Bisshopp & Drucker 1945,
Frisch-Fay 1962 ch. 3), nondimensional with ``alpha = P L^2 / D``:

    theta'' = -alpha cos theta,   theta(0) = 0,   theta'(1) = 0.

A first integral gives ``theta'^2 = 2 alpha (sin theta_1 - sin theta)`` with ``theta_1`` the tip
rotation. With ``k^2 = (1 + sin theta_1) / 2`` and ``1 + sin theta = 2 k^2 sin^2 phi``
(Bisshopp & Drucker 1945, Eqs. 7-12):

    sqrt(alpha) = K(k) - F(k, phi_0),                 sin phi_0 = 1 / (k sqrt 2),
    x_tip / L   = sqrt(2 (2 k^2 - 1) / alpha),
    w_tip / L   = 1 - 2 (E(k) - E(k, phi_0)) / sqrt(alpha),

``F, E`` the incomplete elliptic integrals of the first and second kind (parameter ``m = k^2``).
:func:`tip_load_elliptic` solves this for ``theta_1``; :func:`tip_load_bvp` integrates the
boundary-value problem numerically (``scipy.integrate.solve_bvp``) as a second, independent
route. Both are references for :func:`flagflutter.structure.elastica.plate.static_tip_load`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq
from scipy.special import ellipeinc, ellipkinc

from flagflutter.errors import InputError

__all__ = ["TipLoadElastica", "tip_load_bvp", "tip_load_elliptic"]


@dataclass(frozen=True)
class TipLoadElastica:
    """Tip of the classical cantilever elastica (nondimensional).

    Attributes
    ----------
    alpha : float
        ``P L^2 / D``.
    tip_x, tip_w : float
        ``x(1) / L`` (horizontal projection) and ``w(1) / L`` (transverse deflection).
    tip_angle : float
        ``theta(1)``, rad.
    """

    alpha: float
    tip_x: float
    tip_w: float
    tip_angle: float

    def to_dict(self) -> dict[str, float]:
        """Plain ``dict`` (JSON-ready)."""
        return asdict(self)


def _check_alpha(alpha: float) -> float:
    if not (math.isfinite(alpha) and 0.0 < alpha <= 1000.0):
        raise InputError(f"alpha: must be in (0, 1000] (got {alpha})", field="alpha")
    return float(alpha)


def tip_load_elliptic(alpha: float) -> TipLoadElastica:
    """Closed-form (elliptic-integral) elastica under a dead transverse tip load.

    Parameters
    ----------
    alpha : float
        ``P L^2 / D`` in ``(0, 1000]``.

    Returns
    -------
    TipLoadElastica
        Accurate to ~1e-14 (Brent root on ``theta_1`` with ``xtol = 1e-15``).
    """
    alpha = _check_alpha(alpha)

    def parts(theta1: float) -> tuple[float, float, float]:
        m = 0.5 * (1.0 + math.sin(theta1))
        phi0 = math.asin(min(1.0, 1.0 / math.sqrt(2.0 * m)))
        f = float(ellipkinc(0.5 * math.pi, m) - ellipkinc(phi0, m))
        e = float(ellipeinc(0.5 * math.pi, m) - ellipeinc(phi0, m))
        return m, f, e

    theta1 = brentq(lambda t: parts(t)[1] - math.sqrt(alpha), 1e-12, 0.5 * math.pi - 1e-12,
                    xtol=1e-15, rtol=4 * np.finfo(float).eps)  # fmt: skip
    m, _, e = parts(theta1)
    return TipLoadElastica(
        alpha=alpha,
        tip_x=math.sqrt(2.0 * (2.0 * m - 1.0) / alpha),
        tip_w=1.0 - 2.0 * e / math.sqrt(alpha),
        tip_angle=float(theta1),
    )


def tip_load_bvp(alpha: float, nodes: int = 201, tol: float = 1e-10) -> TipLoadElastica:
    """Elastica by collocation of ``theta'' = -alpha cos theta`` with ``x, w`` integrated along.

    State ``(theta, theta', x, w)``, boundary conditions ``theta(0) = x(0) = w(0) = 0``,
    ``theta'(1) = 0``; the initial guess is the linear solution ``theta = alpha (s - s^2 / 2)``
    continued in ``alpha`` when ``alpha > 2``.

    Parameters
    ----------
    alpha : float
        ``P L^2 / D`` in ``(0, 1000]``.
    nodes : int
        Initial mesh size.
    tol : float
        ``solve_bvp`` residual tolerance.

    Returns
    -------
    TipLoadElastica
    """
    alpha = _check_alpha(alpha)
    s = np.linspace(0.0, 1.0, nodes)

    def rhs(_s: np.ndarray, y: np.ndarray, load: float) -> np.ndarray:
        return np.vstack([y[1], -load * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])])

    def bc(y0: np.ndarray, y1: np.ndarray) -> np.ndarray:
        return np.array([y0[0], y1[1], y0[2], y0[3]])

    y = np.zeros((4, s.size))
    loads = np.geomspace(min(alpha, 2.0), alpha, max(1, math.ceil(math.log2(alpha / 2.0)) + 1))
    if alpha <= 2.0:
        loads = np.array([alpha])
    y[0] = loads[0] * (s - 0.5 * s * s)
    y[1] = loads[0] * (1.0 - s)
    y[2], y[3] = s, loads[0] * (s**2 / 2 - s**3 / 6)
    for load in loads:
        sol = solve_bvp(lambda t, yy, ld=load: rhs(t, yy, ld), bc, s, y, tol=tol,
                        max_nodes=100000)  # fmt: skip
        if not sol.success:  # pragma: no cover
            raise RuntimeError(f"tip_load_bvp: solve_bvp failed at alpha = {load}: {sol.message}")
        s, y = sol.x, sol.y
    return TipLoadElastica(alpha=alpha, tip_x=float(y[2, -1]), tip_w=float(y[3, -1]),
                           tip_angle=float(y[0, -1]))  # fmt: skip
