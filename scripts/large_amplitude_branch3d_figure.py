"""The figure of docs/large_amplitude_branches.md: the 3D large-amplitude branches against the
cubic model's and the marching sweeps, with the experiment's speeds (issue 15).

Reads the branch files written by scripts/large_amplitude_branch3d.py (the flat plate on
20 x 3 and on the paper's 60 x 5 lattice, and the curved plates given with ``--defects``),
the cubic model's branches (``flagflutter branches --aero full --json`` on the same lattices,
``--cubic``) and the 20 x 3 sweeps of docs/data/large_amplitude_sweep.json (the exact plate in
the nonlinear lattice, up and down, 4 s a speed). Writes docs/img/large_amplitude_branch3d.png.

    python scripts/large_amplitude_branch3d_figure.py \\
        --branches docs/data/large_amplitude_branch3d.json \\
        docs/data/large_amplitude_branch3d_60x5_fixed_n.json \\
        --cubic docs/data/cubic_branch_20x3_full_aero.json \\
        docs/data/cubic_branch_60x5_full_aero.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from flagflutter.report.branch_figure import save_branch_figure
from flagflutter.report.reference import reference_value

ROOT = Path(__file__).resolve().parents[1]


def _la(path: Path, label: str, color: str) -> dict:
    d = json.loads(path.read_text())
    br = d.get("branch") or {"branch": d["branch_so_far"], "fold_speeds_m_s": [],
                             "hopf_speed_m_s": d["hopf_fixed_steps"]["hopf_speed_m_s"],
                             "hopf_frequency_hz": d["hopf_fixed_steps"]["hopf_frequency_hz"]}
    pts = br["branch"]
    hopf = br["hopf_speed_m_s"]
    return {"label": label, "nonlinearity": color,
            "speed_m_s": np.array([hopf] + [p["speed_m_s"] for p in pts]),
            "rms_tip_w_over_l": np.array([0.0] + [p["rms_tip_w_over_l"] for p in pts]),
            "frequency_hz": np.array([br["hopf_frequency_hz"]] + [p["frequency_hz"] for p in pts]),
            "stable": np.array([np.nan if pts[0]["stable"] is None else float(pts[0]["stable"])]
                               + [np.nan if p["stable"] is None else float(p["stable"])
                                  for p in pts]),
            "hopf_speed_m_s": hopf, "hopf_frequency_hz": br["hopf_frequency_hz"],
            "fold_speeds_m_s": br.get("fold_speeds_m_s", [])}


def _cubic(path: Path, label: str, color: str) -> dict:
    d = json.loads(path.read_text())
    pts = d["branch"]
    return {"label": label, "nonlinearity": color,
            "speed_m_s": np.array([p["speed_m_s"] for p in pts]),
            "rms_tip_w_over_l": np.array([p["rms_tip_w_over_l"] for p in pts]),
            "frequency_hz": np.array([p["frequency_hz"] for p in pts]),
            "stable": np.array([np.nan if p["stable"] is None else float(p["stable"])
                                for p in pts]),
            "max_slope": np.array([p.get("max_slope", 0.0) for p in pts]),
            "hopf_speed_m_s": d["hopf_speed_m_s"], "hopf_frequency_hz": d["hopf_frequency_hz"],
            "fold_speeds_m_s": d.get("fold_speeds_m_s", [])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--branches", type=Path, nargs="+", default=[
        ROOT / "docs/data/large_amplitude_branch3d.json",
        ROOT / "docs/data/large_amplitude_branch3d_60x5_fixed_n.json"])
    ap.add_argument("--labels", nargs="+", default=["large-amplitude, 20 x 3",
                                                    "large-amplitude, 60 x 5 (paper)"])
    ap.add_argument("--cubic", type=Path, nargs="*", default=[
        ROOT / "docs/data/cubic_branch_20x3_full_aero.json",
        ROOT / "docs/data/cubic_branch_60x5_full_aero.json"])
    ap.add_argument("--cubic-labels", nargs="*", default=["cubic (full aero), 20 x 3",
                                                          "cubic (full aero), 60 x 5 (paper)"])
    ap.add_argument("--sweep", type=Path, default=ROOT / "docs/data/large_amplitude_sweep.json")
    ap.add_argument("--out", type=Path, default=ROOT / "docs/img/large_amplitude_branch3d.png")
    args = ap.parse_args()
    colors = ["full", "stiffness", "k", "C4"]
    branches = [_la(p, lab, c)
                for p, lab, c in zip(args.branches, args.labels, colors, strict=False)
                if p.exists()]
    branches += [_cubic(p, lab, "inertia" if i == 0 else "C5")
                 for i, (p, lab) in enumerate(zip(args.cubic, args.cubic_labels, strict=False))]
    marches = []
    if args.sweep.exists():
        rows = json.loads(args.sweep.read_text())["variants"]["exact plate + nonlinear lattice"]
        for direction, color in (("up", "k"), ("down", "C2")):
            sel = [r for r in rows if r["direction"] == direction and r["outcome"] == "lco"]
            if sel:
                marches.append({"label": f"march, 20 x 3, {direction} (4 s a speed)",
                                "color": color,
                                "speed_m_s": [r["speed_m_s"] for r in sel],
                                "rms_tip_w_over_l": [r["rms_tip_w_over_l"] for r in sel],
                                "frequency_hz": [r["frequency_hz"] for r in sel]})
    experiment = {"jump_speed_m_s": float(reference_value("experiment_jump_speed_m_s")),
                  "lowest_large_speed_m_s":
                  float(reference_value("experiment_large_lco_lowest_speed_m_s"))}
    save_branch_figure(args.out, branches, marches=marches, experiment=experiment,
                       title="limit-cycle branches of the paper's plate: large-amplitude "
                             "orbits (shooting) and the cubic model (harmonic balance); "
                             "solid stable, dashed unstable")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
