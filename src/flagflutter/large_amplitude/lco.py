"""Limit cycles of the large-amplitude model at one speed and in speed sweeps (issue 8, item 4).

The large-amplitude model (geometrically exact plate + nonlinear vortex lattice,
:func:`flagflutter.large_amplitude.march.march_large_amplitude`, 2D or 3D after
``case.model.aerodynamics``) is marched at a speed and the trailing-edge history is measured
as for the cubic model (:mod:`flagflutter.cubic.lco`): outcome by
:func:`flagflutter.post.classify`, r.m.s. and peak w/L, dominant frequency and growth rate of
the steady part by :func:`flagflutter.post.steady_state`.

Speed sweeps (:func:`large_amplitude_sweep`) are continuation runs, as in the experiment, so
that a jump and a hysteresis band show if the model has them:

* each speed starts from the **previous speed's final structural state** (Ritz coordinates
  ``a`` and ``da/d(t/tau)``) with a **fresh wake** (the lattice starts from a flat, empty
  wake at the new speed). The wake carries the memory of the previous speed only for the time
  it takes to convect its vorticity past the plate, a few convection times ``(L0 + L) / U``
  (about 0.01 s at 30 m/s, against the 3 s marched at each speed), so dropping it costs a
  short start-up transient and nothing else;
* if the previous run **decayed** -- classified "decay", or the r.m.s. trailing-edge w/L of
  its last window below the re-seeding floor (default ``initial_amplitude / 10``) while it
  was neither steady nor growing -- or **stopped** early (blow-up, coupling failure), the next
  speed is **re-seeded**: it starts at rest with ``initial_amplitude`` trailing-edge w/L in
  the first Ritz coordinate. Without this an up-sweep that starts below flutter would carry a
  state of round-off size into the unstable range and see the onset only after a very long
  growth. A steady ("lco") or growing oscillation is continued however small: re-seeding it
  at a larger amplitude could push it past an unstable cycle and fake a jump.

``direction="both"`` runs up, then back down from the top speed (the top speed is not run
twice), as :func:`flagflutter.cubic.lco.lco_sweep`.

A sweep can be checkpointed to a folder: every finished speed is written there atomically
(temporary file, fsync, rename), under a key that hashes the case, the options, the speed list
and the direction; the same call again resumes after the last finished speed from its stored
final state, and returns the whole list (see :func:`large_amplitude_sweep`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flagflutter import post
from flagflutter.case import Case, case_to_toml
from flagflutter.errors import InputError
from flagflutter.large_amplitude.march import AERODYNAMICS, STRUCTURES, LargeAmplitudeResult

__all__ = [
    "CHECKPOINT_HISTORY_LIMIT",
    "DEFAULT_DURATION_S",
    "DEFAULT_RTOL",
    "DEFAULT_WINDOW_S",
    "LargeAmplitudeLcoResult",
    "check_options",
    "checkpoint_key",
    "large_amplitude_sweep",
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
steady sine as steady (the cubic model's 1 % goes with 1 s windows, :mod:`.lco`)."""

CHECKPOINT_HISTORY_LIMIT = 20000
"""Histories of at most this many samples are stored in a checkpoint file (about 1 MB of
JSON); longer ones are left out (the summary and the final state are always stored)."""

SPEED_RANGE = (0.0, 1000.0)
DURATION_RANGE = (0.0, 1.0e4)
SCHEMA = 1  # of the checkpoint files
DIRECTIONS = ("up", "down", "both")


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


# ---------------------------------------------------------------------------------------------
# validation


def _check_range(name: str, value: Any, low: float, high: float, unit: str,
                 low_open: bool = True) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (low < value if low_open else low <= value) and value <= high
    if not ok:
        bracket = "(" if low_open else "["
        unit = f" {unit}" if unit else ""
        raise InputError(f"{name}: must be in {bracket}{low:g}, {high:g}]{unit} (got {value!r})",
                         field=name)
    return float(value)


def _check_choice(name: str, value: Any, allowed: Sequence[str]) -> str:
    if value not in allowed:
        raise InputError(f"{name}: must be one of {', '.join(map(repr, allowed))} "
                         f"(got {value!r})", field=name)
    return str(value)


def _check_options(aerodynamics, structure, duration, initial_amplitude, window_s, rtol):
    _check_choice("aerodynamics", aerodynamics, AERODYNAMICS)
    _check_choice("structure", structure, STRUCTURES)
    duration = _check_range("duration", duration, *DURATION_RANGE, "s")
    if window_s is None:
        window_s = min(DEFAULT_WINDOW_S, duration / 3.0)
    _check_range("initial_amplitude", initial_amplitude, 0.0, 0.5, "(trailing-edge w/L)",
                 low_open=False)
    window_s = _check_range("window_s", window_s, 0.0, duration, "s (at most the duration)")
    _check_range("rtol", rtol, 0.0, 1.0, "")
    return duration, window_s


