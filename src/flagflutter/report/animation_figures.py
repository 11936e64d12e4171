"""The report's two animations (GIF): the flutter mode and the stiffness-only limit cycle.

Drawn by :mod:`flagflutter.viz.animation` from the run's datasets (``flutter_full``: the mode
shape and U_f, f_f; ``lco_rom_stiffness_u``: the march's modal history), with the run's case
(``case.toml`` beside the figures folder; the built-in case if absent) for L0, L and b. Kept
cheap: 24 frames of 4.5 x 3.6 inches at 55 dpi (about 2-3 s each on an idle core).
"""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np

from flagflutter.case import Case, load_case
from flagflutter.viz.animation import animate
from flagflutter.viz.motion import flutter_motion, history_motion

__all__ = ["fig_flutter_animation", "fig_lco_animation"]

STYLE = dict(size=(4.5, 3.6), dpi=55, fps=10)
FRAMES = 24


def _case(out: Path) -> Case:
    path = Path(out).parent / "case.toml"
    return load_case(path) if path.is_file() else Case()


def fig_flutter_animation(data, nums, refs, out):
    ds = data["flutter_full"]
    mode = ds["mode_shape_real"].values + 1j * ds["mode_shape_imag"].values
    result = types.SimpleNamespace(
        flutter_speed_m_s=nums.get("flutter_full_speed_m_s", ds.attrs["flutter_speed_m_s"]),
        flutter_frequency_hz=ds.attrs["flutter_frequency_hz"], mode_shape=mode,
        mode_x=ds["x"].values, aero="full")
    if not np.isfinite(result.flutter_frequency_hz):
        return None
    Path(out).mkdir(parents=True, exist_ok=True)
    animate(flutter_motion(result, _case(out), frames=FRAMES), Path(out) / "flutter_mode.gif",
            **STYLE)
    return "flutter_mode"


def fig_lco_animation(data, nums, refs, out):
    ds = data.get("lco_rom_stiffness_u")
    if ds is None:
        return None
    speed = float(ds.attrs["speed_m_s"])
    freq = ds.attrs.get("frequency_hz")
    freq = float(freq) if freq not in ("", None) and np.isfinite(float(freq)) else None
    rms = ds.attrs.get("rms_tip_w_over_l")
    rms = f"{float(rms):.3g}" if rms not in ("", None) else "n/a"
    title = (f"limit cycle (paper's cubic model, ROM, stiffness only): U = {speed:.2f} m/s\n"
             f"f = {'n/a' if freq is None else f'{freq:.3g}'} Hz, r.m.s. tip w/L = {rms}")
    Path(out).mkdir(parents=True, exist_ok=True)
    animate(history_motion(ds["time"].values, ds["q"].values, speed, freq, _case(out), title,
                           frames=FRAMES), Path(out) / "lco.gif", **STYLE)
    return "lco"
