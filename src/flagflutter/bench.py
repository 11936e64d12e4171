"""Benchmark suite: how fast the package runs the paper's analyses (``flagflutter bench``).

On the built-in case (or any case) it times, each as the median of ``repeat`` runs:

* the assembly of the aerodynamic matrices A, B (Eq. 3);
* one dense eigen-solve of the coupled transition matrix (Eq. 24 at U = 27.7 m/s), the unit
  in which the flutter solve is judged;
* one flutter solve of the full model (Eq. 24) and of the reduced model (Eq. 25, Ra = 11),
  each on a freshly assembled model (:func:`~flagflutter.linear.flutter.run_flutter`);
* a nonlinear march of ``march_s`` (20 s) of the full model and of the reduced model
  (stiffness nonlinearity at U = 1.017 U_f from the flutter mode, dt = dx / U), in wall
  seconds per simulated second;
* a forced-response sweep (:func:`~flagflutter.cubic.forced.run_forced`);
* the paper's *direct* algorithm (:mod:`flagflutter.cubic.direct`: the whole coupled
  system assembled and solved at every step) for ``direct_steps`` steps from the same state as
  the fast march of the full model, reporting the speed-up of the fast path per step and the
  largest difference between the two trajectories (relative to the largest |q|);
* one flutter solve on a fine lattice (20 strips x 120 chordwise elements with 120 wake rows:
  4,800 vortices), in a child process so that its peak resident memory is its own;
* a short march of the large-amplitude model (exact plate + nonlinear vortex lattice,
  :func:`large_amplitude_bench`) on the case's lattice at 30 m/s: seconds per step and per
  simulated second, lattice evaluations per step, and the ratio of its step to the full
  linear-aerodynamics model's step timed above in the same run.

Wall-clock and CPU times are both recorded (the machines these run on are shared: ratios
measured in the same run, like the direct speed-up, mean more than seconds). The machine's
load average before and after is part of the output.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from flagflutter.case import Case, apply_overrides
from flagflutter.errors import InputError

__all__ = ["BenchResult", "FINE_LATTICE", "LA_DURATION_S", "LA_OPTIONS",
           "large_amplitude_bench", "run_bench"]

FINE_LATTICE = ["lattice.spanwise=20", "lattice.chordwise=120", "lattice.wake_rows=120"]
QUICK_FINE_LATTICE = ["lattice.spanwise=10", "lattice.chordwise=60", "lattice.wake_rows=60"]
LA_SPEED_M_S = 30.0
"""Flow speed of the large-amplitude march, m/s (the issue's 30 m/s, above the onset)."""
LA_DURATION_S = 0.1
"""Simulated time of the large-amplitude march, s: 162 steps of dt = 3 dx / U on the paper's
lattice, about two periods (``--quick``: :data:`LA_QUICK_DURATION_S`)."""
LA_QUICK_DURATION_S = 0.02

LA_OPTIONS = {"time_step_ratio": 3, "tol": 1e-4, "lumped_wake": 8, "frozen_geometry": True}
"""The large-amplitude march's options in the bench (``run_bench(la_options=...)`` replaces
them): dt = 3 dx / U, coupling tolerance 1e-4, the far wake lumped after 8 rows, the
coupling's corrections with the step's first lattice operators. On the paper's lattice at
30 m/s its limit cycle is within 0.36 % in r.m.s. and 0.10 % in frequency of dt = dx / U at
tol = 1e-8 with the whole wake (docs/large_amplitude_speed.md; the amplitude is first order in
dt, so k = 6 is outside the issue's 0.5 %): the setting the issue's target (5 s per simulated
s) is measured with."""


@dataclass(frozen=True)
class BenchResult:
    """Benchmark figures (see the module docstring); ``to_dict`` is the JSON of the command.

    Attributes
    ----------
    figures : dict
        Headline numbers (seconds, ratios, MiB), each the median over the runs.
    runs : dict
        Every individual wall time, s, per benchmark.
    cpu : dict
        Median CPU (process) times, s, per benchmark.
    machine : dict
        Platform, cores, load averages before and after, numba availability.
    targets : dict
        The targets of the performance brief and whether each is met (None: not run).
    """

    figures: dict
    runs: dict
    cpu: dict
    machine: dict
    targets: dict = field(default_factory=dict)

    def __rich__(self):
        from rich.table import Table

        f = self.figures
        table = Table(title="flagflutter bench (median wall time; CPU time)", title_justify="left")
        for col in ("benchmark", "wall", "cpu", "note"):
            table.add_column(col, justify="left" if col in ("benchmark", "note") else "right")

        def row(name: str, key: str, cpu_key: str | None, note: str = "") -> None:
            val = f.get(key)
            cpu = self.cpu.get(cpu_key) if cpu_key else None
            table.add_row(name, "-" if val is None else f"{val:.4g} s",
                          "-" if cpu is None else f"{cpu:.4g} s", note)

        row("A, B assembly", "assembly_s", "assembly")
        row("dense eigen-solve (coupled)", "dense_eig_s", "dense_eig")
        row("flutter solve, full", "flutter_solve_s", "flutter_solve",
            f"{f['flutter_over_dense_eig']:.2f} dense eigen-solves")
        row("flutter solve, ROM", "rom_flutter_solve_s", "rom_flutter_solve")
        for aero in ("full", "rom"):
            sps = f[f"{aero}_march_s_per_simulated_s"]
            table.add_row(f"march, {aero} (per simulated s)", f"{sps:.4g} s", "-",
                          f"{1 / sps:.0f}x real time, {f[f'{aero}_march_us_per_step']:.2f} us/step")
        table.add_row("direct algorithm (per step)", f"{f['direct_s_per_step']:.4g} s", "-",
                      f"fast path {f['direct_speedup']:.0f}x faster, max difference "
                      f"{f['direct_max_difference']:.1e}")
        row("forced sweep", "forced_sweep_s", "forced_sweep",
            f"{f['forced_sweep_simulated_s']:g} simulated s")
        if f.get("large_amplitude_s_per_simulated_s") is not None:
            evals = f.get("large_amplitude_lattice_evaluations_per_step")
            ratio = f.get("large_amplitude_x_linear_step")
            table.add_row("large-amplitude march (per simulated s)",
                          f"{f['large_amplitude_s_per_simulated_s']:.4g} s", "-",
                          f"{f['large_amplitude_lattice']}: "
                          f"{1e3 * f['large_amplitude_s_per_step']:.3g} ms/step"
                          + ("" if evals is None else f", {evals:.2f} lattice steps/step")
                          + ("" if ratio is None else f", {ratio:.0f}x the linear step"))
        if f.get("fine_lattice_flutter_s") is not None:
            row("fine-lattice flutter", "fine_lattice_flutter_s", None,
                f"{f['fine_lattice_vortices']} vortices, peak {f['fine_lattice_peak_mib']:.0f} MiB")
        for name, ok in self.targets.items():
            verdict = "not run" if ok is None else ("met" if ok else "MISSED")
            table.add_row(f"target: {name}", "", "", verdict)
        load = self.machine.get("load_average_before")
        table.caption = f"{self.machine.get('cpu_count')} cores, load average {load}"
        return table

    def to_dict(self) -> dict:
        out = dict(self.figures)
        out.update({"targets": self.targets, "machine": self.machine, "cpu_s": self.cpu,
                    "runs_s": self.runs})
        return out


def _timed(fn: Callable[[], object], repeat: int) -> tuple[list[float], list[float], object]:
    """Wall and CPU times of ``repeat`` calls, and the last result."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        cpus.append(time.process_time() - c0)
        walls.append(time.perf_counter() - w0)
    return walls, cpus, out


def _peak_rss_mib() -> float:
    """Peak resident memory of this process, MiB.

    VmHWM of /proc/self/status where there is one: unlike ``ru_maxrss`` (which Linux carries
    over an exec from the parent) it belongs to this process image alone.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024.0
    except OSError:  # pragma: no cover - not Linux
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # pragma: no cover


def _fine_lattice_child(overrides: list[str]) -> dict:
    """Run in a child process: one flutter solve on the fine lattice, time and peak RSS."""
    from flagflutter.linear.flutter import run_flutter
    from flagflutter.linear.system import build_model

    base = _peak_rss_mib()
    case = apply_overrides(Case(), overrides)
    w0 = time.perf_counter()
    model = build_model(case)
    res = run_flutter(case, model=model)
    wall = time.perf_counter() - w0
    peak = _peak_rss_mib()
    return {
        "wall_s": wall,
        "peak_mib": peak,
        "baseline_mib": base,
        "vortices": int(model.lattice.n_gamma),
        "flutter_speed_m_s": res.flutter_speed_m_s,
        "flutter_frequency_hz": res.flutter_frequency_hz,
    }


def _fine_lattice(overrides: list[str], repeat: int) -> list[dict]:
    code = (
        "import json, sys; from flagflutter.bench import _fine_lattice_child; "
        "print(json.dumps(_fine_lattice_child(json.loads(sys.argv[1]))))"
    )
    env = dict(os.environ)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.dirname(os.path.dirname(os.path.abspath(__file__)))]
        + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    )
    out = []
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-c", code, json.dumps(overrides)],
                              capture_output=True, text=True, env=env, check=True)
        out.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    return out


