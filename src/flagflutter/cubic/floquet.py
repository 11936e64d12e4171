"""Floquet stability of harmonic-balance limit cycles by Hill's method (beyond the paper).

The limit cycles are those of :class:`~flagflutter.cubic.harmonic_balance.HarmonicBalance` (the
discrete-time model of :mod:`flagflutter.cubic.march`, its state theta = (qdot, q) and its
coefficient layout).

Stability (Hill's method, discrete form): a perturbation mu^k sum_m p_m e^{i m omega t_k}
(m = -H..H) of the linearised step gives the generalised eigenproblem
sum_m [(mu z_m L2 + L1) delta_jm + (mu z_m J'_{j-m} + J0_{j-m}) rows_v] p_m = 0, with J', J0 the
Fourier coefficients of dg/dtheta_{k+1}, dg/dtheta_k along the orbit. The per-period Floquet
multipliers are rho = exp(sigma P), sigma = ln(mu)/dt; one of them is exactly 1 (phase).

Two ways to the multipliers:

* :func:`hill_multipliers`: every multiplier at once, from the dense eigenproblem on a
  state-space system (the ROM, the structure alone, or the full model with its whole
  aerodynamic state);
* :func:`structural_hill`, :func:`refine_multiplier`, :func:`amplitude_multiplier`: the Hill
  matrix with the aerodynamics eliminated, T(mu) p = 0 (exact for any aerodynamic size), and
  Newton or secant iterations for one multiplier at a time, followed along a branch by
  :class:`MultiplierTracker` from seeds (:func:`hill_vector_of_orbit`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.cubic.harmonic_balance import HarmonicBalance, LinearOperator
from flagflutter.cubic.hopf import HopfNormalForm
from flagflutter.linear.flutter import FlutterResult

__all__ = [
    "MultiplierTracker",
    "amplitude_multiplier",
    "HillError",
    "hill_multipliers",
    "hill_vector_of_orbit",
    "refine_multiplier",
    "structural_hill",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class HillError(ArithmeticError):
    """Hill's method could not resolve the Floquet multipliers of a limit cycle."""


