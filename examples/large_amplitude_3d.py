"""The large-amplitude model in Python: one speed, then which nonlinearity bounds the cycle.

The geometrically exact plate in the 3D vortex lattice that follows it (issue 8,
docs/large_amplitude.md), on a coarse lattice so that it runs in about a minute: a march at
31 m/s from a small deflection to its limit cycle, and the same speed with the paper's
linearised coupling (Eqs. 5 and 23: vertical loads) for comparison.

Run:  python examples/large_amplitude_3d.py
"""

import numpy as np

from flagflutter.case import Case, case_with
from flagflutter.large_amplitude.march import march_large_amplitude
from flagflutter.linear.flutter import run_flutter

case = case_with(Case(), **{"lattice.chordwise": 20, "lattice.spanwise": 3,
                            "lattice.wake_rows": 20})
uf = run_flutter(case).flutter_speed_m_s
print(f"linear flutter speed of this lattice: {uf:.2f} m/s")

for label, options in [("exact plate, lattice on the deformed plate", {}),
                       ("exact plate, planar lattice, paper's coupling",
                        dict(aerodynamics="linear", interface="paper"))]:
    run = march_large_amplitude(case, 31.0, 1.5, initial_amplitude=0.05, **options)
    last = run.t > run.t[-1] - 0.5
    w = run.tip_w_over_l[last]
    print(f"{label}: r.m.s. trailing-edge w/L {np.std(w):.3f}, peak {np.max(np.abs(w)):.3f} "
          f"over the last 0.5 s ({run.info['cost_per_step_s'] * 1e3:.1f} ms per step)")