@contextlib.contextmanager
def _lattice_step_counter() -> Iterator[dict[int, int]]:
    """Count the calls of :meth:`RingSheet3D.step` per sheet while the block runs.

    The 3D march evaluates its lattice once per residual (the predictor, each Newton/Broyden
    correction, each column of a finite-difference Jacobian) through the sheet's ``step``; the
    method is wrapped on the class for the block and restored after it. Yields
    ``{id(sheet): calls}``.
    """
    from flagflutter.aero.nonlinear.rings3d import RingSheet3D

    calls: dict[int, int] = {}
    original = RingSheet3D.step

    def counted(self, *args, **kwargs):
        calls[id(self)] = calls.get(id(self), 0) + 1
        return original(self, *args, **kwargs)

    RingSheet3D.step = counted  # type: ignore[method-assign]
    try:
        yield calls
    finally:
        RingSheet3D.step = original  # type: ignore[method-assign]


def large_amplitude_bench(
    case: Case,
    *,
    duration: float = LA_DURATION_S,
    speed: float = LA_SPEED_M_S,
    repeat: int = 1,
    linear_step_s: float | None = None,
    **la_options,
) -> dict:
    """Time the large-amplitude march (exact plate + nonlinear lattice) on ``case``.

    Parameters
    ----------
    case : Case
        Its lattice, modes and ``model.aerodynamics`` (2D or 3D) are used as they are.
    duration : float
        Simulated time of each timed march, s.
    speed : float
        U, m/s.
    repeat : int
        Timed marches (the median is reported).
    linear_step_s : float, optional
        Wall time of one step of the linear-aerodynamics model measured in the same run, s
        (``full_march_us_per_step`` of :func:`run_bench`): gives ``x_linear_step``.
    **la_options
        Passed unchanged to :func:`~flagflutter.large_amplitude.march.march_large_amplitude`
        (``aerodynamics``, ``structure``, the march's options, e.g. a longer time step).

    Returns
    -------
    dict
        Keys (prefix ``large_amplitude_`` in :func:`run_bench`): ``lattice``, ``speed_m_s``,
        ``dt_s``, ``steps``, ``simulated_s``, ``s_per_step`` (the stepping loop only, median),
        ``steps_per_simulated_s`` (1 / dt), ``s_per_simulated_s`` (their product), ``setup_s``
        (the rest of a call: lattice set-up), ``mean_corrections_per_step`` (the march's
        ``mean_iterations``), ``lattice_evaluations_per_step`` (the march's
        ``info["lattice_evaluations"]`` per step if it reports one, else the counted calls of
        the marching sheet's lattice step, finite-difference Jacobians included; None for the
        2D lattice; ``lattice_evaluations_source`` says which),
        ``lattice_evaluations_per_step_estimate`` (1 + corrections: without
        the Jacobians), ``x_linear_step``, ``final_tip_w_over_l``, ``runs_s_per_step``,
        ``load_average_before``/``after`` (1, 5, 15 min) and ``options``.
    """
    from flagflutter.jsonable import to_jsonable
    from flagflutter.large_amplitude.march import march_large_amplitude

    load_before = os.getloadavg()
    # first call: imports, numba kernels from the cache; a few steps only, not timed
    march_large_amplitude(case, speed, duration / 10.0, **la_options)
    per_step: list[float] = []
    setups: list[float] = []
    for _ in range(max(1, int(repeat))):
        with _lattice_step_counter() as counts:
            w0 = time.perf_counter()
            res = march_large_amplitude(case, speed, duration, **la_options)
            wall = time.perf_counter() - w0
        info = res.info or {}
        steps = int(info.get("steps", len(res.t) - 1))
        loop = float(info.get("wall_s", wall))
        per_step.append(loop / max(steps, 1))
        setups.append(wall - loop)
    s_step = statistics.median(per_step)
    mean_it = info.get("mean_iterations")
    if info.get("lattice_evaluations") is not None:  # the march's own count, if it keeps one
        evals, source = float(info["lattice_evaluations"]) / max(steps, 1), "march info"
    elif counts:
        evals, source = max(counts.values()) / max(steps, 1), "counted RingSheet3D.step calls"
    else:
        evals, source = None, None
    lat = case.lattice
    return {
        "lattice": f"{lat.chordwise} x {lat.spanwise}, {lat.wake_rows} wake rows "
                   f"({case.model.aerodynamics}, {case.model.modes} modes)",
        "speed_m_s": float(speed),
        "dt_s": float(res.dt_s),
        "steps": steps,
        "simulated_s": steps * float(res.dt_s),
        "s_per_step": s_step,
        "steps_per_simulated_s": 1.0 / float(res.dt_s),
        "s_per_simulated_s": s_step / float(res.dt_s),
        "setup_s": statistics.median(setups),
        "mean_corrections_per_step": None if mean_it is None else float(mean_it),
        "lattice_evaluations_per_step": evals,
        "lattice_evaluations_source": source,
        "lattice_evaluations_per_step_estimate": None if mean_it is None else 1.0 + mean_it,
        "x_linear_step": None if not linear_step_s else s_step / linear_step_s,
        "final_tip_w_over_l": float(res.tip_w_over_l[-1]),
        "stopped": res.stopped,
        "runs_s_per_step": per_step,
        "load_average_before": list(load_before),
        "load_average_after": list(os.getloadavg()),
        "options": to_jsonable({k: (v if isinstance(v, int | float | str | bool) else repr(v))
                                for k, v in la_options.items()}),
    }


