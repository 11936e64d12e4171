"""Spectra and amplitudes of uniformly sampled histories (paper Section 4.2.2, Fig. 15).

:func:`spectrum` and :func:`dominant_frequency` (Hann-windowed FFT of the mean-removed signal,
peak by zero padding plus a parabolic fit of the log magnitude); :func:`rms` and :func:`peak`
(the paper's r.m.s. and peak amplitude of ``w/L``); the input checks every analysis of a history
shares (a uniform time vector, enough samples).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flagflutter.errors import InputError

__all__ = ["dominant_frequency", "peak", "rms", "spectrum", "time_step", "uniform_history"]

FloatArray = NDArray[np.float64]

_UNIFORM_RTOL = 1e-6  # allowed relative spread of the time steps


# --- input checks ---------------------------------------------------------------------------


def uniform_history(
    t: ArrayLike, y: ArrayLike, *, min_samples: int = 4
) -> tuple[FloatArray, FloatArray]:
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


def time_step(t: FloatArray) -> float:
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
    ta, ya = uniform_history(t, y)
    nfft = _padded_length(ya.size, pad)
    spec, wsum = _windowed_fft(ya, nfft)
    freq = np.fft.rfftfreq(nfft, d=time_step(ta))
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
    ta, ya = uniform_history(t, y)
    dt = time_step(ta)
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
