"""The report's stages of the linear analyses: modes, lattice, flutter, convergence, 2D theory.

Paper Sect. 4 and 4.1.2 (Figs. 4, 5), Sect. 5 (the 2D theory) and the lattice convergence of
the flutter speed; each stage is a pure function of (case, options) (see :mod:`.stages`).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.report.cache import StageOutput
from flagflutter.report.stage_tools import finite, flutter_point, var, xarray

__all__ = ["stage_aero2d", "stage_convergence", "stage_flutter", "stage_flutter_nx",
           "stage_lattice", "stage_modes"]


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
    xr = xarray()
    span = case.plate.width
    edges = lat.y_edges if not lat.is_2d else np.array([-0.5 * span, 0.5 * span])
    centres = lat.y_centres
    ds = xr.Dataset(
        {
            "x_vortex": var("row", lat.x_vortex, "m", "bound/wake vortex x (quarter chord)"),
            "x_collocation": var("element", lat.x_collocation, "m",
                                  "collocation point x (three-quarter chord)"),
            "y_edge": var("edge", edges, "m", "strip edges (trailing legs)"),
            "y_centre": var("strip", centres, "m", "strip centres (collocation points)"),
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
        f"{prefix}_speed_m_s": finite(r.flutter_speed_m_s),
        f"{prefix}_frequency_hz": finite(r.flutter_frequency_hz),
        f"{prefix}_reduced_velocity": finite(r.reduced_flutter_velocity),
        f"{prefix}_critical_branch": None if r.critical_branch is None
        else int(r.critical_branch) + 1,
        f"{prefix}_dense_growth_rate_per_s": finite(r.dense_growth_rate_per_s),
        f"{prefix}_aero_states": int(r.aero_states),
    }
    for i, p in enumerate(r.mode_participation, start=1):
        nums[f"{prefix}_participation_{i}"] = finite(p)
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
            r = flutter_point(c, model, aero, rom_modes, points=16)
            rows[f"uf_{aero}"].append(np.nan if r.flutter_speed_m_s is None
                                      else r.flutter_speed_m_s)
            rows[f"ff_{aero}"].append(np.nan if r.flutter_frequency_hz is None
                                      else r.flutter_frequency_hz)
    xr = xarray()
    ds = xr.Dataset(
        {
            "flutter_speed_full": var("nx", rows["uf_full"], "m/s", "U_f, full model"),
            "flutter_frequency_full": var("nx", rows["ff_full"], "Hz", "f_f, full model"),
            "flutter_speed_rom": var("nx", rows["uf_rom"], "m/s", f"U_f, ROM Ra = {rom_modes}"),
            "flutter_frequency_rom": var("nx", rows["ff_rom"], "Hz", f"f_f, ROM Ra = {rom_modes}"),
        },
        coords={"nx": ("nx", np.asarray(modes, dtype=np.int32),
                       {"units": "1", "long_name": "number of structural modes n_x"})},
    )
    nums = {}
    for n, uf, ff, ur, fr in zip(modes, rows["uf_full"], rows["ff_full"], rows["uf_rom"],
                                 rows["ff_rom"], strict=True):
        nums[f"nx{n}_flutter_full_speed_m_s"] = finite(uf)
        nums[f"nx{n}_flutter_full_frequency_hz"] = finite(ff)
        nums[f"nx{n}_flutter_rom_speed_m_s"] = finite(ur)
        nums[f"nx{n}_flutter_rom_frequency_hz"] = finite(fr)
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

    base = flutter_point(case, build_model(case), "full")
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
    xr = xarray()
    arr = np.array(rows, dtype=float)
    ds = xr.Dataset(
        {
            "chordwise": var("level", arr[:, 1].astype(np.int32), "1", "chordwise elements"),
            "spanwise": var("level", arr[:, 2].astype(np.int32), "1", "spanwise strips"),
            "vortices": var("level", arr[:, 3].astype(np.int32), "1", "vortices incl. wake"),
            "flutter_speed": var("level", arr[:, 4], "m/s", "U_f, full model"),
            "flutter_frequency": var("level", arr[:, 5], "Hz", "f_f, full model"),
            "seconds": var("level", arr[:, 6], "s", "computing time"),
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
    xr = xarray()
    out.datasets["flutter_2d_convergence"] = xr.Dataset(
        {
            "chordwise": var("level", arr[:, 1].astype(np.int32), "1", "chordwise elements"),
            "flutter_speed": var("level", arr[:, 2], "m/s", "U_f, 2D theory"),
            "flutter_frequency": var("level", arr[:, 3], "Hz", "f_f, 2D theory"),
        },
        coords={"level": ("level", arr[:, 0], {"units": "1", "long_name": "refinement factor"})},
    )
    out.numbers["flutter_2d_finest_speed_m_s"] = float(arr[-1, 2])
    out.numbers["flutter_2d_finest_frequency_hz"] = float(arr[-1, 3])
    out.numbers["flutter_2d_finest_chordwise"] = int(arr[-1, 1])
    return out
