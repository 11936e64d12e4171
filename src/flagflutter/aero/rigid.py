"""Verification of the vortex lattice on rigid flat wings: steady lift slope, harmonic heave.

These are user commands (``flagflutter aero steady`` / ``aero heave``): an aerodynamic code's
users need to see it reproduce classic results before trusting its flutter speeds.

Sign conventions: z up, heave displacement h(t) positive up, lift positive up. A wing heaving
with velocity h_dot sees the effective incidence -h_dot / U, so its quasi-steady 2D lift per unit
span is l_qs = -2 pi rho U (c/2) h_dot. Theodorsen (1935) splits the lift of a heaving thin
airfoil into the apparent-mass part l_nc = -pi rho (c/2)^2 h_ddot and the circulatory part
l_c = C(k) l_qs, with k = omega c / (2 U).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import hankel2

from flagflutter.aero.lattice import Lattice, influence_matrix
from flagflutter.aero.uvlm import harmonic_circulation
from flagflutter.errors import InputError

__all__ = [
    "SteadyLiftResult",
    "HeaveResult",
    "steady_lift_slope",
    "heave_response",
    "theodorsen",
    "helmbold_lift_slope",
]


def theodorsen(k: float | np.ndarray) -> complex | np.ndarray:
    """Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)), Hankel functions of 2nd kind."""
    h1 = hankel2(1, k)
    h0 = hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def helmbold_lift_slope(aspect_ratio: float) -> float:
    """Helmbold's lift-curve slope of a thin wing, 2 pi A / (2 + sqrt(A^2 + 4)), per rad.

    A semi-empirical fit to lifting-surface theory (within a few per cent for rectangular
    wings of aspect ratio 0.5..10), given as a reference, not as a truth.
    """
    a = aspect_ratio
    return 2.0 * math.pi * a / (2.0 + math.sqrt(a * a + 4.0))


def _check(name: str, value: float, low: float, high: float, *, integer: bool = False) -> None:
    ok = math.isfinite(value) and low <= value <= high
    if integer and ok:
        ok = float(value).is_integer()
    if not ok:
        kind = "an integer" if integer else "a number"
        raise InputError(f"{name}: must be {kind} in [{low:g}, {high:g}] (got {value!r})")


def _lattice(
    chord: float, span: float, chordwise: int, spanwise: int, wake_rows: int, aerodynamics: str
) -> Lattice:
    _check("chord", chord, 1e-6, 1e6)
    _check("chordwise", chordwise, 1, 2000, integer=True)
    _check("wake_rows", wake_rows, 1, 100000, integer=True)
    two_d = str(aerodynamics) == "2d"
    if str(aerodynamics) not in ("2d", "3d"):
        raise InputError(f"aerodynamics: must be one of '3d', '2d' (got {aerodynamics!r})")
    if not two_d:
        _check("span", span, 1e-6, 1e6)
        _check("spanwise", spanwise, 1, 400, integer=True)
    return Lattice(
        chord=float(chord),
        chordwise=int(chordwise),
        wake_rows=int(wake_rows),
        span=math.inf if two_d else float(span),
        spanwise=1 if two_d else int(spanwise),
    )


@dataclass(frozen=True)
class SteadyLiftResult:
    """Steady lift-curve slope of a rigid flat rectangular wing.

    Attributes
    ----------
    lift_slope_per_rad : float
        dC_L / d alpha, per radian (C_L on the planform area c b).
    aspect_ratio : float
        b / c (inf for 2D).
    span_loading : ndarray, shape (spanwise,)
        Section lift coefficient of each strip per radian, c_l / alpha.
    """

    lift_slope_per_rad: float
    aspect_ratio: float
    span_loading: np.ndarray

    def to_dict(self) -> dict:
        return {
            "lift_slope_per_rad": self.lift_slope_per_rad,
            "aspect_ratio": self.aspect_ratio,
            "span_loading_per_rad": self.span_loading.tolist(),
        }


def steady_lift_slope(
    chord: float,
    span: float = math.inf,
    chordwise: int = 20,
    spanwise: int = 10,
    aerodynamics: str = "3d",
) -> SteadyLiftResult:
    """Steady lift slope of a flat rectangular wing by the horseshoe vortex lattice.

    Horseshoes with trailing legs to infinity (steady wake), small incidence alpha: the body
    rows of Eq. 1 with w_bar = alpha at every collocation point.

    Parameters
    ----------
    chord, span : float
        Chord c and span b, m (span ignored for ``aerodynamics="2d"``).
    chordwise, spanwise : int
        Lattice size.
    aerodynamics : {"3d", "2d"}

    Returns
    -------
    SteadyLiftResult
    """
    lat = _lattice(chord, span, chordwise, spanwise, 1, aerodynamics)
    k = influence_matrix(lat)[:, lat.body_index.ravel()]
    gamma = np.linalg.solve(k, np.ones(lat.n_body)).reshape(lat.spanwise, lat.chordwise)
    # strip lift l = rho U^2 dx sum(Gamma_bar); c_l = l / (q c) = 2 sum(Gamma_bar) / N
    section = 2.0 * gamma.sum(axis=1) / lat.chordwise
    return SteadyLiftResult(
        lift_slope_per_rad=float(section.mean()),
        aspect_ratio=lat.span / lat.chord,
        span_loading=section,
    )


@dataclass(frozen=True)
class HeaveResult:
    """Harmonic heave of a rigid flat wing: the effective Theodorsen function.

    Attributes
    ----------
    reduced_frequency : float
        k = omega c / (2 U).
    lift_deficiency : complex
        Mid-span section's circulatory lift over its quasi-steady 2D value, l_c / l_qs, with
        l_c = l - l_nc and the 2D apparent-mass lift l_nc = -pi rho (c/2)^2 h_ddot subtracted
        (see the module docstring). In 2D it tends to Theodorsen's C(k) as the lattice is
        refined.
    theodorsen : complex
        C(k), for comparison.
    """

    reduced_frequency: float
    lift_deficiency: complex
    theodorsen: complex

    def to_dict(self) -> dict:
        c, t = self.lift_deficiency, self.theodorsen
        return {
            "reduced_frequency": self.reduced_frequency,
            "lift_deficiency": {"real": c.real, "imag": c.imag},
            "theodorsen": {"real": t.real, "imag": t.imag},
        }


def heave_response(
    chord: float,
    span: float = math.inf,
    chordwise: int = 40,
    spanwise: int = 10,
    wake_rows: int = 400,
    reduced_frequency: float = 0.5,
    wake_relaxation: float = 0.992,
    aerodynamics: str = "3d",
) -> HeaveResult:
    """Lift of a rigid flat wing in harmonic heave by the discrete-time lattice (Eqs. 1-4).

    The steady-state harmonic response of Eq. 3 is solved directly at
    z = exp(i omega dt), omega dt = 2 k / chordwise, and the mid-span strip's Eq. 4 pressure,
    referred to its own time t + 1/2, is integrated over the chord.

    Parameters
    ----------
    chord, span : float
        m.
    chordwise, spanwise, wake_rows : int
    reduced_frequency : float
        k = omega c / (2 U), 0 < k <= 10.
    wake_relaxation : float
        alpha in (0, 1].
    aerodynamics : {"3d", "2d"}

    Returns
    -------
    HeaveResult
    """
    _check("reduced_frequency", reduced_frequency, 1e-4, 10.0)
    _check("wake_relaxation", wake_relaxation, 1e-9, 1.0)
    lat = _lattice(chord, span, chordwise, spanwise, wake_rows, aerodynamics)
    k = float(reduced_frequency)
    omega_dt = 2.0 * k / lat.chordwise
    z = np.exp(1j * omega_dt)
    # h_dot = -U w_bar: unit downwash amplitude w_bar = 1 means h_dot = -U.
    gamma = harmonic_circulation(lat, wake_relaxation, omega_dt, np.ones(lat.n_body))
    gamma = gamma.reshape(lat.spanwise, lat.chordwise)
    # Eq. 4 at t + 1/2, referred to its own time (divide by z^(1/2))
    dp = (0.5 * (z + 1.0) * gamma + (z - 1.0) * np.cumsum(gamma, axis=1)) / np.sqrt(z)
    m = lat.spanwise
    mid = dp[(m - 1) // 2 : m // 2 + 1].mean(axis=0)  # centre strip, or the two central ones
    lift = mid.sum()  # l / (rho U^2 dx)
    lift_qs = math.pi * lat.chordwise  # -2 pi rho U (c/2) h_dot / (rho U^2 dx) with h_dot = -U
    deficiency = complex(lift / lift_qs - 0.5j * k)  # minus l_nc / l_qs = i k / 2
    return HeaveResult(
        reduced_frequency=k,
        lift_deficiency=deficiency,
        theodorsen=complex(theodorsen(k)),
    )