def hill_multipliers(
    hb: HarmonicBalance,
    coeffs: Array,
    omega: float,
    system,
) -> tuple[CArray, CArray, int]:
    """Floquet multipliers of a limit cycle by Hill's method on a state-space system.

    Parameters
    ----------
    hb : HarmonicBalance
    coeffs : ndarray, shape (2n, 2H+1)
        The limit cycle.
    omega : float
        rad/s.
    system : DiscreteSystem
        A state-space system (``pencil()``) with the same dt as the HB solution: the ROM, the
        structure alone, or the full model (then the Hill problem has (2H+1)(na+2n) unknowns).

    Returns
    -------
    rho : ndarray, complex, shape (k,)
        Per-period multipliers exp(sigma P), one per Floquet exponent, sorted by decreasing
        modulus. Of the 2H+1 copies sigma + i m omega of each exponent in the Hill problem the
        one whose eigenvector is centred on harmonic 0 is kept.
    sigma : ndarray, complex, shape (k,)
        Floquet exponents, 1/s.
    trivial : int
        Index in ``rho`` of the phase multiplier (eigenvector closest to d theta / d phi).
    """
    n, big_h = hb.n, hb.harmonics
    dt = system.dt
    l2, l1 = system.pencil()
    na = system.n_aero
    m = na + 2 * n
    orders = np.arange(-big_h, big_h + 1)
    nh = len(orders)
    z = np.exp(1j * orders * omega * dt)
    jn, j0 = hb.local_jacobians(coeffs, omega, dt)
    a_big = np.zeros((nh * m, nh * m), dtype=complex)
    b_big = np.zeros((nh * m, nh * m), dtype=complex)
    for jj in range(nh):
        blk = slice(jj * m, (jj + 1) * m)
        a_big[blk, blk] += l1
        b_big[blk, blk] += z[jj] * l2
        r0 = jj * m + na
        for mm in range(nh):
            lag = orders[jj] - orders[mm] + 2 * big_h
            c0 = mm * m + na
            a_big[r0:r0 + n, c0:c0 + 2 * n] += j0[lag]
            b_big[r0:r0 + n, c0:c0 + 2 * n] += z[mm] * jn[lag]
    mu, vec = sla.eig(-a_big, b_big)
    ok = np.isfinite(mu) & (np.abs(mu) > 1e-300)
    mu, vec = mu[ok], vec[:, ok]
    # structural part of each eigenvector by harmonic: weights (nh, k)
    vs = vec.reshape(nh, m, -1)[:, na:, :]
    w = np.sum(np.abs(vs) ** 2, axis=1)
    centre = (orders @ w) / np.sum(w, axis=0)
    keep = (centre > -0.5) & (centre <= 0.5)
    if not np.any(keep):  # the copies could not be told apart (seen: the bare flag's ROM)
        raise HillError("no Floquet exponent's eigenvector is centred on harmonic 0: Hill's "
                        "method could not separate the copies of the exponents")
    mu, vs = mu[keep], vs[:, :, keep]
    sigma = np.log(mu.astype(complex)) / dt
    period = 2.0 * math.pi / omega
    rho = np.exp(sigma * period)
    # the phase mode: p_m = i m X_m (complex harmonics of d theta / d phi)
    x = hb.basis.complex_harmonics(coeffs)  # (2n, H+1), x(phi) = Re sum X_j e^{ij phi}
    t = np.zeros((nh, 2 * n), dtype=complex)
    for jj, o in enumerate(orders):
        if o > 0:
            t[jj] = 0.5j * o * x[:, o]
        elif o < 0:
            t[jj] = np.conj(0.5j * (-o) * x[:, -o])
    tv = t.reshape(-1)
    vv = vs.reshape(nh * 2 * n, -1)
    align = np.abs(tv.conj() @ vv) / (np.linalg.norm(tv) * np.linalg.norm(vv, axis=0) + 1e-300)
    order = np.argsort(-np.abs(rho))
    rho, sigma, align = rho[order], sigma[order], align[order]
    trivial = int(np.argmax(align))
    return rho, sigma, trivial


def structural_hill(
    hb: HarmonicBalance, coeffs: Array, omega: float, system, mu: complex
) -> tuple[CArray, CArray]:
    """Hill matrix with the aerodynamics eliminated, T(mu), and dT/dmu.

    For a perturbation mu^k sum_m p_m e^{i m omega t_k} (m = -H..H, p_m structural, shape 2n),
    block (j, m) of T is delta_jm F(mu z_j) + [J0_{j-m} + mu z_m J'_{j-m}; 0]: the exact
    aerodynamics of ``system`` (full model, ROM or condensed) enters through F. Its roots
    mu are the per-step Floquet multipliers (those of the aerodynamic states excepted).

    Returns
    -------
    t, dt_dmu : ndarray, complex, shape (2n (2H+1), 2n (2H+1))
    """
    n, big_h = hb.n, hb.harmonics
    orders = np.arange(-big_h, big_h + 1)
    nh = len(orders)
    z = np.exp(1j * orders * omega * system.dt)
    jn, j0 = hb.local_jacobians(coeffs, omega, system.dt)
    m2 = 2 * n
    t = np.zeros((nh * m2, nh * m2), dtype=complex)
    dt_ = np.zeros_like(t)
    for jj in range(nh):
        f, df = _f_and_derivative(system, complex(mu * z[jj]))
        blk = slice(jj * m2, (jj + 1) * m2)
        t[blk, blk] += f
        dt_[blk, blk] += z[jj] * df
        r0 = jj * m2
        for mm in range(nh):
            lag = orders[jj] - orders[mm] + 2 * big_h
            c0 = mm * m2
            t[r0:r0 + n, c0:c0 + m2] += j0[lag] + mu * z[mm] * jn[lag]
            dt_[r0:r0 + n, c0:c0 + m2] += z[mm] * jn[lag]
    return t, dt_


