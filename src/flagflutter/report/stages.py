"""The analysis stages of ``flagflutter reproduce``: pure functions of (case, options).

Each stage runs one group of analyses of Tang, Yamamoto & Dowell (2003) on a case and returns a
:class:`~flagflutter.report.cache.StageOutput`: a flat dict of headline numbers and xarray
Datasets of its curves (``units`` and ``long_name`` on every variable). Stages do not read or
write files and do not depend on each other (a stage that needs the flutter speed computes it:
a second or two), so they can run in any order, in parallel, and be cached one by one
(:mod:`flagflutter.report.cache`).

The stage list and the settings of a quick and a full run are in :func:`plan`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.report.cache import StageOutput
from flagflutter.report.reference import reference_value

__all__ = ["STAGES", "StageSpec", "plan", "run_stage_function"]

FLUTTER_RANGE = (5.0, 60.0)
"""Speeds (m/s) searched for the flutter speed a stage needs (refined to 1e-3 m/s)."""


# ---------------------------------------------------------------------------------------------
# helpers


def _xr():
    import xarray as xr

    return xr


def _var(dims, values, units: str, long_name: str):
    return (dims, np.asarray(values), {"units": units, "long_name": long_name})


def _flutter(case: Case, model, aero: str, rom_modes: int = 11, points: int = 23):
    from flagflutter.linear.flutter import run_flutter

    return run_flutter(case, aero=aero, rom_modes=rom_modes, model=model,
                       speed_range=FLUTTER_RANGE, points=points)


def _num(x: Any) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# ---------------------------------------------------------------------------------------------
# stages


def stage_modes(case: Case) -> StageOutput:
    """In-vacuo natural frequencies, mode shapes and backbone coefficients."""
    from flagflutter.linear.natural_modes import run_modes

    r = run_modes(case)
    p = case.plate
    nums: dict[str, Any] = {
        "time_scale_s": r.time_scale_s,
        "bending_stiffness_n_m": r.bending_stiffness_n_m,
        "mass_per_area_kg_m2": r.mass_per_area_kg_m2,
        "mass_ratio": case.flow.density * p.length / p.mass_per_area,
    }
    for i, f in enumerate(r.frequencies_hz, start=1):
        nums[f"natural_frequency_{i}_hz"] = float(f)
        b = r.backbone[i - 1]
        nums[f"backbone_{i}_stiffness"] = float(b.stiffness)
        nums[f"backbone_{i}_inertia"] = float(b.inertia)
        nums[f"backbone_{i}_total"] = float(b.total)
    return StageOutput(nums, {"modes": r.to_dataset()})


def stage_lattice(case: Case) -> StageOutput:
    """Geometry of the vortex lattice (plan view: support, panel, wake, vortices, points)."""
    from flagflutter.linear.system import lattice_of

    lat = lattice_of(case)
    xr = _xr()
    span = case.plate.width
    edges = lat.y_edges if not lat.is_2d else np.array([-0.5 * span, 0.5 * span])
    centres = lat.y_centres
    ds = xr.Dataset(
        {
            "x_vortex": _var("row", lat.x_vortex, "m", "bound/wake vortex x (quarter chord)"),
            "x_collocation": _var("element", lat.x_collocation, "m",
                                  "collocation point x (three-quarter chord)"),
            "y_edge": _var("edge", edges, "m", "strip edges (trailing legs)"),
            "y_centre": _var("strip", centres, "m", "strip centres (collocation points)"),
        },
        attrs={
            "chord_m": case.chord,
            "support_length_m": case.support.length,
            "plate_length_m": case.plate.length,
            "span_m": span,
            "dx_m": lat.dx,
            "chordwise": lat.chordwise,
            "wake_rows": lat.wake_rows,
            "spanwise": lat.spanwise,
            "two_dimensional": int(lat.is_2d),
        },
    )
    nums = {
        "vortices": int(lat.n_gamma),
        "body_vortices": int(lat.n_body),
        "dx_m": lat.dx,
        "clamp_element": int(math.floor(case.support.length / lat.dx)) + 1,
        "aspect_ratio": span / case.chord,
    }
    return StageOutput(nums, {"lattice": ds})


def _mode_numbers(prefix: str, r) -> dict[str, Any]:
    nums: dict[str, Any] = {
        f"{prefix}_speed_m_s": _num(r.flutter_speed_m_s),
        f"{prefix}_frequency_hz": _num(r.flutter_frequency_hz),
        f"{prefix}_reduced_velocity": _num(r.reduced_flutter_velocity),
        f"{prefix}_critical_branch": None if r.critical_branch is None
        else int(r.critical_branch) + 1,
        f"{prefix}_dense_growth_rate_per_s": _num(r.dense_growth_rate_per_s),
        f"{prefix}_aero_states": int(r.aero_states),
    }
    for i, p in enumerate(r.mode_participation, start=1):
        nums[f"{prefix}_participation_{i}"] = _num(p)
    if r.flutter_speed_m_s is not None:
        amp = np.abs(r.mode_shape)
        inner = r.mode_x > 0.3
        nums[f"{prefix}_mode_node_x_over_l"] = float(r.mode_x[inner][np.argmin(amp[inner])])
        nums[f"{prefix}_dominant_mode"] = int(np.argmax(r.mode_participation)) + 1
    if r.notes:
        nums[f"{prefix}_notes"] = "; ".join(r.notes)
    return nums


def stage_flutter(case: Case, *, speed_min: float, speed_max: float, points: int,
                  rom_modes: int) -> StageOutput:
    """Linear flutter of the full model (Eq. 24) and the ROM (Eq. 25): paper Fig. 4."""
    from flagflutter.linear.flutter import run_flutter
    from flagflutter.linear.system import build_model

    model = build_model(case)
    out = StageOutput()
    for aero in ("full", "rom"):
        t0 = time.perf_counter()
        r = run_flutter(case, aero=aero, rom_modes=rom_modes, model=model,
                        speed_range=(speed_min, speed_max), points=points)
        ds = r.to_dataset()
        ds.attrs["rom_modes"] = -1 if r.rom_modes is None else int(r.rom_modes)
        out.datasets[f"flutter_{aero}"] = ds
        out.numbers.update(_mode_numbers(f"flutter_{aero}", r))
        out.numbers[f"flutter_{aero}_seconds"] = time.perf_counter() - t0
    out.numbers["flutter_rom_modes_requested"] = int(rom_modes)
    return out


def stage_flutter_nx(case: Case, *, modes: list[int], rom_modes: int,
                     aeros: tuple[str, ...] = ("full", "rom")) -> StageOutput:
    """Flutter speed and frequency against the number of structural modes: paper Fig. 5."""
    from flagflutter.linear.system import build_model

    rows: dict[str, list] = {k: [] for k in ("uf_full", "ff_full", "uf_rom", "ff_rom")}
    for n in modes:
        c = case_with(case, **{"model.modes": int(n)})
        model = build_model(c)
        for aero in ("full", "rom"):
            if aero not in aeros:
                rows[f"uf_{aero}"].append(np.nan)
                rows[f"ff_{aero}"].append(np.nan)
                continue
            r = _flutter(c, model, aero, rom_modes, points=16)
            rows[f"uf_{aero}"].append(np.nan if r.flutter_speed_m_s is None
                                      else r.flutter_speed_m_s)
            rows[f"ff_{aero}"].append(np.nan if r.flutter_frequency_hz is None
                                      else r.flutter_frequency_hz)
    xr = _xr()
    ds = xr.Dataset(
        {
            "flutter_speed_full": _var("nx", rows["uf_full"], "m/s", "U_f, full model"),
            "flutter_frequency_full": _var("nx", rows["ff_full"], "Hz", "f_f, full model"),
            "flutter_speed_rom": _var("nx", rows["uf_rom"], "m/s", f"U_f, ROM Ra = {rom_modes}"),
            "flutter_frequency_rom": _var("nx", rows["ff_rom"], "Hz", f"f_f, ROM Ra = {rom_modes}"),
        },
        coords={"nx": ("nx", np.asarray(modes, dtype=np.int32),
                       {"units": "1", "long_name": "number of structural modes n_x"})},
    )
    nums = {}
    for n, uf, ff, ur, fr in zip(modes, rows["uf_full"], rows["ff_full"], rows["uf_rom"],
                                 rows["ff_rom"], strict=True):
        nums[f"nx{n}_flutter_full_speed_m_s"] = _num(uf)
        nums[f"nx{n}_flutter_full_frequency_hz"] = _num(ff)
        nums[f"nx{n}_flutter_rom_speed_m_s"] = _num(ur)
        nums[f"nx{n}_flutter_rom_frequency_hz"] = _num(fr)
    return StageOutput(nums, {"flutter_nx": ds})


def _richardson(values: list[float]) -> tuple[float | None, float | None]:
    """(limit, observed order) from the last three values of a refinement by 2, if monotone."""
    if len(values) < 3:
        return None, None
    u1, u2, u3 = values[-3:]
    d1, d2 = u2 - u1, u3 - u2
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or abs(d2) >= abs(d1):
        return None, None
    ratio = d1 / d2
    order = math.log2(ratio)
    return u3 + d2 / (ratio - 1.0), order


def stage_convergence(case: Case, *, factors: list[float]) -> StageOutput:
    """Joint chordwise x spanwise refinement of the lattice: U_f and f_f (full model).

    Level ``f`` has ``round(f * chordwise)`` elements along the chord and as many wake rows
    (wake length kept in chords), and ``ceil(f * spanwise)`` strips. The paper-lattice flutter
    point predicts each finer one, corrected on the wake-condensed exact model
    (:func:`~flagflutter.linear.flutter.refine_flutter`).
    """
    from flagflutter.linear.flutter import refine_flutter
    from flagflutter.linear.system import build_model

    base = _flutter(case, build_model(case), "full")
    if base.flutter_speed_m_s is None:
        raise RuntimeError("convergence: the case has no flutter in the searched range")
    s0 = complex(0.0, 2.0 * math.pi * base.flutter_frequency_hz)
    lat = case.lattice
    wake_chords = lat.wake_rows / lat.chordwise
    rows = []
    for f in factors:
        n = max(2, int(round(f * lat.chordwise)))
        m = max(1, math.ceil(f * lat.spanwise - 1e-9))
        changes = {"lattice.chordwise": n, "lattice.wake_rows": max(1, round(wake_chords * n)),
                   "lattice.spanwise": m}
        t0 = time.perf_counter()
        c = case_with(case, **changes)
        model = build_model(c)
        u, s = refine_flutter(model.condensed, base.flutter_speed_m_s, s0, tolerance=1e-4)
        rows.append((f, n, m, model.lattice.n_gamma, u, s.imag / (2 * math.pi),
                     time.perf_counter() - t0))
    xr = _xr()
    arr = np.array(rows, dtype=float)
    ds = xr.Dataset(
        {
            "chordwise": _var("level", arr[:, 1].astype(np.int32), "1", "chordwise elements"),
            "spanwise": _var("level", arr[:, 2].astype(np.int32), "1", "spanwise strips"),
            "vortices": _var("level", arr[:, 3].astype(np.int32), "1", "vortices incl. wake"),
            "flutter_speed": _var("level", arr[:, 4], "m/s", "U_f, full model"),
            "flutter_frequency": _var("level", arr[:, 5], "Hz", "f_f, full model"),
            "seconds": _var("level", arr[:, 6], "s", "computing time"),
        },
        coords={"level": ("level", arr[:, 0], {"units": "1",
                                              "long_name": "refinement factor of the lattice"})},
    )
    u_lim, order = _richardson(list(arr[:, 4]))
    f_lim, _ = _richardson(list(arr[:, 5]))
    nums: dict[str, Any] = {"convergence_richardson_speed_m_s": u_lim,
                            "convergence_richardson_frequency_hz": f_lim,
                            "convergence_observed_order": order,
                            "convergence_finest_speed_m_s": float(arr[-1, 4]),
                            "convergence_finest_frequency_hz": float(arr[-1, 5]),
                            "convergence_finest_chordwise": int(arr[-1, 1]),
                            "convergence_finest_spanwise": int(arr[-1, 2])}
    for r in rows:
        nums[f"convergence_{r[1]}x{r[2]}_speed_m_s"] = r[4]
    return StageOutput(nums, {"convergence": ds})


def stage_aero2d(case: Case, *, factors: list[float], speed_min: float, speed_max: float,
                 points: int) -> StageOutput:
    """The paper's "two-dimensional theory": infinite span, same chordwise lattice, refined."""
    from flagflutter.linear.flutter import refine_flutter, run_flutter
    from flagflutter.linear.system import build_model

    c2 = case_with(case, **{"model.aerodynamics": "2d"})
    r = run_flutter(c2, aero="full", model=build_model(c2), speed_range=(speed_min, speed_max),
                    points=points)
    out = StageOutput(datasets={"flutter_2d": r.to_dataset()})
    out.numbers.update(_mode_numbers("flutter_2d", r))
    if r.flutter_speed_m_s is None:
        return out
    s0 = complex(0.0, 2.0 * math.pi * r.flutter_frequency_hz)
    lat = case.lattice
    rows = []
    for f in factors:
        n = max(2, int(round(f * lat.chordwise)))
        c = case_with(c2, **{"lattice.chordwise": n,
                             "lattice.wake_rows": max(1, round(lat.wake_rows * n / lat.chordwise))})
        u, s = refine_flutter(build_model(c).condensed, r.flutter_speed_m_s, s0, tolerance=1e-4)
        rows.append((f, n, u, s.imag / (2 * math.pi)))
    arr = np.array(rows, dtype=float)
    xr = _xr()
    out.datasets["flutter_2d_convergence"] = xr.Dataset(
        {
            "chordwise": _var("level", arr[:, 1].astype(np.int32), "1", "chordwise elements"),
            "flutter_speed": _var("level", arr[:, 2], "m/s", "U_f, 2D theory"),
            "flutter_frequency": _var("level", arr[:, 3], "Hz", "f_f, 2D theory"),
        },
        coords={"level": ("level", arr[:, 0], {"units": "1", "long_name": "refinement factor"})},
    )
    out.numbers["flutter_2d_finest_speed_m_s"] = float(arr[-1, 2])
    out.numbers["flutter_2d_finest_frequency_hz"] = float(arr[-1, 3])
    out.numbers["flutter_2d_finest_chordwise"] = int(arr[-1, 1])
    return out


