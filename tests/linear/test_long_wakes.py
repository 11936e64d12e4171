"""Flutter on long wakes: the tracking keeps the structural branch among the wake's roots.

A wake of W rows adds W roots of det F(z) spaced 2 pi U / (W dx) in Im s; with hundreds to
thousands of rows they are finer than the branches' damping and their move between speeds,
and the tracking used to hand a branch over to a wake root ("no flutter" at 960 rows in 2D,
issue 16; at 4,000 rows the wake's line lies right of the flutter branch at the start speed and
the branch has no root of its own until it comes out of it). Coarse lattice (20 elements, 3
strips, 3 modes), 11 speeds around the known flutter speed. The dense verification is
switched off (``DENSE_CHECK_MAX = 0``): it is a check, not part of the answer, and at 1,000
rows it costs more than the whole tracking; without it a lost track cannot be rescued by the
dense fallback, so a lost track fails the test.
"""

from __future__ import annotations

import numpy as np
import pytest

import flagflutter.linear.flutter as flutter_module
from flagflutter.case import Case, case_with
from flagflutter.linear.eigen import SHARE_FOUND, newton_root, structural_share
from flagflutter.linear.factored import factored_system
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model

RANGE = {"2d": (8.0, 18.0), "3d": (20.0, 35.0)}
# U_f at 240 rows, relaxation 0.992 (measured: 2D 15.4929 m/s, 3D 27.8936 m/s)
REFERENCE = {"2d": 15.4929, "3d": 27.8936}
# Measured spread over W = 60-4000 and relaxation 0.992/1.0: 2D 15.493-15.576 m/s (0.5 %, the
# 60-row wake, 1.1 m, is 3 chords: its end still pulls; 240-4000 rows: 15.4929-15.4985), 3D
# 27.8936-27.8959 m/s (0.01 %: the finite span's trailing vortices make the far wake's
# downwash fall off faster). 1 % (2D) and 0.1 % (3D) hold that spread with margin; a branch
# handed to a wake root gives no flutter or a different branch (2D 13 -> none, issue 16), far
# outside.
TOL = {"2d": 0.01, "3d": 0.001}


def _case(aero: str, rows: int, relaxation: float) -> Case:
    return case_with(Case(), **{"model.aerodynamics": aero, "lattice.chordwise": 20,
                                "lattice.spanwise": 3, "lattice.wake_rows": rows,
                                "lattice.wake_relaxation": relaxation})


def _check(aero: str, rows: int, relaxation: float, monkeypatch) -> None:
    monkeypatch.setattr(flutter_module, "DENSE_CHECK_MAX", 0)
    case = _case(aero, rows, relaxation)
    r = run_flutter(case, speed_range=RANGE[aero], points=11)
    assert r.flutter_speed_m_s is not None, r.notes  # never "no flutter" where there is
    assert abs(r.flutter_speed_m_s - REFERENCE[aero]) <= TOL[aero] * REFERENCE[aero]
    # a structural branch, not a neutral wake mode: the tracked second bending branch
    # (coupled-mode flutter between the first two in-vacuo frequencies, 4.6 and 28.6 Hz)
    assert r.critical_branch == 1
    f1, f2 = r.natural_frequencies_hz[:2]
    assert f1 < r.flutter_frequency_hz < f2
    assert not any("stopped" in n for n in r.notes)
    # ... and its root is the plate's: structural share (about 1 for a branch, 0.004-0.07 for
    # a wake root at 4,000 rows; eigen.structural_share) above the search's threshold, 0.5
    sysf = factored_system(build_model(case), r.flutter_speed_m_s)
    root = newton_root(sysf, np.exp(2j * np.pi * r.flutter_frequency_hz * sysf.dt))
    assert abs(root.s.imag / (2 * np.pi) - r.flutter_frequency_hz) < 1e-6 * f2
    assert structural_share(sysf, root.z) >= SHARE_FOUND


FAST_CASES = [(a, w, rel) for a in ("2d", "3d") for w in (60, 240, 1000) for rel in (0.992, 1.0)]


@pytest.mark.parametrize(("aero", "rows", "relaxation"), FAST_CASES)
def test_flutter_speed_converges_with_wake_length(aero, rows, relaxation, monkeypatch):
    _check(aero, rows, relaxation, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize(("aero", "relaxation"), [("2d", 0.992), ("2d", 1.0), ("3d", 0.992),
                                                  ("3d", 1.0)])
def test_flutter_speed_at_4000_wake_rows(aero, relaxation, monkeypatch):
    """4,000 rows: at the start speed the wake's line lies right of the flutter branch (2D:
    Re s ~ -1 against -2.4 1/s at 8 m/s), the branch has no root of its own until it comes out
    of it and is found by search (wake_branches.py). Slow: 3-5 s each alone (measured), 16-70 s
    under load."""
    _check(aero, 4000, relaxation, monkeypatch)


def test_crossing_on_a_searched_root_is_bracketed_on_that_root():
    """A branch found by search at a speed above flutter is followed back in speed
    (wake_branches.bracket_back) to a stable root of the same continuation: the bracket must
    hold U_f (240 rows: 15.4929 m/s, measured above) and straddle Re s = 0, with the two
    roots a small continuation step apart (< 1 % of |s|), not two different roots."""
    from flagflutter.linear.wake_branches import bracket_back

    model = build_model(_case("2d", 240, 0.992))
    sys16 = factored_system(model, 16.0)
    root = newton_root(sys16, np.exp((0.5 + 149.93j) * sys16.dt))  # branch 2 at 16 m/s
    assert root.s.real > 0
    got = bracket_back(lambda u: factored_system(model, u), 15.0, 16.0, root.s,
                       wake_rows=240)
    assert got is not None
    u_a, s_a, u_b, s_b = got
    assert s_a.real < 0 <= s_b.real
    assert u_a <= REFERENCE["2d"] <= u_b
    assert abs(s_a - s_b) < 0.01 * abs(s_b)