def _f_and_derivative(system, z: complex) -> tuple[CArray, CArray]:
    if getattr(system, "n_aero", 1) == 0:
        return z * system.d2 + system.d1, system.d2.astype(complex)
    return system.structural_matrix_and_derivative(z)


def refine_multiplier(
    hb: HarmonicBalance,
    coeffs: Array,
    omega: float,
    system,
    mu0: complex,
    p0: CArray,
    *,
    tol: float = 1e-12,
    max_iter: int = 30,
) -> tuple[complex, CArray, bool]:
    """Newton on T(mu) p = 0, p0^H p = 1 from (mu0, p0): one Floquet multiplier per step.

    Returns (mu, p, converged).
    """
    p = np.asarray(p0, dtype=complex) / np.vdot(p0, p0)
    c = np.asarray(p0, dtype=complex)
    mu = complex(mu0)
    size = p.size
    for _ in range(max_iter):
        t, dt_ = structural_hill(hb, coeffs, omega, system, mu)
        jac = np.zeros((size + 1, size + 1), dtype=complex)
        jac[:size, :size] = t
        jac[:size, size] = dt_ @ p
        jac[size, :size] = c.conj()
        res = np.concatenate([t @ p, [np.vdot(c, p) - 1.0]])
        try:
            d = np.linalg.solve(jac, -res)
        except np.linalg.LinAlgError:
            return mu, p, False
        p = p + d[:size]
        mu = mu + d[size]
        if not np.isfinite(mu):
            return mu, p, False
        if abs(d[size]) <= tol * max(1.0, abs(mu)):
            return mu, p, True
    return mu, p, False


def hill_vector_of_orbit(hb: HarmonicBalance, coeffs: Array, derivative: bool) -> CArray:
    """Complex Hill vector (m = -H..H) of the orbit (amplitude direction) or of d/dphi (phase).

    Returns shape (2n (2H+1),).
    """
    big_h = hb.harmonics
    x = hb.basis.complex_harmonics(coeffs)
    orders = np.arange(-big_h, big_h + 1)
    out = np.zeros((len(orders), coeffs.shape[0]), dtype=complex)
    for jj, o in enumerate(orders):
        fac = 0.5j * abs(o) if derivative else 0.5
        if o > 0:
            out[jj] = fac * x[:, o]
        elif o < 0:
            out[jj] = np.conj(fac * x[:, -o])
        elif not derivative:
            out[jj] = x[:, 0]
    return out.reshape(-1)


def amplitude_multiplier(
    hb: HarmonicBalance,
    coeffs: Array,
    omega: float,
    system: LinearOperator,
    lam0: float,
    *,
    tol: float = 1e-10,
    max_iter: int = 40,
) -> tuple[float, bool]:
    """The real Floquet exponent per period, lambda = ln rho, of the amplitude mode.

    Roots of det J(mu) for real mu = exp(lambda dt / P) (:meth:`HarmonicBalance.
    hill_jacobian_real`), with the phase root mu = 1 divided out:
    f(lambda) = det J(mu(lambda)) / lambda, by the secant method from ``lam0``.

    Returns (lambda, converged); rho = exp(lambda), stable if lambda < 0.
    """
    period = 2.0 * math.pi / omega
    steps = period / system.dt

    def f(lam: float) -> tuple[float, float]:
        sign, logdet = np.linalg.slogdet(hb.hill_jacobian_real(coeffs, omega, system,
                                                                 math.exp(lam / steps)))
        return float(sign), float(logdet) - math.log(abs(lam))

    ref = None

    def g(lam: float) -> float:
        nonlocal ref
        sgn, val = f(lam)
        if ref is None:
            ref = val
        return sgn * math.copysign(1.0, lam) * math.exp(val - ref)

    x0 = float(lam0) if abs(lam0) > 1e-12 else -1e-9
    x1 = x0 * 1.01 + math.copysign(1e-10, x0)
    g0, g1 = g(x0), g(x1)
    for _ in range(max_iter):
        if g1 == g0:
            return x1, False
        x2 = x1 - g1 * (x1 - x0) / (g1 - g0)
        if abs(x2 - x1) <= tol * max(1e-3, abs(x2)):
            return x2, True
        x0, g0 = x1, g1
        x1, g1 = x2, g(x2)
    return x1, False