def stage_forced(case: Case, *, nonlinearity: str, amplitude: float, start_hz: float,
                 stop_hz: float, step_hz: float, dwell_s: float, measure_s: float, dt: float,
                 decimate: int) -> StageOutput:
    """Forced response in vacuo, one structural variant: paper Fig. 3."""
    from flagflutter.cubic.forced import run_forced

    r = run_forced(case, amplitude=amplitude, start_hz=start_hz, stop_hz=stop_hz,
                   step_hz=step_hz, dwell_s=dwell_s, measure_s=measure_s, dt=dt,
                   nonlinearity=nonlinearity, direction="up")
    ds = r.to_dataset().isel(time=slice(None, None, max(1, int(decimate))))
    ds.attrs["history_decimation"] = int(decimate)
    v = nonlinearity
    nums = {
        f"forced_{v}_peak_frequency_hz": _num(r.peak_frequency_hz),
        f"forced_{v}_peak_w_over_l": _num(r.peak_tip_w_over_l),
        f"forced_{v}_jump_frequencies_hz": [float(x) for x in r.jump_frequencies_hz],
        f"forced_{v}_frequencies": int(len(r.frequencies_hz)),
        f"forced_{v}_force_n_per_m": float(r.force_n_per_m),
        f"forced_{v}_diverged_at_hz": None if r.divergence is None
        else float(r.divergence["frequency_hz"]),
    }
    return StageOutput(nums, {f"forced_{v}": ds})


