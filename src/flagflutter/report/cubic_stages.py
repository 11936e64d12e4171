"""The report's stages of the paper's cubic model: forced response, LCOs, runaway, branches.

Paper Sect. 4.1.1 (Fig. 3) and 4.2 (Figs. 15-20), the runaway with the inertia nonlinearity,
and the LCO branches by harmonic balance (beyond the paper); each stage is a pure function of
(case, options) (see :mod:`.stages`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.report.cache import StageOutput
from flagflutter.report.stage_tools import finite, flutter_point, var, xarray

__all__ = ["stage_branches", "stage_forced", "stage_lco_points", "stage_lco_runaway",
           "stage_lco_sweep"]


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
        f"forced_{v}_peak_frequency_hz": finite(r.peak_frequency_hz),
        f"forced_{v}_peak_w_over_l": finite(r.peak_tip_w_over_l),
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
        f"{prefix}_rms_w_over_l": finite(r.rms_tip_w_over_l),
        f"{prefix}_peak_w_over_l": finite(r.peak_tip_w_over_l),
        f"{prefix}_frequency_hz": finite(r.frequency_hz),
        f"{prefix}_growth_rate_per_s": finite(r.growth_rate_per_s),
        f"{prefix}_divergence_time_s": finite(d.get("time_s")),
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
    fl = flutter_point(case, model, aero, rom_modes)
    out = StageOutput()
    out.numbers[f"lco_{aero}_flutter_speed_m_s"] = finite(fl.flutter_speed_m_s)
    out.numbers[f"lco_{aero}_flutter_frequency_hz"] = finite(fl.flutter_frequency_hz)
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
    xr = xarray()
    n = len(results)

    def col(attr):
        return np.array([np.nan if getattr(r, attr) is None else getattr(r, attr)
                         for r in results], dtype=float)

    div = np.array([np.nan if r.divergence is None else r.divergence["time_s"] for r in results])
    return xr.Dataset(
        {
            "speed": var("run", col("speed_m_s"), "m/s", "flow speed U"),
            "speed_ratio": var("run", col("speed_ratio"), "1", "U / U_f of the same model"),
            "rms": var("run", col("rms_tip_w_over_l"), "1", "r.m.s. trailing-edge w/L"),
            "peak": var("run", col("peak_tip_w_over_l"), "1", "peak trailing-edge |w/L|"),
            "frequency": var("run", col("frequency_hz"), "Hz", "dominant LCO frequency"),
            "divergence_time": var("run", div, "s", "time at which |w/L| exceeded 1"),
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
        nums[f"{pre}_top_peak_w_over_l"] = finite(top.peak_tip_w_over_l)
        nums[f"{pre}_top_frequency_hz"] = finite(top.frequency_hz)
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
    fl = flutter_point(case, model, "rom", rom_modes)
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
    xr = xarray()
    out.datasets["subcritical_probe"] = xr.Dataset(
        {
            "nonlinearity": ("run", np.array([r[0] for r in rows], dtype=str),
                             {"units": "1", "long_name": "structural nonlinearity kept"}),
            "initial_amplitude": var("run", [r[1] for r in rows], "1",
                                      "initial trailing-edge w/L (flutter-mode shape)"),
            "outcome": ("run", np.array([r[2] for r in rows], dtype=str),
                        {"units": "1", "long_name": "decay / lco / diverged / not_converged"}),
            "divergence_time": var("run", [r[3] for r in rows], "s",
                                    "time at which |w/L| exceeded 1"),
            "max_tip": var("run", [r[4] for r in rows], "1", "largest |w/L| of the run"),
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
        fl = flutter_point(case, model, aero, rom_modes)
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
