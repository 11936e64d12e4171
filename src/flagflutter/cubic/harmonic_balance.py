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

Stability: the Floquet multipliers of a solution, by Hill's method, are in
:mod:`flagflutter.cubic.floquet` (on :meth:`HarmonicBalance.local_jacobians` and
:meth:`HarmonicBalance.hill_jacobian_real`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from flagflutter.structure.cubic_terms import Nonlinearity
from flagflutter.structure.tensors import StructuralTensors

__all__ = [
    "FourierBasis",
    "HarmonicBalance",
    "LinearOperator",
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

