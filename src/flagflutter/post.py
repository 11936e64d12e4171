"""Post-processing of time histories: frequency, amplitudes, steady state, classification.

Pure functions (NumPy/SciPy only, no state) for the uniformly sampled histories of the
time-marching analysis (paper Section 4.2.2, Figs. 15-16) and for the swept forced responses
of Section 4.1.1 (Fig. 3):

* :func:`dominant_frequency`, :func:`spectrum` -- Hann-windowed FFT of the mean-removed
  signal; the peak is located by zero padding plus a parabolic fit of the log magnitude.
* :func:`rms`, :func:`peak` -- the paper's r.m.s. and peak amplitude of ``w/L``.
* :func:`envelope_amplitudes`, :func:`steady_state`, :func:`classify` -- window-by-window
  amplitudes, detection of a steady limit cycle and the verdict "decay" / "lco" /
  "diverged" / "not_converged".
* :func:`rms_along_chord`, :func:`peak_along_chord` -- r.m.s. and peak of
  ``w(x)/L = q @ shapes`` at chordwise stations (Fig. 16).
* :func:`jumps`, :func:`jump_indices` -- jumps of a swept response curve (Fig. 3).

Conventions
-----------
Times are in seconds and frequencies in Hz. The signal ``y`` is whatever history is analysed,
normally the nondimensional trailing-edge deflection ``w_tip / L``; amplitudes are returned in
the units of ``y``. Time vectors must be uniformly sampled (relative spread of the steps below
1e-6), otherwise :class:`~flagflutter.errors.InputError` is raised.

Amplitudes are taken about zero (the undeflected plate, the equilibrium of the symmetric
problem) unless ``about_mean=True`` is asked for; for an LCO of the symmetric plate the mean is
zero and the two agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError

__all__ = [
    "ABSOLUTE_DECAY_FLOOR",
    "SMALL_RELATIVE_AMPLITUDE",
    "SteadyState",
    "classify",
    "dominant_frequency",
    "envelope_amplitudes",
    "jump_indices",
    "jumps",
    "peak",
    "peak_along_chord",
    "rms",
    "rms_along_chord",
    "spectrum",
    "steady_state",
]

FloatArray = NDArray[np.float64]
Verdict = Literal["decay", "lco", "diverged", "not_converged"]

#: Window r.m.s. below this (units of ``y``) counts as decayed whatever the history (rule 2a).
ABSOLUTE_DECAY_FLOOR = 1e-9
#: A steadily falling amplitude counts as decayed once it is below this fraction of its maximum
#: (rule 2b); an LCO must be at least this fraction of the maximum (rule 3).
SMALL_RELATIVE_AMPLITUDE = 1e-3

_UNIFORM_RTOL = 1e-6  # allowed relative spread of the time steps
_PEAK_CHUNK = 8192  # time steps per block in peak_along_chord (bounds the memory used)


# --- input checks ---------------------------------------------------------------------------


def _signal(t: ArrayLike, y: ArrayLike, *, min_samples: int = 4) -> tuple[FloatArray, FloatArray]:
    """Validate a uniformly sampled 1-D history; return float copies of (t, y)."""
    ta = np.asarray(t, dtype=float)
    ya = np.asarray(y, dtype=float)
    if ta.ndim != 1 or ya.ndim != 1:
        raise InputError(f"t and y must be 1-D (got shapes {ta.shape} and {ya.shape})")
    if ta.shape != ya.shape:
        raise InputError(f"t and y must have the same length (got {ta.size} and {ya.size})")
    if ta.size < min_samples:
        raise InputError(f"need at least {min_samples} samples (got {ta.size})")
    if not np.all(np.isfinite(ta)):
        raise InputError("t must be finite")
    steps = np.diff(ta)
    dt = (ta[-1] - ta[0]) / (ta.size - 1)
    if not dt > 0.0:
        raise InputError("t must increase")
    if np.max(np.abs(steps - dt)) > _UNIFORM_RTOL * dt:
        raise InputError("t must be uniformly sampled (relative spread of the steps > 1e-6)")
    return ta, ya


def _time_step(t: FloatArray) -> float:
    return float((t[-1] - t[0]) / (t.size - 1))


# --- spectra --------------------------------------------------------------------------------


def _windowed_fft(y: FloatArray, nfft: int) -> tuple[FloatArray, float]:
    """|FFT| (one-sided, ``nfft // 2 + 1`` bins) of the mean-removed Hann-windowed signal."""
    window = np.hanning(y.size + 2)[1:-1]  # periodic-style Hann without the two zero end points
    spec = np.abs(np.fft.rfft((y - y.mean()) * window, n=nfft))
    return spec, float(window.sum())


def _padded_length(n: int, pad: int) -> int:
    if pad < 1:
        raise InputError(f"pad must be >= 1 (got {pad})")
    return 1 << max(int(math.ceil(math.log2(pad * n))), 1)


def spectrum(t: ArrayLike, y: ArrayLike, *, pad: int = 1) -> tuple[FloatArray, FloatArray]:
    """One-sided amplitude spectrum of a uniformly sampled signal, for plotting (paper Fig. 15b).

    The mean is removed and a Hann window applied; the magnitude is scaled by
    ``2 / sum(window)`` so that a sine of amplitude ``a`` at a bin frequency peaks at ``a``
    (between bins the Hann scalloping loss is at most 15 %; zero padding, ``pad > 1``,
    interpolates the spectrum and reduces it).

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly sampled times, s.
    y : array_like, shape (N,)
        Signal, any units.
    pad : int, optional
        Zero-padding factor: the FFT length is the next power of two >= ``pad * N``.

    Returns
    -------
    freq_hz : ndarray, shape (M,)
        Frequencies 0 ... fs/2, Hz (``M = nfft // 2 + 1``).
    amplitude : ndarray, shape (M,)
        Amplitude, units of ``y``.
    """
    ta, ya = _signal(t, y)
    nfft = _padded_length(ya.size, pad)
    spec, wsum = _windowed_fft(ya, nfft)
    freq = np.fft.rfftfreq(nfft, d=_time_step(ta))
    return freq, 2.0 * spec / wsum


def dominant_frequency(
    t: ArrayLike,
    y: ArrayLike,
    *,
    pad: int = 4,
    fmin: float | None = None,
    fmax: float | None = None,
) -> float:
    """Frequency of the largest spectral peak of a uniformly sampled signal, Hz.

    The mean-removed signal is Hann windowed and zero padded to the next power of two
    >= ``pad * N`` samples; the largest bin of ``|FFT|`` is refined by a parabola through the
    logarithms of it and its two neighbours (exact for a Gaussian lobe, and the Hann main lobe
    sampled at 1/pad of a bin is very nearly one). For a pure sine covering >= 20 periods the
    error is well below 0.05 % (tested); the limit is then the leakage of the negative-frequency
    image, not the interpolation.

    Frequencies below one period per record (``f < 1 / T``, the main lobe of the residual
    mean) are never returned.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniformly sampled times, s.
    y : array_like, shape (N,)
        Signal, any units.
    pad : int, optional
        Zero-padding factor (>= 1).
    fmin, fmax : float, optional
        Search only in ``fmin <= f <= fmax``, Hz.

    Returns
    -------
    float
        Dominant frequency, Hz; ``nan`` if the signal is constant (no peak) or the band empty.
    """
    ta, ya = _signal(t, y)
    dt = _time_step(ta)
    nfft = _padded_length(ya.size, pad)
    spec, _ = _windowed_fft(ya, nfft)
    freq = np.fft.rfftfreq(nfft, d=dt)
    lo = max(1.0 / (ta[-1] - ta[0] + dt), fmin if fmin is not None else 0.0)
    hi = fmax if fmax is not None else math.inf
    band = np.flatnonzero((freq >= lo) & (freq <= hi))
    if band.size == 0 or not np.any(spec[band] > 0.0):
        return math.nan
    k = int(band[np.argmax(spec[band])])
    df = freq[1] - freq[0]
    if 0 < k < spec.size - 1 and np.all(spec[k - 1 : k + 2] > 0.0):
        a, b, c = np.log(spec[k - 1 : k + 2])
        denom = a - 2.0 * b + c
        offset = 0.5 * (a - c) / denom if denom < 0.0 else 0.0
        return float(freq[k] + offset * df)
    return float(freq[k])


# --- amplitudes -----------------------------------------------------------------------------


def _scalar_or_array(value: NDArray[np.float64]) -> float | FloatArray:
    return float(value) if value.ndim == 0 else value


def rms(y: ArrayLike, *, about_mean: bool = False) -> float | FloatArray:
    """Root mean square of a history over time (axis 0).

    The default is the plain root mean square about zero, ``sqrt(mean(y**2))``: the paper's
    "r.m.s. amplitude (w/L)" (Section 4.2.2, 0.052 at the trailing edge for U = 30 m/s), whose
    zero is the undeflected plate. ``about_mean=True`` gives the r.m.s. of the fluctuation,
    ``sqrt(mean((y - mean(y))**2))`` (the standard deviation). For a sine of amplitude ``a``
    about zero both are ``a / sqrt(2)``.

    Parameters
    ----------
    y : array_like, shape (N,) or (N, ...)
        History, time along axis 0, any units.
    about_mean : bool, optional
        Remove the time mean first.

    Returns
    -------
    float or ndarray, shape (...)
        R.m.s., units of ``y`` (a float for a 1-D ``y``).
    """
    ya = np.asarray(y, dtype=float)
    if ya.ndim == 0 or ya.shape[0] == 0:
        raise InputError("rms needs at least one sample along axis 0")
    if about_mean:
        ya = ya - ya.mean(axis=0)
    return _scalar_or_array(np.sqrt(np.mean(ya * ya, axis=0)))


def peak(y: ArrayLike) -> float | FloatArray:
    """Peak amplitude ``max |y|`` over time (axis 0), about zero.

    This is the paper's "peak amplitude" (Figs. 17a, 19): the maximum excursion of the trailing
    edge from the undeflected plate. ``y`` is **not** mean-removed.

    Parameters
    ----------
    y : array_like, shape (N,) or (N, ...)
        History, time along axis 0, any units.

    Returns
    -------
    float or ndarray, shape (...)
        Peak, units of ``y`` (a float for a 1-D ``y``).
    """
    ya = np.asarray(y, dtype=float)
    if ya.ndim == 0 or ya.shape[0] == 0:
        raise InputError("peak needs at least one sample along axis 0")
    return _scalar_or_array(np.max(np.abs(ya), axis=0))


def _window_slices(t: FloatArray, window_s: float) -> tuple[int, int]:
    """(samples per window, number of complete windows), windows aligned to the record's end."""
    if not window_s > 0.0:
        raise InputError(f"window_s must be > 0 s (got {window_s})")
    dt = _time_step(t)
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
    ta, ya = _signal(t, y)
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
    ta, ya = _signal(t, y)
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
    ta, ya = _signal(t, np.asarray(y, dtype=float))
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


# --- chordwise distributions ----------------------------------------------------------------


def _modal(q: ArrayLike, shapes: ArrayLike) -> tuple[FloatArray, FloatArray]:
    qa = np.asarray(q, dtype=float)
    sa = np.asarray(shapes, dtype=float)
    if qa.ndim != 2 or sa.ndim != 2:
        raise InputError(f"q and shapes must be 2-D (got shapes {qa.shape} and {sa.shape})")
    if qa.shape[1] != sa.shape[0]:
        raise InputError(
            f"q has {qa.shape[1]} modes but shapes has {sa.shape[0]} rows (need q (steps, n), "
            "shapes (n, p))"
        )
    if qa.shape[0] == 0:
        raise InputError("q needs at least one time step")
    return qa, sa


def rms_along_chord(q: ArrayLike, shapes: ArrayLike, *, about_mean: bool = False) -> FloatArray:
    """R.m.s. over time of the deflection ``w(x)/L = q @ shapes`` at chordwise stations (Fig. 16).

    Computed from the modal second moments, ``r_j**2 = phi_j^T (q^T q / N) phi_j``, so the
    ``(steps, p)`` deflection history is never formed.

    Parameters
    ----------
    q : array_like, shape (steps, n)
        Modal coordinates (nondimensional, ``w/L = sum_i q_i phi_i(x/L)``).
    shapes : array_like, shape (n, p)
        Mode shapes ``phi_i(x_j/L)`` at the p stations, e.g.
        :func:`flagflutter.structure.modes.mode_shapes` ``(n, x)``.
    about_mean : bool, optional
        R.m.s. about the time mean at each station (default about zero, as :func:`rms`).

    Returns
    -------
    ndarray, shape (p,)
        R.m.s. of ``w(x_j)/L``, nondimensional.
    """
    qa, sa = _modal(q, shapes)
    if about_mean:
        qa = qa - qa.mean(axis=0)
    second = qa.T @ qa / qa.shape[0]  # (n, n)
    r2 = np.einsum("ip,ij,jp->p", sa, second, sa)
    return np.sqrt(np.maximum(r2, 0.0))


def peak_along_chord(q: ArrayLike, shapes: ArrayLike) -> FloatArray:
    """Peak ``max_t |w(x, t)/L|`` of ``w/L = q @ shapes`` at chordwise stations, about zero.

    Evaluated in blocks of time steps, so memory stays bounded for long histories.

    Parameters
    ----------
    q : array_like, shape (steps, n)
        Modal coordinates (nondimensional).
    shapes : array_like, shape (n, p)
        Mode shapes ``phi_i(x_j/L)`` at the p stations.

    Returns
    -------
    ndarray, shape (p,)
        Peak of ``|w(x_j)/L|``, nondimensional.
    """
    qa, sa = _modal(q, shapes)
    out = np.zeros(sa.shape[1])
    for start in range(0, qa.shape[0], _PEAK_CHUNK):
        block = np.abs(qa[start : start + _PEAK_CHUNK] @ sa)
        np.maximum(out, block.max(axis=0), out=out)
    return out


# --- swept responses ------------------------------------------------------------------------


def jump_indices(
    x: ArrayLike, y: ArrayLike, threshold: float = 10.0, *, half_width: int = 5
) -> NDArray[np.intp]:
    """Indices of the jumps of a swept response curve ``y(x)`` (paper Fig. 3).

    A step ``d_k = y[k+1] - y[k]`` is a jump when ``|d_k| > threshold * median(|d_j|)``, the
    median taken over the local steps ``k - half_width <= j <= k + half_width`` (clipped at the
    ends; the step itself is included, which the median tolerates). A median of zero (a flat
    curve) is replaced by ``1e-12 * max|y|`` so that only real changes count. Runs of
    consecutive jump steps (a jump spread over several samples) are reported once, by the
    largest step of the run.

    Parameters
    ----------
    x : array_like, shape (N,)
        Sweep variable in sweep order (e.g. excitation frequency, Hz, or flow speed, m/s);
        up- and down-sweeps alike.
    y : array_like, shape (N,)
        Response at each ``x`` (e.g. steady-state amplitude of ``w_tip/L``).
    threshold : float, optional
        Ratio to the local median step that makes a jump (> 1).
    half_width : int, optional
        Steps on each side in the local median (>= 1).

    Returns
    -------
    ndarray of int, shape (J,)
        ``k`` such that the jump lies between samples ``k`` and ``k + 1``, ascending.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.ndim != 1 or xa.shape != ya.shape:
        raise InputError(f"x and y must be 1-D of one length (got {xa.shape} and {ya.shape})")
    if xa.size < 3:
        raise InputError(f"need at least 3 samples (got {xa.size})")
    if not threshold > 1.0:
        raise InputError(f"threshold must be > 1 (got {threshold})")
    if half_width < 1:
        raise InputError(f"half_width must be >= 1 (got {half_width})")
    step = np.abs(np.diff(ya))
    n = step.size
    local = np.array(
        [np.median(step[max(0, k - half_width) : k + half_width + 1]) for k in range(n)]
    )
    scale = np.maximum(local, 1e-12 * float(np.max(np.abs(ya))))
    flagged = np.flatnonzero(step > threshold * scale)
    if flagged.size == 0:
        return flagged
    runs = np.split(flagged, np.flatnonzero(np.diff(flagged) > 1) + 1)
    return np.array([run[np.argmax(step[run])] for run in runs], dtype=np.intp)


def jumps(
    x: ArrayLike, y: ArrayLike, threshold: float = 10.0, *, half_width: int = 5
) -> FloatArray:
    """Sweep values at the jumps of a swept response curve ``y(x)`` (paper Fig. 3).

    The jumps are found by :func:`jump_indices`; each is reported at the midpoint
    ``(x[k] + x[k+1]) / 2`` of its step.

    Parameters
    ----------
    x : array_like, shape (N,)
        Sweep variable in sweep order (e.g. excitation frequency, Hz).
    y : array_like, shape (N,)
        Response at each ``x``.
    threshold : float, optional
        Ratio to the local median step that makes a jump (> 1).
    half_width : int, optional
        Steps on each side in the local median (>= 1).

    Returns
    -------
    ndarray, shape (J,)
        ``x`` midpoints of the jumps, units of ``x``, in sweep order.
    """
    k = jump_indices(x, y, threshold, half_width=half_width)
    xa = np.asarray(x, dtype=float)
    return 0.5 * (xa[k] + xa[k + 1])
