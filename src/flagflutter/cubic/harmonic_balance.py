"""Harmonic balance of the discrete-time nonlinear aeroelastic system (beyond the paper).

The time march (:mod:`flagflutter.cubic.march`) advances, at every step k,

    (z D2 + D1) theta + (z C2 + C1) a + [g_k; 0] = 0,    (z A2 + A1) a = (z E2 + E1) theta,

(z the one-step shift), with the nonlinear velocity-row terms of the implicit midpoint step
(model notes 2.7, :mod:`flagflutter.structure.cubic_terms`)

    g_k = dM(q~) dv + h [F_K(q~) + F_M(q~, v~)],
    q~ = (q_{k+1} + q_k)/2,  v~ = (v_{k+1} + v_k)/2,  dv = v_{k+1} - v_k,  h = dt / tau.

A limit cycle of frequency omega is a sequence theta_k = theta(t_k) sampled from a periodic
function theta(t) = Re sum_j X_j exp(i j omega t) (the period need not be a whole number of
steps). Each harmonic then sees the one-step shift as z_j = exp(i j omega dt), so the linear part
of harmonic j is exactly the flutter analysis's eliminated matrix F(z_j) (aerodynamics included,
full model or ROM, no reduction), and the harmonic balance equations are

    F(z_j) X_j + [G_j; 0] = 0,   j = 0 .. H,

with G_j the j-th harmonic of g_k. g is evaluated by alternating frequency-time (AFT) on N >= 4H+1
samples of the period, on the shifted signals q~ = Re sum (z_j + 1)/2 X_j e^{ij phi} etc. (cubic
terms of H harmonics reach 3H, so N > 4H leaves harmonics 0..H alias-free and the truncated
equations exactly phase-shift invariant). The residual is exact to the discrete model: the
only approximation is the truncation at H harmonics.

Coefficient layout. A real periodic signal is stored as 2H+1 reals
``[c0, c1, s1, c2, s2, ..., cH, sH]`` with x(phi) = c0 + sum_j (c_j cos j phi + s_j sin j phi); its
complex harmonic is X_j = c_j - i s_j. The structural state theta = (qdot, q) has coefficients of
shape (2n, 2H+1); qdot is d q / d(t/tau) (nondimensional), q in units of L.

Stability (Hill's method, discrete form): a perturbation mu^k sum_m p_m e^{i m omega t_k}
(m = -H..H) of the linearised step gives the generalised eigenproblem
sum_m [(mu z_m L2 + L1) delta_jm + (mu z_m J'_{j-m} + J0_{j-m}) rows_v] p_m = 0, with J', J0 the
Fourier coefficients of dg/dtheta_{k+1}, dg/dtheta_k along the orbit. The per-period Floquet
multipliers are rho = exp(sigma P), sigma = ln(mu)/dt; one of them is exactly 1 (phase).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.structure.cubic_terms import Nonlinearity
from flagflutter.structure.tensors import StructuralTensors

__all__ = [
    "FourierBasis",
    "HarmonicBalance",
    "LinearOperator",
    "hill_multipliers",
    "tip_rms",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class LinearOperator(Protocol):
    """What the harmonic balance needs of a linear system at one speed."""

    dt: float

    def structural_matrix(self, z: complex) -> CArray: ...


@dataclass(frozen=True)
class FourierBasis:
    """Real Fourier basis of H harmonics sampled at N equally spaced phases.

    Attributes
    ----------
    harmonics : int
        H >= 1.
    samples : int
        N; default 4H + 4 rounded up to a multiple of 4 (alias-free for cubic terms).
    """

    harmonics: int
    samples: int = 0

    def __post_init__(self) -> None:
        if self.harmonics < 1:
            raise ValueError(f"harmonics: must be >= 1 (got {self.harmonics})")
        if self.samples == 0:
            object.__setattr__(self, "samples", 4 * self.harmonics + 4)
        if self.samples < 4 * self.harmonics + 1:
            raise ValueError(f"samples: must be >= 4 H + 1 = {4 * self.harmonics + 1}")

    @property
    def size(self) -> int:
        """2H + 1 real coefficients per signal."""
        return 2 * self.harmonics + 1

    @cached_property
    def phases(self) -> Array:
        return 2.0 * np.pi * np.arange(self.samples) / self.samples

    @cached_property
    def synthesis(self) -> Array:
        """E, shape (N, 2H+1): samples = E @ coefficients."""
        phi = self.phases
        cols = [np.ones_like(phi)]
        for j in range(1, self.harmonics + 1):
            cols += [np.cos(j * phi), np.sin(j * phi)]
        return np.column_stack(cols)

    @cached_property
    def analysis(self) -> Array:
        """P, shape (2H+1, N): coefficients = P @ samples (exact for harmonics <= N/2 - 1)."""
        e = self.synthesis
        w = np.full(self.size, 2.0 / self.samples)
        w[0] = 1.0 / self.samples
        return (e * w).T

    def shift_matrix(self, factors: CArray) -> Array:
        """Real (2H+1)x(2H+1) matrix multiplying harmonic j by the complex ``factors[j]``.

        factors : shape (H+1,), factor of harmonic 0..H (factor 0 must be real).
        """
        w = np.zeros((self.size, self.size))
        w[0, 0] = factors[0].real
        for j in range(1, self.harmonics + 1):
            fr, fi = factors[j].real, factors[j].imag
            a, b = 2 * j - 1, 2 * j
            w[a, a], w[a, b] = fr, fi
            w[b, a], w[b, b] = -fi, fr
        return w

    def complex_harmonics(self, coeffs: Array) -> CArray:
        """X_j (j = 0..H) of real coefficients (..., 2H+1) -> (..., H+1)."""
        out = np.empty(coeffs.shape[:-1] + (self.harmonics + 1,), dtype=complex)
        out[..., 0] = coeffs[..., 0]
        out[..., 1:] = coeffs[..., 1::2] - 1j * coeffs[..., 2::2]
        return out

    def real_coefficients(self, harmonics: CArray) -> Array:
        """Inverse of :meth:`complex_harmonics`."""
        out = np.empty(harmonics.shape[:-1] + (self.size,))
        out[..., 0] = harmonics[..., 0].real
        out[..., 1::2] = harmonics[..., 1:].real
        out[..., 2::2] = -harmonics[..., 1:].imag
        return out


def tip_rms(coeffs_q: Array, tip: Array) -> float:
    """R.m.s. over a period of the trailing-edge deflection w(L)/L.

    coeffs_q : (n, 2H+1) real coefficients of q; tip : (n,) phi_i(1).
    """
    c = tip @ coeffs_q
    return float(math.sqrt(c[0] ** 2 + 0.5 * np.sum(c[1:] ** 2)))


@dataclass(frozen=True)
class _Local:
    """Nonlinear terms and Jacobians at the samples of one orbit."""

    g: Array  # (n, N)
    dq: Array  # (n, n, N) d g / d q~
    dv: Array  # (n, n, N) d g / d v~
    ddv: Array  # (n, n, N) d g / d dv


def _local_terms(
    tensors: StructuralTensors, variant: Nonlinearity, h: float, q: Array, v: Array, dv: Array
) -> _Local:
    """g = dM(q) dv + h [F_K(q) + F_M(q, v)] and its partials at N samples (columns)."""
    n, ns = q.shape
    g = np.zeros((n, ns))
    jq = np.zeros((n, n, ns))
    jv = np.zeros((n, n, ns))
    jdv = np.zeros((n, n, ns))
    if variant.stiffness:
        k = tensors.stiffness
        kq = np.einsum("ikrs,rt,st->ikt", k, q, q)  # sum_rs K_ikrs q_r q_s
        g += h * np.einsum("ikt,kt->it", kq, q)
        jq += 3.0 * h * kq  # K fully symmetric
    if variant.inertia:
        m = tensors.inertia
        dmat = np.einsum("inrs,nt,rt->ist", m, q, q)  # dM(q)_is = sum_nr M_inrs q_n q_r
        mvv = np.einsum("ikrs,rt,st->ikt", m, v, v)  # sum_rs M_ikrs v_r v_s
        g += np.einsum("ist,st->it", dmat, dv) + h * np.einsum("ikt,kt->it", mvv, q)
        jdv += dmat
        jq += np.einsum("ikrs,rt,st->ikt", m, q, dv) + np.einsum("irks,rt,st->ikt", m, q, dv)
        jq += h * mvv
        jv += h * (np.einsum("inks,nt,st->ikt", m, q, v) + np.einsum("insk,nt,st->ikt", m, q, v))
    return _Local(g, jq, jv, jdv)


@dataclass(frozen=True)
class HarmonicBalance:
    """Harmonic-balance equations of one structural variant with H harmonics.

    Parameters
    ----------
    tensors : StructuralTensors
    variant : Nonlinearity
    harmonics : int
        H, harmonics 0..H retained (even ones included; they vanish by symmetry of the cubic
        terms but are solved for, not assumed).
    time_scale : float
        tau, s (h = dt / tau).
    """

    tensors: StructuralTensors
    variant: Nonlinearity
    harmonics: int
    time_scale: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "variant", Nonlinearity(self.variant))

    @cached_property
    def basis(self) -> FourierBasis:
        return FourierBasis(self.harmonics)

    @property
    def n(self) -> int:
        return self.tensors.n_modes

    @property
    def size(self) -> int:
        """Real unknowns of theta: 2n (2H+1)."""
        return 2 * self.n * self.basis.size

    def _shifts(self, omega: float, dt: float) -> tuple[CArray, Array, Array]:
        """z_j and the real shift matrices of (z+1)/2 and (z-1)."""
        z = np.exp(1j * np.arange(self.harmonics + 1) * omega * dt)
        b = self.basis
        return z, b.shift_matrix((z + 1.0) / 2.0), b.shift_matrix(z - 1.0)

    def nonlinear(self, coeffs: Array, omega: float, dt: float) -> tuple[Array, Array]:
        """Harmonics of g and their Jacobian.

        Parameters
        ----------
        coeffs : ndarray, shape (2n, 2H+1)
            Real coefficients of theta = (qdot, q).
        omega : float
            rad/s.
        dt : float
            Step, s.

        Returns
        -------
        gc : ndarray, shape (n, 2H+1)
        jac : ndarray, shape (n, 2H+1, 2n, 2H+1)
            d gc / d coeffs.
        """
        n, b = self.n, self.basis
        size = b.size
        jac = np.zeros((n, size, 2 * n, size))
        if self.variant is Nonlinearity.NONE:
            return np.zeros((n, size)), jac
        h = dt / self.time_scale
        _, w_mid, w_diff = self._shifts(omega, dt)
        e, p = b.synthesis, b.analysis
        vc, qc = coeffs[:n], coeffs[n:]
        em, ed = e @ w_mid, e @ w_diff  # samples per coefficient: x(phi_s) = em @ c
        q = qc @ em.T
        v = vc @ em.T
        dv = vc @ ed.T
        loc = _local_terms(self.tensors, self.variant, h, q, v, dv)
        gc = loc.g @ p.T
        # d gc[i, a] / d c[k, b] = sum_s P[a, s] J[i, k, s] X[s, b]
        jac[:, :, n:, :] = np.einsum("as,iks,sb->iakb", p, loc.dq, em)
        jac[:, :, :n, :] = np.einsum("as,iks,sb->iakb", p, loc.dv, em) + np.einsum(
            "as,iks,sb->iakb", p, loc.ddv, ed
        )
        return gc, jac

    def linear_blocks(self, system: LinearOperator, omega: float) -> list[CArray]:
        """F(z_j), j = 0..H, each (2n, 2n) complex."""
        z = np.exp(1j * np.arange(self.harmonics + 1) * omega * system.dt)
        return [np.asarray(system.structural_matrix(complex(zj))) for zj in z]

    def residual(
        self, coeffs: Array, omega: float, system: LinearOperator, *, jacobian: bool = True
    ) -> tuple[Array, Array | None]:
        """Residual of the HB equations divided by h, and its Jacobian in ``coeffs``.

        Returns
        -------
        r : ndarray, shape (2n, 2H+1)
        jac : ndarray, shape (2n (2H+1), 2n (2H+1)) or None
        """
        n, b = self.n, self.basis
        size = b.size
        h = system.dt / self.time_scale
        blocks = self.linear_blocks(system, omega)
        x = b.complex_harmonics(coeffs)  # (2n, H+1)
        lin = np.stack([blocks[j] @ x[:, j] for j in range(self.harmonics + 1)], axis=1)
        r = b.real_coefficients(lin)
        gc, gjac = self.nonlinear(coeffs, omega, system.dt)
        r[:n] += gc
        r /= h
        if not jacobian:
            return r, None
        jac = np.zeros((2 * n, size, 2 * n, size))
        jac[:n] += gjac
        jac[:, 0, :, 0] += blocks[0].real
        for j in range(1, self.harmonics + 1):
            fr, fi = blocks[j].real, blocks[j].imag
            a, bb = 2 * j - 1, 2 * j
            jac[:, a, :, a] += fr
            jac[:, a, :, bb] += fi
            jac[:, bb, :, a] -= fi
            jac[:, bb, :, bb] += fr
        return r, jac.reshape(self.size, self.size) / h

    def hill_jacobian_real(
        self, coeffs: Array, omega: float, system: LinearOperator, mu: float
    ) -> Array:
        """Real Hill matrix for a real per-step multiplier ``mu`` (cos/sin basis), / h.

        A perturbation mu^k dtheta(phi_k) with dtheta real periodic (H harmonics) solves the
        linearised step iff this matrix annihilates its coefficients; at mu = 1 it is the
        Jacobian of :meth:`residual` (whose null vector d theta / d phi is the phase mode).

        Returns
        -------
        ndarray, shape (2n (2H+1), 2n (2H+1))
        """
        n, b = self.n, self.basis
        size = b.size
        h = system.dt / self.time_scale
        z = np.exp(1j * np.arange(self.harmonics + 1) * omega * system.dt)
        jac = np.zeros((2 * n, size, 2 * n, size))
        f0 = np.asarray(system.structural_matrix(complex(mu)))
        jac[:, 0, :, 0] += f0.real
        for j in range(1, self.harmonics + 1):
            f = np.asarray(system.structural_matrix(complex(mu * z[j])))
            fr, fi = f.real, f.imag
            a, bb = 2 * j - 1, 2 * j
            jac[:, a, :, a] += fr
            jac[:, a, :, bb] += fi
            jac[:, bb, :, a] -= fi
            jac[:, bb, :, bb] += fr
        if self.variant is not Nonlinearity.NONE:
            _, w_mid, w_diff = self._shifts(omega, system.dt)
            e, p = b.synthesis, b.analysis
            em, ed = e @ w_mid, e @ w_diff
            vc, qc = coeffs[:n], coeffs[n:]
            loc = _local_terms(self.tensors, self.variant, h, qc @ em.T, vc @ em.T, vc @ ed.T)
            pm = e @ b.shift_matrix((mu * z + 1.0) / 2.0)
            pd = e @ b.shift_matrix(mu * z - 1.0)
            jac[:n, :, n:, :] += np.einsum("as,iks,sb->iakb", p, loc.dq, pm)
            jac[:n, :, :n, :] += np.einsum("as,iks,sb->iakb", p, loc.dv, pm) + np.einsum(
                "as,iks,sb->iakb", p, loc.ddv, pd
            )
        return jac.reshape(self.size, self.size) / h

    def local_jacobians(
        self, coeffs: Array, omega: float, dt: float
    ) -> tuple[CArray, CArray]:
        """Fourier coefficients of dg/dtheta_{k+1} and dg/dtheta_k along the orbit.

        Returns
        -------
        jn, j0 : ndarray, complex, shape (4H+1, n, 2n)
            Coefficient l - 2H (l = 0..4H) of J'(phi) and J0(phi), J(phi) = sum_l J_l e^{il phi}.
        """
        n, b = self.n, self.basis
        h = dt / self.time_scale
        _, w_mid, w_diff = self._shifts(omega, dt)
        e = b.synthesis
        em, ed = e @ w_mid, e @ w_diff
        vc, qc = coeffs[:n], coeffs[n:]
        loc = _local_terms(self.tensors, self.variant, h, qc @ em.T, vc @ em.T, vc @ ed.T)
        jn = np.concatenate([0.5 * loc.dv + loc.ddv, 0.5 * loc.dq], axis=1)  # (n, 2n, N)
        j0 = np.concatenate([0.5 * loc.dv - loc.ddv, 0.5 * loc.dq], axis=1)
        orders = np.arange(-2 * self.harmonics, 2 * self.harmonics + 1)
        kern = np.exp(-1j * np.outer(orders, b.phases)) / b.samples  # (4H+1, N)
        return (np.einsum("ls,iks->lik", kern, jn), np.einsum("ls,iks->lik", kern, j0))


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