def check_options(speeds: Sequence[float] = (), *, aerodynamics: str = "nonlinear",
                  structure: str = "exact", duration: float = DEFAULT_DURATION_S,
                  initial_amplitude: float = 0.01, window_s: float | None = None,
                  rtol: float = DEFAULT_RTOL, direction: str = "up") -> None:
    """Raise :class:`InputError` (naming the field and its range) for a bad option."""
    for u in speeds:
        _check_range("speed", u, *SPEED_RANGE, "m/s")
    _check_choice("direction", direction, DIRECTIONS)
    _check_options(aerodynamics, structure, duration, initial_amplitude, window_s, rtol)


# ---------------------------------------------------------------------------------------------
# one speed


def _default_marcher() -> Marcher:
    from flagflutter.large_amplitude.march import march_large_amplitude

    return march_large_amplitude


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
    speed = _check_range("speed", speed, *SPEED_RANGE, "m/s")
    duration, window_s = _check_options(aerodynamics, structure, duration, initial_amplitude,
                                        window_s, rtol)
    march_fn = marcher if marcher is not None else _default_marcher()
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


# ---------------------------------------------------------------------------------------------
# sweeps and their checkpoints


def _legs(speeds: Sequence[float], direction: str) -> list[tuple[str, float]]:
    values = sorted(speeds)
    return {"up": [("up", u) for u in values],
            "down": [("down", u) for u in values[::-1]],
            "both": [("up", u) for u in values] + [("down", u) for u in values[::-1][1:]],
            }[direction]


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return repr(value)  # e.g. wake options: their repr names every field


