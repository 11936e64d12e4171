"""First results of the 2D large-amplitude model (issue 8): decay, growth, limit cycle.

The exact plate in the 2D nonlinear vortex lattice (large_amplitude/march.py), the paper's
plate and support, 20 elements, forces at the vortices, prescribed wake; speeds relative to the
linear 2D flutter speed of the same lattice. Prints the r.m.s. and peak trailing-edge w/L in
2 s windows and the final frequency. About 7 minutes on one core.

Run:  python scripts/large_amplitude_2d.py [--ratio 1.2] [--duration 30] [--amplitude 0.05]
      [--structure exact|linear]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.large_amplitude.march2d import march_large_amplitude_2d
from flagflutter.linear.flutter import run_flutter
from flagflutter.post import dominant_frequency


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ratio", type=float, default=1.2)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--amplitude", type=float, default=0.05)
    ap.add_argument("--structure", choices=("exact", "linear"), default="exact")
    args = ap.parse_args()
    case = case_with(Case(), **{"lattice.chordwise": 20, "lattice.wake_rows": 400,
                                "model.aerodynamics": "2d", "lattice.force_sampling": "vortex"})
    fl = run_flutter(case, speed_range=(3.0, 40.0))
    u = args.ratio * fl.flutter_speed_m_s
    print(f"linear 2D flutter {fl.flutter_speed_m_s:.3f} m/s, {fl.flutter_frequency_hz:.2f} Hz; "
          f"march at {u:.3f} m/s")
    t0 = time.perf_counter()
    r = march_large_amplitude_2d(case, u, args.duration, initial_amplitude=args.amplitude,
                                 record_every=2, structure=args.structure)
    w, t = r.tip_w_over_l, r.t
    for end in np.arange(2.0, args.duration + 1e-9, 2.0):
        sel = (t > end - 2.0) & (t <= end)
        if not sel.any():
            break
        print(f"t {end - 2:4.0f}-{end:4.0f} s: rms {np.sqrt(np.mean(w[sel] ** 2)):.4f}  peak "
              f"{np.max(np.abs(w[sel])):.4f}  x_tip min {r.tip_x_over_l[sel].min():.4f}")
    last = t > t[-1] - 2.0
    print(f"last time {t[-1]:.3f} s, frequency {dominant_frequency(t[last], w[last]):.2f} Hz, "
          f"stopped: {r.stopped}, wall {time.perf_counter() - t0:.0f} s, coupling iterations <= "
          f"{r.coupling_iterations}")


if __name__ == "__main__":
    main()
