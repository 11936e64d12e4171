"""Speed sweeps of the large-amplitude model's limit cycles, with checkpoints (issue 8, item 4).

Each speed is a run of :func:`flagflutter.large_amplitude.limit_cycle.run_large_amplitude_lco`.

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
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from flagflutter.atomic import atomic_write
from flagflutter.case import Case, case_to_toml
from flagflutter.errors import InputError
from flagflutter.large_amplitude.limit_cycle import (
    DEFAULT_DURATION_S,
    DEFAULT_RTOL,
    SPEED_RANGE,
    LargeAmplitudeLcoResult,
    Marcher,
    check_choice,
    check_range,
    check_run_options,
    run_large_amplitude_lco,
)

__all__ = [
    "CHECKPOINT_HISTORY_LIMIT",
    "DIRECTIONS",
    "check_options",
    "checkpoint_key",
    "large_amplitude_sweep",
]

CHECKPOINT_HISTORY_LIMIT = 20000
"""Histories of at most this many samples are stored in a checkpoint file (about 1 MB of
JSON); longer ones are left out (the summary and the final state are always stored)."""

SCHEMA = 1  # of the checkpoint files
DIRECTIONS = ("up", "down", "both")


def check_options(speeds: Sequence[float] = (), *, aerodynamics: str = "nonlinear",
                  structure: str = "exact", duration: float = DEFAULT_DURATION_S,
                  initial_amplitude: float = 0.01, window_s: float | None = None,
                  rtol: float = DEFAULT_RTOL, direction: str = "up") -> None:
    """Raise :class:`InputError` (naming the field and its range) for a bad option."""
    for u in speeds:
        check_range("speed", u, *SPEED_RANGE, "m/s")
    check_choice("direction", direction, DIRECTIONS)
    check_run_options(aerodynamics, structure, duration, initial_amplitude, window_s, rtol)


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
    direction = check_choice("direction", direction, DIRECTIONS)
    try:
        values = [float(u) for u in speeds]
    except (TypeError, ValueError):
        raise InputError(f"speeds: must be numbers in m/s (got {speeds!r})",
                         field="speeds") from None
    if not values:
        raise InputError("speeds: give at least one speed", field="speeds")
    for u in values:
        check_range("speeds", u, *SPEED_RANGE, "m/s")
    check_run_options(options.get("aerodynamics", "nonlinear"),
                      options.get("structure", "exact"),
                      options.get("duration", DEFAULT_DURATION_S),
                      options.get("initial_amplitude", 0.01),
                      options.get("window_s"), options.get("rtol", DEFAULT_RTOL))
    amplitude = float(options.get("initial_amplitude", 0.01))
    floor = amplitude / 10.0 if reseed_below is None else check_range(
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