def _lco_dataset(r, decimate: int, spectrum_s: float):
    """Decimated history, chordwise r.m.s. and FFT of one LCO run."""
    from flagflutter import post

    ds = r.to_dataset()
    h = r.history
    # spectrum of the last part of the record (the whole record if it diverged)
    if r.history.diverged:
        part = np.ones(h.t.shape, dtype=bool)
    else:
        part = h.t >= h.t[-1] - spectrum_s
    freq, amp = (np.zeros(0), np.zeros(0))
    if np.count_nonzero(part) >= 8:
        freq, amp = post.spectrum(h.t[part], h.tip[part], pad=4)
        keep = freq <= 100.0
        freq, amp = freq[keep], amp[keep]
    ds = ds.isel(time=slice(None, None, max(1, int(decimate))))
    ds["spectrum"] = (("frequency",), amp,
                      {"units": "1", "long_name": "FFT amplitude of trailing-edge w/L"})
    ds = ds.assign_coords(frequency=("frequency", freq, {"units": "Hz",
                                                         "long_name": "frequency"}))
    ds["tip"].attrs["long_name"] = "trailing-edge w/L"
    ds["time"].attrs["long_name"] = "time"
    ds["q"].attrs["units"] = "1"
    ds["mode"].attrs.update({"units": "1", "long_name": "cantilever mode"})
    d = r.divergence or {}
    ds.attrs.update({"divergence_time_s": d.get("time_s", np.nan),
                     "divergence_tip_w_over_l": d.get("tip_w_over_l", np.nan),
                     "divergence_cause": d.get("cause", ""),
                     "history_decimation": int(decimate),
                     "spectrum_window_s": float(spectrum_s)})
    return ds


