"""Limit-cycle branches by harmonic balance and pseudo-arclength continuation in flow speed.

Beyond the paper: the branch of limit cycles born at the flutter (Hopf) point is followed in U,
stable and unstable alike, through folds, so the criticality (supercritical or subcritical)
and any hysteresis band are computed rather than inferred from time marching.

:func:`run_branches` puts together

* the equations: :class:`~flagflutter.cubic.harmonic_balance.HarmonicBalance` (exact discrete
  aerodynamics of the full model or the ROM at z_j = exp(i j omega dt), H harmonics), plus the
  phase condition s_1(q_k) = 0 (no sine part in the first harmonic of the mode k that dominates
  the flutter eigenvector) and the pseudo-arclength condition t . (y - y_pred) = 0 on the
  unknowns y = (coefficients, omega / omega_h, U / U_h), solved and continued by
  :mod:`flagflutter.cubic.continuation`;
* the start: the Hopf point from the linear flutter analysis, refined, with its normal form
  U = U_h + mu2 A^2 and first Lyapunov coefficient l1 = -mu2 Re(ds/dU)
  (:mod:`flagflutter.cubic.hopf`); the flutter eigenvector as the first direction (two
  small-amplitude points at fixed amplitude, then arclength);
* the stability: Floquet multipliers by Hill's method (:mod:`flagflutter.cubic.floquet`) on
  the state-space system (for the full model the Hill problem carries its whole aerodynamic
  state), or followed along the branch on the Hill problem with the aerodynamics eliminated;
  folds are where the speed along the branch turns.

The result, :class:`BranchResult`, holds :class:`BranchPoint` s in continuation order;
:func:`limit_cycle_at_speed` solves one cycle of a computed branch at a given speed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.cubic.continuation import AugmentedProblem, augmented_newton, continue_branch
from flagflutter.cubic.floquet import HillError, MultiplierTracker, hill_multipliers
from flagflutter.cubic.harmonic_balance import HarmonicBalance, tip_rms
from flagflutter.cubic.hopf import HopfNormalForm, hopf_normal_form
from flagflutter.errors import InputError
from flagflutter.linear.factored import factored_system
from flagflutter.linear.flutter import FlutterResult, run_flutter
from flagflutter.linear.system import AeroelasticModel, build_model
from flagflutter.structure.cubic_terms import Nonlinearity

__all__ = [
    "BranchPoint",
    "BranchResult",
    "limit_cycle_at_speed",
    "run_branches",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BranchPoint:
    """One limit cycle of a branch.

    Attributes
    ----------
    speed_m_s, frequency_hz : float
    rms_tip_w_over_l, peak_tip_w_over_l : float
        R.m.s. and largest |w(L)/L| over the period.
    max_slope : float
        Largest |dw/dx| along the plate over the period (rad): where the cubic expansion in
        the slope stops being credible.
    stable : bool or None
        All non-trivial Floquet multipliers inside the unit circle (None: not computed).
    max_multiplier : float or None
        Largest modulus of the non-trivial Floquet multipliers.
    phase_multiplier_error : float or None
        |rho_phase - 1|: a check of the Hill computation (exactly 0 untruncated).
    coefficients : ndarray, shape (2n, 2H+1)
        Real Fourier coefficients of (qdot, q) (see :mod:`.harmonic_balance`).
    """

    speed_m_s: float
    frequency_hz: float
    rms_tip_w_over_l: float
    peak_tip_w_over_l: float
    max_slope: float
    stable: bool | None
    max_multiplier: float | None
    phase_multiplier_error: float | None
    coefficients: Array = field(repr=False)

    def to_dict(self) -> dict:
        return {
            "speed_m_s": self.speed_m_s,
            "rms_tip_w_over_l": self.rms_tip_w_over_l,
            "peak_tip_w_over_l": self.peak_tip_w_over_l,
            "frequency_hz": self.frequency_hz,
            "max_slope": self.max_slope,
            "stable": self.stable,
            "max_multiplier": self.max_multiplier,
        }


@dataclass(frozen=True)
class BranchResult:
    """A limit-cycle branch from the Hopf point.

    Attributes
    ----------
    hopf : HopfNormalForm
    fold_speeds_m_s : list of float
        Speeds where the branch turns (saddle-node of limit cycles).
    points : list of BranchPoint
        In continuation order from the Hopf point.
    harmonics : int
    aero : str
    rom_modes : int or None
    nonlinearity : str
    stop_reason : str
    notes : list of str
    """

    hopf: HopfNormalForm
    fold_speeds_m_s: list[float]
    points: list[BranchPoint]
    harmonics: int
    aero: str
    rom_modes: int | None
    nonlinearity: str
    stop_reason: str
    notes: list[str] = field(default_factory=list)

    @property
    def criticality(self) -> str:
        return self.hopf.criticality

    def arrays(self) -> dict[str, Array]:
        """Branch columns as arrays (speed, rms, peak, frequency, stable as 1/0/NaN)."""
        pts = self.points
        return {
            "speed_m_s": np.array([p.speed_m_s for p in pts]),
            "rms_tip_w_over_l": np.array([p.rms_tip_w_over_l for p in pts]),
            "peak_tip_w_over_l": np.array([p.peak_tip_w_over_l for p in pts]),
            "frequency_hz": np.array([p.frequency_hz for p in pts]),
            "max_slope": np.array([p.max_slope for p in pts]),
            "stable": np.array(
                [np.nan if p.stable is None else float(p.stable) for p in pts]
            ),
            "max_multiplier": np.array(
                [np.nan if p.max_multiplier is None else p.max_multiplier for p in pts]
            ),
        }

    def to_dict(self) -> dict:
        return {
            "hopf_speed_m_s": self.hopf.speed_m_s,
            "hopf_frequency_hz": self.hopf.frequency_hz,
            "criticality": self.criticality,
            "lyapunov_coefficient_per_s": self.hopf.lyapunov_coefficient,
            "speed_coefficient_m_s": self.hopf.speed_coefficient,
            "fold_speeds_m_s": list(self.fold_speeds_m_s),
            "harmonics": self.harmonics,
            "aero": self.aero,
            "rom_modes": self.rom_modes,
            "nonlinearity": self.nonlinearity,
            "stop_reason": self.stop_reason,
            "branch": [p.to_dict() for p in self.points],
            "notes": list(self.notes),
        }

    def to_dataset(self):
        """xarray Dataset along the branch (dimension ``point``; folds along ``fold``)."""
        import xarray as xr

        cols = self.arrays()
        meta = {
            "rms_tip_w_over_l": ("1", "r.m.s. trailing-edge w/L over the period"),
            "peak_tip_w_over_l": ("1", "largest |w/L| at the trailing edge"),
            "frequency_hz": ("Hz", "limit-cycle frequency"),
            "max_slope": ("rad", "largest plate slope |dw/dx| over the period"),
            "stable": ("1", "1 stable, 0 unstable, NaN not computed"),
            "max_multiplier": ("1", "largest non-trivial Floquet multiplier modulus"),
        }
        data = {k: (("point",), cols[k], {"units": u, "long_name": ln})
                for k, (u, ln) in meta.items()}
        data["fold_speed_m_s"] = (("fold",), np.array(self.fold_speeds_m_s, dtype=float),
                                  {"units": "m/s", "long_name": "speed of a fold (turning "
                                   "point) of the branch"})
        ds = xr.Dataset(
            data,
            coords={
                "point": ("point", np.arange(len(self.points), dtype=np.int32),
                          {"units": "1", "long_name": "branch point, continuation order"}),
                "speed_m_s": (("point",), cols["speed_m_s"],
                              {"units": "m/s", "long_name": "flow speed"}),
            },
        )
        ds.attrs.update(
            hopf_speed_m_s=self.hopf.speed_m_s,
            hopf_frequency_hz=self.hopf.frequency_hz,
            criticality=self.criticality,
            lyapunov_coefficient_per_s=self.hopf.lyapunov_coefficient,
            speed_coefficient_m_s=self.hopf.speed_coefficient,
            harmonics=self.harmonics,
            aero=self.aero,
            nonlinearity=self.nonlinearity,
            stop_reason=self.stop_reason,
        )
        return ds

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


def _shape_stats(model: AeroelasticModel, coeffs: Array, basis) -> tuple[float, float]:
    """Peak |w(L)/L| and peak |w'| over the period (samples of the HB signal)."""
    from flagflutter.structure.modes import mode_shapes

    n = model.n_modes
    qc = coeffs[n:]
    fine = np.linspace(0, 2 * np.pi, 8 * basis.samples, endpoint=False)
    cols = [np.ones_like(fine)]
    for j in range(1, basis.harmonics + 1):
        cols += [np.cos(j * fine), np.sin(j * fine)]
    q_t = qc @ np.array(cols)  # (n, T)
    peak = float(np.max(np.abs(model.tensors.tip @ q_t)))
    xi = np.linspace(0.0, 1.0, 41)
    slope = mode_shapes(n, xi, 1)  # (n, 41), d phi / d xi
    max_slope = float(np.max(np.abs(slope.T @ q_t)))
    return peak, max_slope


