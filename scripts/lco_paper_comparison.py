"""LCO of the paper case against Section 4.2.2 (issue: nonlinear dynamics).

Runs, for the reduced-order model (Ra = 11) and the full model, at U = 30 m/s and at
U = 1.017 U_f of the same model (30 / 29.5): the four structural variants. Then probes the
subcritical character of the variants with inertia: below U_f, which initial amplitudes decay
and which grow. Writes docs/data/lco_comparison.json and prints a table.

Run:  python scripts/lco_paper_comparison.py   (about 5 minutes)
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from flagflutter.case import Case
from flagflutter.cubic.lco import run_lco
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model

PAPER = {"full": (0.052, 22.25), "stiffness": (0.065, 22.67)}  # rms w/L, Hz (Sect. 4.2.2)


def main() -> None:
    case = Case()
    model = build_model(case)
    rows = []
    for aero in ("rom", "full"):
        flutter = run_flutter(case, aero=aero, model=model, speed_range=(15.0, 45.0), points=16)
        for variant in ("stiffness", "full", "inertia", "none"):
            for label, kw in (("30 m/s", {"speed": 30.0}), ("1.017 U_f", {"speed_ratio": 1.017})):
                t0 = time.perf_counter()
                r = run_lco(case, aero=aero, nonlinearity=variant, duration=20.0, model=model,
                            flutter=flutter, **kw)
                row = {"aero": aero, "at": label, **r.to_dict(),
                       "seconds": round(time.perf_counter() - t0, 1)}
                rows.append(row)
                print(f"{aero:4s} {variant:9s} {label:10s} U={r.speed_m_s:6.2f} "
                      f"{r.outcome:13s} rms={r.rms_tip_w_over_l} f={r.frequency_hz} "
                      f"div={r.divergence}", flush=True)
    # subcritical probe: ROM, 0.97 U_f, growing initial amplitudes
    probe = []
    flutter = run_flutter(case, aero="rom", model=model, speed_range=(15.0, 45.0), points=16)
    for variant in ("full", "inertia", "stiffness"):
        for a0 in (0.01, 0.03, 0.06, 0.1, 0.2):
            r = run_lco(case, speed_ratio=0.97, nonlinearity=variant, duration=10.0,
                        initial_amplitude=a0, model=model, flutter=flutter)
            probe.append({"nonlinearity": variant, "initial_amplitude": a0, **r.to_dict()})
            print(f"probe 0.97 U_f {variant:9s} a0={a0:5.2f}: {r.outcome} "
                  f"rms={r.rms_tip_w_over_l} div={r.divergence}", flush=True)
    out = Path("docs/data/lco_comparison.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"paper": PAPER, "runs": rows, "subcritical_probe": probe},
                              indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