def _lco_numbers(prefix: str, r) -> dict[str, Any]:
    d = r.divergence or {}
    return {
        f"{prefix}_speed_m_s": r.speed_m_s,
        f"{prefix}_speed_ratio": r.speed_ratio,
        f"{prefix}_outcome": r.outcome,
        f"{prefix}_rms_w_over_l": _num(r.rms_tip_w_over_l),
        f"{prefix}_peak_w_over_l": _num(r.peak_tip_w_over_l),
        f"{prefix}_frequency_hz": _num(r.frequency_hz),
        f"{prefix}_growth_rate_per_s": _num(r.growth_rate_per_s),
        f"{prefix}_divergence_time_s": _num(d.get("time_s")),
        f"{prefix}_flutter_speed_m_s": r.flutter_speed_m_s,
        f"{prefix}_node_x_over_l": _chord_node(r),
    }


def _chord_node(r) -> float | None:
    c = np.asarray(r.chord_rms)
    if not np.all(np.isfinite(c)):
        return None
    inner = r.chord_x > 0.3
    return float(r.chord_x[inner][np.argmin(c[inner])])


def stage_lco_points(case: Case, *, aero: str, rom_modes: int, nonlinearities: list[str],
                     speed: float, speed_ratio: float, duration: float, decimate: int,
                     spectrum_s: float) -> StageOutput:
    """LCO at the paper's speed (30 m/s) and at the same U / U_f, each variant: Figs. 15, 16, 18."""
    from flagflutter.cubic.lco import run_lco
    from flagflutter.linear.system import build_model

    model = build_model(case)
    fl = _flutter(case, model, aero, rom_modes)
    out = StageOutput()
    out.numbers[f"lco_{aero}_flutter_speed_m_s"] = _num(fl.flutter_speed_m_s)
    out.numbers[f"lco_{aero}_flutter_frequency_hz"] = _num(fl.flutter_frequency_hz)
    for variant in nonlinearities:
        for tag, kw in (("u", {"speed": speed}), ("ratio", {"speed_ratio": speed_ratio})):
            t0 = time.perf_counter()
            r = run_lco(case, aero=aero, rom_modes=rom_modes, nonlinearity=variant,
                        duration=duration, model=model, flutter=fl, **kw)
            name = f"lco_{aero}_{variant}_{tag}"
            out.datasets[name] = _lco_dataset(r, decimate, spectrum_s)
            out.numbers.update(_lco_numbers(name, r))
            out.numbers[f"{name}_seconds"] = time.perf_counter() - t0
    return out


def _sweep_dataset(results):
    xr = _xr()
    n = len(results)

    def col(attr):
        return np.array([np.nan if getattr(r, attr) is None else getattr(r, attr)
                         for r in results], dtype=float)

    div = np.array([np.nan if r.divergence is None else r.divergence["time_s"] for r in results])
    return xr.Dataset(
        {
            "speed": _var("run", col("speed_m_s"), "m/s", "flow speed U"),
            "speed_ratio": _var("run", col("speed_ratio"), "1", "U / U_f of the same model"),
            "rms": _var("run", col("rms_tip_w_over_l"), "1", "r.m.s. trailing-edge w/L"),
            "peak": _var("run", col("peak_tip_w_over_l"), "1", "peak trailing-edge |w/L|"),
            "frequency": _var("run", col("frequency_hz"), "Hz", "dominant LCO frequency"),
            "divergence_time": _var("run", div, "s", "time at which |w/L| exceeded 1"),
            "outcome": ("run", np.array([r.outcome for r in results], dtype=str),
                        {"units": "1", "long_name": "decay / lco / diverged / not_converged"}),
            "direction": ("run", np.array([r.direction or "" for r in results], dtype=str),
                          {"units": "1", "long_name": "sweep direction"}),
        },
        coords={"run": ("run", np.arange(n, dtype=np.int32),
                        {"units": "1", "long_name": "run, in the order run"})},
    )


