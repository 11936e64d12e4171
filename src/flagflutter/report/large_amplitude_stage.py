"""The report's stage of the large-amplitude model: the precomputed speed sweeps (issue 8).

The sweeps are not computed by the report (the 3D sweeps take hours): the package ships them
(``data/large_amplitude_sweep.json``, written by ``scripts/large_amplitude_sweep.py``) and the
stage turns them into datasets and headline numbers.
"""

from __future__ import annotations

import numpy as np

from flagflutter.case import Case
from flagflutter.large_amplitude.sweep_numbers import sweep_numbers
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
        for key, value in sweep_numbers(rows, float(seed or 0.01)).items():
            out.numbers[f"{name}_{key}"] = value
        out.numbers[f"{name}_label"] = label
    return out
