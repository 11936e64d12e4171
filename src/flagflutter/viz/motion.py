"""The plate and its wake over time, ready to draw: :class:`Motion` and its three sources.

* :func:`flutter_motion`: the linear flutter mode, w(x, t) = A Re(phi(x) e^{i omega t}) with
  phi the complex mode shape of :class:`~flagflutter.linear.flutter.FlutterResult` (tip
  normalised to 1, so the amplitude A is the trailing-edge w/L, a display choice: a linear
  mode has no amplitude of its own);
* :func:`lco_motion`: a limit cycle of the paper's cubic model, w(x, t) = q(t) . phi(x) from
  :class:`~flagflutter.cubic.lco.LcoResult`'s history;
* :func:`large_amplitude_motion`: the large-amplitude model's exact-plate positions
  (:class:`~flagflutter.large_amplitude.common.Stations`) from its Ritz history.

The wake is drawn where the shed vorticity is: the trailing edge's path convected at U
(station j behind the trailing edge at time t holds what was shed at t - j dt and has moved
j dt U downstream). For the 3D large-amplitude lattice with its prescribed wake this *is*
the wake's geometry (:mod:`flagflutter.aero.nonlinear.rings3d`); for the planar linear
lattice it is the first-order position of the sheet its circulations represent.

Units: positions in units of L from the clamp (nondimensional x/L, w/L), time in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.structure.modes import mode_shapes

__all__ = ["Motion", "flutter_motion", "large_amplitude_motion", "lco_motion", "window"]

Array = NDArray[np.float64]
WAKE_POINTS = 40


@dataclass(frozen=True)
class Motion:
    """Frames of the plate and its wake (units of L from the clamp).

    Attributes
    ----------
    t : ndarray, shape (k,)
        Time of each frame, s.
    plate_x, plate_z : ndarray, shape (k, p)
        Plate stations x/L and w/L, clamp to trailing edge.
    wake_x, wake_z : ndarray, shape (k, q)
        The wake's stations behind the trailing edge, x/L and w/L.
    support : float
        L0 / L (the rigid support ahead of the clamp, flat).
    span : float
        b / L.
    title : str
        What, speed, frequency and amplitude.
    """

    t: Array
    plate_x: Array
    plate_z: Array
    wake_x: Array
    wake_z: Array
    support: float
    span: float
    title: str

    @property
    def frames(self) -> int:
        return int(self.t.size)


def _check_frames(frames: int, periods: float) -> None:
    if not (isinstance(frames, int) and 2 <= frames <= 2000):
        raise InputError(f"frames: must be an integer in [2, 2000] (got {frames!r})")
    if not (math.isfinite(periods) and 0 < periods <= 100):
        raise InputError(f"periods: must be in (0, 100] (got {periods!r})")


def window(t: Array, frequency_hz: float | None, periods: float, frames: int,
           default_s: float = 0.1) -> NDArray[np.intp]:
    """Indices of ``frames`` records spread over the last ``periods`` periods of a history.

    The last ``default_s`` seconds when the frequency is unknown; records are taken as they
    are (nearest index, no interpolation).
    """
    _check_frames(frames, periods)
    span = periods / frequency_hz if frequency_hz and frequency_hz > 0 else default_s
    start = max(float(t[-1]) - span, float(t[0]))
    i0 = int(np.searchsorted(t, start))
    return np.unique(np.round(np.linspace(i0, t.size - 1, frames)).astype(np.intp))


def _wake_from_path(t_frames: Array, t: Array, tip_x: Array, tip_z: Array, speed: float,
                    length: float, wake_length: float) -> tuple[Array, Array]:
    """Wake stations: the trailing-edge path (t, tip_x, tip_z in L) convected at U."""
    d = np.linspace(0.0, wake_length, WAKE_POINTS)  # distance behind the trailing edge, L
    shed = t_frames[:, None] - d[None, :] * length / speed  # when that vorticity was shed
    x = np.interp(shed, t, tip_x) + d[None, :]
    z = np.interp(shed, t, tip_z)
    return x, z


def flutter_motion(result, case: Case, *, frames: int = 48, periods: float = 1.0,
                   amplitude: float = 0.1, wake_length: float = 1.5) -> Motion:
    """The flutter mode over ``periods`` periods (the last frame one step before the first).

    Parameters
    ----------
    result : FlutterResult
    case : Case
        For L0, L and b.
    frames, periods : int, float
    amplitude : float
        Trailing-edge w/L of the drawing, in (0, 1].
    wake_length : float
        Wake drawn, units of L.
    """
    _check_frames(frames, periods)
    if result.flutter_speed_m_s is None or result.flutter_frequency_hz is None:
        raise InputError("--animate: no flutter mode to draw (no flutter in the speed range)")
    if not (math.isfinite(amplitude) and 0 < amplitude <= 1):
        raise InputError(f"amplitude: must be in (0, 1] (trailing-edge w/L) (got {amplitude!r})")
    u, f = float(result.flutter_speed_m_s), float(result.flutter_frequency_hz)
    omega = 2 * math.pi * f
    t = np.arange(frames) * periods / (f * frames) if f > 0 else np.arange(frames, dtype=float)
    phase = np.exp(1j * omega * t)[:, None]
    x = np.asarray(result.mode_x, dtype=float)
    z = amplitude * np.real(np.asarray(result.mode_shape)[None, :] * phase)
    tip = complex(np.asarray(result.mode_shape)[-1])
    d = np.linspace(0.0, wake_length, WAKE_POINTS)
    lag = np.exp(-1j * omega * d * case.plate.length / u)[None, :]
    wz = amplitude * np.real(tip * phase * lag)
    title = (f"flutter mode (linear, {result.aero}): U_f = {u:.2f} m/s, f = {f:.2f} Hz\n"
             f"trailing-edge amplitude {amplitude:g} L (a linear mode's scale is arbitrary)")
    return Motion(t, np.tile(x, (frames, 1)), z, np.tile(1.0 + d, (frames, 1)), wz,
                  case.support.length / case.plate.length, case.plate.width / case.plate.length,
                  title)


def history_motion(t: Array, q: Array, speed: float, frequency_hz: float | None, case: Case,
                   title: str, *, frames: int = 48, periods: float = 2.0,
                   wake_length: float = 1.5) -> Motion:
    """The cubic model's w(x, t) = q(t) . phi(x) over the last ``periods`` periods.

    ``t`` (k,) s, ``q`` (k, n) modal coordinates (units of L) of a march.
    """
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    idx = window(t, frequency_hz, periods, frames)
    s = np.linspace(0.0, 1.0, 51)
    shapes = mode_shapes(q.shape[1], s, 0)
    tip = q @ mode_shapes(q.shape[1], np.array([1.0]), 0)[:, 0]
    wx, wz = _wake_from_path(t[idx], t, np.ones_like(t), tip, speed, case.plate.length,
                             wake_length)
    return Motion(t[idx], np.tile(s, (idx.size, 1)), q[idx] @ shapes, wx, wz,
                  case.support.length / case.plate.length, case.plate.width / case.plate.length,
                  title)


def lco_motion(result, case: Case, *, frames: int = 48, periods: float = 2.0,
               wake_length: float = 1.5) -> Motion:
    """A limit cycle of the paper's cubic model (:class:`~flagflutter.cubic.lco.LcoResult`)."""
    h = result.history
    title = (f"limit cycle (paper's cubic model, {result.aero}): U = {result.speed_m_s:.2f} m/s,"
             f" {result.outcome}\nf = {_num(result.frequency_hz)} Hz, r.m.s. tip w/L = "
             f"{_num(result.rms_tip_w_over_l)}")
    return history_motion(h.t, h.q, result.speed_m_s, result.frequency_hz, case, title,
                          frames=frames, periods=periods, wake_length=wake_length)