def stage_lco_sweep(case: Case, *, nx: int, nonlinearity: str, speeds: list[float],
                    directions: list[str], rom_modes: int, duration: float) -> StageOutput:
    """LCO amplitude and frequency against speed (ROM), one n_x: Figs. 17, 19, 20."""
    from flagflutter.cubic.lco import lco_sweep

    c = case_with(case, **{"model.modes": int(nx)})
    results = []
    for d in directions:
        results += lco_sweep(c, speeds, direction=d, aero="rom", rom_modes=rom_modes,
                             nonlinearity=nonlinearity, duration=duration)
    ds = _sweep_dataset(results)
    ds.attrs.update({"nx": int(nx), "nonlinearity": nonlinearity, "duration_s": duration})
    pre = f"sweep_{nonlinearity}_nx{nx}"
    uf = results[0].flutter_speed_m_s
    nums: dict[str, Any] = {f"{pre}_flutter_speed_m_s": uf}
    lco = [r for r in results if r.outcome == "lco"]
    nums[f"{pre}_lco_runs"] = len(lco)
    if lco:
        top = max(lco, key=lambda r: r.speed_m_s)
        nums[f"{pre}_top_speed_m_s"] = top.speed_m_s
        nums[f"{pre}_top_peak_w_over_l"] = _num(top.peak_tip_w_over_l)
        nums[f"{pre}_top_frequency_hz"] = _num(top.frequency_hz)
    return StageOutput(nums, {f"sweep_{nonlinearity}_nx{nx}": ds})


def stage_lco_runaway(case: Case, *, nonlinearities: list[str], speeds: list[float],
                      rom_modes: int, duration: float, probe_ratio: float,
                      probe_amplitudes: list[float], probe_nonlinearities: list[str],
                      probe_duration: float) -> StageOutput:
    """Variants with the inertia nonlinearity: independent runs against speed (each from the
    flutter mode at w/L = 0.01) and the subcritical probe below U_f (growing initial amplitude).
    """
    from flagflutter.cubic.lco import run_lco
    from flagflutter.linear.system import build_model

    model = build_model(case)
    fl = _flutter(case, model, "rom", rom_modes)
    out = StageOutput()
    for variant in nonlinearities:
        results = []
        for u in speeds:
            r = run_lco(case, speed=u, aero="rom", rom_modes=rom_modes, nonlinearity=variant,
                        duration=duration, model=model, flutter=fl)
            results.append(r)
        out.datasets[f"runaway_{variant}"] = _sweep_dataset(results)
        div = [r for r in results if r.outcome == "diverged"]
        out.numbers[f"runaway_{variant}_diverged_runs"] = len(div)
        out.numbers[f"runaway_{variant}_runs"] = len(results)
        out.numbers[f"runaway_{variant}_lowest_diverged_speed_m_s"] = (
            min(r.speed_m_s for r in div) if div else None)
        out.numbers[f"runaway_{variant}_lco_runs"] = sum(r.outcome == "lco" for r in results)
    rows = []
    for variant in probe_nonlinearities:
        for a0 in probe_amplitudes:
            r = run_lco(case, speed_ratio=probe_ratio, aero="rom", rom_modes=rom_modes,
                        nonlinearity=variant, duration=probe_duration, initial_amplitude=a0,
                        model=model, flutter=fl)
            d = r.divergence or {}
            rows.append((variant, a0, r.outcome, d.get("time_s", np.nan),
                         float(np.max(np.abs(r.history.tip)))))
    xr = _xr()
    out.datasets["subcritical_probe"] = xr.Dataset(
        {
            "nonlinearity": ("run", np.array([r[0] for r in rows], dtype=str),
                             {"units": "1", "long_name": "structural nonlinearity kept"}),
            "initial_amplitude": _var("run", [r[1] for r in rows], "1",
                                      "initial trailing-edge w/L (flutter-mode shape)"),
            "outcome": ("run", np.array([r[2] for r in rows], dtype=str),
                        {"units": "1", "long_name": "decay / lco / diverged / not_converged"}),
            "divergence_time": _var("run", [r[3] for r in rows], "s",
                                    "time at which |w/L| exceeded 1"),
            "max_tip": _var("run", [r[4] for r in rows], "1", "largest |w/L| of the run"),
        },
        coords={"run": ("run", np.arange(len(rows), dtype=np.int32), {"units": "1"})},
        attrs={"speed_ratio": probe_ratio, "speed_m_s": probe_ratio * fl.flutter_speed_m_s,
               "duration_s": probe_duration},
    )
    for variant in probe_nonlinearities:
        grown = [r[1] for r in rows if r[0] == variant and r[2] == "diverged"]
        out.numbers[f"subcritical_{variant}_smallest_diverging_amplitude"] = (
            min(grown) if grown else None)
    out.numbers["subcritical_speed_ratio"] = probe_ratio
    return out


