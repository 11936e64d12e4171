"""The nonlinear structural terms of one implicit time step (Eqs. 21-22), and the variants.

The velocity row of the trapezoidal step (model notes 2.7: dM and F_N at t + 1/2) is

    [I + dM(q_m)] (qdot' - qdot) + h [2 zeta Omega qdot_m + Omega^2 q_m]
        + h [F_K(q_m) + F_M(q_m, qdot_m)] = h Q^{t+1/2},

with q_m = (q' + q)/2, qdot_m = (qdot' + qdot)/2 and the nondimensional step h = dt / tau. The
linear part lives in the system's D2, D1 blocks; this module supplies the nonlinear part

    g(theta') = dM(q_m) (qdot' - qdot) + h [F_K(q_m) + F_M(q_m, qdot_m)]

and its Jacobian with respect to theta' = (qdot', q'), for Newton's method. The four variants
of the paper (Section 4.1.1) switch terms off, not loops:

* ``full``: F_K, dM and F_M;
* ``stiffness``: F_K only (dM = F_M = 0);
* ``inertia``: dM and F_M only (F_K = 0);
* ``none``: linear.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.structure.tensors import StructuralTensors

__all__ = ["Nonlinearity", "NonlinearTerms"]


class Nonlinearity(enum.StrEnum):
    """Which structural nonlinearities are kept (paper Section 4.1.1, Fig. 3)."""

    FULL = "full"
    """Curvature (stiffness) and inertia nonlinearities."""
    STIFFNESS = "stiffness"
    """Curvature only: dM = F_M = 0."""
    INERTIA = "inertia"
    """Inertia only: F_K = 0."""
    NONE = "none"
    """Linear structure."""

    @property
    def stiffness(self) -> bool:
        return self in (Nonlinearity.FULL, Nonlinearity.STIFFNESS)

    @property
    def inertia(self) -> bool:
        return self in (Nonlinearity.FULL, Nonlinearity.INERTIA)


@dataclass(frozen=True)
class NonlinearTerms:
    """Nonlinear part of the structural step for one variant.

    Parameters
    ----------
    tensors : StructuralTensors
    variant : Nonlinearity
    """

    tensors: StructuralTensors
    variant: Nonlinearity = Nonlinearity.FULL

    def __post_init__(self) -> None:
        object.__setattr__(self, "variant", Nonlinearity(self.variant))
        n = self.tensors.n_modes
        k, m = self.tensors.stiffness, self.tensors.inertia
        # Flattened contractions used in every step (index pairs (i, k) x (r, s)):
        #   k2[ik, rs] = K[i,k,r,s]            (K fully symmetric)
        #   ma[ik, rs] = M[i,k,r,s]            mb[ik, rs] = M[i,r,k,s]
        #   mt[is, nr] = M[i,n,r,s]            (dM(q) = mt @ (q x q))
        object.__setattr__(self, "_k2", k.reshape(n * n, n * n).copy())
        object.__setattr__(self, "_ma", m.reshape(n * n, n * n).copy())
        object.__setattr__(self, "_mb", m.transpose(0, 2, 1, 3).reshape(n * n, n * n).copy())
        object.__setattr__(self, "_mt", m.transpose(0, 3, 1, 2).reshape(n * n, n * n).copy())

    @property
    def active(self) -> bool:
        return self.variant is not Nonlinearity.NONE

    def flat(self) -> tuple[NDArray, NDArray, NDArray, NDArray, bool, bool]:
        """(k2, ma, mb, mt, stiffness on, inertia on): the flattened contractions for kernels."""
        return (self._k2, self._ma, self._mb, self._mt, self.variant.stiffness,
                self.variant.inertia)

    def forces(self, q: NDArray, qdot: NDArray) -> NDArray:
        """F_K + F_M of the variant at (q, qdot), shape (n,) (nondimensional)."""
        out = np.zeros_like(q)
        if self.variant.stiffness:
            out = out + self.tensors.stiffness_force(q)
        if self.variant.inertia:
            out = out + self.tensors.inertia_force(q, qdot)
        return out

    def mass_increment(self, q: NDArray) -> NDArray:
        """dM(q) of the variant, shape (n, n)."""
        n = len(q)
        if not self.variant.inertia:
            return np.zeros((n, n))
        return self.tensors.inertia_matrix_increment(q)

    def step_residual(
        self, theta_new: NDArray, theta: NDArray, h: float
    ) -> tuple[NDArray, NDArray]:
        """g(theta') of the velocity row and its Jacobian d g / d theta'.

        Parameters
        ----------
        theta_new, theta : ndarray, shape (2n,)
            (qdot, q) at t + 1 and t.
        h : float
            Nondimensional step dt / tau.

        Returns
        -------
        g : ndarray, shape (n,)
        jac : ndarray, shape (n, 2n)
            With respect to (qdot', q').
        """
        n = len(theta) // 2
        v1, q1 = theta_new[:n], theta_new[n:]
        v0, q0 = theta[:n], theta[n:]
        qm, vm = 0.5 * (q1 + q0), 0.5 * (v1 + v0)
        g = np.zeros(n)
        jac = np.zeros((n, 2 * n))
        jv, jq = jac[:, :n], jac[:, n:]
        if self.variant.stiffness:
            kq = (self._k2 @ np.outer(qm, qm).ravel()).reshape(n, n)  # sum_rs K_ikrs q_r q_s
            g += h * (kq @ qm)
            jq += 1.5 * h * kq  # d/dq' = 1/2 d/dq_m, dF_K/dq = 3 kq
        if self.variant.inertia:
            dv = v1 - v0
            dmat = (self._mt @ np.outer(qm, qm).ravel()).reshape(n, n)
            mvv = (self._ma @ np.outer(vm, vm).ravel()).reshape(n, n)  # sum_rs M_ikrs v_r v_s
            g += dmat @ dv + h * (mvv @ qm)
            # d(dM(q) dv)/dq_k = sum_rs (M[i,k,r,s] + M[i,r,k,s]) q_r dv_s
            qd = np.outer(qm, dv).ravel()
            jq += 0.5 * ((self._ma @ qd) + (self._mb @ qd)).reshape(n, n)
            jq += 0.5 * h * mvv  # dF_M/dq_k = sum_rs M_ikrs v_r v_s
            # dF_M/dv_k = 2 sum_ns M[i,n,k,s] q_n v_s = 2 mb[ik, ns] (q x v)
            jv += dmat + h * (self._mb @ np.outer(qm, vm).ravel()).reshape(n, n)
        return g, jac
