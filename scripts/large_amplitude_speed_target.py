"""Wall time per simulated second of the 3D large-amplitude model on the cycle (issue 14).

The issue's target: at most 5 s of wall time per simulated second for the exact plate +
nonlinear lattice on the paper's 60 x 5 lattice (60 wake rows, prescribed wake, 30 m/s), and
the same figures for the 20 x 3 lattice and the planar-lattice and linear-plate variants.

Every run starts from a state on the 30 m/s limit cycle (the spun-up start of
docs/data/large_amplitude_time_step[_20x3].json), is marched once for 0.02 s to load the
compiled kernels, then for ``--duration`` s (0.5 by default) with the wall clock and the
process CPU clock. Two settings per lattice: the default (dt = dx / U, tol = 1e-8, every wake
row) and the fast one whose limit cycle the convergence studies of
docs/large_amplitude_speed.md bound (60 x 5: k = 3, tol = 1e-4, lumped_wake = 8, the
corrections with frozen lattice operators; 20 x 3: k = 1, the rest the same: the cycle's
amplitude is first order in dt, +0.17 % per k on 60 x 5 and +0.7 % per k on 20 x 3). The
1-minute load average is recorded before and after each run: on the 2-core machine, a load
above 1 means the march shared its core. Results: docs/data/large_amplitude_speed_target.json.

Run:  python scripts/large_amplitude_speed_target.py          (about 1-2 minutes, quiet)
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from flagflutter.case import case_with, paper_case  # noqa: E402
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FAST = {"60x5": {"time_step_ratio": 3, "tol": 1e-4, "lumped_wake": 8, "frozen_geometry": True},
        "20x3": {"time_step_ratio": 1, "tol": 1e-4, "lumped_wake": 8, "frozen_geometry": True}}
VARIANTS = {"full": {}, "planar lattice": {"aerodynamics": "linear"},
            "linear plate": {"structure": "linear"}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--speed", type=float, default=30.0)
    args = ap.parse_args()
    out_path = ROOT / "docs" / "data" / "large_amplitude_speed_target.json"
    rows = []
    for lattice, fast in FAST.items():
        n, m = (int(v) for v in lattice.split("x"))
        case = case_with(paper_case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                          "lattice.wake_rows": n})
        suffix = "" if lattice == "60x5" else f"_{lattice}"
        start = json.loads((ROOT / "docs" / "data" /
                            f"large_amplitude_time_step{suffix}.json").read_text())["start"]
        a0, adot0 = np.array(start["a"]), np.array(start["adot"])
        for variant, vkw in VARIANTS.items():
            for setting, skw in (("default", {}), ("fast", fast)):
                kw = {**vkw, **skw}
                march_large_amplitude_3d(case, args.speed, 0.02, a0=a0, adot0=adot0, **kw)
                load0 = os.getloadavg()[0]
                wall, cpu = time.perf_counter(), time.process_time()
                r = march_large_amplitude_3d(case, args.speed, args.duration, a0=a0,
                                             adot0=adot0, **kw)
                wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
                steps = r.info["steps"]
                row = {"lattice": lattice, "variant": variant, "setting": setting,
                       "options": skw, "steps": steps, "dt_s": r.dt_s,
                       "ms_per_step": 1e3 * wall / steps, "cpu_ms_per_step": 1e3 * cpu / steps,
                       "s_per_simulated_s": wall / (steps * r.dt_s),
                       "cpu_s_per_simulated_s": cpu / (steps * r.dt_s),
                       "lattice_evaluations_per_step": r.info["lattice_evaluations"] / steps,
                       "frozen_evaluations_per_step": r.info["frozen_evaluations"] / steps,
                       "load_1min": [load0, os.getloadavg()[0]], "stopped": r.stopped}
                rows.append(row)
                print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v)
                                  for k, v in row.items()}), flush=True)
    out_path.write_text(json.dumps({"speed_m_s": args.speed, "duration_s": args.duration,
                                    "cpu_count": os.cpu_count(), "runs": rows}, indent=1)
                        + "\n")
    print(f"wrote {out_path}")


if __name__ == "__main__":
    main()
