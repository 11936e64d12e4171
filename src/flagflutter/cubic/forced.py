"""Forced response of the plate in vacuo: harmonic frequency sweeps (paper Section 4.1.1, Fig. 3).

The aerodynamics is removed and a harmonic line force ``F cos(phase(t))`` (N per metre of span)
acts at the trailing edge. Its virtual work per unit width is

    dW = F dw(L) = F L sum_i phi_i(1) dq_i          (w = L sum_i q_i phi_i, Eq. 20)

and the package measures generalised forces per unit width in ``D / L^2`` (energies in
``D / L``, see :mod:`flagflutter.structure.tensors`), so the nondimensional generalised force
of Eq. (21) is

    Q_i = (F L^2 / D) phi_i(1) cos(phase(t)) = amplitude * phi_i(1) * cos(phase(t)),

with ``amplitude = F L^2 / D`` the input of :func:`run_forced` (phi_i(1) = 2 for every mode).
This is the paper's ``f0 phi_i(1) cos(omega t)`` with f0 read as F L^2 / D; the paper does not
state the units of f0 (see ``scripts/forced_peaks.py`` for what the other readings imply).

Sweep (as in the paper): the excitation frequencies run from ``start_hz`` to ``stop_hz`` in
steps of ``step_hz`` (or back down); at each frequency the structure-only trapezoidal step
(:meth:`~flagflutter.linear.system.AeroelasticModel.structure_only`, with the chosen
:class:`~flagflutter.structure.cubic_terms.Nonlinearity`) is marched by
:func:`~flagflutter.cubic.march.march` for ``dwell_s`` seconds, continuing from the previous
frequency's final state. Time is continuous over the whole sweep (each dwell starts at the
cumulative time ``t0``) and so, by default, is the forcing *phase*: at a frequency change the
phase carries on, ``phase(t) = phase_k + 2 pi f_k (t - t_k)``, so the force has no jump in
value. ``phase="global"`` is the literal ``cos(2 pi f t)`` of the cumulative time t, whose
value jumps (by up to 2 F) at every change and kicks a transient into all three modes. The
first frequency starts by default from the exact steady state of the *linear* discrete system
at that frequency (``initial="linear"``), not from rest (see the end of this docstring).

Measured amplitude: the half peak-to-peak value ``(max w - min w) / (2 L)`` of the trailing edge
over the last ``measure_s`` of each dwell (the paper's "response amplitude (w/L)" from "the time
history for the last one second"). Half peak-to-peak is the amplitude of the motion whatever its
harmonic content, equals the amplitude of a sine exactly and ignores any mean offset; the
responses here are symmetric (odd nonlinearities, no static load), so it agrees with max |w|
(also returned, ``tip_max_abs_w_over_l``) to the sampling error, 1 - cos(pi f dt) < 0.1 % at
28 Hz and dt = 1/2048 s. The least-squares amplitude of the first harmonic at the forcing
frequency is returned as well (``tip_fundamental_w_over_l``).

Default dwell, 5 s. After a frequency step the response relaxes to the new steady state as
exp(-zeta omega_2 t), time constant 1/(zeta omega_2) = 1.11 s at 28.6 Hz, from a free transient
of the order of the change of the steady response between the two frequencies (up to ~30 % of
it near the peak). Measured (``scripts/forced_peaks.py settle``: 20 s dwells recorded whole,
F L^2 / D = 0.13, 0.1 Hz steps through the peak of each variant), the half peak-to-peak of a
1 s window stays within 1 % of its final value from 3-4 s after the change (median; at most
5 s, linear) and within 0.1 % from 6-7 s (at most 8 s); the exception is the frequency just
after a jump, where the approach to the other branch takes 7-10 s to 1 % (the slow passage past
the saddle-node). Sweeping the same bands with 5 s instead of 20 s dwells gives the same peak
and jump frequencies in all four variants and the same amplitudes to 0.75 % (linear) and 0.3 %
(nonlinear), except at the frequency just after a jump (4-74 %: with 5 s the jump is not
complete there) and at the first frequency of a band that starts at a large amplitude (2 %).
Near a saddle-node the slow passage can keep a hardening branch one 0.1 Hz step longer with
5 s: at F L^2 / D = 0.1244 the stiffness-only peak is 29.3 Hz with 5 s and 29.2 Hz with 20 s
dwells (the amplitude that first puts it at 29.3 Hz is 0.1244 and 0.1263). The 5 s dwell
relies on the continuous phase: with ``phase="global"`` the force jumps knock the hardening
branch off early (stiffness-only peak 29.0 instead of 29.2-29.5 Hz, spurious extra jumps),
whereas with 20 s dwells both phase readings give the same peaks and jumps.
``dwell_s=20`` is the paper's choice. Starting from rest instead of the linear steady state,
the first-mode free vibration (4.56 Hz, decay time 1/(zeta omega_1) = 7 s) leaves the 25 Hz
amplitude 21 % high after 5 s and still 3 % high after 20 s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from flagflutter import post
from flagflutter.case import Case
from flagflutter.cubic.march import march
from flagflutter.errors import InputError
from flagflutter.linear.system import AeroelasticModel, DiscreteSystem, build_model
from flagflutter.structure.cubic_terms import Nonlinearity, NonlinearTerms

__all__ = ["ForcedResult", "run_forced", "linear_tip_response", "sweep_frequencies"]

DEFAULT_DWELL_S = 5.0
"""Default dwell per frequency, s (see the module docstring for the settling measurements)."""

MIN_STEPS_PER_PERIOD = 8
"""Coarsest allowed sampling of the forcing (the trapezoidal step's frequency warping is
(pi f dt)^2 / 3: 5 % at 8 steps per period, 6.4e-4 at 28.6 Hz and dt = 1/2048 s)."""

MAX_FREQUENCIES = 100_000

JUMP_THRESHOLD = 6.0
"""Default jump threshold of the swept amplitude curve (step / local median step, 0.1 Hz grid).

