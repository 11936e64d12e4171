"""``summary.json``: every headline number of the run beside the paper's, and their deviations.

The summary is flat: ``run.*`` (the run's settings), ``ours.*`` (every number of the run,
timings left out), ``paper.*`` / ``experiment.*`` (the reference values of
``data/paper_reference.toml``), ``deviation.*``, the relative deviations of the pairs of
:data:`COMPARISONS`, and ``flag_literature.*``, the bare-flag section's numbers (the flag stages'
``flag_*`` numbers, not repeated under ``ours.*``; :func:`~.flag_section.flag_summary`), and
``large_amplitude_branch.*``, the large-amplitude model's branch of limit cycles (its Hopf
speed, criticality and folds; :func:`~.large_amplitude_branch_stage.branch_summary`, not
repeated under ``ours.*``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from flagflutter.report.cache import jsonable
from flagflutter.report.flag_section import flag_summary
from flagflutter.report.formatting import fnum
from flagflutter.report.large_amplitude_branch_stage import PREFIX as LA_BRANCH
from flagflutter.report.large_amplitude_branch_stage import branch_summary
from flagflutter.report.reference import Reference

__all__ = ["COMPARISONS", "build_summary", "write_summary"]

# (id, label, our key, reference key): the pairs compared in summary.json and the page tables
COMPARISONS: list[tuple[str, str, str, str]] = [
    ("natural_frequency_1", "natural frequency 1", "natural_frequency_1_hz",
     "natural_frequency_1_hz"),
    ("natural_frequency_2", "natural frequency 2", "natural_frequency_2_hz",
     "natural_frequency_2_hz"),
    ("natural_frequency_3", "natural frequency 3", "natural_frequency_3_hz",
     "natural_frequency_3_hz"),
    ("measured_natural_frequency_1", "natural frequency 1 (measured)", "natural_frequency_1_hz",
     "measured_natural_frequency_1_hz"),
    ("measured_natural_frequency_2", "natural frequency 2 (measured)", "natural_frequency_2_hz",
     "measured_natural_frequency_2_hz"),
    ("measured_natural_frequency_3", "natural frequency 3 (measured)", "natural_frequency_3_hz",
     "measured_natural_frequency_3_hz"),
    ("forced_peak_full", "forced-response peak, stiffness + inertia",
     "forced_full_peak_frequency_hz", "forced_peak_full_hz"),
    ("forced_peak_stiffness", "forced-response peak, stiffness only",
     "forced_stiffness_peak_frequency_hz", "forced_peak_stiffness_hz"),
    ("forced_peak_inertia", "forced-response peak, inertia only",
     "forced_inertia_peak_frequency_hz", "forced_peak_inertia_hz"),
    ("forced_peak_none", "forced-response peak, linear", "forced_none_peak_frequency_hz",
     "forced_peak_none_hz"),
    ("flutter_speed_full", "flutter speed, full model (paper lattice)", "flutter_full_speed_m_s",
     "flutter_speed_m_s"),
    ("flutter_frequency_full", "flutter frequency, full model", "flutter_full_frequency_hz",
     "flutter_frequency_hz"),
    ("flutter_speed_rom", "flutter speed, ROM Ra = 11", "flutter_rom_speed_m_s",
     "rom_flutter_speed_m_s"),
    ("flutter_frequency_rom", "flutter frequency, ROM Ra = 11", "flutter_rom_frequency_hz",
     "rom_flutter_frequency_hz"),
    ("flutter_mode_dominant", "dominant mode of the flutter mode", "flutter_full_dominant_mode",
     "flutter_mode_dominant"),
    ("flutter_speed_converged", "flutter speed, converged lattice (Richardson)",
     "convergence_richardson_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_finest", "flutter speed, finest lattice of this run",
     "convergence_finest_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_2d", "flutter speed, 2D theory (paper lattice) vs paper 3D",
     "flutter_2d_speed_m_s", "flutter_speed_m_s"),
    ("flutter_speed_2d_vs_experiment", "flutter speed, 2D theory vs first LCO of the experiment",
     "flutter_2d_speed_m_s", "experiment_small_lco_speeds_m_s"),
    ("flutter_speed_3d_vs_experiment", "flutter speed, 3D (paper lattice) vs first LCO of the "
     "experiment", "flutter_full_speed_m_s", "experiment_small_lco_speeds_m_s"),
    ("lco_rms_full_u", "LCO r.m.s. w/L, both nonlinearities, U = 30 m/s",
     "lco_rom_full_u_rms_w_over_l", "lco_rms_full"),
    ("lco_rms_full_ratio", "LCO r.m.s. w/L, both nonlinearities, U = 1.017 U_f",
     "lco_rom_full_ratio_rms_w_over_l", "lco_rms_full"),
    ("lco_frequency_full_u", "LCO frequency, both nonlinearities, U = 30 m/s",
     "lco_rom_full_u_frequency_hz", "lco_frequency_full_hz"),
    ("lco_frequency_full_ratio", "LCO frequency, both nonlinearities, U = 1.017 U_f",
     "lco_rom_full_ratio_frequency_hz", "lco_frequency_full_hz"),
    ("lco_rms_stiffness_u", "LCO r.m.s. w/L, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_rms_w_over_l", "lco_rms_stiffness"),
    ("lco_rms_stiffness_ratio", "LCO r.m.s. w/L, stiffness only, U = 1.017 U_f",
     "lco_rom_stiffness_ratio_rms_w_over_l", "lco_rms_stiffness"),
    ("lco_frequency_stiffness_u", "LCO frequency, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_frequency_hz", "lco_frequency_stiffness_hz"),
    ("lco_frequency_stiffness_ratio", "LCO frequency, stiffness only, U = 1.017 U_f",
     "lco_rom_stiffness_ratio_frequency_hz", "lco_frequency_stiffness_hz"),
    ("lco_node_stiffness_u", "LCO node line x/L, stiffness only, U = 30 m/s",
     "lco_rom_stiffness_u_node_x_over_l", "lco_node_x_over_l"),
    ("flutter_node", "flutter-mode node (min |w|) x/L", "flutter_full_mode_node_x_over_l",
     "lco_node_x_over_l"),
]


def _ref_key(name: str) -> str:
    if name.startswith("experiment_"):
        return "experiment." + name[len("experiment_"):]
    return "paper." + name


def build_summary(nums: dict[str, Any], refs: dict[str, Reference],
                  run: dict[str, Any]) -> dict[str, Any]:
    """The flat summary: ``run.*``, ``ours.*`` (every number of the run, timings left out),
    ``paper.*`` / ``experiment.*`` (the reference values) and ``deviation.*`` (relative,
    (ours - reference) / reference, for the pairs of :data:`COMPARISONS`)."""
    out: dict[str, Any] = {f"run.{k}": v for k, v in run.items()}
    for k in sorted(nums):
        if k.endswith("_seconds") or k.startswith(("flag_", LA_BRANCH)):
            continue
        out[f"ours.{k}"] = jsonable(nums[k])
    for name, r in refs.items():
        out[_ref_key(name)] = r.value
    for cid, _label, ours, ref in COMPARISONS:
        a = fnum(nums.get(ours))
        b = fnum(refs[ref].value) if ref in refs else None
        out[f"deviation.{cid}"] = None if a is None or b in (None, 0.0) else (a - b) / b
    out.update(flag_summary(nums))
    out.update(branch_summary(nums))
    return out


def write_summary(path: Path, nums: dict[str, Any], refs: dict[str, Reference],
                  run: dict[str, Any]) -> dict[str, Any]:
    """Write :func:`build_summary` to ``path`` (JSON, through a temporary file) and return it."""
    summary = build_summary(nums, refs, run)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, allow_nan=False), "utf-8")
    tmp.replace(path)
    return summary
