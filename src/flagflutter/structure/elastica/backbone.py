"""Backbones (frequency vs amplitude) of free vibration of the exact and the cubic cantilever.

Single-mode restriction, exact period by quadrature
---------------------------------------------------
Keeping one coordinate, the conservative one-degree-of-freedom system
``E = 1/2 m(a) adot^2 + U(a)`` has the period ``T = 4 int_0^A da / adot``. With
``a = A sin phi`` the turning-point singularity disappears:

* exact elastica, ``theta = a psi_m`` (:class:`flagflutter.structure.elastica.plate.Elastica`):
  ``m(a) = M_mm(a)``, ``U = 1/2 lambda_m^4 a^2``, so ``T = 4 int_0^{pi/2} sqrt(m / k) dphi``;
* cubic model (Eq. 21 with one mode, :mod:`flagflutter.structure.backbone`):
  ``m(q) = 1 + M q^2``, ``U = 1/2 omega_0^2 q^2 + 1/4 K q^4``, so
  ``T = 4 int_0^{pi/2} sqrt(m(q) / (omega_0^2 + K A^2 (1 + sin^2 phi) / 2)) dphi``.

Both integrands are smooth and periodic in ``phi``; Gauss-Legendre with 32 points gives the
period to round-off. The time along the orbit, ``t(phi) = int_0^phi sqrt(m / ...) dphi``, gives
the first-harmonic amplitude of the trailing-edge motion by the same quadrature, so the two
models are compared at the same measured quantity (the first harmonic of ``w_tip(t) / L``, as
the harmonic balance of :func:`flagflutter.structure.backbone.backbone_frequency_ratio`).

By Lindstedt-Poincare, the ``O(A^2)`` frequency correction of a system with no quadratic
terms depends only on the projection of the cubic terms on the linear mode: the higher modes
are excited at ``O(A^3)`` and shift the frequency at ``O(A^4)``. Since the cubic model is the
fourth-order expansion of the exact Lagrangian, the single-mode exact, the multi-mode exact and
the cubic model share the coefficient ``c`` of ``omega / omega_0 = 1 + c (w_tip / L)^2``.

Multi-mode periodic orbits by shooting
--------------------------------------
:func:`shooting_backbone` finds the symmetric periodic orbit (nonlinear normal mode) of the
full ``n``-coordinate model started from rest, ``a(0) = (.., A, ..)``, ``adot(0) = 0``: by
time-reversal symmetry ``adot(T / 2) = 0``, ``n`` conditions for the ``n - 1`` free initial
coordinates and the period. Integration by ``scipy.integrate.solve_ivp`` (DOP853), Newton
with a finite-difference Jacobian.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from flagflutter.errors import InputError
from flagflutter.structure.elastica.plate import Elastica
from flagflutter.structure.modes import composite_gauss_legendre
from flagflutter.structure.tensors import StructuralTensors

__all__ = [
    "BackbonePoint",
    "cubic_single_mode_backbone",
    "elastica_single_mode_backbone",
    "shooting_backbone",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BackbonePoint:
    """One point of a backbone curve (nondimensional).

    Attributes
    ----------
    mode : int
        1-based mode number.
    coordinate : float
        Amplitude ``A`` of the mode's own coordinate at the turning point.
    tip_peak : float
        Largest trailing-edge deflection ``max |w_tip| / L`` over the orbit.
    tip_first_harmonic : float
        Amplitude of the first harmonic of ``w_tip(t) / L``.
    frequency_ratio : float
        ``omega / omega_0`` with ``omega_0 = lambda_m^2``.
    """

    mode: int
    coordinate: float
    tip_peak: float
    tip_first_harmonic: float
    frequency_ratio: float

    def to_dict(self) -> dict[str, float | int]:
        """Plain ``dict`` (JSON-ready)."""
        return asdict(self)


_PHI, _WPHI = np.polynomial.legendre.leggauss(32)
_PHI, _WPHI = 0.25 * math.pi * (_PHI + 1.0), 0.25 * math.pi * _WPHI
_CUMULATIVE = composite_gauss_legendre(1, 32)  # the same 32 nodes, scaled to [0, 1]


def _quarter_orbit(dt_dphi: FloatArray, tip: FloatArray) -> tuple[float, float]:
    """Period and first-harmonic tip amplitude from ``dt/dphi`` and ``w_tip`` at ``_PHI``.

    The motion has the symmetries of ``sin``: ``w_tip(t)`` odd in ``t`` about the zero crossing
    and even about the turning point. With ``phi`` from the zero crossing (``a = A sin phi``)
    ``b1 = (8 / T) int_0^{T/4} w_tip sin(omega t) dt``; ``t(phi)`` needs the cumulative integral,
    done by exact integration of the Gauss interpolant (same rule as the quadrature).
    """
    quarter = float(dt_dphi @ _WPHI)
    period = 4.0 * quarter
    t_nodes = 0.5 * math.pi * _CUMULATIVE.cumulative(dt_dphi)  # rule on [0, 1], phi = pi/2 u
    b1 = 8.0 / period * float((tip * np.sin(2.0 * math.pi * t_nodes / period) * dt_dphi) @ _WPHI)
    return period, b1


def _check_mode(n: int, mode: int) -> int:
    if not 1 <= mode <= n:
        raise InputError(f"mode: must be in 1..{n} (got {mode})", field="mode")
    return mode - 1


def elastica_single_mode_backbone(
    model: Elastica, mode: int, amplitudes: ArrayLike
) -> list[BackbonePoint]:
    """Exact backbone of the elastica restricted to ``theta = a psi_m`` (modes basis).

    Parameters
    ----------
    model : Elastica
        Model with the ``"modes"`` basis and ``n_modes >= mode``.
    mode : int
        1-based mode number.
    amplitudes : array_like, shape (K,)
        Coordinate amplitudes ``A`` (``theta = A psi_m`` at the turning point), > 0.

    Returns
    -------
    list of BackbonePoint, length K
    """
    if model.basis != "modes":
        raise InputError("model.basis: the single-mode backbone needs the modes basis", "basis")
    k = _check_mode(model.n_modes, mode)
    stiff = float(model.stiffness[k, k])
    omega0 = math.sqrt(stiff)
    out = []
    for amp in np.atleast_1d(np.asarray(amplitudes, dtype=float)):
        coords = np.zeros((_PHI.size, model.n_modes))
        coords[:, k] = amp * np.sin(_PHI)
        mass = np.array([model.mass_matrix(c)[k, k] for c in coords])
        dt_dphi = np.sqrt(mass / stiff)
        tip = model.tip(coords)[1]
        period, b1 = _quarter_orbit(dt_dphi, tip)
        turning = np.zeros(model.n_modes)
        turning[k] = amp
        peak = abs(float(model.tip(turning)[1]))
        out.append(BackbonePoint(mode, float(amp), peak, abs(b1), 2 * math.pi / period / omega0))
    return out


def cubic_single_mode_backbone(
    tensors: StructuralTensors, mode: int, amplitudes: ArrayLike
) -> list[BackbonePoint]:
    """Exact periodic-orbit backbone of the single-mode cubic model (Eq. 21, one mode).

    Unlike :func:`flagflutter.structure.backbone.backbone_frequency_ratio` (first-harmonic
    balance) this is the exact period of ``(1 + M q^2) qdd + M q qd^2 + omega_0^2 q + K q^3 = 0``.

    Parameters
    ----------
    tensors : StructuralTensors
    mode : int
        1-based mode number.
    amplitudes : array_like, shape (K,)
        Modal amplitudes ``A`` of ``q``; the trailing edge moves as ``w_tip = q phi_m(1)``.

    Returns
    -------
    list of BackbonePoint, length K
    """
    k = _check_mode(tensors.n_modes, mode)
    kk, mm = float(tensors.stiffness[k, k, k, k]), float(tensors.inertia[k, k, k, k])
    omega0, tip1 = float(tensors.omega[k]), float(tensors.tip[k])
    out = []
    for amp in np.atleast_1d(np.asarray(amplitudes, dtype=float)):
        q = amp * np.sin(_PHI)
        stiff = omega0**2 + 0.5 * kk * amp**2 * (1.0 + np.sin(_PHI) ** 2)
        dt_dphi = np.sqrt((1.0 + mm * q * q) / stiff)
        period, b1 = _quarter_orbit(dt_dphi, tip1 * q)
        out.append(BackbonePoint(mode, float(amp), abs(tip1 * amp), abs(b1),
                                 2 * math.pi / period / omega0))  # fmt: skip
    return out


def shooting_backbone(
    model: Elastica | StructuralTensors,
    mode: int,
    amplitude: float,
    *,
    guess: ArrayLike | None = None,
    rtol: float = 1e-11,
    tol: float = 1e-10,
) -> tuple[BackbonePoint, FloatArray]:
    """Periodic orbit of the full ``n``-coordinate model through ``a_m(0) = A``, at rest.

    Parameters
    ----------
    model : Elastica or StructuralTensors
        The exact elastica (modes basis) or the cubic model (Eq. 21, undamped, unforced).
    mode : int
        1-based mode followed.
    amplitude : float
        ``A = a_m(0)`` (turning point), > 0.
    guess : array_like, shape (n + 1,), optional
        Initial coordinates (``a(0)`` with entry ``m`` ignored) and the period, e.g. the
        previous point of a continuation; by default the linear mode and period.
    rtol : float
        ``solve_ivp`` relative tolerance (absolute ``rtol * 1e-3``).
    tol : float
        Newton tolerance on the half-period velocity residual, relative to ``A omega_0``.

    Returns
    -------
    point : BackbonePoint
        ``tip_peak`` is ``|w_tip|`` at the turning point; ``tip_first_harmonic`` is from the
        trapezoid rule on 256 samples of the orbit (spectrally accurate for a periodic signal).
    state : ndarray, shape (n + 1,)
        Converged ``a(0)`` and the period (to continue with ``guess=``).
    """
    if isinstance(model, Elastica):
        if model.basis != "modes":
            raise InputError("model.basis: shooting_backbone needs the modes basis", "basis")
        n = model.n_modes
        accel = model.acceleration

        def tip_of(states: FloatArray) -> FloatArray:
            return model.tip(states)[1]
    else:
        n = model.n_modes
        accel = model.acceleration
        tip_vec = np.asarray(model.tip)

        def tip_of(states: FloatArray) -> FloatArray:
            return states @ tip_vec
    k = _check_mode(n, mode)
    omega0 = (math.sqrt(float(model.stiffness[k, k])) if isinstance(model, Elastica)
              else float(model.omega[k]))  # fmt: skip
    if guess is None:
        x = np.zeros(n + 1)
        x[n] = 2.0 * math.pi / omega0
    else:
        x = np.array(guess, dtype=float)
    x[k] = amplitude
    free = [i for i in range(n + 1) if i != k]

    def rhs(_t: float, y: FloatArray) -> FloatArray:
        return np.concatenate([y[n:], accel(y[:n], y[n:])])

    def shoot(z: FloatArray, dense: bool = False):
        y0 = np.concatenate([z[:n], np.zeros(n)])
        span = (0.0, z[n]) if dense else (0.0, 0.5 * z[n])
        return solve_ivp(rhs, span, y0, method="DOP853", rtol=rtol, atol=rtol * 1e-3,
                         dense_output=dense)  # fmt: skip

    def residual(z: FloatArray) -> FloatArray:
        return shoot(z).y[n:, -1]

    for _ in range(12):
        res = residual(x)
        if np.linalg.norm(res) < tol * max(1.0, amplitude * omega0):
            break
        jac = np.empty((n, n))
        for col, i in enumerate(free):
            h = 1e-7 * max(1.0, abs(x[i]))
            xp = x.copy()
            xp[i] += h
            jac[:, col] = (residual(xp) - res) / h
        step = np.linalg.solve(jac, -res)
        # damp steps larger than the amplitude itself (a bad guess near an internal resonance
        # would otherwise send the next shot far off the orbit, into very stiff motion)
        step *= min(1.0, 0.5 * amplitude / max(np.max(np.abs(step[:-1]), initial=0.0), 1e-300))
        x[free] += step
    else:
        raise RuntimeError(f"shooting_backbone: no convergence at amplitude {amplitude}")
    sol = shoot(x, dense=True)
    t = np.linspace(0.0, x[n], 257)[:-1]
    tip = tip_of(sol.sol(t)[:n].T)
    b1 = 2.0 * abs(float(np.mean(tip * np.cos(2.0 * math.pi * t / x[n]))))
    point = BackbonePoint(mode, float(amplitude), abs(float(tip[0])), b1,
                          2.0 * math.pi / x[n] / omega0)  # fmt: skip
    return point, x