def plate_positions(case: Case, a: Array, structure: str = "exact",
                    stations: int = 41) -> Array:
    """Exact (or small-slope) plate positions (k, 2, m) in L from Ritz coordinates a (k, n)."""
    from flagflutter.large_amplitude.common import LinearStations, Stations
    from flagflutter.structure.elastica.plate import elastica

    model = elastica(case.model.modes)
    s = np.linspace(0.0, 1.0, stations)
    st = LinearStations(model, s) if structure == "linear" else Stations(model, s)
    return np.stack([st.positions(row) for row in np.asarray(a, dtype=float)])


def large_amplitude_motion(result, case: Case, *, frames: int = 48, periods: float = 2.0,
                           wake_length: float = 1.5) -> Motion:
    """A limit cycle of the large-amplitude model (its exact plate, its prescribed wake)."""
    m = result.march
    if m is None:
        raise InputError("--animate: this result has no march history (read from a checkpoint)")
    t = np.asarray(m.t, dtype=float)
    idx = window(t, result.frequency_hz, periods, frames)
    pos = plate_positions(case, m.a[idx], result.structure)
    wx, wz = _wake_from_path(t[idx], t, np.asarray(m.tip_x_over_l), np.asarray(m.tip_w_over_l),
                             result.speed_m_s, case.plate.length, wake_length)
    title = (f"limit cycle (large-amplitude model, {result.lattice}): U = "
             f"{result.speed_m_s:.2f} m/s, {result.outcome}\nf = {_num(result.frequency_hz)} Hz,"
             f" r.m.s. tip w/L = {_num(result.rms_tip_w_over_l)}")
    return Motion(t[idx], pos[:, 0], pos[:, 1], wx, wz, case.support.length / case.plate.length,
                  case.plate.width / case.plate.length, title)


def _num(v: float | None) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v:.3g}"
