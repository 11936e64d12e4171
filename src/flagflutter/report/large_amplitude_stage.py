"""The report's stage of the large-amplitude model: the precomputed speed sweeps (issue 8).

The sweeps are not computed by the report (the 3D sweeps take hours): the package ships them
(``data/large_amplitude_sweep.json``, written by ``scripts/large_amplitude_sweep.py``) and the
stage turns them into datasets and headline numbers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flagflutter.case import Case
from flagflutter.report.cache import StageOutput
from flagflutter.report.stage_tools import finite, var, xarray

__all__ = ["LARGE_AMPLITUDE_FILE", "large_amplitude_file", "stage_large_amplitude"]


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
        rms = finite(r.get("final_rms_tip_w_over_l"))
        if rms is None:
            rms = finite(r.get("rms_tip_w_over_l"))
        return r.get("outcome") != "diverged" and rms is not None and rms >= floor

    def amp(r):
        v = finite(r.get("final_rms_tip_w_over_l"))
        return v if v is not None else finite(r.get("rms_tip_w_over_l"))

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
    top = max((finite(r.get("rms_tip_w_over_l")) or 0.0 for r in rows), default=None)
    # hysteresis: the largest relative difference between the up- and down-sweep cycles at a
    # speed where both ended steady ("lco")
    steady_up = {r["speed_m_s"]: finite(r.get("rms_tip_w_over_l")) for r in up
                 if r.get("outcome") == "lco"}
    diffs = [abs(steady_up[r["speed_m_s"]] - b) / max(steady_up[r["speed_m_s"]], b)
             for r in down if r.get("outcome") == "lco" and r["speed_m_s"] in steady_up
             and (b := finite(r.get("rms_tip_w_over_l"))) and steady_up[r["speed_m_s"]]]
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
    xr = xarray()
    out = StageOutput()
    case_hash = hashlib.sha256(case_to_toml(case).encode("utf-8")).hexdigest()[:16]
    out.numbers.update({
        "large_amplitude_variants": list(variants),
        "large_amplitude_file_sha256": hashlib.sha256(raw).hexdigest(),
        "large_amplitude_case_matches": meta.get("case_sha256") == case_hash,
        "large_amplitude_command": str(meta.get("command", "")),
        "large_amplitude_date": str(meta.get("date", "")),
        "large_amplitude_version": str(meta.get("version", "")),
        "large_amplitude_flutter_speed_m_s": finite(meta.get("flutter_speed_m_s")),
    })
    for k, (label, rows) in enumerate(variants.items(), start=1):
        def col(key, rows=rows):
            return [np.nan if r.get(key) is None else float(r[key]) for r in rows]

        name = f"large_amplitude_v{k}"
        out.datasets[name] = xr.Dataset(
            {
                "speed": var("run", col("speed_m_s"), "m/s", "flow speed U"),
                "direction": var("run", [str(r.get("direction", "up")) for r in rows], "1",
                                  "sweep direction (up/down)"),
                "outcome": var("run", [str(r.get("outcome")) for r in rows], "1",
                                "decay / lco / diverged / not_converged"),
                "rms": var("run", col("rms_tip_w_over_l"), "1",
                            "r.m.s. trailing-edge w/L of the steady part"),
                "peak": var("run", col("peak_tip_w_over_l"), "1", "peak trailing-edge w/L"),
                "frequency": var("run", col("frequency_hz"), "Hz", "dominant frequency"),
                "cost_per_step": var("run", col("cost_per_step_s"), "s",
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
