"""Example: how the flutter speed of the paper case depends on the spanwise lattice.

Run:  python examples/flutter_convergence_spanwise.py
"""

from flagflutter.case import Case, case_with
from flagflutter.linear.flutter import run_flutter

for strips in (3, 5, 7, 10):
    case = case_with(Case(), **{"lattice.spanwise": strips})
    r = run_flutter(case, speed_range=(15.0, 45.0), points=16)
    print(f"{strips:3d} strips: U_f = {r.flutter_speed_m_s:7.3f} m/s, "
          f"f_f = {r.flutter_frequency_hz:6.3f} Hz")
