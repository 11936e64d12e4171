"""Exact frequency-domain transfer of the full lattice model, with the wake condensed out.

In the z-domain (Gamma^t = G z^t) the wake rows of Eq. 3 are solved analytically
(:func:`flagflutter.aero.uvlm.wake_transfer`: each strip's wake is g(z) times the strip's total
bound circulation), so the full model's aerodynamic resolvent needs only the *body* unknowns:

    [K_bb + K_w(z)] G_b = E_b theta,    K_w(z) = sum_s v_s(z) 1_s^T,
    v_s(z) = sum_k K[:, (s, wake k)] g_k(z),

(the z on both sides of the body rows cancels: A has the kernel there and B zeros), and the
eliminated structural problem of the full model (Eq. 24) is

    F(z) = z D2 + D1 + (z C2_b + C1_b) [K_bb + K_w(z)]^{-1} E_b.

This is the same F(z) as
:meth:`flagflutter.linear.system.DiscreteSystem.structural_matrix` of the full model (checked in
the tests), at a cost set by the body size alone: it is how the package solves flutter of fine
lattices (thousands of bound vortices) whose dense pencil would not fit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.aero.kernel import horseshoe_downwash, vortex_2d_downwash
from flagflutter.aero.lattice import Lattice, symmetric_strip_basis

__all__ = ["CondensedKernel", "CondensedSystem", "EliminatedSystem", "wake_transfer_derivative"]


def wake_transfer_derivative(
    wake_rows: int, relaxation: float, z: complex
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """g(z) of :func:`~flagflutter.aero.uvlm.wake_transfer` and dg/dz, shape (wake_rows,)."""
    w, a = wake_rows, relaxation
    g = np.empty(w, dtype=complex)
    dg = np.empty(w, dtype=complex)
    if w == 1:
        g[0] = -(z - 1.0) / (z - a)
        dg[0] = -(1.0 - a) / (z - a) ** 2
        return g, dg
    k = np.arange(w - 1)  # rows 1..W-1: g_k = g_1 z^-(k-1)
    g1, dg1 = -(1.0 - 1.0 / z), -1.0 / z**2
    g[:-1] = g1 * z ** (-k)
    dg[:-1] = dg1 * z ** (-k) - k * g1 * z ** (-k - 1.0)
    g[-1] = g[-2] / (z - a)
    dg[-1] = dg[-2] / (z - a) - g[-2] / (z - a) ** 2
    return g, dg


@dataclass(frozen=True)
class CondensedKernel:
    """Body-body influence and per-strip wake influence rows of a lattice, symmetric subspace.

    Attributes
    ----------
    lattice : Lattice
    relaxation : float
    """

    lattice: Lattice
    relaxation: float

    @cached_property
    def _table(self) -> NDArray[np.float64]:
        """Downwash per unit Gamma_bar by (strip offset, chordwise offset), see influence_matrix."""
        lat = self.lattice
        offsets = np.arange(-(lat.rows - 1), lat.chordwise) + 0.5
        if lat.is_2d:
            return vortex_2d_downwash(offsets, 0.0)[None, :]
        h = lat.strip_width / lat.dx
        dm = np.arange(-(lat.spanwise - 1), lat.spanwise)
        return horseshoe_downwash(
            offsets[None, :], 0.0, 0.0, ((dm - 0.5) * h)[:, None], ((dm + 0.5) * h)[:, None]
        )

    @cached_property
    def body_basis(self) -> NDArray[np.float64]:
        """Orthonormal spanwise-symmetric basis of the body circulations, (n_body, n_sym)."""
        return symmetric_strip_basis(self.lattice.spanwise, self.lattice.chordwise)

    @cached_property
    def body(self) -> NDArray[np.float64]:
        """K_bb in the symmetric body basis, shape (n_sym, n_sym)."""
        lat = self.lattice
        n, m, rows = lat.chordwise, lat.spanwise, lat.rows
        i = np.arange(n)
        col = (i[:, None] - i[None, :]) + rows - 1
        sr = np.arange(m)
        cs = (sr[None, :] - sr[:, None]) + m - 1
        kbb = self._table[cs[:, None, :, None], col[None, :, None, :]].reshape(m * n, m * n)
        s = self.body_basis
        return s.T @ kbb @ s

    @cached_property
    def wake(self) -> NDArray[np.float64]:
        """Wake influence rows: [(receiving sym coordinate), (source half-strip), wake row].

        Downwash at each symmetric body coordinate per unit *symmetric* strip sum and per
        wake-row transfer value, shape (n_sym, n_half, W).
        """
        lat = self.lattice
        n, m, rows, w = lat.chordwise, lat.spanwise, lat.rows, lat.wake_rows
        i = np.arange(n)
        k = n + np.arange(w)
        col = (i[:, None] - k[None, :]) + rows - 1  # (n, W)
        sr = np.arange(m)
        cs = (sr[None, :] - sr[:, None]) + m - 1  # (m_recv, m_src)
        kw = self._table[cs[:, None, :, None], col[None, :, None, :]]  # (m, n, m, W)
        kw = kw.reshape(m * n, m, w)
        half = (m + 1) // 2
        s = self.body_basis
        # K_w(z) = sum_s v_s(z) sums_s^T; project the receiving side on the basis
        proj = np.einsum("ia,isw->asw", s, kw)  # (n_sym, m, W)
        # combine mirrored source strips (their sums are equal for symmetric vectors)
        out = np.zeros((s.shape[1], half, w))
        for src in range(m):
            out[:, min(src, m - 1 - src)] += proj[:, src]
        return out

    @cached_property
    def half_sums(self) -> NDArray[np.float64]:
        """Strip totals of the symmetric coordinates for the first half strips, (n_half, n_sym).

        A symmetric vector has equal totals on mirrored strips, so half the strips suffice.
        """
        lat = self.lattice
        half = (lat.spanwise + 1) // 2
        return self.body_basis.reshape(lat.spanwise, lat.chordwise, -1).sum(axis=1)[:half]

    def matrix(self, z: complex) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """K(z) = K_bb + K_w(z) and dK/dz in the symmetric body basis."""
        g, dg = wake_transfer_derivative(self.lattice.wake_rows, self.relaxation, z)
        wk = self.wake
        v, dv = wk @ g, wk @ dg  # (n_sym, n_half)
        sums = self.half_sums
        return self.body + v @ sums, dv @ sums


class EliminatedSystem:
    """What a system with ``d2`` and ``structural_matrix_and_derivative(z)`` (F(z), dF/dz)
    derives from them: ``n_struct`` and F(z) alone (a base of the frozen dataclasses
    :class:`CondensedSystem` and :class:`~flagflutter.linear.factored.FactoredSystem`)."""

    @property
    def n_struct(self) -> int:
        return self.d2.shape[0]

    def structural_matrix(self, z: complex) -> NDArray[np.complex128]:
        return self.structural_matrix_and_derivative(z)[0]


@dataclass(frozen=True)
class CondensedSystem(EliminatedSystem):
    """Full-model eliminated structural problem F(z) theta = 0 at one speed (wake condensed).

    Offers the same ``dt`` / ``structural_matrix_and_derivative`` interface as
    :class:`flagflutter.linear.system.DiscreteSystem`, so the eigenvalue tracking accepts either.

    Attributes
    ----------
    speed, dt : float
        m/s and s.
    kernel : CondensedKernel
    e : ndarray, shape (n_sym, 2n)
        Body downwash matrix E_b.
    c2, c1 : ndarray, shape (2n, n_sym)
        Force blocks on the body circulations.
    d2, d1 : ndarray, shape (2n, 2n)
    """

    speed: float
    dt: float
    kernel: CondensedKernel
    e: NDArray[np.float64]
    c2: NDArray[np.float64]
    c1: NDArray[np.float64]
    d2: NDArray[np.float64]
    d1: NDArray[np.float64]

    def structural_matrix_and_derivative(
        self, z: complex
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """F(z) and dF/dz (one LU factorisation of the body-sized K(z))."""
        k, dk = self.kernel.matrix(z)
        lu = sla.lu_factor(k)
        y = sla.lu_solve(lu, self.e)  # K^{-1} E_b
        dy = -sla.lu_solve(lu, dk @ y)
        cz = z * self.c2 + self.c1
        f = z * self.d2 + self.d1 + cz @ y
        df = self.d2 + self.c2 @ y + cz @ dy
        return f, df