def _machine(load_before: tuple[float, float, float]) -> dict:
    from flagflutter.cubic import compiled

    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": compiled.HAVE_NUMBA,
        "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "load_average_before": list(load_before),
        "load_average_after": list(os.getloadavg()),
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def run_bench(
    case: Case | None = None,
    *,
    repeat: int = 3,
    march_s: float = 20.0,
    direct_steps: int = 200,
    fine: bool = True,
    quick: bool = False,
    large_amplitude: bool = True,
    la_options: dict | None = None,
    progress: Callable[[str], None] | None = None,
) -> BenchResult:
    """Run the benchmark suite.

    Parameters
    ----------
    case : Case, optional
        Default: the paper case.
    repeat : int
        Runs per benchmark (the median is reported), 1..20.
    march_s : float
        Simulated time of each nonlinear march, s.
    direct_steps : int
        Steps of the direct algorithm (and of the fast march it is compared with).
    fine : bool
        Run the fine-lattice flutter solve (a child process, ~10 s).
    quick : bool
        Smoke-test settings: one run each, 1 s marches, 20 direct steps, a coarse forced sweep,
        a 10 x 60 "fine" lattice and a 0.01 s large-amplitude march. The figures are then not
        the brief's.
    large_amplitude : bool
        Run the large-amplitude section (:func:`large_amplitude_bench`, 0.03 s at 30 m/s).
    la_options : dict, optional
        Keywords passed unchanged to the large-amplitude march; default :data:`LA_OPTIONS`
        (``{}`` for the paper's dt = dx / U).
    progress : callable, optional
        Called with the name of each benchmark as it starts.

    Returns
    -------
    BenchResult
    """
    from flagflutter.aero.uvlm import DiscreteAeroModel
    from flagflutter.cubic.direct import direct_march
    from flagflutter.cubic.forced import run_forced
    from flagflutter.cubic.march import march
    from flagflutter.linear.flutter import run_flutter
    from flagflutter.linear.system import build_model
    from flagflutter.structure.cubic_terms import NonlinearTerms

    if not 1 <= int(repeat) <= 20:
        raise InputError(f"repeat: must be in [1, 20] (got {repeat})")
    if not (math.isfinite(march_s) and 0.01 <= march_s <= 1000):
        raise InputError(f"march_s: must be in [0.01, 1000] s (got {march_s})")
    if not 1 <= int(direct_steps) <= 5000:
        raise InputError(f"direct_steps: must be in [1, 5000] (got {direct_steps})")
    if quick:
        repeat, march_s, direct_steps = 1, min(march_s, 1.0), min(direct_steps, 20)
    load_before = os.getloadavg()
    case = case if case is not None else Case()
    say = progress or (lambda _name: None)
    runs: dict[str, list[float]] = {}
    cpu: dict[str, float] = {}
    fig: dict[str, float | int | None] = {}

    def record(name: str, walls: list[float], cpus: list[float]) -> float:
        runs[name] = walls
        cpu[name] = statistics.median(cpus)
        return statistics.median(walls)

    model = build_model(case)
    say("aerodynamic matrices")
    w, c, _ = _timed(lambda: DiscreteAeroModel(model.lattice, case.lattice.wake_relaxation,
                                               True), repeat)
    fig["assembly_s"] = record("assembly", w, c)
    model.aero  # noqa: B018 - assemble once for the rest

    say("dense eigen-solve")
    sys_ref = model.full(27.7)
    w, c, _ = _timed(lambda: np.linalg.eigvals(sys_ref.transition()), repeat)
    fig["dense_eig_s"] = record("dense_eig", w, c)

    def fresh_flutter(aero: str):
        m = build_model(case)
        m.aero  # noqa: B018 - the assembly is timed above
        w0, c0 = time.perf_counter(), time.process_time()
        r = run_flutter(case, aero=aero, model=m)
        return time.perf_counter() - w0, time.process_time() - c0, r

    flutter = {}
    for aero in ("full", "rom"):
        say(f"flutter solve ({aero})")
        first = fresh_flutter(aero)  # loads the compiled kernels: reported apart
        fig[f"{'' if aero == 'full' else 'rom_'}flutter_solve_first_call_s"] = first[0]
        res = [fresh_flutter(aero) for _ in range(repeat)]
        flutter[aero] = res[-1][2]
        key = "flutter_solve_s" if aero == "full" else "rom_flutter_solve_s"
        fig[key] = record(key[:-2], [r[0] for r in res], [r[1] for r in res])
    fig["flutter_speed_m_s"] = flutter["full"].flutter_speed_m_s
    fig["flutter_over_dense_eig"] = fig["flutter_solve_s"] / fig["dense_eig_s"]

    nl = NonlinearTerms(model.tensors, "stiffness")
    kw = dict(time_scale=model.time_scale, tip_values=model.tensors.tip)
    systems = {}
    for aero in ("full", "rom"):
        say(f"{march_s:g} s march ({aero})")
        fl = flutter[aero]
        u = 1.017 * fl.flutter_speed_m_s
        system = model.full(u) if aero == "full" else model.rom(u, 11)
        systems[aero] = (system, 0.01 * fl.mode_vector.real)
        theta0 = systems[aero][1]
        march(system, nl, theta0, 20 * system.dt, **kw)  # compile / load the kernel
        w, c, hist = _timed(lambda s=system, t=theta0: march(s, nl, t, march_s, **kw), repeat)
        fig[f"{aero}_march_s_per_simulated_s"] = record(f"{aero}_march", w, c) / march_s
        fig[f"{aero}_march_us_per_step"] = 1e6 * fig[f"{aero}_march_s_per_simulated_s"] * (
            system.dt)
        fig[f"{aero}_march_final_tip_w_over_l"] = float(hist.tip[-1])

    say(f"direct algorithm ({direct_steps} steps)")
    system, theta0 = systems["full"]
    w, c, ref = _timed(lambda: direct_march(system, nl, theta0, int(direct_steps),
                                            time_scale=model.time_scale), repeat)
    direct_step = record("direct", w, c) / direct_steps
    fast = march(system, nl, theta0, direct_steps * system.dt, **kw)
    scale = np.abs(ref.q).max()
    fig["direct_s_per_step"] = direct_step
    fig["direct_speedup"] = direct_step / (fig["full_march_s_per_simulated_s"] * system.dt)
    fig["direct_max_difference"] = float(np.abs(fast.q - ref.q).max() / scale)
    fig["direct_aero_max_difference"] = float(
        np.abs(fast.aero_state - ref.aero[-1]).max() / np.abs(ref.aero[-1]).max())
    fig["direct_steps"] = int(direct_steps)

    say("forced-response sweep")
    f_opts = dict(amplitude=0.13, start_hz=25.0, stop_hz=35.0, step_hz=0.5, dwell_s=2.0)
    if quick:
        f_opts.update(step_hz=5.0, dwell_s=1.0)
    w, c, _ = _timed(lambda: run_forced(case, model=model, **f_opts), repeat)
    fig["forced_sweep_s"] = record("forced_sweep", w, c)
    n_freq = len(np.arange(f_opts["start_hz"], f_opts["stop_hz"] + 1e-9, f_opts["step_hz"]))
    fig["forced_sweep_simulated_s"] = n_freq * f_opts["dwell_s"]

    if fine:
        say("fine-lattice flutter (child process)")
        over = QUICK_FINE_LATTICE if quick else FINE_LATTICE
        out = _fine_lattice(over, repeat)
        runs["fine_lattice_flutter"] = [o["wall_s"] for o in out]
        fig["fine_lattice_flutter_s"] = statistics.median(runs["fine_lattice_flutter"])
        fig["fine_lattice_peak_mib"] = max(o["peak_mib"] for o in out)
        fig["fine_lattice_baseline_mib"] = out[-1]["baseline_mib"]
        fig["fine_lattice_vortices"] = out[-1]["vortices"]
        fig["fine_lattice_flutter_speed_m_s"] = out[-1]["flutter_speed_m_s"]
    else:
        fig["fine_lattice_flutter_s"] = fig["fine_lattice_peak_mib"] = None

    if large_amplitude:
        la_s = LA_QUICK_DURATION_S if quick else LA_DURATION_S
        say(f"large-amplitude march ({la_s:g} s at {LA_SPEED_M_S:g} m/s)")
        la = large_amplitude_bench(case, duration=la_s, repeat=repeat,
                                   linear_step_s=1e-6 * fig["full_march_us_per_step"],
                                   **(LA_OPTIONS if la_options is None else la_options))
        runs["large_amplitude_march_per_step"] = la.pop("runs_s_per_step")
        fig.update({f"large_amplitude_{k}": v for k, v in la.items()})

    fig["repeat"] = int(repeat)
    fig["quick"] = bool(quick)
    targets = {
        "direct_speedup >= 100": fig["direct_speedup"] >= 100,
        "direct_max_difference <= 1e-8": fig["direct_max_difference"] <= 1e-8,
        "full march >= 20x real time": fig["full_march_s_per_simulated_s"] <= 1 / 20,
        "rom march >= 500x real time": fig["rom_march_s_per_simulated_s"] <= 1 / 500,
        "flutter solve <= 3 dense eigen-solves": fig["flutter_over_dense_eig"] <= 3.0,
        "fine lattice <= 2 GiB": (None if fig["fine_lattice_peak_mib"] is None
                                  else fig["fine_lattice_peak_mib"] <= 2048.0),
        "large-amplitude march <= 5 s per simulated s": (
            None if fig.get("large_amplitude_s_per_simulated_s") is None
            else fig["large_amplitude_s_per_simulated_s"] <= 5.0),
    }
    return BenchResult(figures=fig, runs=runs, cpu=cpu, machine=_machine(load_before),
                       targets=targets)
