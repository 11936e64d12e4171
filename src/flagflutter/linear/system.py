"""The coupled aeroelastic system in discrete time (paper Eqs. 22-25), linear part.

A validated :class:`~flagflutter.case.Case` builds the speed-independent operators once
(:func:`build_model`): the structural tensors, the lattice's A and B, and the mode shapes sampled
on the lattice. At a flow speed U, :meth:`AeroelasticModel.full` and :meth:`AeroelasticModel.rom`
return a :class:`DiscreteSystem`: plain matrices of the block form

    [[A2, -E2], [C2, D2]] x^{t+1} + [[A1, -E1], [C1, D1]] x^t = [0, -F_N]^{t+1/2}

with x = (aerodynamic states, theta), theta = (qdot, q), and time step dt = dx / U.

Structure (Eq. 22, linear terms), trapezoidal (Tustin) in nondimensional time t_bar = t / tau
with step h = dx / (U tau): the velocity and displacement rows are

    (qdot^{t+1} - qdot^t) + h [2 zeta Omega qdot + Omega^2 q]^{t+1/2} = h Q^{t+1/2}
    (q^{t+1} - q^t) - h qdot^{t+1/2} = 0,

with []^{t+1/2} the mean of the two time levels and Q^{t+1/2} the Eq. 5 generalised force of the
Eq. 4 half-step pressure, Q = (rho U^2 L^3 / D) F (see :mod:`flagflutter.aero.interface`).

Full model (Eq. 24): A2 = A, A1 = B, E2 = E (Eq. 23), E1 = 0.

Reduced-order model with static correction (Eq. 25): Gamma = X_Ra gamma + (A + B)^{-1} E theta,
with the aerodynamic eigenmodes A X Z + B X = 0 normalised Y^T A X = I; then A2 = I, A1 = -Z,
E2 = Y^T [I - A (A + B)^{-1}] E, E1 = -Y^T B (A + B)^{-1} E, C -> C X, D -> D + C (A + B)^{-1} E.
Complex-conjugate eigenpairs are carried in real coordinates (Re x, Im x), so the ROM is real.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from flagflutter.aero.interface import ModalInterface, modal_interface
from flagflutter.aero.lattice import Lattice
from flagflutter.aero.uvlm import DiscreteAeroModel
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.linear.transfer import CondensedKernel, CondensedSystem
from flagflutter.structure.modes import mode_shapes
from flagflutter.structure.tensors import StructuralTensors, structural_tensors

__all__ = ["AeroelasticModel", "AeroEigenmodes", "DiscreteSystem", "build_model", "lattice_of"]

Array = NDArray[np.float64]


def lattice_of(case: Case) -> Lattice:
    """The vortex lattice of a case (support + panel, 3D or infinite span)."""
    two_d = str(case.model.aerodynamics) == "2d"
    return Lattice(
        chord=case.chord,
        chordwise=case.lattice.chordwise,
        wake_rows=case.lattice.wake_rows,
        span=math.inf if two_d else case.plate.width,
        spanwise=1 if two_d else case.lattice.spanwise,
        support_length=case.support.length,
    )


@dataclass(frozen=True)
class DiscreteSystem:
    """Linear discrete-time aeroelastic system at one flow speed (matrices only, no state).

    Attributes
    ----------
    speed : float
        Flow speed U, m/s.
    dt : float
        Time step, s.
    a2, a1 : ndarray, shape (na, na)
        Aerodynamic state blocks.
    e2, e1 : ndarray, shape (na, 2n)
        Downwash coupling blocks (enter with a minus sign).
    c2, c1 : ndarray, shape (2n, na)
        Aerodynamic force blocks.
    d2, d1 : ndarray, shape (2n, 2n)
        Structural blocks (linear part).
    """

    speed: float
    dt: float
    a2: Array
    a1: Array
    e2: Array
    e1: Array
    c2: Array
    c1: Array
    d2: Array
    d1: Array
    aero_schur: tuple[NDArray, NDArray, NDArray] | None = field(default=None, repr=False)

    @property
    def n_aero(self) -> int:
        return self.a2.shape[0]

    @property
    def n_struct(self) -> int:
        """Structural state size 2 n (velocities then displacements)."""
        return self.d2.shape[0]

    def pencil(self) -> tuple[Array, Array]:
        """(L2, L1) with L2 x^{t+1} + L1 x^t = 0 (linear, unforced)."""
        l2 = np.block([[self.a2, -self.e2], [self.c2, self.d2]])
        l1 = np.block([[self.a1, -self.e1], [self.c1, self.d1]])
        return l2, l1

    def transition(self) -> Array:
        """Transition matrix T with x^{t+1} = T x^t."""
        l2, l1 = self.pencil()
        return -np.linalg.solve(l2, l1)

    def eigenvalues(self, vectors: bool = False):
        """Discrete-time eigenvalues z (and right eigenvectors if ``vectors``).

        Returns
        -------
        z : ndarray, shape (na + 2n,), complex
        v : ndarray, shape (na + 2n, na + 2n), complex, only if ``vectors``
        """
        t = self.transition()
        if vectors:
            return np.linalg.eig(t)
        return np.linalg.eigvals(t)

    def continuous(self, z: NDArray[np.complex128]) -> NDArray[np.complex128]:
        """Continuous-time eigenvalues s = ln(z) / dt, 1/s (z = 0 maps to -inf)."""
        z = np.asarray(z, dtype=complex)
        with np.errstate(divide="ignore"):
            return np.log(z) / self.dt

    def structural_matrix(self, z: complex) -> NDArray[np.complex128]:
        """F(z) of the eliminated problem F(z) theta = 0, shape (2n, 2n).

        Eliminating the aerodynamic states of (z L2 + L1) x = 0:
        F(z) = z D2 + D1 + (z C2 + C1) (z A2 + A1)^{-1} (z E2 + E1).
        """
        return self.structural_matrix_and_derivative(z)[0]

    def structural_matrix_and_derivative(
        self, z: complex
    ) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
        """F(z) and dF/dz, with one LU factorisation of z A2 + A1.

        With G = (z A2 + A1)^{-1} (z E2 + E1): dG/dz = (z A2 + A1)^{-1} (E2 - A2 G) and
        dF/dz = D2 + C2 G + (z C2 + C1) dG/dz.
        """
        if self.aero_schur is not None:
            cq2, cq1, pe2, pe1, t = self._schur_parts
            shifted = z * np.eye(t.shape[0]) - t
            y = sla.solve_triangular(shifted, z * pe2 + pe1)
            dy = sla.solve_triangular(shifted, pe2 - y)
            cz = z * cq2 + cq1
            f = z * self.d2 + self.d1 + cz @ y
            df = self.d2 + cq2 @ y + cz @ dy
            return f, df
        lu = sla.lu_factor(z * self.a2 + self.a1)
        g = sla.lu_solve(lu, z * self.e2 + self.e1)
        dg = sla.lu_solve(lu, self.e2 - self.a2 @ g)
        cz = z * self.c2 + self.c1
        f = z * self.d2 + self.d1 + cz @ g
        df = self.d2 + self.c2 @ g + cz @ dg
        return f, df

    @cached_property
    def _schur_parts(self) -> tuple[NDArray, ...]:
        """Aerodynamic pencil in Schur coordinates (see ``aero_schur``).

        With -A2^{-1} A1 = Q T Q^H (complex Schur, T upper triangular) and P = Q^H A2^{-1},
        (z A2 + A1)^{-1} = Q (z I - T)^{-1} P: each resolvent is a triangular solve.
        """
        q, t, p = self.aero_schur
        return self.c2 @ q, self.c1 @ q, p @ self.e2, p @ self.e1, t


@dataclass(frozen=True)
class AeroEigenmodes:
    """Aerodynamic eigenmodes of A Gamma^{t+1} + B Gamma^t = 0, symmetric subspace.

    Attributes
    ----------
    z : ndarray, complex, shape (na,)
        Eigenvalues, ordered by |ln z| (slowest decay / lowest frequency first).
    right, left : ndarray, complex, shape (na, na)
        X and Y with Y^T A X = I (so Y^T B X = -diag(z)).
    """

    z: NDArray[np.complex128]
    right: NDArray[np.complex128]
    left: NDArray[np.complex128]

    def real_basis(self, count: int) -> tuple[Array, Array, Array, int]:
        """Real ROM basis of the first ``count`` modes (a split conjugate pair is completed).

        Returns
        -------
        X, Y : ndarray, shape (na, r)
            Real right and left bases with Y^T A X = I.
        Z : ndarray, shape (r, r)
            Real block-diagonal eigenvalue matrix, Y^T B X = -Z.
        r : int
            Number of real coordinates actually used (``count`` or ``count + 1``).
        """
        z = self.z
        cols_x, cols_y, blocks = [], [], []
        i = 0
        while i < min(count, len(z)):
            zi = z[i]
            if abs(zi.imag) <= 1e-12 * max(1.0, abs(zi)):
                cols_x.append(self.right[:, i].real)
                cols_y.append(self.left[:, i].real)
                blocks.append(np.array([[zi.real]]))
                i += 1
                continue
            # the partner is the next eigenvalue (conjugates have equal |ln z|)
            j = i + 1
            if j >= len(z) or abs(z[j] - np.conj(zi)) > 1e-8 * max(1.0, abs(zi)):
                raise RuntimeError("aerodynamic eigenvalues are not in conjugate pairs")
            x, y = self.right[:, i], self.left[:, i]
            cols_x += [x.real, x.imag]
            cols_y += [2.0 * y.real, -2.0 * y.imag]
            blocks.append(np.array([[zi.real, zi.imag], [-zi.imag, zi.real]]))
            i += 2
        return (
            np.column_stack(cols_x),
            np.column_stack(cols_y),
            sla.block_diag(*blocks),
            len(cols_x),
        )


@dataclass(frozen=True)
class AeroelasticModel:
    """Speed-independent operators of a case (built once, used at every speed).

    Use :func:`build_model` to construct. The dense aerodynamic matrices (``aero``) are
    assembled only when first needed (the dense pencil, the ROM); the wake-condensed full model
    (:meth:`condensed`) never needs them.
    """

    case: Case
    lattice: Lattice
    tensors: StructuralTensors
    interface: ModalInterface
    symmetric: bool = True
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @cached_property
    def aero(self) -> DiscreteAeroModel:
        """The dense discrete-time aerodynamic model (Eq. 3), built on first use."""
        return DiscreteAeroModel(self.lattice, self.case.lattice.wake_relaxation, self.symmetric)

    # -- constants ---------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        return self.tensors.n_modes

    @property
    def time_scale(self) -> float:
        """tau = sqrt(m_p L^4 / D), s."""
        return self.case.plate.time_scale

    @property
    def natural_frequencies_hz(self) -> Array:
        """In-vacuo natural frequencies lambda^2 / (2 pi tau), Hz."""
        return self.tensors.omega / (2.0 * math.pi * self.time_scale)

    def time_step(self, speed: float) -> float:
        """Aerodynamic time step dt = dx / U, s."""
        return self.lattice.dx / speed

    def dynamic_pressure_parameter(self, speed: float) -> float:
        """rho U^2 L^3 / D (nondimensional)."""
        p = self.case.plate
        return self.case.flow.density * speed**2 * p.length**3 / p.bending_stiffness

    def velocity_scale(self, speed: float) -> float:
        """L / (U tau): panel velocity dw/dt over U per unit nondimensional qdot."""
        return self.case.plate.length / (speed * self.time_scale)

    # -- blocks ------------------------------------------------------------------------------
    def structural_blocks(self, speed: float, dt: float | None = None) -> tuple[Array, Array]:
        """D2, D1 of the trapezoidal structural step (linear part), shape (2n, 2n).

        The step is ``dt`` (s) if given, else the aerodynamic step dx / U.
        """
        n = self.n_modes
        h = (self.time_step(speed) if dt is None else dt) / self.time_scale
        om = self.tensors.omega
        zeta = self.case.plate.damping_ratio
        eye = np.eye(n)
        damp = np.diag(h * zeta * om)
        stiff = np.diag(0.5 * h * om**2)
        d2 = np.block([[eye + damp, stiff], [-0.5 * h * eye, eye]])
        d1 = np.block([[-eye + damp, stiff], [-0.5 * h * eye, -eye]])
        return d2, d1

    @cached_property
    def _downwash_parts(self) -> tuple[Array, Array]:
        """Downwash per unit qdot (times L/(U tau)) and per unit q, in aero coordinates."""
        rows = self.aero.body_rows
        return -rows @ self.interface.shape, -rows @ self.interface.slope

    def downwash_matrix(self, speed: float) -> Array:
        """E of Eq. 23 in aerodynamic coordinates, shape (na, 2n), theta = (qdot, q)."""
        ev, ed = self._downwash_parts
        return np.hstack([self.velocity_scale(speed) * ev, ed])

    @cached_property
    def _force_parts(self) -> tuple[Array, Array]:
        """Generalised force per unit (G1 + G0)/2 and per unit (G1 - G0), shape (n, na)."""
        sel, cum = self.aero.pressure
        return self.interface.steady_weights @ sel, self.interface.unsteady_weights @ cum

    def force_blocks(self, speed: float, dt: float | None = None) -> tuple[Array, Array]:
        """C2, C1 of Eq. 22, shape (2n, na).

        With a step ``dt`` other than dx / U the unsteady pressure term, a difference of
        circulations over one step (Eq. 4), is rescaled by (dx / U) / dt so that it stays
        rho d(potential jump)/dt.
        """
        fs, fu = self._force_parts
        lam = self.dynamic_pressure_parameter(speed)
        dt_a = self.time_step(speed)
        dt = dt_a if dt is None else dt
        h = dt / self.time_scale
        r = dt_a / dt
        p2 = lam * (0.5 * fs + r * fu)
        p1 = lam * (0.5 * fs - r * fu)
        zero = np.zeros_like(p2)
        return np.vstack([-h * p2, zero]), np.vstack([-h * p1, zero])

    # -- systems -----------------------------------------------------------------------------
    def full(self, speed: float) -> DiscreteSystem:
        """The full linear model of Eq. 24 at flow speed ``speed`` (m/s)."""
        _check_speed(speed)
        d2, d1 = self.structural_blocks(speed)
        c2, c1 = self.force_blocks(speed)
        e = self.downwash_matrix(speed)
        return DiscreteSystem(
            speed=float(speed),
            dt=self.time_step(speed),
            a2=self.aero.A,
            a1=self.aero.B,
            e2=e,
            e1=np.zeros_like(e),
            c2=c2,
            c1=c1,
            d2=d2,
            d1=d1,
            aero_schur=self.aero_schur,
        )

    @cached_property
    def aero_schur(self) -> tuple[NDArray, NDArray, NDArray]:
        """(Q, T, P) with -A^{-1} B = Q T Q^H (complex Schur) and P = Q^H A^{-1}.

        Speed-independent; makes every resolvent (z A + B)^{-1} of the full model a
        backward-stable triangular solve (used by the eigenvalue tracking).
        """
        lu = sla.lu_factor(self.aero.A)
        m = -sla.lu_solve(lu, self.aero.B)
        t, q = sla.schur(m, output="complex")
        p = sla.lu_solve(lu, q.conj(), trans=1).T  # Q^H A^{-1} = (A^{-T} conj(Q))^T
        return q, t, p

    @cached_property
    def eigenmodes(self) -> AeroEigenmodes:
        """Aerodynamic eigenmodes (computed once per model)."""
        z, vl, vr = sla.eig(-self.aero.B, self.aero.A, left=True, right=True)
        y = np.conj(vl)
        scale = np.einsum("ij,ik,kj->j", y, self.aero.A, vr)
        y = y / scale
        order = np.lexsort((np.imag(z), np.abs(np.log(z.astype(complex)))))
        return AeroEigenmodes(z=z[order], right=vr[:, order], left=y[:, order])

    @cached_property
    def _static_parts(self) -> tuple[Array, Array]:
        """(A + B)^{-1} times the two downwash parts, shape (na, n) each."""
        lu = sla.lu_factor(self.aero.A + self.aero.B)
        ev, ed = self._downwash_parts
        return sla.lu_solve(lu, ev), sla.lu_solve(lu, ed)

    def rom_basis(self, modes: int) -> tuple[Array, Array, Array, int]:
        """Cached real ROM basis (X, Y, Z, r) of ``modes`` aerodynamic eigenmodes."""
        key = ("rom", int(modes))
        if key not in self._cache:
            self._cache[key] = self.eigenmodes.real_basis(int(modes))
        return self._cache[key]

    def rom(self, speed: float, modes: int, dt: float | None = None) -> DiscreteSystem:
        """The reduced-order model of Eq. 25 with ``modes`` aerodynamic eigenmodes.

        A complex eigenpair split by ``modes`` is completed, so the ROM may carry
        ``modes + 1`` states; ``modes`` >= the aerodynamic size reproduces the full model.

        ``dt`` (s) re-samples the ROM at a step other than the lattice's dx / U (the paper's
        Section 4.2.2: the ROM's step can be chosen for numerical stability). The aerodynamic
        state equation a2 z gamma + a1 gamma = (z e2 + e1) theta is mapped through the
        bilinear (Tustin) equivalence s = (2/dt_a)(z - 1)/(z + 1) = (2/dt)(z' - 1)/(z' + 1),
        i.e. z = ((1 + r) z' + 1 - r) / ((1 - r) z' + 1 + r), r = dt_a / dt, which gives
        a2' = (1+r) a2 + (1-r) a1, a1' = (1-r) a2 + (1+r) a1 (and likewise e2', e1'); the
        structure and the force blocks are built with the new step. ``dt = dx / U`` (or None)
        is Eq. 25 exactly.
        """
        _check_speed(speed)
        if not 1 <= modes <= self.aero.size:
            raise InputError(f"rom_modes: must be in [1, {self.aero.size}] (got {modes})")
        if dt is not None and not (math.isfinite(dt) and dt > 0):
            raise InputError(f"dt: must be > 0 s (got {dt!r})")
        x, y, z, r = self.rom_basis(modes)
        d2, d1 = self.structural_blocks(speed, dt)
        c2, c1 = self.force_blocks(speed, dt)
        e = self.downwash_matrix(speed)
        sv, sd = self._static_parts
        s_e = np.hstack([self.velocity_scale(speed) * sv, sd])  # (A + B)^{-1} E
        a, b = self.aero.A, self.aero.B
        a2, a1 = np.eye(r), -z
        e2, e1 = y.T @ e - (y.T @ a) @ s_e, -(y.T @ b) @ s_e
        dt_a = self.time_step(speed)
        if dt is not None and dt != dt_a:
            ratio = dt_a / dt
            al, be = 1.0 + ratio, 1.0 - ratio
            a2, a1 = al * a2 + be * a1, be * a2 + al * a1
            e2, e1 = al * e2 + be * e1, be * e2 + al * e1
        return DiscreteSystem(
            speed=float(speed),
            dt=dt_a if dt is None else float(dt),
            a2=a2,
            a1=a1,
            e2=e2,
            e1=e1,
            c2=c2 @ x,
            c1=c1 @ x,
            d2=d2 + c2 @ s_e,
            d1=d1 + c1 @ s_e,
        )

    def structure_only(self, dt: float) -> DiscreteSystem:
        """The structure alone (no aerodynamics) with time step ``dt`` (s): forced response."""
        if not (math.isfinite(dt) and dt > 0):
            raise InputError(f"dt: must be > 0 s (got {dt!r})")
        d2, d1 = self.structural_blocks(1.0, dt)
        n2 = d2.shape[0]
        empty = np.zeros((0, 0))
        return DiscreteSystem(
            speed=0.0,
            dt=float(dt),
            a2=empty,
            a1=empty,
            e2=np.zeros((0, n2)),
            e1=np.zeros((0, n2)),
            c2=np.zeros((n2, 0)),
            c1=np.zeros((n2, 0)),
            d2=d2,
            d1=d1,
        )

    @cached_property
    def condensed_kernel(self) -> CondensedKernel:
        """Body-sized, wake-condensed influence operators (:mod:`flagflutter.linear.transfer`)."""
        return CondensedKernel(self.lattice, self.case.lattice.wake_relaxation)

    @cached_property
    def _condensed_parts(self) -> tuple[Array, Array, Array, Array]:
        """Body-coordinate downwash (per qdot, per q) and force (steady, unsteady) parts."""
        sb = self.condensed_kernel.body_basis
        lat = self.lattice
        cum = np.kron(np.eye(lat.spanwise), np.tril(np.ones((lat.chordwise, lat.chordwise))))
        ev = -sb.T @ self.interface.shape
        ed = -sb.T @ self.interface.slope
        fs = self.interface.steady_weights @ sb
        fu = self.interface.unsteady_weights @ cum @ sb
        return ev, ed, fs, fu

    def condensed(self, speed: float) -> CondensedSystem:
        """The full model (Eq. 24) at ``speed`` as a wake-condensed z-domain problem.

        Same eigenvalues as :meth:`full` (off the aerodynamic poles) at the cost of the body
        size: for lattices too fine for the dense pencil.
        """
        _check_speed(speed)
        ev, ed, fs, fu = self._condensed_parts
        lam = self.dynamic_pressure_parameter(speed)
        h = self.time_step(speed) / self.time_scale
        zero = np.zeros_like(fs)
        d2, d1 = self.structural_blocks(speed)
        return CondensedSystem(
            speed=float(speed),
            dt=self.time_step(speed),
            kernel=self.condensed_kernel,
            e=np.hstack([self.velocity_scale(speed) * ev, ed]),
            c2=np.vstack([-h * lam * (0.5 * fs + fu), zero]),
            c1=np.vstack([-h * lam * (0.5 * fs - fu), zero]),
            d2=d2,
            d1=d1,
        )

    def system(self, speed: float, aero: str = "full", rom_modes: int = 11) -> DiscreteSystem:
        """``full(speed)`` or ``rom(speed, rom_modes)`` by name."""
        if str(aero) == "full":
            return self.full(speed)
        if str(aero) == "rom":
            return self.rom(speed, rom_modes)
        raise InputError(f"aero: must be one of 'full', 'rom' (got {aero!r})")


def _check_speed(speed: float) -> None:
    if not (math.isfinite(speed) and 0.0 < speed <= 1e4):
        raise InputError(f"speed: must be in (0, 1e4] m/s (got {speed!r})")


def build_model(case: Case, *, symmetric: bool = True) -> AeroelasticModel:
    """Build the speed-independent aeroelastic operators of a case.

    Parameters
    ----------
    case : Case
    symmetric : bool
        Restrict the lattice to spanwise-symmetric circulations (exact for this structure;
        see :class:`~flagflutter.aero.uvlm.DiscreteAeroModel`).

    Returns
    -------
    AeroelasticModel
    """
    lat = lattice_of(case)
    n = case.model.modes
    if lat.chordwise * case.plate.length / case.chord < 2:  # also checked by the case
        raise InputError("lattice.chordwise: the panel must carry at least 2 elements")
    interface = modal_interface(
        lat,
        lambda xi, d: mode_shapes(n, xi, d),
        panel_length=case.plate.length,
        force_sampling=str(case.lattice.force_sampling),
    )
    return AeroelasticModel(
        case=case,
        lattice=lat,
        tensors=structural_tensors(n),
        interface=interface,
        symmetric=symmetric,
    )
