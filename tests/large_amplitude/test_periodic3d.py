"""Periodic orbits of the 3D large-amplitude model by shooting (issue 15).

The stored orbit is the 30 m/s one of docs/data/large_amplitude_orbits3d.json (the paper's
plate on the 20 x 3 lattice, 20 wake rows; scripts/large_amplitude_orbits3d.py). The other
checks run on an 8 x 2 lattice (8 wake rows), where a march over a period costs ~0.1 s.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flagflutter.case import Case, case_with
from flagflutter.errors import InputError
from flagflutter.large_amplitude.periodic3d import (
    flow_map_3d,
    march_tip_history,
    periodic_orbit_3d,
    phase_state_3d,
    station_indices,
    wake_independence,
)
from flagflutter.large_amplitude.shooting import dense_monodromy, multipliers_of, shoot_dense
from flagflutter.large_amplitude.stepper3d import Stepper3D

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "docs" / "data" / "large_amplitude_orbits3d.json"
START = ROOT / "docs" / "data" / "large_amplitude_time_step_20x3.json"


def _case(n: int, m: int) -> Case:
    return case_with(Case(), **{"lattice.chordwise": n, "lattice.spanwise": m,
                                "lattice.wake_rows": n})


@pytest.fixture(scope="module")
def small() -> tuple[Stepper3D, object]:
    """8 x 2 lattice at 30 m/s, coupling tol 1e-11, 150 steps from the stored start."""
    st = Stepper3D(_case(8, 2), 30.0, tol=1e-11)
    start = json.loads(START.read_text())["start"]
    state = st.start(np.array(start["a"]), np.array(start["adot"]))
    _, state = march_tip_history(st, state, 150)
    return st, state


def test_station_indices_are_the_packed_stations_and_pack_round_trips(small) -> None:
    # the indices that periodic3d treats as stations hold the lattice's (x, z) stations, and
    # unpack(pack) is the identity on the packed vector (bitwise: a copy, no arithmetic)
    st, state = small
    x = st.pack(state)
    wake, body = station_indices(st)
    assert np.array_equal(x[wake], state.lattice.wake_corners[:, 0, ::2].ravel())
    assert np.array_equal(x[body], state.lattice.body_corners[:, 0, ::2].ravel())
    assert np.array_equal(st.pack(st.unpack(x)), x)


def test_flow_map_is_a_function_of_the_state(small) -> None:
    # a fresh coupling memory at every call: the same x gives the same end state bitwise,
    # whatever was marched in between (the difference Jacobian needs a deterministic map)
    st, state = small
    flow = flow_map_3d(st)
    x = st.pack(state)
    first = flow(x, 16 * st.dt, 16)
    flow(x + 1e-3 * st.scale(), 16 * st.dt, 16)
    assert np.array_equal(flow(x, 16 * st.dt, 16), first)


def test_period_map_ignores_the_body_stations_and_barely_sees_the_wake_stations(small) -> None:
    # the step never reads the body's stations (exactly zero change) and overwrites the wake's
    # within W = 8 steps (here 16 a "period"): their effect is only the velocities they induce
    # before that, measured 4.4e-5 against 2.6e-2 for the other components (perturbation 1e-3
    # of the scale; 8.6e-6 against 1.5e-2 over 32 steps); asserted below 1e-2 of the others'
    # (six times the measured ratio)
    st, state = small
    d = wake_independence(st, st.pack(state), 16 * st.dt, 16)
    assert d["body_stations"] == 0.0
    assert d["wake_stations"] < 1e-2 * d["others"]
    assert d["others"] > 1e-4  # the others do move the end state (the test can fail)


def test_bad_period_and_too_short_a_period_are_refused(small) -> None:
    st, state = small
    with pytest.raises(InputError, match="period"):
        periodic_orbit_3d(_case(8, 2), 30.0, state, -1.0)
    with pytest.raises(InputError, match="steps"):  # 4 steps shed 4 of the 8 wake rows
        periodic_orbit_3d(_case(8, 2), 30.0, state, 0.05, steps=4)


def test_phase_state_is_at_the_upward_crossing_of_p1(small) -> None:
    # the returned level is the nearer of the two around the upward p_1 = 0: |p_1| within half
    # a step's change of p_1 (0.6 for the change's variation from one step to the next)
    st, state = small
    s0, k = phase_state_3d(st, state)
    after = st.step(s0, st.coupling(s0))
    assert k > 0 and after.p[0] > s0.p[0]
    assert abs(s0.p[0]) < 0.6 * (after.p[0] - s0.p[0])


MU, OMEGA, B = 0.5, 2.0 * np.pi, 0.3  # Stuart-Landau with slaved coordinates (test_shooting)
RATES = 3.0 + np.arange(4)


def _rhs(z: np.ndarray) -> np.ndarray:
    x, y, s = z[0], z[1], z[2:]
    r2 = x * x + y * y
    w = OMEGA + B * r2
    return np.concatenate([[MU * x - w * y - r2 * x, w * x + MU * y - r2 * y],
                           -RATES * s + (r2 - MU)])


def _flow(z: np.ndarray, period: float, steps: int) -> np.ndarray:
    h = period / steps
    for _ in range(steps):
        k1 = _rhs(z)
        k2 = _rhs(z + 0.5 * h * k1)
        k3 = _rhs(z + 0.5 * h * k2)
        k4 = _rhs(z + h * k3)
        z = z + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return z


def test_dense_shooting_finds_the_stuart_landau_cycle() -> None:
    """r = sqrt(mu), T = 2 pi / (omega + b mu), multipliers 1, exp(-2 mu T), exp(-3 T): from
    20 % off in r and 5 % in T the dense Newton converges to 1e-10 (measured: two Jacobians,
    then the chord iteration contracting by 0.095 a step, 12 steps, 26 marches); r and T to
    the RK4 error (400 steps a period, ~1e-10; asserted 1e-8); the dense monodromy's
    multipliers to 1e-5 (differences of 1e-7)."""
    period = 2 * np.pi / (OMEGA + B * MU)
    x0 = np.concatenate([[1.2 * np.sqrt(MU), 0.0], np.full(RATES.size, 0.1)])
    scale = np.ones(x0.size)
    orbit = shoot_dense(_flow, x0, 1.05 * period, 400, scale=scale, phase_index=1, tol=1e-10,
                        fd_step=1e-7, max_newton=20)
    assert orbit.converged and orbit.residual < 1e-10
    assert abs(orbit.x[0] - np.sqrt(MU)) < 1e-8
    assert abs(orbit.period - period) < 1e-8 * period
    mono, _, _ = dense_monodromy(_flow, orbit.x, orbit.period, 400, scale=scale, fd_step=1e-7)
    flo = multipliers_of(mono, k=3)
    got = np.abs(flo["multipliers"])
    assert got[0] == pytest.approx(1.0, abs=1e-5)
    assert got[1] == pytest.approx(np.exp(-2 * MU * period), abs=1e-5)
    assert got[2] == pytest.approx(np.exp(-RATES[0] * period), abs=1e-5)
    assert flo["nearest_to_one"][1] < 1e-5 and flo["stable"]


def _stored() -> tuple[dict, Stepper3D, np.ndarray]:
    doc = json.loads(DATA.read_text())
    d = next(r for r in doc["results"] if r["speed_m_s"] == 30.0)
    st = Stepper3D(_case(20, 3), 30.0, tol=doc["meta"]["coupling_tol"])
    return d, st, np.array(d["orbit"]["x"])


def test_stored_orbit_is_a_fixed_point_of_one_period_s_march() -> None:
    """One march over the stored period (N steps of T / N, 20 x 3 lattice) returns to the
    stored state: scaled residual within 10 times the one found (another machine's
    round-off) and below the shooting's 1e-8 times 10; its trailing-edge r.m.s. is the stored
    one to 1e-9 (the same march)."""
    d, st, x = _stored()
    o = d["orbit"]
    flow = flow_map_3d(st)
    r = (flow(x, o["period_s"], o["steps_per_period"]) - x) / st.scale()
    assert np.max(np.abs(r)) < max(10 * o["residual"], 1e-9)
    assert np.max(np.abs(r)) < 1e-7
    w, _ = march_tip_history(st.with_dt(o["dt_s"]), st.unpack(x), o["steps_per_period"])
    assert float(np.sqrt(np.mean(w[:-1] ** 2))) == pytest.approx(o["rms_tip_w_over_l"],
                                                                  rel=1e-9)


@pytest.mark.slow
def test_shooting_finds_the_8x2_cycle_with_its_phase_multiplier() -> None:
    """On the 8 x 2 lattice at 30 m/s, from a 1 s march: the orbit converges (1e-8), a march of
    10 periods from it at its dt stays on it (r.m.s. of each period equal to 1e-6: a periodic
    solution, stable), the multiplier nearest 1 is within 1e-3 of it (the difference Jacobian's
    error) and the others inside the unit circle."""
    case = _case(8, 2)
    st = Stepper3D(case, 30.0, tol=1e-11)
    start = json.loads(START.read_text())["start"]
    state = st.start(np.array(start["a"]), np.array(start["adot"]))
    w, state = march_tip_history(st, state, int(round(1.0 / st.dt)))
    from flagflutter.large_amplitude.periodic2d import march_cycle_statistics
    cyc = march_cycle_statistics(np.arange(w.size) * st.dt, w, 10)
    orb = periodic_orbit_3d(case, 30.0, state, cyc["period_s"])
    assert orb.converged and orb.residual < 1e-8
    w, _ = march_tip_history(st.with_dt(orb.period_s / orb.steps), st.unpack(orb.x),
                             10 * orb.steps)
    rms = np.sqrt(np.mean(w[:-1].reshape(10, orb.steps) ** 2, axis=1))
    assert np.max(np.abs(rms / orb.rms_tip_w_over_l - 1.0)) < 1e-6
    assert orb.floquet["nearest_to_one"][1] < 1e-3
    assert orb.stable
