"""Steady state of a time history: window amplitudes, limit-cycle detection, the verdict.

:func:`envelope_amplitudes` (window-by-window r.m.s., aligned to the record's end),
:func:`steady_state` (a steady limit cycle, its amplitude, frequency and growth rate) and
:func:`classify` ("decay" / "lco" / "diverged" / "not_converged").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError
from flagflutter.post.signals import dominant_frequency, peak, rms, time_step, uniform_history

FloatArray = NDArray[np.float64]
Verdict = Literal["decay", "lco", "diverged", "not_converged"]

#: Window r.m.s. below this (units of ``y``) counts as decayed whatever the history (rule 2a).
ABSOLUTE_DECAY_FLOOR = 1e-9
#: A steadily falling amplitude counts as decayed once it is below this fraction of its maximum
#: (rule 2b); an LCO must be at least this fraction of the maximum (rule 3).
SMALL_RELATIVE_AMPLITUDE = 1e-3


def _window_slices(t: FloatArray, window_s: float) -> tuple[int, int]:
    """(samples per window, number of complete windows), windows aligned to the record's end."""
    if not window_s > 0.0:
        raise InputError(f"window_s must be > 0 s (got {window_s})")
    dt = time_step(t)
    m = int(round(window_s / dt))
    if m < 2:
        raise InputError(f"window_s = {window_s} s holds fewer than 2 samples (dt = {dt} s)")
    return m, t.size // m


