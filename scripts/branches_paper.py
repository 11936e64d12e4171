"""LCO branches of the paper's case by harmonic balance, against time marching (issue 7).

For each structural variant (both nonlinearities, curvature only, inertia only) and each
aerodynamic model (full lattice, ROM Ra = 11): the Hopf normal form (criticality, l1), the
branch to r.m.s. w/L = 0.3 with Floquet stability, folds; for the curvature-only variant the
time-marched LCO at three speeds and the convergence in H. Writes docs/data/branches.json and
docs/img/branches.png.

Run:  python scripts/branches_paper.py [--harmonics 5]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from flagflutter.case import Case
from flagflutter.cubic.branches import limit_cycle_at_speed, run_branches
from flagflutter.cubic.lco import run_lco
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model
from flagflutter.report.branch_figure import CREDIBLE_SLOPE_RAD, branch_dict, save_branch_figure
from flagflutter.report.reference import reference_value

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--harmonics", type=int, default=5)
    args = ap.parse_args()
    case = Case()
    model = build_model(case)
    out: dict = {"harmonics": args.harmonics, "credible_slope_rad": CREDIBLE_SLOPE_RAD}
    figs = []
    marches = []
    for aero in ("full", "rom"):
        fl = run_flutter(case, aero=aero, model=model)
        for variant in ("full", "stiffness", "inertia"):
            t0 = time.perf_counter()
            br = run_branches(case, aero=aero, nonlinearity=variant, harmonics=args.harmonics,
                              model=model, flutter=fl, amplitude_max=0.3)
            wall = time.perf_counter() - t0
            credible = [p for p in br.points if p.max_slope <= CREDIBLE_SLOPE_RAD]
            d = br.to_dict()
            d.pop("branch")
            d["wall_s"] = wall
            d["points"] = len(br.points)
            d["credible_limit"] = {
                "speed_m_s": credible[-1].speed_m_s,
                "rms_tip_w_over_l": credible[-1].rms_tip_w_over_l,
                "max_slope": credible[-1].max_slope,
            }
            d["stable_points"] = sum(bool(p.stable) for p in br.points)
            d["max_phase_multiplier_error"] = max(p.phase_multiplier_error or 0.0
                                                  for p in br.points)
            out[f"{aero}_{variant}"] = d
            print(aero, variant, f"{wall:.1f} s", br.criticality,
                  f"l1 = {br.hopf.lyapunov_coefficient:.2f} 1/s", "folds", br.fold_speeds_m_s)
            if aero == "full":
                figs.append(branch_dict(br))
            if variant == "stiffness":
                rows = []
                for ratio in (1.005, 1.017, 1.04):
                    u = ratio * fl.flutter_speed_m_s
                    conv = {h: limit_cycle_at_speed(br, u, model=model, harmonics=h)
                            for h in (1, 3, 5, 7)}
                    lco = run_lco(case, aero=aero, speed_ratio=ratio, nonlinearity="stiffness",
                                  duration=40.0, model=model, flutter=fl)
                    hb = conv[args.harmonics] if args.harmonics in conv else conv[5]
                    rows.append({
                        "speed_m_s": u,
                        "hb_rms": hb.rms_tip_w_over_l,
                        "march_rms": lco.rms_tip_w_over_l,
                        "rms_rel_diff": hb.rms_tip_w_over_l / lco.rms_tip_w_over_l - 1,
                        "hb_frequency_hz": hb.frequency_hz,
                        "march_frequency_hz": lco.frequency_hz,
                        "frequency_rel_diff": hb.frequency_hz / lco.frequency_hz - 1,
                        "rms_by_harmonics": {h: p.rms_tip_w_over_l for h, p in conv.items()},
                    })
                    print("   ", rows[-1])
                out[f"{aero}_stiffness_vs_march"] = rows
                if aero == "full":
                    marches.append({
                        "speed_m_s": [r["speed_m_s"] for r in rows],
                        "rms_tip_w_over_l": [r["march_rms"] for r in rows],
                        "frequency_hz": [r["march_frequency_hz"] for r in rows],
                        "label": "time marching, stiffness only (full model)",
                        "color": "C1",
                    })
    exp = {
        "jump_speed_m_s": reference_value("experiment_jump_speed_m_s"),
        "lowest_large_speed_m_s": reference_value("experiment_large_lco_lowest_speed_m_s"),
        "small_lco_speeds_m_s": reference_value("experiment_small_lco_speeds_m_s"),
    }
    (ROOT / "docs" / "data").mkdir(parents=True, exist_ok=True)
    (ROOT / "docs" / "data" / "branches.json").write_text(json.dumps(out, indent=1, default=float))
    save_branch_figure(ROOT / "docs" / "img" / "branches.png", figs, marches=marches,
                       experiment=exp)
    print("wrote docs/data/branches.json, docs/img/branches.png")


if __name__ == "__main__":
    main()
