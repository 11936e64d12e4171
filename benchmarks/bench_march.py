"""Benchmark: wall-clock seconds per simulated second of the nonlinear time march.

Full model (Eq. 24, 360 symmetric aerodynamic states at the paper's lattice) and ROM
(Ra = 11), both nonlinearities, at U = 1.017 U_f, dt = dx / U. Reports the median of
``--repeat`` runs of ``--duration`` simulated seconds.

Run:  python benchmarks/bench_march.py [--duration 2] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from flagflutter.case import Case
from flagflutter.cubic.lco import run_lco
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    case = Case()
    model = build_model(case)
    out = {}
    for aero in ("full", "rom"):
        flutter = run_flutter(case, aero=aero, model=model, speed_range=(15.0, 45.0), points=16)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run_lco(case, aero=aero, speed_ratio=1.017, nonlinearity="stiffness",
                    duration=args.duration, model=model, flutter=flutter)
            times.append(time.perf_counter() - t0)
        out[f"{aero}_march_s_per_simulated_s"] = statistics.median(times) / args.duration
    print(json.dumps(out))


if __name__ == "__main__":
    main()