def envelope_amplitudes(
    t: ArrayLike, y: ArrayLike, window_s: float, *, about_mean: bool = False
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """R.m.s. and peak of a history in consecutive windows of ``window_s`` seconds.

    Each window holds ``m = round(window_s / dt)`` samples. The windows are laid back to back
    from the **end** of the record (the last window ends at the last sample, which is what a
    steady-state test needs); the incomplete remainder at the start, fewer than ``m`` samples,
    is not used. A record shorter than one window gives empty arrays.

    For a sine the window r.m.s. depends slightly on the phase unless the window holds a whole
    number of periods: it is ``a / sqrt(2)`` within ``1 / (4 pi f window_s)`` relative, so the
    r.m.s. of a steady sine can differ between windows by up to ``1 / (2 pi f window_s)``. For
    :func:`steady_state` and :func:`classify` to see a steady sine as steady this must stay
    below ``rtol``: ``f * window_s >= 1 / (2 pi rtol)``, i.e. >= 16 periods per window for
    ``rtol = 0.01`` (the default 1 s suits the paper's LCO near 22 Hz, spread <= 0.7 %; a
    4.6 Hz response needs ``window_s >= 3.5`` s).

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly sampled times, s.
    y : array_like, shape (N,)
        Signal, any units.
    window_s : float
        Window length, s.
    about_mean : bool, optional
        Take each window's r.m.s. and peak about the window mean (default: about zero, as
        :func:`rms` and :func:`peak`).

    Returns
    -------
    centres : ndarray, shape (K,)
        Mean sample time of each window, s, ascending.
    rms : ndarray, shape (K,)
        R.m.s. in each window, units of ``y``.
    peak : ndarray, shape (K,)
        ``max |y|`` in each window, units of ``y``.
    """
    ta, ya = uniform_history(t, y)
    m, k = _window_slices(ta, window_s)
    start = ta.size - k * m
    tw = ta[start:].reshape(k, m)
    yw = ya[start:].reshape(k, m)
    if about_mean:
        yw = yw - yw.mean(axis=1, keepdims=True)
    return (
        tw.mean(axis=1),
        np.sqrt(np.mean(yw * yw, axis=1)),
        np.max(np.abs(yw), axis=1, initial=0.0),
    )


@dataclass(frozen=True)
class SteadyState:
    """Steady-state statistics of a history (see :func:`steady_state`).

    Attributes
    ----------
    is_steady : bool
        The r.m.s. of the last ``windows`` windows agree within ``rtol``.
    start_time : float or None
        Start of the steady part, s (None if not steady).
    rms : float
        R.m.s. of the steady part (of the last window if not steady), units of ``y``.
    peak : float
        ``max |y|`` of the steady part (of the last window if not steady), units of ``y``.
    frequency_hz : float
        Dominant frequency of the steady part (of the last window if not steady), Hz.
    growth_rate_per_s : float
        Least-squares slope of ``ln(window r.m.s.)`` against time over the windows centred in
        the last half of the record, 1/s (negative: decaying; nan if fewer than two windows
        with non-zero r.m.s. lie there).
    spread : float
        Relative spread ``(max - min) / mean`` of the r.m.s. of the last ``windows`` windows
        (0 if they are all zero, nan if there are fewer than ``windows`` windows).
    """

    is_steady: bool
    start_time: float | None
    rms: float
    peak: float
    frequency_hz: float
    growth_rate_per_s: float
    spread: float


def _growth_rate(centres: FloatArray, wrms: FloatArray, t_half: float) -> float:
    use = (centres >= t_half) & (wrms > 0.0)
    if np.count_nonzero(use) < 2:
        return math.nan
    slope, _ = np.polyfit(centres[use], np.log(wrms[use]), 1)
    return float(slope)


def _relative_spread(values: FloatArray) -> float:
    top, bottom = float(values.max()), float(values.min())
    return 0.0 if top == 0.0 else (top - bottom) / float(values.mean())


def steady_state(
    t: ArrayLike,
    y: ArrayLike,
    window_s: float = 1.0,
    rtol: float = 0.01,
    windows: int = 3,
    *,
    about_mean: bool = False,
) -> SteadyState:
    """Detect a steady oscillation at the end of a history and measure it.

    With the window r.m.s. ``r_1 ... r_K`` of :func:`envelope_amplitudes` (windows laid back
    from the end of the record):

    * **steady** if ``K >= windows`` and the last ``windows`` values agree within ``rtol``:
      ``(max - min) / mean <= rtol`` (all-zero windows count as steady);
    * the **steady part** then begins at the start of the earliest window of the unbroken run,
      back from the end, of windows with ``|r_k - r_ref| <= rtol * r_ref``, where ``r_ref`` is
      the mean of the last ``windows`` values (the last ``windows`` windows always belong to
      it); ``rms``, ``peak`` and ``frequency_hz`` are measured over that part, or over the last
      window if the history is not steady (over the whole record if it is shorter than one
      window);
    * ``growth_rate_per_s`` is the least-squares slope of ``ln r_k`` against the window centres
      for the windows centred in the last half of the record, 1/s; for ``A exp(sigma t)
      sin(omega t)`` it is ``sigma``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly sampled times, s.
    y : array_like, shape (N,)
        Signal, any units (normally ``w_tip / L``).
    window_s : float, optional
        Window length, s; should hold at least ``1 / (2 pi rtol)`` periods (16 for 1 %), see
        :func:`envelope_amplitudes`.
    rtol : float, optional
        Relative tolerance on the window r.m.s.
    windows : int, optional
        Number of final windows that must agree (>= 2).
    about_mean : bool, optional
        Window amplitudes about the window mean, and ``rms`` / ``peak`` about the mean of the
        measured part, instead of about zero.

    Returns
    -------
    SteadyState
    """
    ta, ya = uniform_history(t, y)
    if windows < 2:
        raise InputError(f"windows must be >= 2 (got {windows})")
    if not rtol > 0.0:
        raise InputError(f"rtol must be > 0 (got {rtol})")
    centres, wrms, _ = envelope_amplitudes(ta, ya, window_s, about_mean=about_mean)
    m, k = _window_slices(ta, window_s)
    growth = _growth_rate(centres, wrms, ta[0] + 0.5 * (ta[-1] - ta[0]))

    steady = False
    spread = math.nan
    first = k - 1  # earliest window of the measured part
    if k >= windows:
        last = wrms[-windows:]
        spread = _relative_spread(last)
        steady = spread <= rtol
        if steady:
            ref = float(last.mean())
            first = k - windows
            while first > 0 and abs(wrms[first - 1] - ref) <= rtol * ref:
                first -= 1
    begin = ta.size - (k - first) * m if k > 0 else 0
    part = ya[begin:]
    if about_mean:
        part = part - part.mean()
    freq = dominant_frequency(ta[begin:], part) if part.size >= 4 else math.nan
    return SteadyState(
        is_steady=bool(steady),
        start_time=float(ta[begin]) if steady else None,
        rms=float(rms(part)),
        peak=float(peak(part)),
        frequency_hz=freq,
        growth_rate_per_s=growth,
        spread=spread,
    )


def classify(
    t: ArrayLike,
    y: ArrayLike,
    *,
    diverged: bool,
    window_s: float = 1.0,
    rtol: float = 0.01,
    decay_floor: float = 1e-6,
    windows: int = 3,
    about_mean: bool = False,
) -> Verdict:
    """Classify a response history as "decay", "lco", "diverged" or "not_converged".

    With the window r.m.s. ``r_1 ... r_K`` of :func:`envelope_amplitudes` and
    ``r_max = max r_k``, the rules are applied in this order:

    1. **"diverged"** if ``diverged`` is true (the time marching stopped on a blow-up), or if
       ``y`` holds a non-finite value.
    2. **"decay"** if

       a. ``r_K < decay_floor * r_max`` or ``r_K < ABSOLUTE_DECAY_FLOOR`` (1e-9, units of
          ``y``), or
       b. the amplitude is still falling clearly -- each of the last ``windows`` windows has
          ``r_k < (1 - rtol) r_(k-1)``, i.e. the amplitude drops by more than ``rtol`` per
          window -- and it is already small: ``r_K < SMALL_RELATIVE_AMPLITUDE * r_max``
          (1e-3).
    3. **"lco"** if :func:`steady_state` (same ``window_s``, ``rtol``, ``windows``) finds the
       history steady and the amplitude is not negligible, ``r_K >= SMALL_RELATIVE_AMPLITUDE *
       r_max``.
    4. **"not_converged"** otherwise: run longer. Rule 2b needs at least ``windows + 1``
       windows and rule 3 at least ``windows``; a shorter record ends here.

    A steady but negligible oscillation (below 1e-3 of an earlier transient) is therefore
    "not_converged", not "lco", and a decay that is not yet below 1e-3 of its maximum is also
    "not_converged". A very slow growth (less than about ``rtol / windows`` per window) passes
    as "lco": ``rtol`` sets what counts as steady.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly sampled times, s.
    y : array_like, shape (N,)
        Signal, any units (normally ``w_tip / L``).
    diverged : bool
        The integrator's divergence flag.
    window_s : float, optional
        Window length, s; should hold at least ``1 / (2 pi rtol)`` periods (16 for 1 %), see
        :func:`envelope_amplitudes`.
    rtol : float, optional
        Relative tolerance on the window r.m.s.
    decay_floor : float, optional
        Relative floor of rule 2a.
    windows : int, optional
        Number of final windows used by rules 2b and 3 (>= 2).
    about_mean : bool, optional
        Amplitudes about the window mean instead of about zero (for oscillations about a
        non-zero static deflection).

    Returns
    -------
    str
        One of ``"decay"``, ``"lco"``, ``"diverged"``, ``"not_converged"``.
    """
    if diverged:
        return "diverged"
    ta, ya = uniform_history(t, np.asarray(y, dtype=float))
    if not np.all(np.isfinite(ya)):
        return "diverged"
    if windows < 2:
        raise InputError(f"windows must be >= 2 (got {windows})")
    _, wrms, _ = envelope_amplitudes(ta, ya, window_s, about_mean=about_mean)
    if wrms.size == 0:
        return "not_converged"
    r_last, r_max = float(wrms[-1]), float(wrms.max())
    if r_last < decay_floor * r_max or r_last < ABSOLUTE_DECAY_FLOOR:
        return "decay"
    small = r_last < SMALL_RELATIVE_AMPLITUDE * r_max
    if small and wrms.size > windows:
        tail = wrms[-(windows + 1) :]
        if np.all(tail[1:] < (1.0 - rtol) * tail[:-1]):
            return "decay"
    if not small and wrms.size >= windows:
        state = steady_state(ta, ya, window_s, rtol, windows, about_mean=about_mean)
        if state.is_steady:
            return "lco"
    return "not_converged"