def stage_branches(case: Case, *, aeros: list[str], nonlinearities: list[str], harmonics: int,
                   rom_modes: int, amplitude_max: float, max_points: int = 120) -> StageOutput:
    """Limit-cycle branches by harmonic balance and continuation (beyond the paper)."""
    from flagflutter.cubic.branches import run_branches
    from flagflutter.linear.system import build_model
    from flagflutter.report.branch_figure import CREDIBLE_SLOPE_RAD

    model = build_model(case)
    out = StageOutput()
    for aero in aeros:
        fl = _flutter(case, model, aero, rom_modes)
        for v in nonlinearities:
            br = run_branches(case, aero=aero, rom_modes=rom_modes, nonlinearity=v,
                              harmonics=harmonics, amplitude_max=amplitude_max, model=model,
                              flutter=fl, max_points=max_points)
            pre = f"branch_{aero}_{v}"
            out.datasets[pre] = br.to_dataset()
            credible = [p for p in br.points if p.max_slope <= CREDIBLE_SLOPE_RAD]
            out.numbers.update({
                f"{pre}_hopf_speed_m_s": br.hopf.speed_m_s,
                f"{pre}_criticality": br.criticality,
                f"{pre}_lyapunov_per_s": br.hopf.lyapunov_coefficient,
                f"{pre}_speed_coefficient_m_s": br.hopf.speed_coefficient,
                f"{pre}_folds": len(br.fold_speeds_m_s),
                f"{pre}_fold_speeds_m_s": list(br.fold_speeds_m_s),
                f"{pre}_stable_points": sum(bool(p.stable) for p in br.points),
                f"{pre}_points": len(br.points),
                f"{pre}_credible_speed_m_s": credible[-1].speed_m_s if credible else None,
                f"{pre}_credible_rms": credible[-1].rms_tip_w_over_l if credible else None,
            })
    return out


LARGE_AMPLITUDE_FILE = "data/large_amplitude_sweep.json"
"""Precomputed large-amplitude sweeps shipped in the package (``scripts/large_amplitude_sweep.py``
writes them): {"meta": {...}, "variants": {label: [result dicts in run order]}}."""


def large_amplitude_file():
    """The packaged sweep file (a Traversable; it may not exist)."""
    from importlib import resources

    return resources.files("flagflutter").joinpath(LARGE_AMPLITUDE_FILE)


def _sweep_numbers(rows: list[dict], floor: float = 0.01) -> dict[str, Any]:
    """Onset on the up-sweep, lowest oscillation kept on the down-sweep, biggest jump up.

    A run "oscillates" if the r.m.s. trailing-edge w/L at its end is at least ``floor`` (the
    sweep's seed amplitude): a decay, and the slow transients near the onset that have not
    grown to the seed's size, do not count. The jump is the largest ratio of the r.m.s.
    between consecutive up-sweep speeds into an oscillating run.
    """
    def osc(r):
        rms = _num(r.get("final_rms_tip_w_over_l"))
        if rms is None:
            rms = _num(r.get("rms_tip_w_over_l"))
        return r.get("outcome") != "diverged" and rms is not None and rms >= floor

    def amp(r):
        v = _num(r.get("final_rms_tip_w_over_l"))
        return v if v is not None else _num(r.get("rms_tip_w_over_l"))

    up = [r for r in rows if r.get("direction", "up") == "up"]
    down = [r for r in rows if r.get("direction") == "down"]
    onset = next((r["speed_m_s"] for r in up if osc(r)), None)
    low = None
    for r in down:  # descending: the last one still oscillating, before the first that is not
        if low is None and r.get("outcome") == "diverged":
            continue  # runs that blew up at the top of the sweep
        if not osc(r):
            break
        low = r["speed_m_s"]
    jump, ratio = None, 1.0
    for a, b in zip(up[:-1], up[1:], strict=False):
        ra, rb = amp(a), amp(b)
        if osc(b) and ra and rb and rb / max(ra, floor) > ratio:
            jump, ratio = b["speed_m_s"], rb / max(ra, floor)
    top = max((_num(r.get("rms_tip_w_over_l")) or 0.0 for r in rows), default=None)
    # hysteresis: the largest relative difference between the up- and down-sweep cycles at a
    # speed where both ended steady ("lco")
    steady_up = {r["speed_m_s"]: _num(r.get("rms_tip_w_over_l")) for r in up
                 if r.get("outcome") == "lco"}
    diffs = [abs(steady_up[r["speed_m_s"]] - b) / max(steady_up[r["speed_m_s"]], b)
             for r in down if r.get("outcome") == "lco" and r["speed_m_s"] in steady_up
             and (b := _num(r.get("rms_tip_w_over_l"))) and steady_up[r["speed_m_s"]]]
    return {"onset_up_m_s": onset, "lowest_down_m_s": low, "largest_jump_up_m_s": jump,
            "largest_jump_up_ratio": ratio if jump is not None else None,
            "largest_rms": top, "runs": len(rows),
            "stopped_runs": sum(r.get("outcome") == "diverged" for r in rows),
            "up_down_largest_difference": max(diffs) if diffs else None,
            "up_down_compared": len(diffs)}


