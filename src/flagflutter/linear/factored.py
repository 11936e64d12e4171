"""The full model's structural matrix F(z) from one factorisation of the body kernel.

The wake-condensed full model (:mod:`flagflutter.linear.transfer`) needs, at every trial z,

    F(z) = z D2 + D1 + (z C2_b + C1_b) K(z)^{-1} E_b,    K(z) = K_bb + V(z) S,

with V(z) = sum_k W_k g_k(z) the wake's downwash per unit strip total (n_sym x n_half) and S the
strip totals (n_half x n_sym). The wake term has the rank of the number of strips in half the
span (3 at the paper's lattice, 1 in 2D), so with K_bb factored once (speed- and
z-independent) the Sherman-Morrison-Woodbury identity gives exactly

    K(z)^{-1} E_b = X_e - X_w(z) Phi(z)^{-1} S X_e,   Phi(z) = I + S X_w(z),
    X_e = K_bb^{-1} E_b,   X_w(z) = sum_k (K_bb^{-1} W_k) g_k(z),

and, since only the projections of K^{-1} E_b on the force rows (F_s, F_u) and on S are
needed, every z costs a few products of size (2n + n_half) x n_half x W instead of an
n_sym-sized LU. With S Y = Phi^{-1} S X_e (Y = K^{-1} E_b) the derivative is
dY/dz = -K^{-1} dV S Y with K^{-1} dV = X_w' - X_w Phi^{-1} S X_w', X_w' = sum_k K_bb^{-1} W_k g_k'.

The speed enters only as scalars (the downwash velocity scale, the dynamic pressure and the
step), so :class:`FactoredKernel` is built once per model and serves every speed. The result
equals :class:`~flagflutter.linear.transfer.CondensedSystem` to round-off (tested); it is what makes
branch tracking of the full model, and of lattices with thousands of vortices, cheap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.errors import InputError
from flagflutter.linear.system import AeroelasticModel
from flagflutter.linear.transfer import (
    CondensedKernel,
    EliminatedSystem,
    wake_transfer_derivative,
)

__all__ = ["FactoredKernel", "FactoredSystem", "factored_kernel", "factored_system",
           "wake_projection"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FactoredKernel:
    """Speed-independent projections of the factored body kernel.

    Attributes
    ----------
    pe : ndarray, shape (2n + n_half, 2n)
        [F_s; F_u; S] K_bb^{-1} [E_v, E_d] (downwash per unit qdot (times L/(U tau)), per q).
    pw : ndarray, shape (2n + n_half, n_half, W)
        [F_s; F_u; S] K_bb^{-1} W_k.
    n : int
        Modes.
    wake_rows : int
    relaxation : float
    """

    pe: Array
    pw: Array
    n: int
    wake_rows: int
    relaxation: float


def wake_projection(ck: CondensedKernel) -> Array:
    """:attr:`CondensedKernel.wake <flagflutter.linear.transfer.CondensedKernel.wake>` by one BLAS
    product (the same numbers to round-off; the einsum there is slow on fine lattices).

    Returns
    -------
    ndarray, shape (n_sym, n_half, W)
    """
    lat = ck.lattice
    n, m, rows, w = lat.chordwise, lat.spanwise, lat.rows, lat.wake_rows
    i = np.arange(n)
    col = (i[:, None] - (n + np.arange(w))[None, :]) + rows - 1  # (n, W)
    sr = np.arange(m)
    cs = (sr[None, :] - sr[:, None]) + m - 1  # (m_recv, m_src)
    kw = ck._table[cs[:, None, :, None], col[None, :, None, :]].reshape(m * n, m * w)
    proj = (ck.body_basis.T @ kw).reshape(-1, m, w)  # (n_sym, m_src, W)
    half = (m + 1) // 2
    out = np.zeros((proj.shape[0], half, w))
    for src in range(m):  # mirrored source strips carry equal totals
        out[:, min(src, m - 1 - src)] += proj[:, src]
    return out


def factored_kernel(model: AeroelasticModel) -> FactoredKernel:
    """Factor K_bb once and project (cached on the model)."""
    key = ("factored_kernel",)
    if key in model._cache:
        return model._cache[key]
    ck = model.condensed_kernel
    ev, ed, fs, fu = model._condensed_parts
    lu = sla.lu_factor(ck.body)
    wake = wake_projection(ck)
    nsym, half, w = wake.shape
    xe = sla.lu_solve(lu, np.hstack([ev, ed]))
    xw = sla.lu_solve(lu, wake.reshape(nsym, half * w))
    proj = np.vstack([fs, fu, ck.half_sums])
    out = FactoredKernel(
        pe=proj @ xe,
        pw=(proj @ xw).reshape(-1, half, w),
        n=model.n_modes,
        wake_rows=model.lattice.wake_rows,
        relaxation=float(model.case.lattice.wake_relaxation),
    )
    model._cache[key] = out
    return out


@dataclass(frozen=True)
class FactoredSystem(EliminatedSystem):
    """Full-model F(z) at one speed through :class:`FactoredKernel`.

    Same interface as :class:`~flagflutter.linear.transfer.CondensedSystem` (``dt``, ``n_struct``,
    ``structural_matrix_and_derivative``, ``structural_matrix``).
    """

    speed: float
    dt: float
    kernel: FactoredKernel
    pe: Array  # pe with the speed's downwash scale, (2n + n_half, 2n)
    force: float  # -h lambda, the force-row factor
    d2: Array
    d1: Array

    def structural_matrix_and_derivative(
        self, z: complex
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """F(z) and dF/dz (small products only; see the module docstring).

        Compiled (numba) when available, else :meth:`structural_matrix_and_derivative_numpy`.
        """
        if _f_and_df_compiled is None:  # pragma: no cover - depends on the environment
            return self.structural_matrix_and_derivative_numpy(z)
        k = self.kernel
        return _f_and_df_compiled(k.pw, self.pe, self.force, self.d2, self.d1, complex(z),
                                  k.relaxation, k.n)

    def structural_matrix_and_derivative_numpy(
        self, z: complex
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """The same F(z), dF/dz with NumPy products (the reference of the compiled loop)."""
        k = self.kernel
        n = k.n
        g, dg = wake_transfer_derivative(k.wake_rows, k.relaxation, z)
        both = k.pw @ np.stack([g, dg], axis=1)  # (2n + half, half, 2)
        wg, wdg = both[..., 0], both[..., 1]
        phi = np.eye(wg.shape[1]) + wg[2 * n:]
        pe = self.pe
        m = pe.shape[1]
        sol = np.linalg.solve(phi, np.hstack([pe[2 * n:], wdg[2 * n:]]))
        s_y = sol[:, :m]  # S Y = Phi^{-1} S X_e
        y = pe[:2 * n] - wg[:2 * n] @ s_y  # [F_s; F_u] Y
        kdv = wdg[:2 * n] - wg[:2 * n] @ sol[:, m:]
        dy = -kdv @ s_y
        ys, yu = y[:n], y[n:]
        dys, dyu = dy[:n], dy[n:]
        a = self.force
        cz_y = a * (0.5 * (z + 1.0) * ys + (z - 1.0) * yu)
        c2_y = a * (0.5 * ys + yu)
        cz_dy = a * (0.5 * (z + 1.0) * dys + (z - 1.0) * dyu)
        f = z * self.d2 + self.d1 + 0j
        df = self.d2 + 0j
        f[:n] += cz_y
        df[:n] += c2_y + cz_dy
        return f, df


def _f_and_df_loops(pw, pe, force, d2, d1, z, relaxation, n):
    """Plain-loop F(z), dF/dz of :class:`FactoredSystem` (compiled by numba if present)."""
    rows, half, w = pw.shape
    m2 = 2 * n
    g = np.empty(w, dtype=np.complex128)
    dg = np.empty(w, dtype=np.complex128)
    if w == 1:
        g[0] = -(z - 1.0) / (z - relaxation)
        dg[0] = -(1.0 - relaxation) / (z - relaxation) ** 2
    else:  # transfer.wake_transfer_derivative, with the powers of 1/z by recurrence
        zi = 1.0 / z
        g1 = -(1.0 - zi)
        dg1 = -zi * zi
        p = 1.0 + 0.0j
        for k in range(w - 1):
            g[k] = g1 * p
            dg[k] = dg1 * p - k * g1 * p * zi
            p = p * zi
        g[w - 1] = g[w - 2] / (z - relaxation)
        dg[w - 1] = dg[w - 2] / (z - relaxation) - g[w - 2] / (z - relaxation) ** 2
    wg = np.zeros((rows, half), dtype=np.complex128)
    wdg = np.zeros((rows, half), dtype=np.complex128)
    for r in range(rows):
        for c in range(half):
            a = 0.0j
            b = 0.0j
            for k in range(w):
                a += pw[r, c, k] * g[k]
                b += pw[r, c, k] * dg[k]
            wg[r, c] = a
            wdg[r, c] = b
    # Phi X = [S X_e, S X_w'] by Gaussian elimination with partial pivoting
    ncol = m2 + half
    phi = np.zeros((half, half), dtype=np.complex128)
    x = np.zeros((half, ncol), dtype=np.complex128)
    for i in range(half):
        for j in range(half):
            phi[i, j] = wg[m2 + i, j]
        phi[i, i] += 1.0
        for j in range(m2):
            x[i, j] = pe[m2 + i, j]
        for j in range(half):
            x[i, m2 + j] = wdg[m2 + i, j]
    for c in range(half):
        piv = c
        for r in range(c + 1, half):
            if abs(phi[r, c]) > abs(phi[piv, c]):
                piv = r
        if piv != c:
            for j in range(half):
                t = phi[c, j]
                phi[c, j] = phi[piv, j]
                phi[piv, j] = t
            for j in range(ncol):
                t = x[c, j]
                x[c, j] = x[piv, j]
                x[piv, j] = t
        for r in range(c + 1, half):
            f = phi[r, c] / phi[c, c]
            for j in range(c, half):
                phi[r, j] -= f * phi[c, j]
            for j in range(ncol):
                x[r, j] -= f * x[c, j]
    for c in range(half - 1, -1, -1):
        for j in range(ncol):
            acc = x[c, j]
            for k in range(c + 1, half):
                acc -= phi[c, k] * x[k, j]
            x[c, j] = acc / phi[c, c]
    # Y = [F_s; F_u] K^{-1} E, dY, then F and dF/dz
    y = np.empty((m2, m2), dtype=np.complex128)
    kdv = np.empty((m2, half), dtype=np.complex128)
    for i in range(m2):
        for j in range(m2):
            acc = pe[i, j] + 0.0j
            for c in range(half):
                acc -= wg[i, c] * x[c, j]
            y[i, j] = acc
        for j in range(half):
            acc = wdg[i, j]
            for c in range(half):
                acc -= wg[i, c] * x[c, m2 + j]
            kdv[i, j] = acc
    f = np.empty((m2, m2), dtype=np.complex128)
    df = np.empty((m2, m2), dtype=np.complex128)
    for i in range(m2):
        for j in range(m2):
            f[i, j] = z * d2[i, j] + d1[i, j]
            df[i, j] = d2[i, j] + 0.0j
    for i in range(n):
        for j in range(m2):
            dys = 0.0j
            dyu = 0.0j
            for c in range(half):
                dys -= kdv[i, c] * x[c, j]
                dyu -= kdv[n + i, c] * x[c, j]
            ys, yu = y[i, j], y[n + i, j]
            f[i, j] += force * (0.5 * (z + 1.0) * ys + (z - 1.0) * yu)
            df[i, j] += force * (0.5 * ys + yu + 0.5 * (z + 1.0) * dys + (z - 1.0) * dyu)
    return f, df


try:  # numba is optional
    import numba

    _f_and_df_compiled = numba.njit(cache=True)(_f_and_df_loops)
except ImportError:  # pragma: no cover - depends on the environment
    _f_and_df_compiled = None


def factored_system(model: AeroelasticModel, speed: float) -> FactoredSystem:
    """The full model at ``speed`` (m/s) as a :class:`FactoredSystem`."""
    if not (np.isfinite(speed) and 0.0 < speed <= 1e4):
        raise InputError(f"speed: must be in (0, 1e4] m/s (got {speed!r})")
    kern = factored_kernel(model)
    d2, d1 = model.structural_blocks(speed)
    n = kern.n
    scale = np.ones(2 * n)
    scale[:n] = model.velocity_scale(speed)
    h = model.time_step(speed) / model.time_scale
    lam = model.dynamic_pressure_parameter(speed)
    return FactoredSystem(
        speed=float(speed),
        dt=model.time_step(speed),
        kernel=kern,
        pe=kern.pe * scale,
        force=-h * lam,
        d2=d2,
        d1=d1,
    )
