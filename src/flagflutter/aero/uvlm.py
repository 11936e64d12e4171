"""Discrete-time linear vortex-lattice model: A, B, pressure (paper Eqs. 1, 3, 4).

Nondimensional form (used everywhere in this package): circulation Gamma = U dx Gamma_bar,
downwash w = U w_bar, time step dt = dx / U, pressure jump Delta_p = rho U^2 Delta_p_bar. In
these units the matrices A and B depend on the lattice geometry only, not on U: one model
serves every speed of a sweep.

Equations per time step (Hall 1994, AIAA J. 32, 2426; Tang et al. 1999, and the model notes
Section 3), strip by strip:

* body rows (collocation points): sum_j K_bar_ij Gamma_bar_j^{t+1} = w_bar_i^{t+1}   (Eq. 1)
* first wake row (Kelvin): Gamma_w1^{t+1} = -(sum_body Gamma^{t+1} - sum_body Gamma^t)
* wake rows k = 2..W: Gamma_wk^{t+1} = Gamma_w(k-1)^t (convection by one element per step)
* last wake row (relaxation): Gamma_wW^{t+1} = Gamma_w(W-1)^t + alpha Gamma_wW^t

collected as A Gamma^{t+1} + B Gamma^t = w^{t+1} (Eq. 3), with w zero on the wake rows. The
equation rows are ordered like the unknowns (strip-major, see :mod:`.lattice`).

Pressure (Eq. 4, divided by c/dx because Gamma is scaled by U dx here rather than U c), at the
half step t + 1/2:

    Delta_p_bar_j = (Gamma_j^{t+1} + Gamma_j^t) / 2 + sum_{i <= j} (Gamma_i^{t+1} - Gamma_i^t),

the sum running over the body elements of j's strip from the leading edge: the first term is
the quasi-steady Kutta-Joukowski load rho U Gamma_j / dx, the second the unsteady term
rho d(phi_upper - phi_lower)/dt, the potential jump behind vortex j being the circulation
upstream of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from flagflutter.aero.lattice import Lattice, influence_matrix

__all__ = [
    "DiscreteAeroModel",
    "aero_matrices",
    "pressure_operators",
    "wake_transfer",
    "harmonic_circulation",
]


def aero_matrices(
    lattice: Lattice, relaxation: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Assemble the discrete-time aerodynamic matrices A and B of Eq. 3.

    Parameters
    ----------
    lattice : Lattice
    relaxation : float
        Wake relaxation factor alpha of the last wake row, 0 < alpha <= 1 (paper: 0.992).

    Returns
    -------
    A, B : ndarray, shape (n_gamma, n_gamma)
        Nondimensional (see module docstring).
    """
    if not 0.0 < relaxation <= 1.0:
        raise ValueError(f"wake_relaxation: must be in (0, 1] (got {relaxation!r})")
    n, rows, m = lattice.chordwise, lattice.rows, lattice.spanwise
    size = lattice.n_gamma
    a = np.zeros((size, size))
    b = np.zeros((size, size))
    a[lattice.body_index.ravel(), :] = influence_matrix(lattice)
    for s in range(m):
        body = s * rows + np.arange(n)
        wake = s * rows + n + np.arange(lattice.wake_rows)
        # Kelvin: first wake vortex takes minus the change of the strip's bound circulation.
        a[wake[0], wake[0]] = 1.0
        a[wake[0], body] = 1.0
        b[wake[0], body] = -1.0
        # convection by one element per step
        a[wake[1:], wake[1:]] = 1.0
        b[wake[1:], wake[:-1]] = -1.0
        # relaxation: the last row keeps alpha times its value plus what arrives
        b[wake[-1], wake[-1]] -= relaxation
    return a, b


