"""The 3D large-amplitude model's Hopf point and branch (issue 15, item 2) on a small lattice
(8 x 2, 8 wake rows), where a march over a period costs ~0.05 s."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import Case, case_with
from flagflutter.errors import InputError
from flagflutter.large_amplitude.branch3d import Model3D, branch_3d, hopf_3d
from flagflutter.linear.flutter import run_flutter


@pytest.fixture(scope="module")
def model() -> Model3D:
    case = case_with(Case(), **{"lattice.chordwise": 8, "lattice.spanwise": 2,
                                "lattice.wake_rows": 8})
    return Model3D(case)


def test_hopf_point_at_the_lattice_step_is_the_linear_flutter_speed(model) -> None:
    """The march's step map linearised at the flat fixed point (dt = dx / U) is the linear
    discrete-time model of the same lattice (Eq. 24 with the same wake and relaxation), so
    its Hopf speed is ``run_flutter``'s: to 1e-4 m/s (the issue asks 0.01; measured 1e-8 m/s
    on 20 x 3, limited by brentq's xtol 1e-7 and the differences' 1e-6), the frequency to
    1e-6 relative. The direction has no p_1 and unit a_1."""
    lin = run_flutter(model.case, speed_range=(15.0, 40.0), points=11, tolerance=1e-7)
    h = hopf_3d(model, (lin.flutter_speed_m_s - 0.5, lin.flutter_speed_m_s + 0.5), xtol=1e-7)
    assert abs(h.speed_m_s - lin.flutter_speed_m_s) < 1e-4
    assert h.frequency_hz == pytest.approx(lin.flutter_frequency_hz, rel=1e-6)
    assert abs(h.direction[model.phase_index]) < 1e-12
    assert h.direction[model.amplitude_index] == pytest.approx(1.0)


@pytest.mark.slow
def test_branch_starts_supercritical_and_stable(model) -> None:
    """Two orbits from the Hopf point at N = round(T_h / dt_h): converged (scaled residual
    1e-8) above the Hopf speed (supercritical, as on 20 x 3 and 60 x 5), U - U_h in the
    ratio of a_1 squared (4) to the A^4 term (asserted 4 +- 0.4), stable, the phase
    multiplier within 1e-3 of 1 and the amplitude's multiplier inside the circle but near it
    (it tends to 1 at the Hopf point: asserted in (0.9, 1))."""
    lat = hopf_3d(model, (20.0, 40.0), xtol=1e-6)
    steps = int(round(1.0 / (lat.frequency_hz * lat.dt_s)))
    h = hopf_3d(model, (lat.speed_m_s - 1.0, lat.speed_m_s + 1.0), steps=steps,
                dt_guess=lat.dt_s, xtol=1e-7)
    br = branch_3d(model, h, [0.005, 0.01], subspace=16)
    assert len(br.points) == 2 and all(p.residual < 1e-8 for p in br.points)
    du = [p.speed_m_s - h.speed_m_s for p in br.points]
    assert du[0] > 0 and du[1] / du[0] == pytest.approx(4.0, abs=0.4)
    assert br.criticality == "supercritical"
    for p in br.points:
        assert p.stable
        near = p.multipliers[np.argmin(np.abs(p.multipliers - 1.0))]
        assert abs(near - 1.0) < 1e-3
        assert 0.9 < p.max_multiplier < 1.0


def test_bad_input_is_refused_by_name(model) -> None:
    """A time-step ratio, a coupling tolerance or a Hopf point without N refused by name."""
    with pytest.raises(InputError, match="time_step_ratio"):
        Model3D(model.case, time_step_ratio=0)
    with pytest.raises(InputError, match="coupling_tol"):
        Model3D(model.case, coupling_tol=1e-3)
    lat = hopf_3d(model, (20.0, 40.0), xtol=1e-3)
    with pytest.raises(InputError, match="hopf"):
        branch_3d(model, lat, [0.01])


@pytest.mark.slow
def test_curved_plate_steady_state_is_a_fixed_point_deflected_less_than_at_rest(model) -> None:
    """A plate curved at rest (first mode, trailing edge at w/L = 0.03 at rest) in the flow:
    the steady state found by Newton-Picard is a fixed point of one step (scaled residual
    below 1e-7, the acceptance of ``fixed_point``), and the steady load of the cambered plate
    (a flap up gives a down load) pushes the trailing edge back towards flat, 0 < w/L < 0.03
    (on 20 x 3 at 27.5 m/s: 0.0071). Without a defect the fixed point is the flat plate
    exactly."""
    e = np.zeros(model.n)
    e[0] = 1e-6
    rest = np.zeros(model.n)
    rest[0] = 0.03 / (float(model.base.tip(e)[1]) / 1e-6)
    curved = Model3D(model.case, rest=rest)
    assert curved.curved and not model.curved
    u = 25.0
    dt = curved.dx / u
    x = curved.fixed_point(u, dt)
    one = curved.flow(x, dt, 1, u)
    assert np.max(np.abs((one - x) / curved.scale(u))) < 1e-7
    tip = float(curved.base.tip(x[:curved.n])[1])
    assert 0.0 < tip < 0.03
    flat = model.fixed_point(u, dt)
    assert np.max(np.abs(flat[: 2 * model.n])) == 0.0
