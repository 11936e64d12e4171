"""What the branches section shows of the large-amplitude model's branch (issue 15).

:func:`branch_rows` gathers one row per branch of the run, the cubic model's (harmonic balance,
stage ``branches``) and the large-amplitude model's (periodic orbits, stage
``large_amplitude_branch``): model, lattice, Hopf speed, the linear flutter speed of the same
lattice, criticality, c2 (U - U_h = c2 rms^2 near the Hopf point), folds and cost; every value
from the run's numbers. :func:`la_branch_context` is the rest of what the template
``sections/large_amplitude_branch.html.j2`` reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from flagflutter.report.formatting import fnum
from flagflutter.report.labels import VARIANT_LABEL
from flagflutter.report.large_amplitude_branch_stage import PREFIX

__all__ = ["branch_rows", "la_branch_context"]

_LA_KEYS = ("chordwise", "spanwise", "wake_rows", "modes", "coarse", "time_step_ratio",
            "coupling_tol", "linear_flutter_speed_m_s", "linear_flutter_frequency_hz",
            "hopf_lattice_dt_speed_m_s", "hopf_lattice_dt_frequency_hz", "hopf_lattice_dt_s",
            "hopf_minus_linear_m_s", "steps_per_period", "hopf_speed_m_s", "hopf_frequency_hz",
            "hopf_dt_s", "criticality", "speed_coefficient_m_s", "folds", "fold_speeds_m_s",
            "points", "stable_points", "unknown_points", "first_speed_m_s", "top_speed_m_s",
            "top_rms_w_over_l", "top_peak_w_over_l", "top_frequency_hz", "stop_reason",
            "notes", "max_speed_m_s", "max_peak_w_over_l", "amplitudes", "hopf_seconds",
            "branch_seconds", "per_point_seconds", "flutter_seconds", "flow_evaluations")
"""The branch stage's numbers the section quotes (without the prefix)."""


def _lattice(attrs: Mapping[str, Any] | None) -> str:
    if not attrs:
        return "the case's"
    return (f"{int(attrs['chordwise'])} x {int(attrs['spanwise'])}, "
            f"{int(attrs['wake_rows'])} wake rows")


def branch_rows(nums: Mapping[str, Any], data: Mapping[str, Any] | None = None
                ) -> list[dict[str, Any]]:
    """The rows of the branches' table (cubic ones first, the large-amplitude one last).

    The cubic model's c2 is 2 mu2 (mu2 of U = U_h + mu2 A^2, A the trailing-edge amplitude of
    the Hopf point's normal form: a harmonic cycle has A^2 = 2 rms^2), so that both are the
    slope of U - U_h against the r.m.s. squared near the Hopf point.
    """
    data = data or {}
    lat = getattr(data.get("lattice"), "attrs", None)
    rows = []
    for aero in ("full", "rom"):
        for v in ("full", "stiffness", "inertia"):
            pre = f"branch_{aero}_{v}"
            if nums.get(f"{pre}_criticality") is None:
                continue
            ds = data.get(pre)
            harmonics = int(ds.attrs["harmonics"]) if ds is not None else None
            mu2 = fnum(nums.get(f"{pre}_speed_coefficient_m_s"))
            rows.append(dict(
                kind="cubic", variant=v, aero=aero,
                model=f"cubic, {VARIANT_LABEL[v]}, {aero} aerodynamics"
                      + (f", harmonic balance H = {harmonics}" if harmonics else ""),
                lattice=_lattice(lat),
                hopf_speed=nums.get(f"{pre}_hopf_speed_m_s"),
                flutter_speed=nums.get(f"flutter_{aero}_speed_m_s"),
                criticality=nums.get(f"{pre}_criticality"),
                lyapunov=nums.get(f"{pre}_lyapunov_per_s"),
                c2=None if mu2 is None else 2.0 * mu2,
                folds=nums.get(f"{pre}_fold_speeds_m_s") or [],
                points=nums.get(f"{pre}_points"), seconds=None))
    if nums.get(PREFIX + "criticality") is not None:
        p = PREFIX
        lattice = (f"{nums[p + 'chordwise']} x {nums[p + 'spanwise']}, "
                   f"{nums[p + 'wake_rows']} wake rows")
        rows.append(dict(
            kind="large_amplitude", variant="large_amplitude", aero="3d",
            model=f"large-amplitude (exact plate, lattice following it), "
                  f"N = {nums.get(p + 'steps_per_period')} steps a period",
            lattice=lattice + (" (coarse)" if nums.get(p + "coarse") else ""),
            hopf_speed=nums.get(p + "hopf_lattice_dt_speed_m_s"),
            flutter_speed=nums.get(p + "linear_flutter_speed_m_s"),
            criticality=nums.get(p + "criticality"), lyapunov=None,
            c2=nums.get(p + "speed_coefficient_m_s"),
            folds=nums.get(p + "fold_speeds_m_s") or [], points=nums.get(p + "points"),
            seconds=(fnum(nums.get(p + "hopf_seconds")) or 0.0)
            + (fnum(nums.get(p + "branch_seconds")) or 0.0)))
    return rows


def la_branch_context(nums: Mapping[str, Any], data: Mapping[str, Any] | None = None,
                      refs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """What the template reads: ``rows`` (:func:`branch_rows`), ``la`` (the branch stage's
    numbers without their prefix, or None when the run had none), ``sweeps`` (label and lattice
    of each large-amplitude sweep drawn in the figure), ``paper_lattice`` (the paper's
    chordwise x spanwise, from the reference file)."""
    la = None
    if nums.get(PREFIX + "chordwise") is not None:
        la = {k: nums.get(PREFIX + k) for k in _LA_KEYS}
    refs = refs or {}

    def ref(name: str) -> Any:
        r = refs.get(name)
        return None if r is None else r.value

    from flagflutter.report.large_amplitude_stage import VARIANTS

    sweeps = [dict(label=nums[f"large_amplitude_{v}_label"],
                   lattice=f"{nums.get(f'large_amplitude_{v}_chordwise')} x "
                           f"{nums.get(f'large_amplitude_{v}_spanwise')}")
              for v in VARIANTS if nums.get(f"large_amplitude_{v}_label") is not None
              and (data or {}).get(f"large_amplitude_{v}") is not None]
    paper = (ref("lattice_chordwise"), ref("lattice_spanwise"))
    return dict(rows=branch_rows(nums, data), la=la, sweeps=sweeps,
                paper_lattice=None if None in paper else f"{paper[0]} x {paper[1]}")