def pressure_operators(
    lattice: Lattice,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Operators of the pressure formula, Eq. 4.

    Returns
    -------
    select, cumulative : ndarray, shape (n_body, n_gamma)
        ``select @ Gamma`` picks the body circulations; ``cumulative @ Gamma`` sums them from
        the leading edge of each strip up to and including each element. The half-step
        pressure is ``select @ (G1 + G0) / 2 + cumulative @ (G1 - G0)``.
    """
    n, rows, m = lattice.chordwise, lattice.rows, lattice.spanwise
    select = np.zeros((lattice.n_body, lattice.n_gamma))
    cumulative = np.zeros((lattice.n_body, lattice.n_gamma))
    tril = np.tril(np.ones((n, n)))
    for s in range(m):
        r = s * n + np.arange(n)
        c = s * rows + np.arange(n)
        select[r, c] = 1.0
        cumulative[np.ix_(r, c)] = tril
    return select, cumulative


def wake_transfer(wake_rows: int, relaxation: float, z: complex) -> NDArray[np.complex128]:
    """Harmonic wake circulations per unit harmonic bound circulation of a strip.

    For Gamma^t = G exp(i omega t), z = exp(i omega dt), the wake equations of Eq. 3 give
    G_w1 = -(1 - 1/z) S (S the strip's total bound circulation), G_wk = G_w(k-1) / z, and the
    relaxed last row G_wW = G_w(W-1) / (z - alpha). (For W = 1: G_w1 = -(z - 1) S / (z - alpha).)

    Returns
    -------
    ndarray, shape (wake_rows,)
        g with G_wk = g_k S.
    """
    g = np.empty(wake_rows, dtype=complex)
    if wake_rows == 1:
        g[0] = -(z - 1.0) / (z - relaxation)
        return g
    g[0] = -(1.0 - 1.0 / z)
    g[1:-1] = g[0] * z ** (-np.arange(1, wake_rows - 1))
    g[-1] = g[-2] / (z - relaxation)
    return g


def harmonic_circulation(
    lattice: Lattice, relaxation: float, omega_dt: float, downwash: NDArray
) -> NDArray[np.complex128]:
    """Harmonic body circulations for a harmonic body downwash, with the wake eliminated.

    Exactly the body part of ``solve(z A + B, z w)`` (Eq. 3 at z = exp(i omega dt)), but the
    wake, a pure shift with relaxation, is condensed out analytically
    (:func:`wake_transfer`), so the cost grows with the body size only. Meant for long wakes.

    Parameters
    ----------
    lattice : Lattice
    relaxation : float
    omega_dt : float
        Phase advance per time step, rad.
    downwash : ndarray, shape (n_body,)
        Body downwash amplitudes (nondimensional), ordered like ``lattice.body_index``.

    Returns
    -------
    ndarray, shape (n_body,)
        Bound circulation amplitudes (Gamma / (U dx)).
    """
    z = np.exp(1j * omega_dt)
    n, m, w = lattice.chordwise, lattice.spanwise, lattice.wake_rows
    kfull = influence_matrix(lattice).reshape(lattice.n_body, m, lattice.rows)
    kbody = kfull[:, :, :n].reshape(lattice.n_body, m * n)
    g = wake_transfer(w, relaxation, z)
    v = kfull[:, :, n:] @ g  # (n_body, m): downwash of strip s's wake per unit S_s
    kwake = np.repeat(v, n, axis=1)  # S_s = sum of strip s's bound circulation
    return np.linalg.solve(kbody + kwake, np.asarray(downwash, dtype=complex))


@dataclass(frozen=True)
class DiscreteAeroModel:
    """The speed-independent discrete-time aerodynamic model of a lattice.

    Parameters
    ----------
    lattice : Lattice
    relaxation : float
        Wake relaxation factor alpha.
    symmetric : bool
        If True (default) the model is restricted to spanwise-symmetric circulations, which is
        exact for a spanwise-uniform structure (the antisymmetric aerodynamic modes are neither
        excited by its downwash nor felt by its generalised forces) and halves the size.
        The 2D lattice has one strip and is unaffected.

    Attributes
    ----------
    A, B : ndarray, shape (n, n)
        Eq. 3 matrices in the model's coordinates (n = n_gamma, or the symmetric size).
    basis : ndarray, shape (n_gamma, n)
        Map from model coordinates to the full circulation vector (identity if not reduced).
    """

    lattice: Lattice
    relaxation: float
    symmetric: bool = True
    A: NDArray[np.float64] = field(init=False, repr=False)
    B: NDArray[np.float64] = field(init=False, repr=False)
    basis: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        a, b = aero_matrices(self.lattice, self.relaxation)
        if self.symmetric and self.lattice.spanwise > 1:
            basis = self.lattice.symmetric_basis()
            a, b = basis.T @ a @ basis, basis.T @ b @ basis
        else:
            basis = np.eye(self.lattice.n_gamma)
        object.__setattr__(self, "A", a)
        object.__setattr__(self, "B", b)
        object.__setattr__(self, "basis", basis)

    @property
    def size(self) -> int:
        """Number of aerodynamic states of the model."""
        return self.A.shape[0]

    @cached_property
    def body_rows(self) -> NDArray[np.float64]:
        """Map from body downwash values (n_body,) to the equation right-hand side (size,).

        ``basis.T`` restricted to the body rows: the downwash enters only the collocation rows.
        """
        return self.basis[self.lattice.body_index.ravel(), :].T

    @cached_property
    def pressure(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(select, cumulative) of :func:`pressure_operators` in model coordinates."""
        sel, cum = pressure_operators(self.lattice)
        return sel @ self.basis, cum @ self.basis

    def frequency_response(self, omega_dt: float, downwash: NDArray) -> NDArray[np.complex128]:
        """Harmonic circulation amplitudes for a harmonic body downwash.

        With Gamma^t = G exp(i omega t) and w^t = W exp(i omega t), Eq. 3 gives
        (z A + B) G = z W, z = exp(i omega dt).

        Parameters
        ----------
        omega_dt : float
            omega * dt, the phase advance per step (rad).
        downwash : ndarray, shape (n_body,) or (n_body, k)
            Complex body downwash amplitudes (nondimensional).

        Returns
        -------
        ndarray, shape (size,) or (size, k)
            Circulation amplitudes in model coordinates.
        """
        z = np.exp(1j * omega_dt)
        return np.linalg.solve(z * self.A + self.B, z * (self.body_rows @ downwash))

    def half_step_pressure(self, omega_dt: float, gamma: NDArray) -> NDArray[np.complex128]:
        """Harmonic amplitude of the Eq. 4 pressure, referred to its own time t + 1/2.

        Returns the complex amplitude P such that Delta_p_bar^{t+1/2} = P exp(i omega (t + dt/2))
        for the circulation amplitudes ``gamma`` (referred to integer steps).
        """
        z = np.exp(1j * omega_dt)
        sel, cum = self.pressure
        return (0.5 * (z + 1.0) * (sel @ gamma) + (z - 1.0) * (cum @ gamma)) / np.sqrt(z)