def stage_large_amplitude(case: Case, *, path: str, sha256: str) -> StageOutput:
    """Precomputed large-amplitude speed sweeps (issue 8), read from ``path`` (not computed
    here: the 3D sweeps take hours; ``sha256`` of the file keys the cache)."""
    import hashlib
    import json
    from pathlib import Path

    from flagflutter.case import case_to_toml

    raw = Path(path).read_bytes()
    doc = json.loads(raw)
    meta, variants = dict(doc.get("meta", {})), doc["variants"]
    xr = _xr()
    out = StageOutput()
    case_hash = hashlib.sha256(case_to_toml(case).encode("utf-8")).hexdigest()[:16]
    out.numbers.update({
        "large_amplitude_variants": list(variants),
        "large_amplitude_file_sha256": hashlib.sha256(raw).hexdigest(),
        "large_amplitude_case_matches": meta.get("case_sha256") == case_hash,
        "large_amplitude_command": str(meta.get("command", "")),
        "large_amplitude_date": str(meta.get("date", "")),
        "large_amplitude_version": str(meta.get("version", "")),
        "large_amplitude_flutter_speed_m_s": _num(meta.get("flutter_speed_m_s")),
    })
    for k, (label, rows) in enumerate(variants.items(), start=1):
        def col(key, rows=rows):
            return [np.nan if r.get(key) is None else float(r[key]) for r in rows]

        name = f"large_amplitude_v{k}"
        out.datasets[name] = xr.Dataset(
            {
                "speed": _var("run", col("speed_m_s"), "m/s", "flow speed U"),
                "direction": _var("run", [str(r.get("direction", "up")) for r in rows], "1",
                                  "sweep direction (up/down)"),
                "outcome": _var("run", [str(r.get("outcome")) for r in rows], "1",
                                "decay / lco / diverged / not_converged"),
                "rms": _var("run", col("rms_tip_w_over_l"), "1",
                            "r.m.s. trailing-edge w/L of the steady part"),
                "peak": _var("run", col("peak_tip_w_over_l"), "1", "peak trailing-edge w/L"),
                "frequency": _var("run", col("frequency_hz"), "Hz", "dominant frequency"),
                "cost_per_step": _var("run", col("cost_per_step_s"), "s",
                                      "wall time per time step"),
            },
            coords={"run": ("run", np.arange(len(rows), dtype=np.int32), {"units": "1"})},
            attrs={"title": f"large-amplitude sweep (precomputed): {label}", "label": label},
        )
        seed = (meta.get("options", {}).get(label, {}) or {}).get("initial_amplitude", 0.01)
        for key, value in _sweep_numbers(rows, float(seed or 0.01)).items():
            out.numbers[f"{name}_{key}"] = value
        out.numbers[f"{name}_label"] = label
    return out


STAGES: dict[str, Callable[..., StageOutput]] = {
    "large_amplitude": stage_large_amplitude,
    "branches": stage_branches,
    "modes": stage_modes,
    "lattice": stage_lattice,
    "flutter": stage_flutter,
    "flutter_nx": stage_flutter_nx,
    "convergence": stage_convergence,
    "aero2d": stage_aero2d,
    "forced": stage_forced,
    "lco_points": stage_lco_points,
    "lco_sweep": stage_lco_sweep,
    "lco_runaway": stage_lco_runaway,
}


def run_stage_function(function: str, case: Case, options: dict[str, Any]) -> StageOutput:
    """Call stage ``function`` (a key of :data:`STAGES`) with ``options``."""
    return STAGES[function](case, **options)


# ---------------------------------------------------------------------------------------------
# the plan


@dataclass(frozen=True)
class StageSpec:
    """One stage of a run: an id (unique in the run), its function and options.

    ``cost`` is a rough relative cost, used only to start the longest stages first.
    """

    id: str
    function: str
    options: dict[str, Any] = field(default_factory=dict)
    cost: float = 1.0
    title: str = ""


def _speed_list(lo: float, hi: float, step: float) -> list[float]:
    k = int(math.floor((hi - lo) / step + 1e-9))
    return [round(lo + i * step, 6) for i in range(k + 1)]


