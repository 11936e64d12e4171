"""Limit cycle of the large-amplitude model at one speed (issue 8, item 4).

The large-amplitude model (geometrically exact plate + nonlinear vortex lattice,
:func:`flagflutter.large_amplitude.march.march_large_amplitude`, 2D or 3D after
``case.model.aerodynamics``) is marched at a speed and the trailing-edge history is measured
as for the cubic model (:mod:`flagflutter.cubic.lco`): outcome by
:func:`flagflutter.post.classify`, r.m.s. and peak w/L, dominant frequency and growth rate of
the steady part by :func:`flagflutter.post.steady_state`.

Speed sweeps of these runs, continued from speed to speed and checkpointed, are in
:mod:`flagflutter.large_amplitude.sweep`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flagflutter import post
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.large_amplitude.march import (
    AERODYNAMICS,
    STRUCTURES,
    LargeAmplitudeResult,
    march_large_amplitude,
)

__all__ = [
    "DEFAULT_DURATION_S",
    "DEFAULT_RTOL",
    "DEFAULT_WINDOW_S",
    "DURATION_RANGE",
    "SPEED_RANGE",
    "LargeAmplitudeLcoResult",
    "Marcher",
    "check_choice",
    "check_range",
    "check_run_options",
    "run_large_amplitude_lco",
]

Array = NDArray[np.float64]
Marcher = Callable[..., LargeAmplitudeResult]

DEFAULT_DURATION_S = 3.0
"""Simulated time per speed, s: about 60-75 periods of the 20-25 Hz cycle."""

DEFAULT_WINDOW_S = 0.5
"""Window of the steady-state detection, s: about 11 periods at 22 Hz."""

DEFAULT_RTOL = 0.02
"""Relative agreement of the window r.m.s. that counts as steady. A 0.5 s window of a pure
sine at 22 Hz holds a non-integer number (~11) of periods, so its r.m.s. scatters by up to
about 1 / (2 pi 11) = 1.4 % from window to window: 2 % is the tightest tolerance that sees a
steady sine as steady (the cubic model's 1 % goes with 1 s windows,
:mod:`flagflutter.cubic.lco`)."""

SPEED_RANGE = (0.0, 1000.0)
DURATION_RANGE = (0.0, 1.0e4)


@dataclass(frozen=True)
class LargeAmplitudeLcoResult:
    """Outcome of one large-amplitude run at one speed.

    Field names follow :class:`flagflutter.cubic.lco.LcoResult` where they mean the same.

    Attributes
    ----------
    speed_m_s : float
    outcome : str
        "decay", "lco", "diverged" (the march stopped early) or "not_converged"
        (:func:`flagflutter.post.classify` of the trailing-edge w/L).
    rms_tip_w_over_l, peak_tip_w_over_l : float or None
        R.m.s. and peak trailing-edge w/L (nondimensional) of the steady part (of the last
        window if not steady); None if the run diverged.
    frequency_hz : float or None
        Dominant frequency of the same part, Hz.
    growth_rate_per_s : float or None
        Slope of ln(window r.m.s.) over the last half of the record, 1/s.
    final_rms_tip_w_over_l : float
        R.m.s. trailing-edge w/L of the last window (decides re-seeding in sweeps).
    mean_tip_x_over_l : float or None
        Mean trailing-edge x/L of the same part as ``rms_tip_w_over_l`` (1 at rest; below 1
        when the inextensible plate is drawn in by a large deflection).
    aerodynamics, structure : str
        "nonlinear"/"linear" lattice, "exact"/"linear" plate.
    lattice : str
        "2d" or "3d" (``case.model.aerodynamics``).
    modes : int
        Ritz coordinates (``case.model.modes``).
    dt_s, duration_s : float
        Time step and simulated time asked for, s.
    steps : int
        Steps marched (fewer than ``duration_s / dt_s`` if the march stopped).
    wall_time_s, cost_per_step_s : float
        Wall-clock time of the whole march (set-up and compilation included) and per step,
        s (the marcher's own timing of its stepping loop, ``info["cost_per_step_s"]``, when it
        reports one; else ``wall_time_s / steps``).
    coupling_iterations : int
        Largest number of fluid-structure iterations in one step.
    stopped : str or None
        Why the march stopped early (None: it ran to the end).
    start : str
        "seeded" (at rest, ``initial_amplitude`` in the first Ritz coordinate), "continued"
        (from the previous speed's final state) or "given" (from ``initial_state``).
    final_a, final_adot : ndarray, shape (n,)
        Final Ritz coordinates and their d/d(t/tau) (nondimensional).
    t, tip_w_over_l, tip_x_over_l : ndarray, shape (k,) or None
        The recorded history: time (s) and trailing-edge position (units of L); None for a
        result read back from a checkpoint without its history.
    direction : str or None
        "up" or "down" within a sweep.
    march : LargeAmplitudeResult or None
        The whole march (Ritz coordinates at every record) when computed in this process.
    interface : str
        The 3D marcher's ``interface`` ("exact", or the paper's coupling, Eqs. 5 and 23).
    """

    speed_m_s: float
    outcome: str
    rms_tip_w_over_l: float | None
    peak_tip_w_over_l: float | None
    frequency_hz: float | None
    growth_rate_per_s: float | None
    final_rms_tip_w_over_l: float
    mean_tip_x_over_l: float | None
    aerodynamics: str
    structure: str
    lattice: str
    modes: int
    dt_s: float
    duration_s: float
    steps: int
    wall_time_s: float
    cost_per_step_s: float
    coupling_iterations: int
    stopped: str | None
    start: str
    final_a: Array
    final_adot: Array
    t: Array | None = field(default=None, repr=False)
    tip_w_over_l: Array | None = field(default=None, repr=False)
    tip_x_over_l: Array | None = field(default=None, repr=False)
    direction: str | None = None
    march: LargeAmplitudeResult | None = field(default=None, repr=False, compare=False)
    interface: str = "exact"

    @property
    def final_state(self) -> tuple[Array, Array]:
        """(a, adot) at the end of the run."""
        return self.final_a, self.final_adot

    def summary(self) -> dict[str, Any]:
        """The scalar fields (one CSV row of a sweep)."""
        out = {
            "speed_m_s": self.speed_m_s,
            "outcome": self.outcome,
            "rms_tip_w_over_l": self.rms_tip_w_over_l,
            "peak_tip_w_over_l": self.peak_tip_w_over_l,
            "frequency_hz": self.frequency_hz,
            "growth_rate_per_s": self.growth_rate_per_s,
            "final_rms_tip_w_over_l": self.final_rms_tip_w_over_l,
            "mean_tip_x_over_l": self.mean_tip_x_over_l,
            "model": "large-amplitude",
            "aerodynamics": self.aerodynamics,
            "structure": self.structure,
            "interface": self.interface,
            "lattice": self.lattice,
            "modes": self.modes,
            "dt_s": self.dt_s,
            "duration_s": self.duration_s,
            "steps": self.steps,
            "wall_time_s": self.wall_time_s,
            "cost_per_step_s": self.cost_per_step_s,
            "coupling_iterations": self.coupling_iterations,
            "stopped": self.stopped,
            "start": self.start,
        }
        if self.direction is not None:
            out["direction"] = self.direction
        return out

    def to_dict(self, history: bool = True) -> dict[str, Any]:
        """The JSON of ``flagflutter lco --model large-amplitude``.

        The scalars of :meth:`summary`, ``final_state`` {"a", "adot"} and, with ``history``
        (and if known), ``history`` {"t_s", "tip_w_over_l", "tip_x_over_l"}.
        """
        out = self.summary()
        out["final_state"] = {"a": self.final_a.tolist(), "adot": self.final_adot.tolist()}
        if history and self.t is not None:
            out["history"] = {"t_s": self.t.tolist(),
                              "tip_w_over_l": self.tip_w_over_l.tolist(),
                              "tip_x_over_l": self.tip_x_over_l.tolist()}
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> LargeAmplitudeLcoResult:
        """Inverse of :meth:`to_dict` (the full march is not restored)."""
        h = d.get("history")

        def arr(k: str) -> Array | None:
            return None if h is None else np.asarray(h[k], dtype=float)

        return cls(
            speed_m_s=float(d["speed_m_s"]), outcome=str(d["outcome"]),
            rms_tip_w_over_l=d["rms_tip_w_over_l"], peak_tip_w_over_l=d["peak_tip_w_over_l"],
            frequency_hz=d["frequency_hz"], growth_rate_per_s=d["growth_rate_per_s"],
            final_rms_tip_w_over_l=float(d["final_rms_tip_w_over_l"]),
            mean_tip_x_over_l=d["mean_tip_x_over_l"], aerodynamics=str(d["aerodynamics"]),
            structure=str(d["structure"]), lattice=str(d["lattice"]), modes=int(d["modes"]),
            dt_s=float(d["dt_s"]), duration_s=float(d["duration_s"]), steps=int(d["steps"]),
            wall_time_s=float(d["wall_time_s"]), cost_per_step_s=float(d["cost_per_step_s"]),
            coupling_iterations=int(d["coupling_iterations"]), stopped=d["stopped"],
            start=str(d["start"]),
            final_a=np.asarray(d["final_state"]["a"], dtype=float),
            final_adot=np.asarray(d["final_state"]["adot"], dtype=float),
            t=arr("t_s"), tip_w_over_l=arr("tip_w_over_l"), tip_x_over_l=arr("tip_x_over_l"),
            direction=d.get("direction"), interface=str(d.get("interface", "exact")),
        )

    def to_dataset(self):
        """The history as an xarray Dataset (needs xarray and a computed history)."""
        import xarray as xr

        if self.t is None:
            raise InputError("history: this result has no stored history (read from a "
                             "checkpoint of a long run)")
        coords = {"time": ("time", self.t, {"units": "s"})}
        data = {
            "tip_w_over_l": (("time",), self.tip_w_over_l,
                             {"units": "1", "long_name": "trailing-edge w/L"}),
            "tip_x_over_l": (("time",), self.tip_x_over_l,
                             {"units": "1", "long_name": "trailing-edge x/L"}),
        }
        if self.march is not None:
            coords["ritz"] = ("ritz", np.arange(1, self.march.a.shape[1] + 1))
            data["a"] = (("time", "ritz"), self.march.a,
                         {"units": "1", "long_name": "Ritz coordinate of the rotation angle"})
            data["adot"] = (("time", "ritz"), self.march.adot,
                            {"units": "1", "long_name": "d a / d(t / tau)"})
        attrs = {k: ("" if v is None else v) for k, v in self.summary().items()}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


# ---------------------------------------------------------------------------------------------
# validation


def check_range(name: str, value: Any, low: float, high: float, unit: str,
                low_open: bool = True) -> float:
    """``value`` as a float if a finite number in (low, high] ([low, high] if not
    ``low_open``); else :class:`InputError` naming ``name``, the range and ``unit``."""
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (low < value if low_open else low <= value) and value <= high
    if not ok:
        bracket = "(" if low_open else "["
        unit = f" {unit}" if unit else ""
        raise InputError(f"{name}: must be in {bracket}{low:g}, {high:g}]{unit} (got {value!r})",
                         field=name)
    return float(value)


def check_choice(name: str, value: Any, allowed: Sequence[str]) -> str:
    """``value`` if one of ``allowed``; else :class:`InputError` naming ``name``."""
    if value not in allowed:
        raise InputError(f"{name}: must be one of {', '.join(map(repr, allowed))} "
                         f"(got {value!r})", field=name)
    return str(value)


def check_run_options(aerodynamics: Any, structure: Any, duration: Any, initial_amplitude: Any,
                      window_s: Any, rtol: Any) -> tuple[float, float]:
    """Check the options of one run (see :func:`run_large_amplitude_lco`).

    Returns
    -------
    duration, window_s : float
        s; ``window_s`` defaults to ``min(DEFAULT_WINDOW_S, duration / 3)``.
    """
    check_choice("aerodynamics", aerodynamics, AERODYNAMICS)
    check_choice("structure", structure, STRUCTURES)
    duration = check_range("duration", duration, *DURATION_RANGE, "s")
    if window_s is None:
        window_s = min(DEFAULT_WINDOW_S, duration / 3.0)
    check_range("initial_amplitude", initial_amplitude, 0.0, 0.5, "(trailing-edge w/L)",
                low_open=False)
    window_s = check_range("window_s", window_s, 0.0, duration, "s (at most the duration)")
    check_range("rtol", rtol, 0.0, 1.0, "")
    return duration, window_s


# ---------------------------------------------------------------------------------------------
# one speed


def _measure(t: Array, w: Array, x: Array, stopped: str | None, window_s: float, rtol: float):
    """Outcome and steady-state numbers of a trailing-edge history."""
    diverged = stopped is not None
    outcome = post.classify(t, w, diverged=diverged, window_s=window_s, rtol=rtol)
    last = t >= t[-1] - window_s
    final_rms = float(post.rms(w[last])) if np.all(np.isfinite(w[last])) else math.inf
    if diverged or t.size < 4:
        return outcome, None, None, None, None, final_rms, None
    st = post.steady_state(t, w, window_s=window_s, rtol=rtol)
    start = st.start_time if st.start_time is not None else t[-1] - window_s
    part = t >= start
    growth = st.growth_rate_per_s if math.isfinite(st.growth_rate_per_s) else None
    freq = st.frequency_hz if math.isfinite(st.frequency_hz) else None
    return (outcome, float(st.rms), float(st.peak), freq, growth, final_rms,
            float(np.mean(x[part])))


def run_large_amplitude_lco(
    case: Case,
    speed: float,
    *,
    aerodynamics: str = "nonlinear",
    structure: str = "exact",
    duration: float = DEFAULT_DURATION_S,
    initial_amplitude: float = 0.01,
    initial_state: tuple[Array, Array] | None = None,
    window_s: float | None = None,
    rtol: float = DEFAULT_RTOL,
    progress: Callable[[float], None] | None = None,
    marcher: Marcher | None = None,
    **march_options: Any,
) -> LargeAmplitudeLcoResult:
    """March the large-amplitude model at one speed and measure its limit cycle.

    Parameters
    ----------
    case : Case
        ``model.aerodynamics`` chooses the 2D or the 3D lattice, ``model.modes`` the number of
        Ritz coordinates, ``lattice.*`` the lattice.
    speed : float
        U, m/s, in (0, 1000].
    aerodynamics : {"nonlinear", "linear"}
        Lattice on the deformed plate with the wake shed from the actual trailing edge, or the
        planar lattice (3D only).
    structure : {"exact", "linear"}
        Geometrically exact plate, or the linear modal plate.
    duration : float
        Simulated time, s, in (0, 1e4].
    initial_amplitude : float
        Trailing-edge w/L of the starting shape (first Ritz coordinate, at rest), in [0, 0.5];
        ignored when ``initial_state`` is given.
    initial_state : (a, adot), optional
        Start from these Ritz coordinates (shape (n,)) and d a / d(t / tau) (shape (n,)).
    window_s : float, optional
        Window of the steady-state detection, s, in (0, duration]; default
        ``min(DEFAULT_WINDOW_S, duration / 3)`` (:data:`DEFAULT_WINDOW_S`; at least the three
        windows a steady-state verdict needs).
    rtol : float
        Relative agreement of the window r.m.s. that counts as steady (:data:`DEFAULT_RTOL`).
    progress : callable, optional
        Fraction of the march done, 0..1.
    marcher : callable, optional
        Replaces :func:`~flagflutter.large_amplitude.march.march_large_amplitude` (same
        signature; for tests).
    **march_options
        ``record_every``, ``tol``, ``max_coupling``, ``max_tip`` and the wake options of the
        marcher.

    Returns
    -------
    LargeAmplitudeLcoResult
    """
    speed = check_range("speed", speed, *SPEED_RANGE, "m/s")
    duration, window_s = check_run_options(aerodynamics, structure, duration,
                                           initial_amplitude, window_s, rtol)
    march_fn = marcher if marcher is not None else march_large_amplitude
    if initial_state is not None:
        a0, adot0 = (np.asarray(v, dtype=float) for v in initial_state)
        start = "given"
    else:
        a0 = adot0 = None
        start = "seeded"
    t0 = time.perf_counter()
    res = march_fn(case, speed, duration, aerodynamics=aerodynamics, structure=structure,
                   a0=a0, adot0=adot0, initial_amplitude=initial_amplitude, progress=progress,
                   **march_options)
    wall = time.perf_counter() - t0
    t = np.asarray(res.t, dtype=float)
    w = np.asarray(res.tip_w_over_l, dtype=float)
    x = np.asarray(res.tip_x_over_l, dtype=float)
    outcome, rms, pk, freq, growth, final_rms, mean_x = _measure(t, w, x, res.stopped,
                                                                 window_s, rtol)
    info = getattr(res, "info", None) or {}  # the marcher's own count and timing, if any
    steps = int(info.get("steps", round((t[-1] - t[0]) / res.dt_s) if t.size > 1 else 0))
    cost = info.get("cost_per_step_s")
    cost = float(cost) if cost is not None else (wall / steps if steps else math.nan)
    return LargeAmplitudeLcoResult(
        speed_m_s=speed, outcome=outcome, rms_tip_w_over_l=rms, peak_tip_w_over_l=pk,
        frequency_hz=freq, growth_rate_per_s=growth, final_rms_tip_w_over_l=final_rms,
        mean_tip_x_over_l=mean_x, aerodynamics=aerodynamics, structure=structure,
        interface=str(march_options.get("interface", "exact")),
        lattice=str(case.model.aerodynamics), modes=int(case.model.modes), dt_s=float(res.dt_s),
        duration_s=duration, steps=steps, wall_time_s=wall,
        cost_per_step_s=cost,
        coupling_iterations=int(res.coupling_iterations), stopped=res.stopped, start=start,
        final_a=np.asarray(res.a[-1], dtype=float).copy(),
        final_adot=np.asarray(res.adot[-1], dtype=float).copy(),
        t=t, tip_w_over_l=w, tip_x_over_l=x, march=res,
    )