def run_branches(
    case: Case | None = None,
    *,
    aero: str = "full",
    rom_modes: int = 11,
    harmonics: int = 5,
    nonlinearity: str | Nonlinearity = "full",
    speed_min: float | None = None,
    speed_max: float | None = None,
    amplitude_max: float = 0.3,
    max_points: int = 120,
    step: float = 0.01,
    step_max: float = 0.04,
    tol: float = 1e-10,
    stability: bool = True,
    hill: str = "auto",
    model: AeroelasticModel | None = None,
    flutter: FlutterResult | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> BranchResult:
    """Follow the limit-cycle branch from the flutter (Hopf) point.

    Parameters
    ----------
    case : Case, optional
        Default: the built-in paper case.
    aero : {"full", "rom"}
        Exact full lattice model (Eq. 24) or the ROM (Eq. 25) in the HB equations.
    rom_modes : int
        Ra of the ROM.
    harmonics : int
        H >= 1.
    nonlinearity : {"full", "stiffness", "inertia"}
    speed_min, speed_max : float, optional
        Stop outside [speed_min, speed_max], m/s (default 0.5 U_h and 1.5 U_h).
    amplitude_max : float
        Stop when the r.m.s. trailing-edge deflection w/L exceeds this (> 0, <= 1).
    max_points : int
        Branch points at most.
    step, step_max : float
        Initial and largest arclength step in the scaled unknowns (coefficients of q in units
        of L, U / U_h, omega / omega_h).
    tol : float
        Newton tolerance on the update (max-norm, relative).
    stability : bool
        Compute Floquet multipliers (Hill's method) at every point.
    hill : {"auto", "dense", "tracked"}
        "dense": every multiplier from the state-space Hill problem (its size is
        (2H+1)(na+2n): the default for the ROM); "tracked": the phase, amplitude and structural
        multipliers followed by Newton on the Hill problem with the aerodynamics eliminated
        (exact for any aerodynamic size: the default for the full model).
    model, flutter : optional
        Prebuilt operators and a flutter result of the same case and aero.
    progress : callable, optional
        ``progress(done, max_points)``.

    Returns
    -------
    BranchResult
    """
    case = case if case is not None else Case()
    aero = str(aero)
    if aero not in ("full", "rom"):
        raise InputError(f"aero: must be one of 'full', 'rom' (got {aero!r})")
    variant = Nonlinearity(str(nonlinearity))
    if variant is Nonlinearity.NONE:
        raise InputError("nonlinearity: must be one of 'full', 'stiffness', 'inertia' "
                         "(a linear system has no limit-cycle branch)")
    if not (isinstance(harmonics, int) and 1 <= harmonics <= 40):
        raise InputError(f"harmonics: must be an integer in [1, 40] (got {harmonics!r})")
    if not (0 < amplitude_max <= 1):
        raise InputError(f"amplitude_max: must be in (0, 1] (got {amplitude_max!r})")
    if not (isinstance(max_points, int) and max_points >= 3):
        raise InputError(f"max_points: must be an integer >= 3 (got {max_points!r})")
    if hill not in ("auto", "dense", "tracked"):
        raise InputError(f"hill: must be one of 'auto', 'dense', 'tracked' (got {hill!r})")
    if not (0 < step <= step_max):
        raise InputError(f"step: must be in (0, step_max] (got {step!r}, {step_max!r})")
    model = model if model is not None else build_model(case)
    if flutter is None:
        flutter = run_flutter(case, aero=aero, rom_modes=rom_modes, model=model)
    if flutter.flutter_speed_m_s is None:
        raise InputError("speed_range: no flutter in the analysed speed range, so no branch")

    def system_at(u: float):
        # the full model through its factored body kernel: F(z) in microseconds, exact
        return factored_system(model, u) if aero == "full" else model.rom(u, rom_modes)

    hb = HarmonicBalance(model.tensors, variant, harmonics, model.time_scale)
    n = model.n_modes
    tip = model.tensors.tip
    u0 = flutter.flutter_speed_m_s
    om0 = 2 * math.pi * flutter.flutter_frequency_hz
    nf, u_h, om_h, v = hopf_normal_form(hb, system_at, u0, om0, flutter.mode_vector, tip)
    speed_min = 0.5 * u_h if speed_min is None else float(speed_min)
    speed_max = 1.5 * u_h if speed_max is None else float(speed_max)
    if not (0 < speed_min < u_h < speed_max):
        raise InputError(f"speed_min, speed_max: must bracket the Hopf speed {u_h:.3f} m/s "
                         f"(got {speed_min!r}, {speed_max!r})")
    k = int(np.argmax(np.abs(v[n:])))
    v = v * (abs(v[n + k]) / v[n + k])  # q_k real positive
    v = v / (tip @ v[n:])  # tip amplitude 1 (keeps q_k real: tip . v_q is real here)
    prob = AugmentedProblem(hb, system_at, (n + k, 2), u_h, om_h)
    size = hb.basis.size

    def initial(amplitude: float) -> Array:
        c = np.zeros((2 * n, size))
        c[:, 1], c[:, 2] = (amplitude * v).real, -(amplitude * v).imag
        u_g = u_h + nf.speed_coefficient * amplitude**2
        om_g = om_h + 2 * math.pi * nf.frequency_coefficient * amplitude**2
        return np.concatenate([c.ravel(), [om_g / om_h, u_g / u_h]])

    amp_row = np.zeros(hb.size + 2)
    amp_row[(n + k) * size + 1] = 1.0
    pts_y: list[Array] = []
    a_start = 2e-3
    for amp in (a_start, 2 * a_start):
        y0 = initial(amp)
        y, _, ok = augmented_newton(prob, y0, amp_row, y0[(n + k) * size + 1], tol, 30)
        if not ok:
            raise RuntimeError("harmonic balance did not converge near the Hopf point")
        pts_y.append(y)

    def weights() -> Array:
        wgt = np.ones(hb.size + 2)
        c = wgt[: hb.size].reshape(2 * n, size)
        c[:n] = 1.0 / max(1.0, om_h * hb.time_scale)  # velocities ~ omega tau q
        return wgt

    wv = weights()

    method = ("tracked" if aero == "full" else "dense") if hill == "auto" else hill
    tracker = MultiplierTracker(hb, nf, flutter, system_at, tip) if method == "tracked" else None

    unresolved: list[float] = []  # speeds whose multipliers Hill's method could not resolve

    def make_point(y: Array) -> BranchPoint:
        c, om, u = prob.split(y)
        peak, slope = _shape_stats(model, c, hb.basis)
        stable = max_mult = err = None
        if stability:
            ssys = system_at(u)
            if tracker is None:  # state-space system: every multiplier, dense Hill
                ssys = model.full(u) if aero == "full" else ssys
                try:
                    rho, _, triv = hill_multipliers(hb, c, om, ssys)
                except HillError:
                    unresolved.append(float(u))
                    rho = None
                if rho is not None:
                    others = np.delete(np.abs(rho), triv)
                    max_mult = float(others.max()) if others.size else 0.0
                    err = float(abs(rho[triv] - 1.0))
            else:
                max_mult, err = tracker.update(c, om, ssys)
            stable = None if max_mult is None else bool(max_mult < 1.0)
        return BranchPoint(
            speed_m_s=float(u), frequency_hz=float(om / (2 * math.pi)),
            rms_tip_w_over_l=tip_rms(c[n:], tip), peak_tip_w_over_l=peak, max_slope=slope,
            stable=stable, max_multiplier=max_mult, phase_multiplier_error=err,
            coefficients=c.copy(),
        )

    points, folds, stop, notes = continue_branch(
        prob, pts_y[0], pts_y[1], wv, make_point, step=step, step_max=step_max, tol=tol,
        max_points=max_points, speed_min=speed_min, speed_max=speed_max,
        amplitude_max=amplitude_max, progress=progress)
    if unresolved:
        notes.append(f"stability unknown at {len(unresolved)} of {len(points)} points "
                     f"({min(unresolved):.3f}-{max(unresolved):.3f} m/s): Hill's method on "
                     f"this state-space system could not separate the exponents' copies "
                     f"(hill='tracked', the default with aero='full', follows them instead)")
    stab = [p.stable for p in points if p.stable is not None]
    if stability and len(stab) > 2:
        flips = sum(1 for a, b in zip(stab, stab[1:], strict=False) if a != b)
        if flips > len(folds):
            notes.append(f"{flips} stability changes but {len(folds)} folds: a secondary "
                         "(torus or period-doubling) bifurcation on the branch")
    return BranchResult(
        hopf=nf, fold_speeds_m_s=folds, points=points, harmonics=harmonics, aero=aero,
        rom_modes=rom_modes if aero == "rom" else None, nonlinearity=str(variant),
        stop_reason=stop, notes=notes,
    )


def limit_cycle_at_speed(
    result: BranchResult,
    speed: float,
    *,
    model: AeroelasticModel,
    harmonics: int | None = None,
    tol: float = 1e-11,
) -> BranchPoint:
    """The limit cycle of a computed branch at a given speed (Newton with U fixed).

    Starts from the branch point nearest in speed; ``harmonics`` (default the branch's) may
    differ from the branch's, for convergence studies in H. Stability is not computed.
    """
    aero = result.aero
    big_h = result.harmonics if harmonics is None else int(harmonics)
    hb = HarmonicBalance(model.tensors, Nonlinearity(result.nonlinearity), big_h,
                         model.time_scale)

    def system_at(u: float):
        return factored_system(model, u) if aero == "full" else model.rom(u, result.rom_modes)

    n = model.n_modes
    best = min(result.points, key=lambda p: abs(p.speed_m_s - speed))
    c0 = best.coefficients
    size = hb.basis.size
    c = np.zeros((2 * n, size))
    m = min(size, c0.shape[1])
    c[:, :m] = c0[:, :m]
    k = int(np.argmax(np.abs(c[n:, 1]))) + n
    if abs(c[k, 2]) > 1e-12 * max(1.0, abs(c[k, 1])):
        k = next(i for i in range(n, 2 * n) if abs(c0[i, 2]) <= 1e-12 * max(1.0, abs(c0[i, 1])))
    prob = AugmentedProblem(hb, system_at, (k, 2), result.hopf.speed_m_s,
                    2 * math.pi * result.hopf.frequency_hz)
    y0 = np.concatenate([c.ravel(), [best.frequency_hz / result.hopf.frequency_hz,
                                     speed / result.hopf.speed_m_s]])
    row = np.zeros(hb.size + 2)
    row[-1] = 1.0
    y, _, ok = augmented_newton(prob, y0, row, speed / result.hopf.speed_m_s, tol, 30)
    if not ok:
        raise RuntimeError(f"harmonic balance did not converge at {speed} m/s")
    cc, om, u = prob.split(y)
    peak, slope = _shape_stats(model, cc, hb.basis)
    return BranchPoint(
        speed_m_s=float(u), frequency_hz=float(om / (2 * math.pi)),
        rms_tip_w_over_l=tip_rms(cc[n:], model.tensors.tip), peak_tip_w_over_l=peak,
        max_slope=slope, stable=None, max_multiplier=None, phase_multiplier_error=None,
        coefficients=cc.copy(),
    )

