"""Exact reorganisation of the linear aerodynamic step for fast time marching.

The aerodynamic states of one step obey (paper Eq. 24, or Eq. 25 for the ROM)

    A2 a' + A1 a = E2 theta' + E1 theta,

and the structure feels them only through the force C2 a' + C1 a. For the full vortex-lattice
model most states are *delay* states: wake rows 2..W of Eq. 3 are a pure convection
(Gamma_wk' = Gamma_w(k-1), the last row relaxed by alpha), i.e. rows j of A2 that are the unit
row e_j with no downwash (E2, E1 zero there). The other (*core*) states -- bound circulations and
the Kelvin (first wake) rows -- are implicit. The split used here is found from the matrices
alone, so it serves any system:

    a_D' = -A2[D,D]^{-1} (A1[D,D] a_D + A1[D,C] a_C)                     (explicit, sparse)
    a_C' = M^{-1} (E2_C theta' + E1_C theta - A1[C,C] a_C - A1[C,D] a_D - A2[C,D] a_D'),

M = A2[C,C]. The core states are needed only through a few linear functionals: the rows of
A1[C,C] and A1[D,C] that are not zero (Kelvin: the old strip totals, and the shed row that
convects) and the rows of C1 (the old force). With y = Y a_C those functionals (Y a handful of
rows), one step is, with u = (y, a_D, a_D'),

    b      = K_t theta - Z u (+ h Q_ext)            right-hand side of the structural rows
    S theta' + [g(theta'); 0] = b                   Newton, structural size (see compiled)
    y'     = Y_g theta' + Y_h theta + W u,

with S = D2 + C2_C M^{-1} E2_C, K_t = -(D1 + C2_C M^{-1} E1_C), and Z, W, Y_g, Y_h constant
products formed once. The cost per step is then set by the wake length times the handful of
functionals (about 10 x 180 multiply-adds at the paper's lattice) instead of a dense
360 x 360 product; nothing is approximated (no eigenvectors are used: the eigenvector matrix of
A2^{-1} A1 has condition number ~1e14, the wake shift being highly non-normal). When the core
has fewer states than functionals (the ROM) y is the core state itself (Y = I) and the step is
the dense recursion of Eq. 25.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.linear.system import DiscreteSystem

__all__ = ["SplitStep", "split_step"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SplitStep:
    """Constant operators of the split step (see the module docstring).

    Attributes
    ----------
    core, delay : ndarray of int
        Indices of the core and delay aerodynamic states.
    y_map : ndarray, shape (ny, nc)
        Y: the stored functionals y = Y a_C.
    d_indptr, d_indices, d_data : ndarray
        CSR rows of a_D' = D_op @ (a_D, y), shape (nd, nd + ny).
    z_mat : ndarray, shape (2n, nu)
        Z of b = K_t theta - Z u.
    z_active : ndarray of bool, shape (2n,)
        Rows of Z that are not zero.
    w_mat : ndarray, shape (ny, nu)
        W of y' = Y_g theta' + Y_h theta + W u.
    wy_indptr, wy_indices, wy_data : ndarray
        CSR rows of the first ny columns of W (the y block; block diagonal for the ROM).
    y_g, y_h : ndarray, shape (ny, 2n)
    k_t, s_mat, s_inv : ndarray, shape (2n, 2n)
    uses_old_delay : bool
        Whether u carries a_D (old delay states); if not u = (y, a_D').
    """

    core: NDArray[np.int64]
    delay: NDArray[np.int64]
    y_map: Array
    d_indptr: NDArray[np.int64]
    d_indices: NDArray[np.int64]
    d_data: Array
    z_mat: Array
    z_active: NDArray[np.bool_]
    w_mat: Array
    wy_indptr: NDArray[np.int64]
    wy_indices: NDArray[np.int64]
    wy_data: Array
    y_g: Array
    y_h: Array
    k_t: Array
    s_mat: Array
    s_inv: Array
    uses_old_delay: bool
    _core_lu: tuple
    _r_parts: tuple

    @property
    def n_y(self) -> int:
        return self.y_map.shape[0]

    @property
    def n_delay(self) -> int:
        return len(self.delay)

    def reduce(self, a: Array) -> tuple[Array, Array]:
        """(y, a_D) of a full aerodynamic state a, shape (na,)."""
        a = np.asarray(a, dtype=float)
        return self.y_map @ a[self.core], a[self.delay].copy()

    def expand(self, y_prev: Array, ad_prev: Array, theta_prev: Array, ad: Array,
               theta: Array) -> Array:
        """The full aerodynamic state after a step, from the split state before and after it.

        Solves the core rows once (one back-substitution with the factors of M).
        """
        ge, he, l2, a1cd, a2cd = self._r_parts
        rhs = ge @ theta + he @ theta_prev - l2 @ y_prev - a2cd @ ad
        if a1cd is not None:
            rhs = rhs - a1cd @ ad_prev
        ac = sla.lu_solve(self._core_lu, rhs) if len(self.core) else rhs
        na = len(self.core) + len(self.delay)
        a = np.empty(na)
        a[self.core] = ac
        a[self.delay] = ad
        return a


def _delay_states(s: DiscreteSystem) -> NDArray[np.int64]:
    """States j whose A2 row is a multiple of e_j and that receive no downwash."""
    a2 = s.a2
    diag = np.diag(a2)
    off = np.abs(a2).sum(axis=1) - np.abs(diag)
    no_e = (np.abs(s.e2).sum(axis=1) == 0) & (np.abs(s.e1).sum(axis=1) == 0)
    ok = (off <= 1e-14 * np.abs(diag)) & (np.abs(diag) > 0) & no_e
    return np.nonzero(ok)[0]


def _nonzero_rows(m: Array) -> NDArray[np.int64]:
    return np.nonzero(np.any(m != 0.0, axis=1))[0]


def _csr(m: Array) -> tuple[NDArray[np.int64], NDArray[np.int64], Array]:
    """(indptr, indices, data) of the non-zero entries of a dense matrix, row by row."""
    rows, cols = np.nonzero(m)
    indptr = np.zeros(m.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    return np.cumsum(indptr), cols.astype(np.int64), np.ascontiguousarray(m[rows, cols])


def split_step(system: DiscreteSystem) -> SplitStep:
    """Build the split step of a linear discrete system (constant, once per speed).

    Parameters
    ----------
    system : DiscreteSystem
        Any linear system (also the structure alone, with no aerodynamic state).

    Returns
    -------
    SplitStep
    """
    s = system
    na = s.n_aero
    delay = _delay_states(s)
    core = np.setdiff1d(np.arange(na), delay)
    nc, nd = len(core), len(delay)
    a2, a1 = s.a2, s.a1
    a2cc, a2cd = a2[np.ix_(core, core)], a2[np.ix_(core, delay)]
    a1cc, a1cd = a1[np.ix_(core, core)], a1[np.ix_(core, delay)]
    a1dc, a1dd = a1[np.ix_(delay, core)], a1[np.ix_(delay, delay)]
    dscale = np.diag(a2)[delay]
    c2c, c2d = s.c2[:, core], s.c2[:, delay]
    c1c, c1d = s.c1[:, core], s.c1[:, delay]
    # the functionals of a_C that the next step needs
    r_dc, r_cc, r_c1 = _nonzero_rows(a1dc), _nonzero_rows(a1cc), _nonzero_rows(c1c)
    k1, k2, k3 = len(r_dc), len(r_cc), len(r_c1)
    if nc == 0 or k1 + k2 + k3 < nc:
        y_map = np.vstack([a1dc[r_dc], a1cc[r_cc], c1c[r_c1]])
        ny = k1 + k2 + k3
        l1 = np.zeros((nd, ny))
        l1[r_dc, np.arange(k1)] = 1.0
        l2 = np.zeros((nc, ny))
        l2[r_cc, k1 + np.arange(k2)] = 1.0
        l3 = np.zeros((s.c1.shape[0], ny))
        l3[r_c1, k1 + k2 + np.arange(k3)] = 1.0
    else:
        y_map = np.eye(nc)
        ny = nc
        l1, l2, l3 = a1dc, a1cc, c1c
    # delay update on (a_D, y): a_D' = -(A1[D,D] a_D + L1 y) / diag(A2[D,D])
    d_op = -np.hstack([a1dd, l1]) / dscale[:, None] if nd else np.zeros((0, ny))
    indptr, cols, d_data = _csr(d_op)
    # core solve pieces
    lu = sla.lu_factor(a2cc) if nc else (np.zeros((0, 0)), np.zeros(0, dtype=np.int32))
    def solve(rhs: Array) -> Array:
        return sla.lu_solve(lu, rhs) if nc else np.zeros((0,) + rhs.shape[1:])

    ge, he = solve(s.e2[core]), solve(s.e1[core])
    r_y = -solve(l2)
    r_dn = -solve(a2cd) if nd else np.zeros((nc, 0))
    uses_old = nd > 0 and (np.any(a1cd != 0.0) or np.any(c1d != 0.0))
    blocks_w = [y_map @ r_y]
    blocks_z = [c2c @ r_y + l3]
    if uses_old:
        r_d = -solve(a1cd)
        blocks_w.append(y_map @ r_d)
        blocks_z.append(c2c @ r_d + c1d)
    blocks_w.append(y_map @ r_dn)
    blocks_z.append(c2c @ r_dn + c2d)
    s_mat = s.d2 + c2c @ ge
    k_t = -(s.d1 + c2c @ he)
    z_mat = np.ascontiguousarray(np.hstack(blocks_z))
    wy = _csr(blocks_w[0])
    return SplitStep(
        core=core,
        delay=delay,
        y_map=np.ascontiguousarray(y_map),
        d_indptr=indptr,
        d_indices=cols,
        d_data=d_data,
        z_mat=z_mat,
        z_active=np.any(z_mat != 0.0, axis=1),
        w_mat=np.ascontiguousarray(np.hstack(blocks_w)),
        wy_indptr=wy[0],
        wy_indices=wy[1],
        wy_data=wy[2],
        y_g=np.ascontiguousarray(y_map @ ge),
        y_h=np.ascontiguousarray(y_map @ he),
        k_t=k_t,
        s_mat=s_mat,
        s_inv=np.linalg.inv(s_mat),
        uses_old_delay=bool(uses_old),
        _core_lu=lu,
        _r_parts=(s.e2[core], s.e1[core], l2, a1cd if uses_old else None, a2cd),
    )
