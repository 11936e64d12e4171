"""Limit-cycle branches of the paper's plate: is flutter a gentle onset or a jump?

Harmonic balance + continuation from the flutter (Hopf) point for the curvature-only and the
full cubic structure, on the full lattice model; prints the criticality and the branch, checks
one cycle against time marching, and draws the branches to branches.png.

Run:  python examples/lco_branches.py
"""

from __future__ import annotations

from flagflutter.case import Case
from flagflutter.cubic.branches import limit_cycle_at_speed, run_branches
from flagflutter.cubic.lco import run_lco
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model
from flagflutter.report.branch_figure import branch_dict, save_branch_figure


def main() -> None:
    case = Case()  # the paper's case; load_case("my_case.toml") for your own
    model = build_model(case)
    flutter = run_flutter(case, aero="full", model=model)
    branches = []
    for variant in ("stiffness", "full"):
        br = run_branches(case, aero="full", nonlinearity=variant, harmonics=5, model=model,
                          flutter=flutter, amplitude_max=0.15)
        branches.append(br)
        print(f"{variant}: Hopf at {br.hopf.speed_m_s:.3f} m/s, {br.hopf.frequency_hz:.3f} Hz, "
              f"{br.criticality} (l1 = {br.hopf.lyapunov_coefficient:+.1f} 1/s), "
              f"folds: {br.fold_speeds_m_s or 'none'}")
        for p in br.points[::4]:
            print(f"   U = {p.speed_m_s:7.3f} m/s  rms w/L = {p.rms_tip_w_over_l:.4f}  "
                  f"f = {p.frequency_hz:.3f} Hz  {'stable' if p.stable else 'unstable'}")
    u = 1.02 * flutter.flutter_speed_m_s
    cycle = limit_cycle_at_speed(branches[0], u, model=model)
    march = run_lco(case, aero="full", speed=u, nonlinearity="stiffness", duration=30.0,
                    model=model, flutter=flutter)
    print(f"at {u:.2f} m/s, stiffness only: harmonic balance rms w/L {cycle.rms_tip_w_over_l:.5f}"
          f", time marching {march.rms_tip_w_over_l:.5f}")
    save_branch_figure("branches.png", [branch_dict(b) for b in branches])
    print("wrote branches.png")


if __name__ == "__main__":
    main()
