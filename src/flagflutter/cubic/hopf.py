"""The Hopf (flutter) point of the cubic model and its first Lyapunov coefficient.

Beyond the paper.

Hopf normal form: with right and left null vectors v, w of F(z_h; U_h) (the flutter analysis's
eliminated matrix at z_h = exp(i omega_h dt), :class:`~flagflutter.cubic.harmonic_balance.
HarmonicBalance`) and the first harmonic A^3 n1 of the cubic terms for X_1 = A v (A the
trailing-edge amplitude, w/L), the branch of limit cycles leaves the Hopf point as
U = U_h + mu2 A^2, omega = omega_h + nu2 A^2 with
mu2 w^H F_U v + nu2 w^H F_omega v = -w^H n1 (cubic terms only: no quadratic corrections).
With the growth rate slope d Re(s)/dU the first Lyapunov coefficient of the amplitude equation
dA/dt = Re(ds/dU)(U - U_h) A + l1 A^3 is l1 = -mu2 Re(ds/dU): negative is supercritical.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.cubic.harmonic_balance import HarmonicBalance

__all__ = ["HopfNormalForm", "hopf_normal_form"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HopfNormalForm:
    """Leading-order behaviour of the branch at the Hopf point.

    Attributes
    ----------
    speed_m_s, frequency_hz : float
        Hopf (flutter) point.
    growth_rate_slope : float
        d Re(s) / dU of the critical eigenvalue, 1/(s m/s) = 1/m.
    speed_coefficient : float
        mu2 in U = U_h + mu2 A^2 (A = trailing-edge amplitude w/L), m/s.
    frequency_coefficient : float
        nu2 in f = f_h + nu2 A^2, Hz.
    lyapunov_coefficient : float
        l1 = -mu2 Re(ds/dU), 1/s (A in w/L): < 0 supercritical, > 0 subcritical.
    """

    speed_m_s: float
    frequency_hz: float
    growth_rate_slope: float
    speed_coefficient: float
    frequency_coefficient: float
    lyapunov_coefficient: float

    @property
    def criticality(self) -> str:
        return "supercritical" if self.lyapunov_coefficient < 0 else "subcritical"

    def to_dict(self) -> dict:
        return {
            "speed_m_s": self.speed_m_s,
            "frequency_hz": self.frequency_hz,
            "growth_rate_slope_per_m": self.growth_rate_slope,
            "speed_coefficient_m_s": self.speed_coefficient,
            "frequency_coefficient_hz": self.frequency_coefficient,
            "lyapunov_coefficient_per_s": self.lyapunov_coefficient,
            "criticality": self.criticality,
        }


def hopf_normal_form(
    hb: HarmonicBalance,
    system_at: Callable[[float], object],
    speed: float,
    omega: float,
    vector: NDArray[np.complex128],
    tip: Array,
    *,
    tol: float = 1e-12,
) -> tuple[HopfNormalForm, float, float, NDArray[np.complex128]]:
    """Refine the Hopf point and compute the branch's leading-order coefficients.

    Parameters
    ----------
    hb : HarmonicBalance
        Any H (only the first harmonic is used).
    system_at : callable
        U -> linear system with ``dt`` and ``structural_matrix(z)``.
    speed, omega : float
        Estimate of the Hopf point, m/s and rad/s.
    vector : ndarray, complex, shape (2n,)
        Estimate of the flutter eigenvector (qdot, q).
    tip : ndarray, shape (n,)
        phi_i(1).

    Returns
    -------
    normal_form : HopfNormalForm
    speed, omega : float
        Refined Hopf point.
    v : ndarray, complex, shape (2n,)
        Right null vector with tip . v_q = 1.
    """
    n = hb.n
    tau = hb.time_scale

    def fmat(u: float, om: float) -> NDArray[np.complex128]:
        s = system_at(u)
        return s.structural_matrix(complex(np.exp(1j * om * s.dt))) / (s.dt / tau)

    # Newton on F v = 0, tip . v_q = 1, unknowns (v, U, omega)
    v = np.asarray(vector, dtype=complex) / (tip @ vector[n:])
    u, om = float(speed), float(omega)
    for _ in range(40):
        f = fmat(u, om)
        du, dw = 1e-6 * u, 1e-6 * om
        fu = (fmat(u + du, om) - fmat(u - du, om)) / (2 * du)
        fw = (fmat(u, om + dw) - fmat(u, om - dw)) / (2 * dw)
        res = np.concatenate([f @ v, [tip @ v[n:] - 1.0]])
        jac = np.zeros((2 * n + 1, 2 * n + 2), dtype=complex)
        jac[: 2 * n, : 2 * n] = f
        jac[: 2 * n, 2 * n] = fu @ v
        jac[: 2 * n, 2 * n + 1] = fw @ v
        jac[2 * n, n: 2 * n] = tip
        # real unknowns (Re v, Im v, U, omega); real equations (Re, Im)
        jr = np.block([
            [jac[:, : 2 * n].real, -jac[:, : 2 * n].imag, jac[:, 2 * n:].real],
            [jac[:, : 2 * n].imag, jac[:, : 2 * n].real, jac[:, 2 * n:].imag],
        ])
        rr = np.concatenate([res.real, res.imag])
        d = np.linalg.lstsq(jr, -rr, rcond=None)[0]
        v = v + d[: 2 * n] + 1j * d[2 * n: 4 * n]
        u += d[4 * n]
        om += d[4 * n + 1]
        if np.max(np.abs(d)) <= tol * max(1.0, np.max(np.abs(v))) and abs(d[4 * n]) < 1e-9 * u:
            break
    f = fmat(u, om)
    du, dw = 1e-6 * u, 1e-6 * om
    fu = (fmat(u + du, om) - fmat(u - du, om)) / (2 * du)
    fw = (fmat(u, om + dw) - fmat(u, om - dw)) / (2 * dw)
    # left null vector: smallest singular vector of F^H
    _, _, vh = np.linalg.svd(f.conj().T)
    w = vh[-1].conj()
    # first harmonic of the cubic terms for X_1 = v (A = 1), from the AFT with amplitude eps
    eps = 1e-4
    size = hb.basis.size
    coeffs = np.zeros((2 * n, size))
    coeffs[:, 1], coeffs[:, 2] = (eps * v).real, -(eps * v).imag
    s = system_at(u)
    gc, _ = hb.nonlinear(coeffs, om, s.dt)
    n1 = (gc[:, 1] - 1j * gc[:, 2]) / eps**3 / (s.dt / tau)
    n1 = np.concatenate([n1, np.zeros(n)])
    a_u, a_w, b = w.conj() @ fu @ v, w.conj() @ fw @ v, -(w.conj() @ n1)
    m = np.array([[a_u.real, a_w.real], [a_u.imag, a_w.imag]])
    mu2, nu2 = np.linalg.solve(m, [b.real, b.imag])
    # growth-rate slope: F(e^{s dt}; U) v = 0 -> ds/dU = -(w^H F_U v) / (w^H F_s v), F_s = -i F_w
    ds_du = -a_u / (-1j * a_w)
    l1 = -mu2 * ds_du.real
    nf = HopfNormalForm(
        speed_m_s=u,
        frequency_hz=om / (2 * math.pi),
        growth_rate_slope=float(ds_du.real),
        speed_coefficient=float(mu2),
        frequency_coefficient=float(nu2 / (2 * math.pi)),
        lyapunov_coefficient=float(l1),
    )
    return nf, u, om, v
