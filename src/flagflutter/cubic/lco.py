"""Limit-cycle oscillations beyond flutter by nonlinear time marching (paper Section 4.2.2).

A run starts from the flutter mode (its real part, velocity included) scaled to a small
trailing-edge deflection, marches the nonlinear aeroelastic system (full model, Eq. 24, or the
reduced-order model, Eq. 25) and measures the steady part of the trailing-edge history
(r.m.s. and peak w/L, dominant frequency by FFT, r.m.s. deflection along the chord, Fig. 16).
Speed sweeps run a list of speeds in order, each starting from the previous final state, so
that hysteresis shows if the model has it (Figs. 17, 19, 20).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from flagflutter import post
from flagflutter.case import Case
from flagflutter.cubic.advice import lco_advice
from flagflutter.cubic.march import MarchResult, march
from flagflutter.errors import InputError
from flagflutter.linear.flutter import FlutterResult, run_flutter
from flagflutter.linear.system import AeroelasticModel, build_model
from flagflutter.structure.cubic_terms import Nonlinearity, NonlinearTerms
from flagflutter.structure.modes import mode_shapes

__all__ = ["LcoResult", "run_lco", "lco_sweep"]

CHORD_STATIONS = np.linspace(0.0, 1.0, 51)


@dataclass(frozen=True)
class LcoResult:
    """Outcome of one nonlinear time-marching run at one speed.

    Attributes
    ----------
    speed_m_s : float
    outcome : str
        "decay", "lco", "diverged" or "not_converged" (:func:`flagflutter.post.classify`).
    rms_tip_w_over_l, peak_tip_w_over_l : float or None
        R.m.s. and peak trailing-edge w/L of the steady part (last second if not steady);
        None if the run diverged.
    frequency_hz : float or None
        Dominant frequency of the same part.
    growth_rate_per_s : float or None
        Slope of ln(window r.m.s.) over the last half of the record.
    flutter_speed_m_s : float
        Linear flutter speed of the same model (aerodynamics, Ra, lattice).
    speed_ratio : float
        U / U_f.
    aero, nonlinearity : str
    rom_modes : int or None
    dt_s, duration_s : float
    chord_x : ndarray, shape (p,)
        x/L stations; ``chord_rms`` the r.m.s. of w/L there over the steady part.
    history : MarchResult
        The time history (t, q, qdot, tip) and the final state.
    divergence : dict or None
        {"time_s", "tip_w_over_l", "cause"} if the march stopped.
    direction : str or None
        "up" or "down" within a sweep.
    initial_amplitude : float or None
        Trailing-edge w/L of the start, None when the run continued from a given state.
    advice : str or None
        Why a run that gave no limit cycle did not, and what to run instead
        (:func:`flagflutter.cubic.advice.lco_advice`; None for "lco" and "decay").
    """

    speed_m_s: float
    outcome: str
    rms_tip_w_over_l: float | None
    peak_tip_w_over_l: float | None
    frequency_hz: float | None
    growth_rate_per_s: float | None
    flutter_speed_m_s: float
    speed_ratio: float
    aero: str
    nonlinearity: str
    rom_modes: int | None
    dt_s: float
    duration_s: float
    chord_x: NDArray[np.float64]
    chord_rms: NDArray[np.float64]
    history: MarchResult = field(repr=False)
    divergence: dict | None = None
    direction: str | None = None
    initial_amplitude: float | None = None

    @property
    def advice(self) -> str | None:
        """Why the run gave no limit cycle and what to run instead (None if it gave one)."""
        return lco_advice(self, self.initial_amplitude)

    def to_dict(self) -> dict:
        """The JSON of ``flagflutter lco``."""
        out = {
            "speed_m_s": self.speed_m_s,
            "outcome": self.outcome,
            "rms_tip_w_over_l": self.rms_tip_w_over_l,
            "peak_tip_w_over_l": self.peak_tip_w_over_l,
            "frequency_hz": self.frequency_hz,
            "growth_rate_per_s": self.growth_rate_per_s,
            "flutter_speed_m_s": self.flutter_speed_m_s,
            "speed_ratio": self.speed_ratio,
            "aero": self.aero,
            "rom_modes": self.rom_modes,
            "nonlinearity": self.nonlinearity,
            "dt_s": self.dt_s,
            "duration_s": self.duration_s,
            "divergence": self.divergence,
        }
        if self.direction is not None:
            out["direction"] = self.direction
        out["advice"] = self.advice
        return out

    def to_dataset(self):
        """Time history and chordwise r.m.s. as an xarray Dataset."""
        import xarray as xr

        h = self.history
        mode = np.arange(1, h.q.shape[1] + 1)
        return xr.Dataset(
            {
                "tip": (("time",), h.tip, {"units": "1", "long_name": "trailing-edge w/L"}),
                "q": (("time", "mode"), h.q, {"units": "1", "long_name": "modal coordinate"}),
                "chord_rms": (("x",), self.chord_rms,
                              {"units": "1", "long_name": "r.m.s. of w/L along the chord"}),
            },
            coords={
                "time": ("time", h.t, {"units": "s"}),
                "mode": ("mode", mode),
                "x": ("x", self.chord_x, {"units": "1", "long_name": "x / L"}),
            },
            attrs={k: ("" if v is None else v) for k, v in self.to_dict().items()
                   if not isinstance(v, dict)},
        )

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


def _check(name: str, value: float, low: float, high: float) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and low <= value <= high):
        raise InputError(f"{name}: must be in [{low:g}, {high:g}] (got {value!r})")
    return float(value)


def _initial_state(flutter: FlutterResult, amplitude: float) -> NDArray[np.float64]:
    """Real part of the flutter eigenvector (qdot, q) scaled to tip w/L = amplitude."""
    return amplitude * flutter.mode_vector.real


def run_lco(
    case: Case | None = None,
    *,
    speed: float | None = None,
    speed_ratio: float | None = None,
    aero: str = "rom",
    rom_modes: int = 11,
    nonlinearity: str = "full",
    duration: float = 20.0,
    initial_amplitude: float = 0.01,
    dt: float | None = None,
    model: AeroelasticModel | None = None,
    flutter: FlutterResult | None = None,
    initial_state: tuple[NDArray, NDArray] | None = None,
    window_s: float = 1.0,
    progress: Callable[[float], None] | None = None,
) -> LcoResult:
    """Nonlinear aeroelastic response at one speed.

    Parameters
    ----------
    case : Case, optional
        Default: the paper case.
    speed, speed_ratio : float
        Flow speed U (m/s), or U / U_f of the same model; exactly one.
    aero : {"rom", "full"}
        Reduced-order (Eq. 25, the paper's choice for LCO) or full model (Eq. 24).
    rom_modes : int
        Ra.
    nonlinearity : {"full", "stiffness", "inertia", "none"}
    duration : float
        Simulated time, s.
    initial_amplitude : float
        Trailing-edge w/L of the initial state, in the shape of the flutter mode.
    dt : float, optional
        Time step of the ROM, s (default dx / U); the full model always steps dx / U.
    model, flutter : optional
        Prebuilt operators and the model's flutter result (saves work in sweeps).
    initial_state : (aero, theta), optional
        Start from this state instead (sweeps); overrides ``initial_amplitude``.
    window_s : float
        Window of the steady-state detection, s.
    progress : callable, optional
        Fraction done, 0..1.

    Returns
    -------
    LcoResult
    """
    case = case if case is not None else Case()
    aero = str(aero)
    if aero not in ("rom", "full"):
        raise InputError(f"aero: must be one of 'full', 'rom' (got {aero!r})")
    try:
        variant = Nonlinearity(str(nonlinearity))
    except ValueError:
        allowed = ", ".join(repr(v.value) for v in Nonlinearity)
        raise InputError(f"nonlinearity: must be one of {allowed} (got {nonlinearity!r})") from None
    if (speed is None) == (speed_ratio is None):
        raise InputError("speed: give exactly one of speed (m/s) and speed_ratio (U / U_f)")
    duration = _check("duration", duration, 1e-3, 1e5)
    initial_amplitude = _check("initial_amplitude", initial_amplitude, 0.0, 0.5)
    model = model if model is not None else build_model(case)
    if flutter is None:
        flutter = run_flutter(case, aero=aero, rom_modes=rom_modes, model=model,
                              speed_range=(5.0, 80.0), points=40)
    if flutter.flutter_speed_m_s is None:
        raise InputError("speed_ratio: the model has no flutter between 5 and 80 m/s")
    u_f = flutter.flutter_speed_m_s
    u = speed if speed is not None else speed_ratio * u_f
    u = _check("speed", u, 1e-3, 1e4)
    if aero == "full":
        if dt is not None:
            raise InputError("dt: the full model's step is fixed at dx / U; use --aero rom")
        system = model.full(u)
    else:
        system = model.rom(u, rom_modes, dt=dt)
    if initial_state is not None:
        aero0, theta0 = initial_state
    else:
        aero0, theta0 = None, _initial_state(flutter, initial_amplitude)
    hist = march(
        system,
        NonlinearTerms(model.tensors, variant),
        theta0,
        duration,
        time_scale=model.time_scale,
        tip_values=model.tensors.tip,
        aero0=aero0,
        progress=progress,
    )
    n = model.n_modes
    shapes = mode_shapes(n, CHORD_STATIONS, 0)
    diverged = hist.diverged
    outcome = post.classify(hist.t, hist.tip, diverged=diverged, window_s=window_s)
    if diverged:
        rms_tip = peak_tip = freq = growth = None
        chord = np.full(CHORD_STATIONS.shape, np.nan)
    else:
        st = post.steady_state(hist.t, hist.tip, window_s=window_s)
        rms_tip, peak_tip, freq, growth = st.rms, st.peak, st.frequency_hz, st.growth_rate_per_s
        start = st.start_time if st.start_time is not None else hist.t[-1] - window_s
        part = hist.t >= start
        chord = post.rms_along_chord(hist.q[part], shapes)
        growth = None if not math.isfinite(growth) else growth
    return LcoResult(
        speed_m_s=u,
        outcome=outcome,
        rms_tip_w_over_l=rms_tip,
        peak_tip_w_over_l=peak_tip,
        frequency_hz=freq,
        growth_rate_per_s=growth,
        flutter_speed_m_s=u_f,
        speed_ratio=u / u_f,
        aero=aero,
        nonlinearity=variant.value,
        rom_modes=flutter.rom_modes,
        dt_s=system.dt,
        duration_s=duration,
        chord_x=CHORD_STATIONS,
        chord_rms=chord,
        history=hist,
        divergence=None if hist.divergence is None else hist.divergence.to_dict(),
        initial_amplitude=initial_amplitude if initial_state is None else None,
    )


def lco_sweep(
    case: Case | None = None,
    speeds: Sequence[float] = (),
    *,
    direction: str = "up",
    on_result: Callable[[LcoResult], None] | None = None,
    **options,
) -> list[LcoResult]:
    """LCO at a list of speeds, each run starting from the previous final state.

    Parameters
    ----------
    case : Case, optional
    speeds : sequence of float
        m/s, in any order; sorted ascending for "up", descending for "down"; "both" runs up
        then back down from the top.
    direction : {"up", "down", "both"}
    on_result : callable, optional
        Called with each result as soon as it is finished (to save progress).
    **options
        Passed to :func:`run_lco` (aero, rom_modes, nonlinearity, duration,
        initial_amplitude, dt); ``initial_state`` (aero, theta) starts the first speed from a
        given state, ``model`` and ``flutter`` reuse prebuilt ones.

    Returns
    -------
    list of LcoResult, in the order run, each with ``direction`` set.
    """
    case = case if case is not None else Case()
    if str(direction) not in ("up", "down", "both"):
        raise InputError(f"direction: must be one of 'up', 'down', 'both' (got {direction!r})")
    values = sorted(float(s) for s in speeds)
    if not values:
        raise InputError("speeds: give at least one speed")
    legs = {"up": [("up", values)], "down": [("down", values[::-1])],
            "both": [("up", values), ("down", values[::-1][1:])]}[str(direction)]
    aero = str(options.get("aero", "rom"))
    rom_modes = int(options.get("rom_modes", 11))
    state = options.pop("initial_state", None)
    model = options.pop("model", None) or build_model(case)
    flutter = options.pop("flutter", None) or run_flutter(
        case, aero=aero, rom_modes=rom_modes, model=model, speed_range=(5.0, 80.0), points=40
    )
    results: list[LcoResult] = []
    for leg, speeds_leg in legs:
        for u in speeds_leg:
            r = run_lco(case, speed=u, model=model, flutter=flutter, initial_state=state,
                        **options)
            r = replace(r, direction=leg)
            results.append(r)
            if on_result is not None:
                on_result(r)
            # continue from the final state unless the run blew up
            state = None if r.history.diverged else (r.history.aero_state, r.history.theta)
    return results