def checkpoint_key(case: Case, options: dict[str, Any], speeds: Sequence[float],
                   direction: str, marcher: Marcher | None = None) -> str:
    """Content hash (16 hex digits) of what a sweep computes: the case, the options, the
    speed list (m/s, as run), the direction and the marcher's name."""
    if marcher is None:
        name = "default"
    elif hasattr(marcher, "__qualname__"):  # a function
        name = f"{marcher.__module__}.{marcher.__qualname__}"
    else:  # a callable object: its class
        name = f"{type(marcher).__module__}.{type(marcher).__qualname__}"
    payload = {"schema": SCHEMA, "case": case_to_toml(case), "options": _jsonable(options),
               "speeds": [float(u) for u in speeds], "direction": direction, "marcher": name}
    text = json.dumps(payload, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


class _Checkpoint:
    """``DIR/KEY/run.json`` (what is computed) and ``DIR/KEY/NNNN.json`` (finished speed NNNN
    of the run order), each written atomically."""

    def __init__(self, folder: Path, key: str, meta: dict[str, Any]) -> None:
        self.folder = Path(folder) / key
        self.key = key
        self.meta = meta

    def _file(self, index: int) -> Path:
        return self.folder / f"{index:04d}.json"

    def start(self) -> None:
        from flagflutter.atomic import atomic_write

        self.folder.mkdir(parents=True, exist_ok=True)
        for tmp in self.folder.glob(".*.tmp"):  # leftovers of a run killed while writing
            with contextlib.suppress(OSError):
                tmp.unlink()
        if not (self.folder / "run.json").is_file():
            atomic_write(self.folder / "run.json",
                         json.dumps({"key": self.key, **self.meta}, indent=1, allow_nan=True))

    def load(self, index: int, direction: str, speed: float) -> LargeAmplitudeLcoResult | None:
        """The stored result of speed ``index``, or None if absent, unreadable or not this
        speed of this sweep."""
        try:
            record = json.loads(self._file(index).read_text("utf-8"))
            if (record.get("key") != self.key or record.get("index") != index
                    or record["result"].get("direction") != direction
                    or float(record["result"]["speed_m_s"]) != float(speed)):
                return None
            return LargeAmplitudeLcoResult.from_dict(record["result"])
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None

    def write(self, index: int, result: LargeAmplitudeLcoResult) -> None:
        from flagflutter.atomic import atomic_write

        small = result.t is not None and result.t.size <= CHECKPOINT_HISTORY_LIMIT
        record = {"key": self.key, "index": index, "result": result.to_dict(history=small)}
        atomic_write(self._file(index), json.dumps(record, allow_nan=True))


def _reseed(r: LargeAmplitudeLcoResult, floor: float) -> bool:
    """Whether the speed after ``r`` starts from the seed instead of r's final state."""
    if r.stopped is not None or r.outcome in ("decay", "diverged"):
        return True
    if not math.isfinite(r.final_rms_tip_w_over_l):
        return True
    small = r.final_rms_tip_w_over_l < floor
    growing = r.growth_rate_per_s is not None and r.growth_rate_per_s > 0
    return small and r.outcome != "lco" and not growing


def large_amplitude_sweep(
    case: Case,
    speeds: Sequence[float],
    *,
    direction: str = "up",
    on_result: Callable[[LargeAmplitudeLcoResult], None] | None = None,
    checkpoint: str | Path | None = None,
    progress: Callable[[int, int, float], None] | None = None,
    reseed_below: float | None = None,
    marcher: Marcher | None = None,
    **options: Any,
) -> list[LargeAmplitudeLcoResult]:
    """Large-amplitude runs at a list of speeds, each continuing from the previous one.

    Continuation rules (see the module docstring): each speed starts from the previous speed's
    final structural state (a, adot) with a fresh wake; it is re-seeded instead -- at rest,
    ``initial_amplitude`` trailing-edge w/L in the first Ritz coordinate -- when the previous
    run decayed or stopped early: its outcome was "decay" or "diverged", or its last-window
    r.m.s. trailing-edge w/L is below ``reseed_below`` (default ``initial_amplitude / 10``)
    while it was neither steady ("lco") nor growing. A steady or growing oscillation is
    always continued, however small, so that re-seeding never kicks a small cycle onto a
    larger one (which would show a jump that is not there). The first speed starts from
    ``initial_state`` if given, else from the seed.

    Parameters
    ----------
    case : Case
    speeds : sequence of float
        m/s, in any order (sorted ascending for "up", descending for "down").
    direction : {"up", "down", "both"}
        "both" runs up, then back down from the top speed (not repeated).
    on_result : callable, optional
        Called with each result as soon as it is finished (also for results read back from
        the checkpoint, in order).
    checkpoint : path, optional
        Folder of the checkpoint. Each finished speed is written to
        ``checkpoint/KEY/NNNN.json`` (summary, final state, and the history if it has at most
        :data:`CHECKPOINT_HISTORY_LIMIT` samples), atomically; ``KEY`` =
        :func:`checkpoint_key`. A later call with the same arguments reads the finished speeds
        back in run order (without marching them again), continues from the last one's final
        state and returns the whole list. A file that is unreadable, partial or of another
        sweep ends the reading: that speed and all after it are run again.
    progress : callable, optional
        ``progress(index, total, fraction)``: speed ``index`` (0-based, in run order) of
        ``total`` is ``fraction`` (0..1) done.
    reseed_below : float, optional
        Re-seeding floor of the last-window r.m.s. trailing-edge w/L (nondimensional).
    marcher : callable, optional
        Replaces :func:`~flagflutter.large_amplitude.march.march_large_amplitude`.
    **options
        Passed to :func:`run_large_amplitude_lco` (aerodynamics, structure, duration,
        initial_amplitude, initial_state, window_s, rtol and the marcher's options).

    Returns
    -------
    list of LargeAmplitudeLcoResult
        In the order run, each with ``direction`` set.
    """
    direction = _check_choice("direction", direction, DIRECTIONS)
    try:
        values = [float(u) for u in speeds]
    except (TypeError, ValueError):
        raise InputError(f"speeds: must be numbers in m/s (got {speeds!r})",
                         field="speeds") from None
    if not values:
        raise InputError("speeds: give at least one speed", field="speeds")
    for u in values:
        _check_range("speeds", u, *SPEED_RANGE, "m/s")
    _check_options(options.get("aerodynamics", "nonlinear"), options.get("structure", "exact"),
                   options.get("duration", DEFAULT_DURATION_S),
                   options.get("initial_amplitude", 0.01),
                   options.get("window_s"), options.get("rtol", DEFAULT_RTOL))
    amplitude = float(options.get("initial_amplitude", 0.01))
    floor = amplitude / 10.0 if reseed_below is None else _check_range(
        "reseed_below", reseed_below, 0.0, 1.0, "(trailing-edge w/L)", low_open=False)
    state = options.pop("initial_state", None)
    given = state is not None
    if options.get("progress") is not None:
        raise InputError("progress: give the sweep's progress(index, total, fraction)")
    order = _legs(values, direction)
    store = None
    if checkpoint is not None:
        key_options = dict(options, initial_state=state, reseed_below=floor)
        key = checkpoint_key(case, key_options, [u for _, u in order], direction, marcher)
        store = _Checkpoint(Path(checkpoint), key, {
            "options": _jsonable(key_options), "speeds": [u for _, u in order],
            "direction": direction, "case": case_to_toml(case)})
        store.start()
    results: list[LargeAmplitudeLcoResult] = []
    resuming = store is not None
    for index, (leg, u) in enumerate(order):
        r = store.load(index, leg, u) if resuming else None
        if r is None:
            resuming = False
            cb = None if progress is None else (
                lambda f, i=index: progress(i, len(order), float(f)))
            if cb is not None:
                cb(0.0)
            r = run_large_amplitude_lco(case, u, initial_state=state, progress=cb,
                                        marcher=marcher, **options)
            r = replace(r, direction=leg, start=(
                "seeded" if state is None else "given" if given and index == 0 else "continued"))
            if store is not None:
                store.write(index, r)
            if cb is not None:
                cb(1.0)
        results.append(r)
        if on_result is not None:
            on_result(r)
        state = None if _reseed(r, floor) else (r.final_a, r.final_adot)
    return results