def plan(quick: bool = False) -> list[StageSpec]:
    """The stages of a run and their settings (quick: coarser; see the report's notes).

    The paper's speeds and forcing come from the reference file: LCO at
    ``lco_speed_m_s`` (30 m/s) and at the same ratio U / U_f as the paper,
    ``lco_speed_m_s / flutter_speed_m_s`` (30 / 29.5); forced response of amplitude
    ``forced_amplitude_f0`` from ``forced_start_hz`` to ``forced_stop_hz``.
    """
    u_lco = float(reference_value("lco_speed_m_s"))
    ratio = u_lco / float(reference_value("flutter_speed_m_s"))
    ra = int(reference_value("rom_modes"))
    f_lo, f_hi = float(reference_value("forced_start_hz")), float(reference_value("forced_stop_hz"))
    f0 = float(reference_value("forced_amplitude_f0"))
    dt_forced = float(reference_value("forced_time_step_s"))
    nx_paper = [2, 3] + [int(n) for n in reference_value("lco_nx_values") if int(n) != 2]
    s_lo = float(reference_value("experiment_large_lco_lowest_speed_m_s"))
    if quick:
        forced = dict(step_hz=0.25, dwell_s=2.0, measure_s=1.0)
        sweep_speeds = _speed_list(round(s_lo), 32.0, 1.0)
        lco_duration, sweep_duration = 20.0, 10.0
        conv = [0.5, 1.0, 2.0]
        nx_flutter = [2, 3, 4, 5]
        nx_lco = [2, 3]
        probe = [0.03, 0.1, 0.2]
        runaway_speeds = _speed_list(round(s_lo), 32.0, 1.0)
        aero_full_lco: list[str] = []
    else:
        # the forced module's default dwell (5 s, settled to well under 1 % away from jumps)
        forced = dict(step_hz=0.1, dwell_s=5.0, measure_s=1.0)
        sweep_speeds = _speed_list(s_lo, 32.0, 0.25)
        lco_duration, sweep_duration = 30.0, 20.0
        conv = [0.5, 1.0, 2.0, 4.0]
        nx_flutter = [2, 3, 4, 5, 6]
        nx_lco = nx_paper
        probe = [0.01, 0.03, 0.06, 0.1, 0.2]
        runaway_speeds = _speed_list(s_lo, 32.0, 0.5)
        aero_full_lco = ["stiffness", "full"]
    specs = [
        StageSpec("modes", "modes", {}, 0.1, "in-vacuo modes"),
        StageSpec("lattice", "lattice", {}, 0.1, "vortex lattice"),
        StageSpec("flutter", "flutter", dict(speed_min=5.0, speed_max=50.0, points=46,
                                             rom_modes=ra), 3, "flutter, full and ROM"),
        StageSpec("flutter_nx", "flutter_nx",
                  dict(modes=nx_flutter, rom_modes=ra,
                       aeros=["full"] if quick else ["full", "rom"]),
                  2 * len(nx_flutter), "flutter against n_x"),
        StageSpec("convergence", "convergence", dict(factors=conv),
                  150 if 4.0 in conv else 5, "lattice convergence"),
        StageSpec("aero2d", "aero2d", dict(factors=[1.0, 2.0, 4.0] if not quick else [1.0, 2.0],
                                           speed_min=2.0, speed_max=40.0, points=39),
                  2, "2D theory"),
    ]
    for v in ("full", "stiffness", "inertia", "none"):
        cost = (100.0 / forced["step_hz"]) * forced["dwell_s"] * (0.004 if v != "none" else 0.001)
        specs.append(StageSpec(f"forced_{v}", "forced",
                               dict(nonlinearity=v, amplitude=f0, start_hz=f_lo, stop_hz=f_hi,
                                    dt=dt_forced, decimate=4, **forced),
                               cost, f"forced response, {v}"))
    variants = ["full", "stiffness", "inertia", "none"]
    specs.append(StageSpec("lco_rom", "lco_points",
                           dict(aero="rom", rom_modes=ra, nonlinearities=variants, speed=u_lco,
                                speed_ratio=ratio, duration=lco_duration, decimate=4,
                                spectrum_s=10.0), 4, "LCO at 30 m/s and 1.017 U_f, ROM"))
    if aero_full_lco:
        specs.append(StageSpec("lco_full", "lco_points",
                               dict(aero="full", rom_modes=ra, nonlinearities=aero_full_lco,
                                    speed=u_lco, speed_ratio=ratio, duration=lco_duration,
                                    decimate=4, spectrum_s=10.0),
                               40, "LCO at 30 m/s and 1.017 U_f, full model"))
    for nx in nx_lco:
        dirs = ["down", "up"] if nx == 3 else ["down"]
        specs.append(StageSpec(f"sweep_nx{nx}", "lco_sweep",
                               dict(nx=nx, nonlinearity="stiffness", speeds=sweep_speeds,
                                    directions=dirs, rom_modes=ra, duration=sweep_duration),
                               0.06 * len(sweep_speeds) * sweep_duration * len(dirs),
                               f"LCO sweep, stiffness only, n_x = {nx}"))
    specs.append(StageSpec("branches", "branches",
                           dict(aeros=["rom"] if quick else ["rom", "full"],
                                nonlinearities=["full", "stiffness", "inertia"],
                                harmonics=3 if quick else 5, rom_modes=ra, amplitude_max=0.3),
                           2 if quick else 8, "LCO branches by harmonic balance"))
    specs.append(StageSpec("lco_runaway", "lco_runaway",
                           dict(nonlinearities=["full", "inertia"], speeds=runaway_speeds,
                                rom_modes=ra, duration=sweep_duration, probe_ratio=0.97,
                                probe_amplitudes=probe, probe_nonlinearities=["full", "inertia",
                                                                              "stiffness"],
                                probe_duration=10.0 if not quick else 5.0),
                           5, "runaway with the inertia nonlinearity"))
    la = large_amplitude_file()
    if la.is_file():  # precomputed (scripts/large_amplitude_sweep.py); skipped when absent
        import hashlib

        specs.append(StageSpec("large_amplitude", "large_amplitude",
                               dict(path=str(la), sha256=hashlib.sha256(
                                   la.read_bytes()).hexdigest()),
                               0.1, "large-amplitude sweeps (precomputed)"))
    return specs
