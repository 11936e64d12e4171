"""The Python API at the top level: one function per command, ``import flagflutter as ff``.

Each function takes a case (a :class:`~flagflutter.case.Case`, a TOML file path, or ``None``
for the paper's case) and the options of its command under the same names (``--speed-min`` is
``speed_min``), with the command's defaults, and returns the analysis's result object:
``result.to_dict()`` is what ``flagflutter COMMAND --json`` prints for the same inputs
(through :func:`flagflutter.jsonable.to_jsonable`: NaN -> ``None``), and ``result.to_xarray()``
the curves as an :class:`xarray.Dataset` where there are curves. Inputs and outputs are SI
(m/s, Hz, s); ``w_over_l`` quantities are nondimensional. Bad input raises
:class:`~flagflutter.errors.InputError` naming the argument and what is allowed, before any
computation. The analysis modules are imported when a function is called, so
``import flagflutter`` stays light.

The lower level, with more options, is in the modules named in each docstring (docs/api.md).

The examples run on a coarse lattice, a few seconds each (``tests/test_api.py`` runs them):

>>> import flagflutter as ff
>>> coarse = ff.case_with(ff.paper_case(), **{"lattice.chordwise": 15,
...                       "lattice.spanwise": 2, "lattice.wake_rows": 15})
>>> round(ff.flutter(coarse, speed_min=15.0, speed_max=40.0).flutter_speed_m_s)
27
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from flagflutter.api.checks import (
    CaseLike,
    as_case,
    choice,
    integer,
    number,
    reject,
    speed_list,
)
from flagflutter.api.results import LcoSweepResult, StudyResult
from flagflutter.case import Case
from flagflutter.errors import InputError

if TYPE_CHECKING:
    from flagflutter.cubic.branches import BranchResult
    from flagflutter.cubic.forced import ForcedResult
    from flagflutter.cubic.lco import LcoResult
    from flagflutter.large_amplitude.limit_cycle import LargeAmplitudeLcoResult
    from flagflutter.linear.flutter import FlutterResult
    from flagflutter.linear.natural_modes import ModesResult
    from flagflutter.report.reproduce import ReproduceResult

__all__ = [
    "LCO_MODELS", "LcoSweepResult", "StudyResult", "branches", "flutter",
    "forced", "lco", "modes", "reproduce", "speed_list", "sweep",
]

LCO_MODELS = ("paper", "large-amplitude")
"""The models of :func:`lco`; the first is the default (as for ``flagflutter lco``)."""
NONLINEARITIES = ("full", "stiffness", "inertia", "none")


# ---------------------------------------------------------------------------------------------
# one function per command


def modes(case: CaseLike = None) -> ModesResult:
    """Natural frequencies, mode shapes and backbone coefficients in vacuo (``flagflutter modes``).

    Parameters
    ----------
    case
        A :class:`~flagflutter.case.Case`, a TOML case file, or ``None`` (the paper's case).

    Returns
    -------
    flagflutter.linear.natural_modes.ModesResult
        ``frequencies_hz`` (Hz), ``shapes``, ``backbone``; ``to_dict()`` (the command's JSON),
        ``to_xarray()``.

    Examples
    --------
    >>> import flagflutter as ff
    >>> [round(float(f), 2) for f in ff.modes().frequencies_hz]
    [4.56, 28.59, 80.04]
    """
    from flagflutter.linear.natural_modes import run_modes

    return run_modes(as_case(case))


def flutter(case: CaseLike = None, *, aero: str = "full", rom_modes: int | None = None,
            speed_min: float = 1.0, speed_max: float = 80.0,
            progress: Callable[[int, int], None] | None = None) -> FlutterResult:
    """The linear flutter speed by eigenvalue tracking (``flagflutter flutter``).

    Parameters
    ----------
    case
        A case, a TOML case file, or ``None`` (the paper's case).
    aero : {"full", "rom"}
        The full discrete-time vortex lattice (Eq. 24) or the reduced-order model (Eq. 25).
    rom_modes
        Aerodynamic eigenmodes kept by ``aero="rom"`` (the paper's Ra), >= 1; default 11.
        Refused with ``aero="full"``.
    speed_min, speed_max
        The flow speeds searched, m/s: 0 < ``speed_min`` < ``speed_max``.
    progress
        ``progress(done, total)`` after each speed of the tracking grid.

    Returns
    -------
    flagflutter.linear.flutter.FlutterResult
        ``flutter_speed_m_s`` (None: no flutter in the range), ``flutter_frequency_hz``,
        ``speeds`` and ``eigenvalues`` of the branches; ``to_dict()``, ``to_xarray()``
        (damping and frequency against speed, paper Fig. 4).

    Examples
    --------
    >>> import flagflutter as ff
    >>> coarse = ff.case_with(ff.paper_case(), **{"lattice.chordwise": 15,
    ...                       "lattice.spanwise": 2, "lattice.wake_rows": 15})
    >>> r = ff.flutter(coarse, speed_min=15.0, speed_max=40.0)
    >>> 20.0 < r.flutter_speed_m_s < 35.0, 15.0 < r.flutter_frequency_hz < 28.0
    (True, True)
    """
    aero = choice("aero", aero, ("full", "rom"))
    if aero == "full":
        reject({"rom_modes": rom_modes}, "only with aero='rom'")
    rom_modes = 11 if rom_modes is None else integer("rom_modes", rom_modes)
    speed_min = number("speed_min", speed_min, "m/s", above=0.0)
    if not (isinstance(speed_max, int | float) and math.isfinite(speed_max)
            and speed_max > speed_min):
        raise InputError(f"speed_max: must be > speed_min = {speed_min:g} m/s "
                         f"(got {speed_max!r})", field="speed_max")
    c = as_case(case)
    from flagflutter.linear.flutter import run_flutter

    return run_flutter(c, aero=aero, rom_modes=rom_modes, speed_range=(speed_min,
                       float(speed_max)), progress=progress)


def lco(case: CaseLike = None, *, speed: float | None = None, speed_ratio: float | None = None,
        speeds: str | Sequence[float] | None = None, direction: str = "up",
        model: str = LCO_MODELS[0], aero: str | None = None, rom_modes: int | None = None,
        nonlinearity: str | None = None, duration: float | None = None,
        initial_amplitude: float = 0.01, aerodynamics: str | None = None,
        structure: str | None = None, interface: str | None = None,
        checkpoint: str | os.PathLike | None = None,
        on_result: Callable[[Any], None] | None = None,
        progress: Callable[..., None] | None = None,
        ) -> LcoResult | LargeAmplitudeLcoResult | LcoSweepResult:
    """Limit cycles by nonlinear time marching, at one speed or a sweep (``flagflutter lco``).

    Parameters
    ----------
    case
        A case, a TOML case file, or ``None`` (the paper's case).
    speed, speed_ratio, speeds
        Exactly one: the flow speed U (m/s); U / U_f of the same model (paper model only); or a
        sweep, ``"START:STOP:STEP"``, ``"U1,U2"`` or a sequence of speeds (m/s), each run
        starting from the last state.
    direction : {"up", "down", "both"}
        Order of a sweep.
    model : {"paper", "large-amplitude"}
        The paper's cubic model (:mod:`flagflutter.cubic.lco`), or the large-amplitude model,
        exact plate + nonlinear vortex lattice (:mod:`flagflutter.large_amplitude`).
    aero, rom_modes, nonlinearity
        Paper model only: ``"rom"`` (default) or ``"full"`` aerodynamics; Ra >= 1 (default 11);
        ``"full"`` (default), ``"stiffness"``, ``"inertia"`` or ``"none"``.
    duration
        Simulated time per speed, s (default 20 for the paper model, 3 for large-amplitude).
    initial_amplitude
        Initial trailing-edge w/L, in the shape of the flutter mode (large-amplitude: of the
        first Ritz coordinate), in [0, 0.5].
    aerodynamics, structure, interface, checkpoint
        Large-amplitude model only: ``"nonlinear"`` (default) or ``"linear"`` lattice;
        ``"exact"`` (default) or ``"linear"`` plate; the lattice-plate coupling ``"exact"``
        (default), ``"paper"``, ``"paper-loads"`` or ``"paper-downwash"``; a sweep's checkpoint
        folder (a rerun resumes after the last finished speed).
    on_result
        A sweep calls it with each result as soon as it is finished.
    progress
        One speed: ``progress(fraction)``, 0..1. A large-amplitude sweep:
        ``progress(index, total, fraction)``.

    Returns
    -------
    LcoResult, LargeAmplitudeLcoResult or LcoSweepResult
        One speed: the model's result (``outcome``, ``rms_tip_w_over_l``, ``frequency_hz``,
        ...; ``to_dict()``, ``to_xarray()`` the time history). A sweep: an
        :class:`LcoSweepResult` of them (``to_list()`` is the command's JSON list).

    Examples
    --------
    >>> import flagflutter as ff
    >>> coarse = ff.case_with(ff.paper_case(), **{"lattice.chordwise": 15,
    ...                       "lattice.spanwise": 2, "lattice.wake_rows": 15})
    >>> r = ff.lco(coarse, speed=30.0, duration=1.0)
    >>> r.outcome, round(r.speed_m_s, 1), r.aero
    ('diverged', 30.0, 'rom')
    >>> sweep = ff.lco(coarse, speeds=[26.0, 27.0], duration=0.5, nonlinearity="stiffness")
    >>> [(s.speed_m_s, s.direction) for s in sweep], len(sweep.to_list())
    ([(26.0, 'up'), (27.0, 'up')], 2)
    >>> flag2d = ff.case_with(coarse, **{"model.aerodynamics": "2d", "model.modes": 2})
    >>> la = ff.lco(flag2d, speed=30.0, model="large-amplitude", duration=0.05)
    >>> la.steps, la.lattice, la.structure
    (61, '2d', 'exact')
    """
    if sum(v is not None for v in (speed, speed_ratio, speeds)) != 1:
        raise InputError("speed: give exactly one of speed (m/s), speed_ratio (U / U_f) and "
                         "speeds (a sweep)", field="speed")
    model = choice("model", model, LCO_MODELS)
    direction = choice("direction", direction, ("up", "down", "both"))
    values = None if speeds is None else speed_list(speeds)
    if speed is not None:
        speed = number("speed", speed, "m/s", above=0.0)
    if speed_ratio is not None:
        speed_ratio = number("speed_ratio", speed_ratio, "(U / U_f)", above=0.0)
    if duration is not None:
        duration = number("duration", duration, "s", above=0.0)
    initial_amplitude = number("initial_amplitude", initial_amplitude, "(trailing-edge w/L)",
                                at_least=0.0)
    if model == "large-amplitude":
        reject({"aero": aero, "rom_modes": rom_modes, "nonlinearity": nonlinearity,
                 "speed_ratio": speed_ratio},
                "only with model='paper' (the cubic model); the large-amplitude model takes "
                "aerodynamics, structure and interface")
        return _large_amplitude(
            as_case(case), speed, values, direction,
            choice("aerodynamics", aerodynamics or "nonlinear", ("nonlinear", "linear")),
            choice("structure", structure or "exact", ("exact", "linear")),
            choice("interface", interface or "exact",
                    ("exact", "paper", "paper-loads", "paper-downwash")),
            3.0 if duration is None else duration, initial_amplitude, checkpoint, on_result,
            progress)
    reject({"aerodynamics": aerodynamics, "structure": structure, "interface": interface,
             "checkpoint": checkpoint}, "only with model='large-amplitude'")
    options: dict[str, Any] = dict(
        aero=choice("aero", aero or "rom", ("rom", "full")),
        rom_modes=11 if rom_modes is None else integer("rom_modes", rom_modes),
        nonlinearity=choice("nonlinearity", nonlinearity or "full", NONLINEARITIES),
        duration=20.0 if duration is None else duration, initial_amplitude=initial_amplitude)
    c = as_case(case)
    from flagflutter.cubic import lco as cubic

    if values is not None:
        results = cubic.lco_sweep(c, values, direction=direction, on_result=on_result,
                                  **options)
        return LcoSweepResult(results, model="paper", direction=direction)
    return cubic.run_lco(c, speed=speed, speed_ratio=speed_ratio, progress=progress, **options)


def _large_amplitude(c: Case, speed: float | None, values: list[float] | None, direction: str,
                     aerodynamics: str, structure: str, interface: str, duration: float,
                     initial_amplitude: float, checkpoint: str | os.PathLike | None,
                     on_result: Callable[[Any], None] | None,
                     progress: Callable[..., None] | None) -> Any:
    """:func:`lco` with ``model="large-amplitude"`` (as ``flagflutter lco`` calls it)."""
    from flagflutter.large_amplitude.limit_cycle import run_large_amplitude_lco
    from flagflutter.large_amplitude.sweep import check_options, large_amplitude_sweep

    options: dict[str, Any] = dict(aerodynamics=aerodynamics, structure=structure,
                                   duration=duration, initial_amplitude=initial_amplitude)
    check_options([speed] if values is None else values, direction=direction, **options)
    if interface != "exact":  # as the command: the default keeps the checkpoint keys
        options["interface"] = interface
    if values is None:
        reject({"checkpoint": checkpoint}, "only for a sweep (speeds)")
        return run_large_amplitude_lco(c, speed, progress=progress, **options)
    results = large_amplitude_sweep(c, values, direction=direction, on_result=on_result,
                                    checkpoint=checkpoint, progress=progress, **options)
    return LcoSweepResult(results, model="large-amplitude", direction=direction)


def forced(amplitude: float, case: CaseLike = None, *, start_hz: float = 25.0,
           stop_hz: float = 35.0, step_hz: float = 0.1, dwell_s: float = 5.0,
           nonlinearity: str = "full", direction: str = "up",
           progress: Callable[[int, int], None] | None = None) -> ForcedResult:
    """Forced response in vacuo, swept in frequency (``flagflutter forced``, paper Fig. 3).

    Parameters
    ----------
    amplitude
        Trailing-edge line force F as F L^2 / D (F in N per metre of span), >= 0.
    case
        A case, a TOML case file, or ``None`` (the paper's case).
    start_hz, stop_hz, step_hz
        The excitation frequencies, Hz: ``start_hz`` to ``stop_hz`` (included) in steps of
        ``step_hz`` (the command's ``--start``, ``--stop``, ``--step``).
    dwell_s
        Simulated time per frequency, s (the paper used 20); the command's ``--dwell``.
    nonlinearity : {"full", "stiffness", "inertia", "none"}
        Structural nonlinearities kept.
    direction : {"up", "down"}
        Sweep order; each frequency starts from the last state.
    progress
        ``progress(done, total)`` after each frequency.

    Returns
    -------
    flagflutter.cubic.forced.ForcedResult
        ``frequencies_hz``, ``tip_amplitude_w_over_l``, ``peak_frequency_hz``,
        ``jump_frequencies_hz``, ``divergence``; ``to_dict()``, ``to_xarray()``.

    Examples
    --------
    >>> import flagflutter as ff
    >>> coarse = ff.case_with(ff.paper_case(), **{"lattice.chordwise": 15,
    ...                       "lattice.spanwise": 2, "lattice.wake_rows": 15})
    >>> r = ff.forced(0.5, coarse, start_hz=27.0, stop_hz=29.0, step_hz=1.0, dwell_s=1.0)
    >>> r.frequencies_hz.tolist(), r.peak_frequency_hz
    ([27.0, 28.0, 29.0], 28.0)
    """
    amplitude = number("amplitude", amplitude, "(F L^2 / D)", at_least=0.0)
    for name, value in (("start_hz", start_hz), ("stop_hz", stop_hz), ("step_hz", step_hz),
                        ("dwell_s", dwell_s)):
        number(name, value, "s" if name == "dwell_s" else "Hz", above=0.0)
    nonlinearity = choice("nonlinearity", nonlinearity, NONLINEARITIES)
    direction = choice("direction", direction, ("up", "down"))
    c = as_case(case)
    from flagflutter.cubic.forced import run_forced

    return run_forced(c, amplitude=amplitude, start_hz=start_hz, stop_hz=stop_hz,
                      step_hz=step_hz, dwell_s=dwell_s, nonlinearity=nonlinearity,
                      direction=direction, progress=progress)


def branches(case: CaseLike = None, *, aero: str = "full", rom_modes: int | None = None,
             harmonics: int = 5, nonlinearity: str = "full", speed_min: float | None = None,
             speed_max: float | None = None, amplitude_max: float = 0.3,
             max_points: int = 120, stability: bool = True,
             progress: Callable[[int, int], None] | None = None) -> BranchResult:
    """The limit-cycle branch from the Hopf point by harmonic balance (``flagflutter branches``).

    Parameters
    ----------
    case
        A case, a TOML case file, or ``None`` (the paper's case).
    aero : {"full", "rom"}
        Aerodynamics of the harmonic balance: the full lattice (exact, Eq. 24) or the ROM.
    rom_modes
        Ra of ``aero="rom"``, >= 1 (default 11); refused with ``aero="full"``.
    harmonics
        H of the Fourier series, in [1, 40].
    nonlinearity : {"full", "stiffness", "inertia"}
        Structural nonlinearities kept.
    speed_min, speed_max
        Stop below / above these speeds, m/s (default 0.5 and 1.5 U_f).
    amplitude_max
        Stop above this r.m.s. trailing-edge w/L, in (0, 1].
    max_points
        Branch points at most, >= 3.
    stability
        Floquet multipliers (Hill's method) at every point.
    progress
        ``progress(done, max_points)``.

    Returns
    -------
    flagflutter.cubic.branches.BranchResult
        ``hopf``, ``criticality``, ``fold_speeds_m_s``, ``points``; ``to_dict()``,
        ``to_xarray()`` (the branch against speed).

    Examples
    --------
    >>> import flagflutter as ff
    >>> coarse = ff.case_with(ff.paper_case(), **{"lattice.chordwise": 15,
    ...                       "lattice.spanwise": 2, "lattice.wake_rows": 15})
    >>> b = ff.branches(coarse, harmonics=2, max_points=5, stability=False)
    >>> b.criticality, len(b.points), bool(20.0 < b.hopf.speed_m_s < 35.0)
    ('subcritical', 5, True)
    """
    aero = choice("aero", aero, ("full", "rom"))
    if aero == "full":
        reject({"rom_modes": rom_modes}, "only with aero='rom'")
    rom_modes = 11 if rom_modes is None else integer("rom_modes", rom_modes)
    harmonics = integer("harmonics", harmonics)
    nonlinearity = choice("nonlinearity", nonlinearity, ("full", "stiffness", "inertia"))
    for name, value in (("speed_min", speed_min), ("speed_max", speed_max)):
        if value is not None:
            number(name, value, "m/s", above=0.0)
    number("amplitude_max", amplitude_max, "(r.m.s. w/L)", above=0.0)
    max_points = integer("max_points", max_points, 3)
    if not isinstance(stability, bool):
        raise InputError(f"stability: must be True or False (got {stability!r})",
                         field="stability")
    c = as_case(case)
    from flagflutter.cubic.branches import run_branches

    return run_branches(c, aero=aero, rom_modes=rom_modes, harmonics=harmonics,
                        nonlinearity=nonlinearity, speed_min=speed_min, speed_max=speed_max,
                        amplitude_max=amplitude_max, max_points=max_points,
                        stability=stability, progress=progress)


def sweep(study: str | os.PathLike | Mapping[str, Any] | Any, out: str | os.PathLike, *,
          workers: int | None = None, scheduler: str | None = None, retry_failed: bool = False,
          progress: Callable[[Any], None] | None = None) -> StudyResult:
    """A parameter study over a grid of cases, resumable (``flagflutter sweep``, docs/studies.md).

    Parameters
    ----------
    study
        A study TOML file, the study as a mapping, or a :class:`flagflutter.study.Study`.
    out
        The study folder (``points/``, ``results.nc``, ``results.csv``); points finished there
        are not run again.
    workers
        Worker processes, >= 1 (default: the number of cores; 1 runs in this process).
    scheduler
        ``None`` (local processes), ``"local"`` (a Dask LocalCluster) or ``"tcp://host:port"``.
    retry_failed
        Run again the points that failed.
    progress
        Called with a :class:`flagflutter.study.Progress` after every point.

    Returns
    -------
    StudyResult
        ``to_dict()`` the command's JSON (points, failed, skipped, run, seconds);
        ``to_xarray()`` the results (grid keys as dimensions); indexing it
        (``result["flutter_speed_m_s"]``) reads the dataset.

    Examples
    --------
    >>> import tempfile
    >>> import flagflutter as ff
    >>> with tempfile.TemporaryDirectory() as out:
    ...     r = ff.sweep({"analysis": "modes", "grid": {"plate.thickness": [3e-4, 4e-4]}},
    ...                  out, workers=1)
    >>> r.to_dict()["points"], r.to_dict()["failed"]
    (2, 0)
    """
    if workers is not None:
        workers = integer("workers", workers)
    from flagflutter.study.runner import sweep as run_study

    seen: dict[str, Any] = {}

    def track(p: Any) -> None:
        seen.update(vars(p))
        if progress is not None:
            progress(p)

    ds = run_study(study, out, workers=workers, scheduler=scheduler, retry_failed=retry_failed,
                   progress=track)
    return StudyResult(dataset=ds, out=Path(out), skipped=seen.get("skipped"),
                       run=seen.get("done"), seconds=seen.get("elapsed_s"))


def reproduce(case: CaseLike = None, *, out: str | os.PathLike = "flagflutter-report",
              quick: bool = False, jobs: int | None = None,
              progress: Callable[[str, str, dict], None] | None = None,
              large_amplitude: dict | None = None) -> ReproduceResult:
    """Every analysis of the paper, as a report folder (``flagflutter reproduce``).

    Parameters
    ----------
    case
        A case, a TOML case file, or ``None`` (the paper's case).
    out
        The report folder (``index.html``, ``summary.json``, ``figures/``, ``data/``;
        ``cache/`` keeps finished stages, so a second run is quick).
    quick
        Coarser settings: about a minute on two cores (the full run takes several).
    jobs
        Worker processes, >= 1 (default: up to 2).
    progress
        ``progress(event, stage, info)`` (:data:`flagflutter.report.reproduce.Progress`).
    large_amplitude
        Settings of the large-amplitude sweeps that replace those of
        :data:`flagflutter.report.stages.LARGE_AMPLITUDE_FULL` (or ``..._QUICK``):
        ``variants``, ``chordwise``, ``spanwise``, ``wake_rows``, ``duration``,
        ``speed_ratios``, ``initial_amplitude``, ``march_options`` (e.g.
        ``{"time_step_ratio": 2}``), ``coarse``.

    Returns
    -------
    ReproduceResult
        ``index`` (the page), ``summary`` (``to_dict()``: the contents of ``summary.json``, the
        command's JSON), ``timings``, ``seconds``.

    Examples
    --------
    >>> import flagflutter as ff
    >>> report = ff.reproduce(out="flagflutter-report", quick=True)  # doctest: +SKIP
    >>> report.to_dict()["ours.flutter_full_speed_m_s"]  # doctest: +SKIP
    """
    if jobs is not None:
        jobs = integer("jobs", jobs)
    if not isinstance(quick, bool):
        raise InputError(f"quick: must be True or False (got {quick!r})", field="quick")
    c = as_case(case)
    from flagflutter.report.reproduce import reproduce as run_report

    return run_report(c, out=out, quick=quick, progress=progress, jobs=jobs,
                      large_amplitude=large_amplitude)