class MultiplierTracker:
    """Floquet multipliers of the full model followed along the branch (structural Hill).

    The Hill problem with the aerodynamics eliminated, T(mu) p = 0
    (:func:`~flagflutter.cubic.harmonic_balance.structural_hill`), is solved by Newton's
    method for the phase multiplier (the check, exactly 1), the amplitude multiplier (seeded at
    the first point by the normal form, sigma = 2 l1 A^2) and one multiplier of each
    non-critical structural branch (seeded by its linear eigenvalue at the Hopf point); each
    later point starts from the previous one. The aerodynamic (wake) multipliers are not
    followed: they are those of the linear wake, far inside the unit circle.
    """

    def __init__(self, hb: HarmonicBalance, nf: HopfNormalForm, flutter: FlutterResult,
                 system_at: Callable[[float], object], tip: Array) -> None:
        self.hb, self.nf, self.flutter, self.system_at, self.tip = hb, nf, flutter, system_at, tip
        self.roots: list[tuple[complex, NDArray]] | None = None

    def _seeds(self, c: Array, om: float, system) -> list[tuple[complex, NDArray]]:
        hb, n = self.hb, self.hb.n
        dt = system.dt
        nh = 2 * hb.harmonics + 1
        amp = float(np.hypot(*(self.tip @ c[n:, 1:3])))
        seeds = [
            (1.0 + 0j, hill_vector_of_orbit(hb, c, derivative=True)),
            (complex(np.exp(2 * self.nf.lyapunov_coefficient * amp**2 * dt)),
             hill_vector_of_orbit(hb, c, derivative=False)),
        ]
        fl = self.flutter
        u_h = self.nf.speed_m_s
        for b in range(n):
            if b == fl.critical_branch:
                continue
            s_lin = complex(np.interp(u_h, fl.speeds, fl.eigenvalues[:, b].real)
                            + 1j * np.interp(u_h, fl.speeds, fl.eigenvalues[:, b].imag))
            z = np.exp(s_lin * dt)
            f = system.structural_matrix(complex(z))
            vec = np.linalg.svd(f)[2][-1].conj()
            p = np.zeros((nh, 2 * n), dtype=complex)
            p[hb.harmonics] = vec
            seeds.append((complex(z), p.reshape(-1)))
        return seeds

    def update(self, c: Array, om: float, system) -> tuple[float, float]:
        seeds = self.roots if self.roots is not None else self._seeds(c, om, system)
        steps_per_period = 2 * math.pi / om / system.dt
        new, rho = [], []
        for k, (mu0, p0) in enumerate(seeds):
            if k == 1:  # the amplitude mode: real, next to the phase root
                lam0 = float(np.log(abs(mu0)) * steps_per_period)
                lam, ok = amplitude_multiplier(self.hb, c, om, system, lam0)
                if not ok:
                    lam = lam0
                mu = complex(math.exp(lam / steps_per_period))
                new.append((mu, p0))
                rho.append(math.exp(lam))
                continue
            mu, p, ok = refine_multiplier(self.hb, c, om, system, mu0, p0)
            if not ok:
                mu, p = mu0, p0
            new.append((mu, p))
            rho.append(np.exp(np.log(complex(mu)) * steps_per_period))
        self.roots = new
        err = float(abs(rho[0] - 1.0))
        return float(max(abs(r) for r in rho[1:])), err