The linear resonance (zeta = 0.005) sampled every 0.1 Hz has ratios <= 2.4 anywhere in
25-35 Hz; nonlinear curves just below the onset of bistability (steep but single-valued
flanks) reach 4-5; the real jumps of the nonlinear variants measured here give 7-15
(``post.jumps``' own default of 10 misses some of them)."""


@dataclass(frozen=True)
class ForcedResult:
    """Outcome of one frequency sweep of the harmonically forced plate (paper Fig. 3).

    Attributes
    ----------
    frequencies_hz : ndarray, shape (k,)
        Excitation frequencies in sweep order (only those completed, if the sweep stopped).
    tip_amplitude_w_over_l : ndarray, shape (k,)
        Half peak-to-peak trailing-edge w/L over the last ``measure_s`` of each dwell.
    tip_fundamental_w_over_l : ndarray, shape (k,)
        Least-squares amplitude of the first harmonic (forcing frequency) over the same window.
    tip_max_abs_w_over_l : ndarray, shape (k,)
        max |w/L| over the same window.
    peak_frequency_hz, peak_tip_w_over_l : float or None
        Frequency and value of the largest ``tip_amplitude_w_over_l`` (None if no frequency
        was completed).
    jump_frequencies_hz : ndarray, shape (j,)
        Jumps of the swept amplitude curve (:func:`flagflutter.post.jumps`, midpoints of the
        jump steps, sweep order).
    nonlinearity : str
        "full", "stiffness", "inertia" or "none".
    amplitude : float
        Nondimensional force amplitude F L^2 / D.
    force_n_per_m : float
        The same as a dimensional line force F, N per metre of span.
    direction : str
        "up" or "down".
    dwell_s, measure_s, dt_s : float
        Time per frequency, measured part of it, time step (s).
    initial : str
        "linear" (steady state of the linear system at the first frequency), "rest" or
        "state" (a given state).
    phase : str
        "continuous" or "global" (forcing phase at the frequency changes).
    natural_frequencies_hz : ndarray, shape (n,)
        Linear natural frequencies of the model.
    history_t_s, history_tip_w_over_l : ndarray, shape (k * m,)
        The "time history" of paper Fig. 3(b): the last ``measure_s`` of each dwell, laid end
        to end on a time axis ``i * measure_s + (sample time within the window)``.
    history_frequency_hz : ndarray, shape (k * m,)
        Excitation frequency of each history sample.
    window_start_s : ndarray, shape (k,)
        Sweep time at which each measured window starts (the real, cumulative time).
    theta : ndarray, shape (2n,)
        Final structural state (qdot, q): continue a sweep from it with ``initial=theta``.
    divergence : dict or None
        {"frequency_hz", "time_s", "tip_w_over_l", "cause"} if the sweep stopped early.
    newton_iterations : int
        Largest number of Newton iterations taken in one step.
    """

    frequencies_hz: NDArray[np.float64]
    tip_amplitude_w_over_l: NDArray[np.float64]
    tip_fundamental_w_over_l: NDArray[np.float64]
    tip_max_abs_w_over_l: NDArray[np.float64]
    peak_frequency_hz: float | None
    peak_tip_w_over_l: float | None
    jump_frequencies_hz: NDArray[np.float64]
    nonlinearity: str
    amplitude: float
    force_n_per_m: float
    direction: str
    dwell_s: float
    measure_s: float
    dt_s: float
    initial: str
    phase: str
    natural_frequencies_hz: NDArray[np.float64]
    history_t_s: NDArray[np.float64] = field(repr=False)
    history_tip_w_over_l: NDArray[np.float64] = field(repr=False)
    history_frequency_hz: NDArray[np.float64] = field(repr=False)
    window_start_s: NDArray[np.float64] = field(repr=False)
    theta: NDArray[np.float64] = field(repr=False)
    divergence: dict | None = None
    newton_iterations: int = 0

    @property
    def diverged(self) -> bool:
        return self.divergence is not None

    def to_dict(self) -> dict:
        """The JSON of ``flagflutter forced`` (the time history is left out: see to_dataset)."""
        return {
            "frequencies_hz": self.frequencies_hz.tolist(),
            "tip_amplitude_w_over_l": self.tip_amplitude_w_over_l.tolist(),
            "peak_frequency_hz": self.peak_frequency_hz,
            "peak_tip_w_over_l": self.peak_tip_w_over_l,
            "jump_frequencies_hz": self.jump_frequencies_hz.tolist(),
            "tip_fundamental_w_over_l": self.tip_fundamental_w_over_l.tolist(),
            "tip_max_abs_w_over_l": self.tip_max_abs_w_over_l.tolist(),
            "nonlinearity": self.nonlinearity,
            "amplitude": self.amplitude,
            "force_n_per_m": self.force_n_per_m,
            "direction": self.direction,
            "dwell_s": self.dwell_s,
            "measure_s": self.measure_s,
            "dt_s": self.dt_s,
            "initial": self.initial,
            "phase": self.phase,
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "newton_iterations": self.newton_iterations,
            "divergence": self.divergence,
        }

    def rows_csv(self) -> str:
        """One CSV row per excitation frequency (the swept curve of Fig. 3a)."""
        lines = ["frequency_hz,tip_amplitude_w_over_l,tip_fundamental_w_over_l,"
                 "tip_max_abs_w_over_l"]
        lines += [
            f"{f:.12g},{a:.9g},{b:.9g},{c:.9g}"
            for f, a, b, c in zip(self.frequencies_hz, self.tip_amplitude_w_over_l,
                                  self.tip_fundamental_w_over_l, self.tip_max_abs_w_over_l,
                                  strict=True)
        ]
        return "\n".join(lines) + "\n"

    def to_dataset(self):
        """Swept curve (dimension ``frequency``) and Fig. 3(b) history (``time``) as xarray."""
        import xarray as xr

        attrs = {k: ("" if v is None else v) for k, v in self.to_dict().items()
                 if not isinstance(v, dict | list)}
        attrs["jump_frequencies_hz"] = self.jump_frequencies_hz
        if self.divergence is not None:
            attrs.update({f"divergence_{k}": v for k, v in self.divergence.items()})
        return xr.Dataset(
            {
                "tip_amplitude": (("frequency",), self.tip_amplitude_w_over_l,
                                  {"units": "1", "long_name": "half peak-to-peak w/L at x = L"}),
                "tip_fundamental": (("frequency",), self.tip_fundamental_w_over_l,
                                    {"units": "1", "long_name": "first-harmonic amplitude w/L"}),
                "tip_max_abs": (("frequency",), self.tip_max_abs_w_over_l,
                                {"units": "1", "long_name": "max |w/L| at x = L"}),
                "window_start": (("frequency",), self.window_start_s,
                                 {"units": "s", "long_name": "sweep time of the window start"}),
                "history_tip": (("time",), self.history_tip_w_over_l,
                                {"units": "1", "long_name": "trailing-edge w/L, last window of "
                                 "each dwell laid end to end"}),
                "history_frequency": (("time",), self.history_frequency_hz,
                                      {"units": "Hz", "long_name": "excitation frequency"}),
            },
            coords={
                "frequency": ("frequency", self.frequencies_hz, {"units": "Hz"}),
                "time": ("time", self.history_t_s, {"units": "s"}),
            },
            attrs=attrs,
        )

    to_xarray = to_dataset  # the documented name (docs/api.md); to_dataset stays


# --- helpers ----------------------------------------------------------------------------------


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{name}: must be a finite number (got {value!r})", field=name)
    return float(value)


def sweep_frequencies(start_hz: float, stop_hz: float, step_hz: float,
                      direction: str = "up") -> NDArray[np.float64]:
    """The excitation frequencies of a sweep, in sweep order (Hz).

    ``start_hz + k step_hz`` up to ``stop_hz`` inclusive (within round-off), reversed for
    ``direction="down"`` (which then starts at the highest of them).

    Raises
    ------
    InputError
        Naming ``start_hz``, ``stop_hz``, ``step_hz`` or ``direction``.
    """
    start = _number("start_hz", start_hz)
    stop = _number("stop_hz", stop_hz)
    step = _number("step_hz", step_hz)
    if not start > 0:
        raise InputError(f"start_hz: must be > 0 Hz (got {start_hz!r})", field="start_hz")
    if not stop >= start:
        raise InputError(f"stop_hz: must be >= start_hz = {start:g} Hz (got {stop_hz!r})",
                         field="stop_hz")
    if not step > 0:
        raise InputError(f"step_hz: must be > 0 Hz (got {step_hz!r})", field="step_hz")
    if str(direction) not in ("up", "down"):
        raise InputError(f"direction: must be one of 'up', 'down' (got {direction!r})",
                         field="direction")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > MAX_FREQUENCIES:
        raise InputError(f"step_hz: {count} frequencies is more than {MAX_FREQUENCIES} "
                         f"(got {step_hz!r})", field="step_hz")
    values = np.array([round(start + k * step, 12) for k in range(count)])
    return values if str(direction) == "up" else values[::-1].copy()


def linear_tip_response(
    model: AeroelasticModel,
    frequencies_hz: NDArray | float,
    amplitude: float,
    *,
    dt: float | None = None,
) -> NDArray[np.complex128]:
    """Complex steady-state trailing-edge w/L of the *linear* plate per unit phasor of forcing.

    Continuous time (``dt=None``), modal superposition with Omega = 2 pi f tau:

        w(L)/L = amplitude * sum_i phi_i(1)^2 / (omega_i^2 - Omega^2 + 2 i zeta omega_i Omega).

    With ``dt`` (s) the exact steady state of the discrete trapezoidal step with the force
    sampled at t + dt/2 (as :func:`~flagflutter.cubic.march.march` does): with h = dt / tau
    the step maps i Omega to i (2/h) tan(Omega h / 2) and the mid-step force to
    Q / cos(Omega h / 2), a relative frequency warping of (Omega h)^2 / 12.

    Returns
    -------
    ndarray, complex
        ``|.|`` is the amplitude, ``arg`` the phase relative to the force.
    """
    f = np.asarray(frequencies_hz, dtype=float)
    tau = model.time_scale
    t = model.tensors
    zeta = model.case.plate.damping_ratio
    om = 2.0 * math.pi * f * tau
    if dt is None:
        s, gain = 1j * om, np.ones_like(om)
    else:
        h = dt / tau
        s, gain = 1j * (2.0 / h) * np.tan(0.5 * om * h), 1.0 / np.cos(0.5 * om * h)
    w = t.omega[:, None] if f.ndim else t.omega
    phi2 = (t.tip**2)[:, None] if f.ndim else t.tip**2
    return amplitude * gain * np.sum(phi2 / (w**2 + 2.0 * zeta * w * s + s**2), axis=0)


def _linear_steady_state(system: DiscreteSystem, tau: float, q_hat: NDArray,
                         frequency_hz: float) -> NDArray[np.float64]:
    """State (qdot, q) at phase 0 of the exact linear discrete steady state.

    With theta_k = Re(Theta z^k), z = exp(i Omega h), the step D2 theta_{k+1} + D1 theta_k =
    [h Q(t_{k+1/2}); 0] gives (z D2 + D1) Theta = [h Q z^(1/2); 0].
    """
    h = system.dt / tau
    zh = np.exp(0.5j * 2.0 * math.pi * frequency_hz * system.dt)
    n = len(q_hat)
    rhs = np.zeros(2 * n, dtype=complex)
    rhs[:n] = h * q_hat * zh
    theta = np.linalg.solve(zh**2 * system.d2 + system.d1, rhs)
    return theta.real.copy()


def _fundamental(phase: NDArray, y: NDArray) -> float:
    """Least-squares amplitude of a cos(phase) + b sin(phase) (+ mean) in y."""
    basis = np.column_stack([np.cos(phase), np.sin(phase), np.ones_like(phase)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(math.hypot(coef[0], coef[1]))


# --- the sweep --------------------------------------------------------------------------------


def run_forced(
    case: Case | None = None,
    *,
    amplitude: float,
    start_hz: float = 25.0,
    stop_hz: float = 35.0,
    step_hz: float = 0.1,
    dwell_s: float = DEFAULT_DWELL_S,
    nonlinearity: str = "full",
    direction: str = "up",
    dt: float = 1.0 / 2048.0,
    measure_s: float = 1.0,
    initial: str | NDArray = "linear",
    phase: str = "continuous",
    jump_threshold: float = JUMP_THRESHOLD,
    max_tip: float = 1.0,
    model: AeroelasticModel | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> ForcedResult:
    """Frequency sweep of the plate in vacuo under a harmonic trailing-edge line force.

    Parameters
    ----------
    case : Case, optional
        Default: the paper case (only the plate and ``model.modes`` matter: no aerodynamics).
    amplitude : float
        Nondimensional force amplitude F L^2 / D (F in N per metre of span), >= 0; the
        generalised force is Q_i = amplitude phi_i(1) cos(phase(t)) (module docstring).
    start_hz, stop_hz, step_hz : float
        Excitation frequencies start, start + step, ... <= stop (Hz), 0 < start <= stop.
    dwell_s : float
        Simulated time per frequency, s (default 5 s, see the module docstring; the paper used
        about 20 s).
    nonlinearity : {"full", "stiffness", "inertia", "none"}
        Structural variant (paper Fig. 3: both, stiffness only, inertia only, linear).
    direction : {"up", "down"}
        Sweep order; every frequency continues from the previous final state.
    dt : float
        Time step, s (paper: 1/2048 s); at least 8 steps per period of ``stop_hz``.
    measure_s : float
        Measured (last) part of each dwell, s, 0 < measure_s <= dwell_s, at least one forcing
        period.
    initial : "linear", "rest" or ndarray of shape (2n,)
        Starting state: the exact steady state of the linear discrete system at the first
        frequency (default), rest, or a given (qdot, q) (e.g. ``ForcedResult.theta`` to
        continue a sweep; its forcing phase then restarts at 0).
    phase : {"continuous", "global"}
        Forcing phase at a frequency change: carried on (default, no jump of the force), or
        the literal ``cos(2 pi f t)`` of the cumulative time t (the force jumps at each change).
    jump_threshold : float
        Ratio of an amplitude step to the local median step that makes a jump
        (:func:`flagflutter.post.jumps`); see :data:`JUMP_THRESHOLD`.
    max_tip : float
        A trailing-edge |w/L| above this stops the sweep as diverged.
    model : AeroelasticModel, optional
        Prebuilt operators of ``case``.
    progress : callable, optional
        ``progress(done, total)`` after each frequency.

    Returns
    -------
    ForcedResult
        If the march diverges (Newton failure or |w/L| > ``max_tip``) the sweep stops there;
        the result holds the completed frequencies and ``divergence``.

    Raises
    ------
    InputError
        For an out-of-range input, naming it.
    """
    case = case if case is not None else Case()
    amplitude = _number("amplitude", amplitude)
    if amplitude < 0:
        raise InputError(f"amplitude: must be >= 0 (F L^2 / D; got {amplitude!r})",
                         field="amplitude")
    freqs = sweep_frequencies(start_hz, stop_hz, step_hz, direction)
    try:
        variant = Nonlinearity(str(nonlinearity))
    except ValueError:
        allowed = ", ".join(repr(v.value) for v in Nonlinearity)
        raise InputError(f"nonlinearity: must be one of {allowed} (got {nonlinearity!r})",
                         field="nonlinearity") from None
    dt = _number("dt", dt)
    if not dt > 0:
        raise InputError(f"dt: must be > 0 s (got {dt!r})", field="dt")
    f_max = float(freqs.max())
    if f_max * dt * MIN_STEPS_PER_PERIOD > 1.0 + 1e-12:
        raise InputError(f"dt: must give at least {MIN_STEPS_PER_PERIOD} steps per period of "
                         f"{f_max:g} Hz, i.e. <= {1 / (MIN_STEPS_PER_PERIOD * f_max):.3g} s "
                         f"(got {dt!r})", field="dt")
    dwell_s = _number("dwell_s", dwell_s)
    measure_s = _number("measure_s", measure_s)
    if not measure_s > 0:
        raise InputError(f"measure_s: must be > 0 s (got {measure_s!r})", field="measure_s")
    if not dwell_s >= measure_s:
        raise InputError(f"dwell_s: must be >= measure_s = {measure_s:g} s (got {dwell_s!r})",
                         field="dwell_s")
    if measure_s * freqs.min() < 1.0 - 1e-9:
        raise InputError(f"measure_s: must hold at least one period of {freqs.min():g} Hz "
                         f"(got {measure_s!r})", field="measure_s")
    if str(phase) not in ("continuous", "global"):
        raise InputError(f"phase: must be one of 'continuous', 'global' (got {phase!r})",
                         field="phase")
    jump_threshold = _number("jump_threshold", jump_threshold)
    if not jump_threshold > 1:
        raise InputError(f"jump_threshold: must be > 1 (got {jump_threshold!r})",
                         field="jump_threshold")
    max_tip = _number("max_tip", max_tip)
    if not max_tip > 0:
        raise InputError(f"max_tip: must be > 0 (got {max_tip!r})", field="max_tip")

    model = model if model is not None else build_model(case)
    tau = model.time_scale
    tip = np.asarray(model.tensors.tip, dtype=float)
    n = model.n_modes
    system = model.structure_only(dt)
    terms = NonlinearTerms(model.tensors, variant)
    q_hat = amplitude * tip
    plate = model.case.plate
    force = amplitude * plate.bending_stiffness / plate.length**2

    if isinstance(initial, str):
        if initial == "linear":
            theta = _linear_steady_state(system, tau, q_hat, float(freqs[0]))
        elif initial == "rest":
            theta = np.zeros(2 * n)
        else:
            raise InputError(f"initial: must be 'linear', 'rest' or a state array "
                             f"(got {initial!r})", field="initial")
        initial_name = initial
    else:
        theta = np.asarray(initial, dtype=float).copy()
        if theta.shape != (2 * n,) or not np.all(np.isfinite(theta)):
            raise InputError(f"initial: a state must be {2 * n} finite numbers (qdot, q) "
                             f"(got shape {theta.shape})", field="initial")
        initial_name = "state"

    dwell_steps = max(1, int(round(dwell_s / dt)))
    m = max(2, int(round(measure_s / dt)))
    m = min(m, dwell_steps + 1)
    done_steps = 0
    phase_k = 0.0
    amps, funds, maxabs, starts = [], [], [], []
    hist_tip: list[NDArray] = []
    max_it = 0
    divergence = None
    completed: list[float] = []
    for k, f in enumerate(freqs):
        t_start = done_steps * dt
        omega = 2.0 * math.pi * float(f)
        ph0 = phase_k if phase == "continuous" else omega * t_start
        # Q = q_hat cos(ph0 + omega (t - t_start)), through the compiled harmonic kernel
        r = march(system, terms, theta, dwell_steps * dt, time_scale=tau, tip_values=tip,
                  harmonic=(q_hat, omega, ph0 - omega * t_start), max_tip=max_tip, t0=t_start)
        max_it = max(max_it, r.newton_iterations)
        if r.diverged:
            d = r.divergence
            divergence = {"frequency_hz": float(f), "time_s": d.time_s,
                          "tip_w_over_l": d.tip_w_over_l, "cause": d.cause}
            break
        y = r.tip[-m:]
        tw = r.t[-m:]
        amps.append(0.5 * float(y.max() - y.min()))
        maxabs.append(float(np.max(np.abs(y))))
        funds.append(_fundamental(ph0 + omega * (tw - t_start), y))
        starts.append(float(tw[0]))
        hist_tip.append(y.copy())
        completed.append(float(f))
        theta = r.theta
        done_steps += dwell_steps
        phase_k = math.fmod(ph0 + omega * dwell_steps * dt, 2.0 * math.pi)
        if progress is not None:
            progress(k + 1, len(freqs))

    fr = np.array(completed)
    amp = np.array(amps)
    if amp.size:
        i = int(np.argmax(amp))
        peak_f, peak_a = float(fr[i]), float(amp[i])
    else:
        peak_f = peak_a = None
    jumps = post.jumps(fr, amp, jump_threshold) if amp.size >= 3 else np.zeros(0)
    local = np.arange(m) * dt
    return ForcedResult(
        frequencies_hz=fr,
        tip_amplitude_w_over_l=amp,
        tip_fundamental_w_over_l=np.array(funds),
        tip_max_abs_w_over_l=np.array(maxabs),
        peak_frequency_hz=peak_f,
        peak_tip_w_over_l=peak_a,
        jump_frequencies_hz=np.asarray(jumps, dtype=float),
        nonlinearity=variant.value,
        amplitude=amplitude,
        force_n_per_m=force,
        direction=str(direction),
        dwell_s=dwell_steps * dt,
        measure_s=m * dt,
        dt_s=dt,
        initial=initial_name,
        phase=str(phase),
        natural_frequencies_hz=np.asarray(model.natural_frequencies_hz, dtype=float),
        history_t_s=(np.concatenate([i * m * dt + local for i in range(len(fr))])
                     if len(fr) else np.zeros(0)),
        history_tip_w_over_l=np.concatenate(hist_tip) if hist_tip else np.zeros(0),
        history_frequency_hz=np.repeat(fr, m),
        window_start_s=np.array(starts),
        theta=np.asarray(theta, dtype=float),
        divergence=divergence,
        newton_iterations=max_it,
    )
