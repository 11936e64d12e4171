"""The 3D large-amplitude march (issue 8): exact plate + nonlinear vortex-ring lattice.

Checks: at small amplitude every variant (either nonlinearity on or off) is the paper's linear
discrete-time model (Eq. 24, the package's full-model march) with the same lattice, so it has
the same flutter speed; in vacuum without damping the coupled step is the exact plate's
symplectic integrator (bounded energy error).
"""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.aero.nonlinear.rings3d import Wake3DOptions
from flagflutter.case import Case, case_with
from flagflutter.cubic.lco import run_lco
from flagflutter.errors import InputError
from flagflutter.large_amplitude.march import march_large_amplitude
from flagflutter.large_amplitude.march3d import march_large_amplitude_3d
from flagflutter.linear.flutter import run_flutter
from flagflutter.structure.elastica.plate import elastica

SMALL = {"lattice.chordwise": 12, "lattice.spanwise": 2, "lattice.wake_rows": 12}


@pytest.fixture(scope="module")
def small_case() -> Case:
    return case_with(Case(), **SMALL)


@pytest.fixture(scope="module")
def linear_reference(small_case):
    return run_lco(small_case, speed=25.0, aero="full", nonlinearity="none", duration=0.08,
                   initial_amplitude=1e-6)


@pytest.mark.parametrize("structure", ["exact", "linear"])
@pytest.mark.parametrize("aerodynamics", ["nonlinear", "linear"])
def test_small_amplitude_is_the_linear_discrete_model(small_case, linear_reference,
                                                      structure, aerodynamics) -> None:
    h = linear_reference.history
    run = march_large_amplitude(small_case, 25.0, 0.08, structure=structure,
                                aerodynamics=aerodynamics, a0=h.q[0], adot0=h.qdot[0],
                                tol=1e-11)
    assert run.stopped is None
    assert run.t.shape == h.t.shape
    # same lattice (rings = cumulative horseshoes), same midpoint rule; what is left is
    # O(amplitude^2) = 1e-12 geometry and the coupling tolerance: measured 3-6e-12
    assert np.max(np.abs(run.a - h.q)) <= 1e-9 * np.max(np.abs(h.q))
    assert np.max(np.abs(run.tip_w_over_l - h.tip)) <= 1e-9 * np.max(np.abs(h.tip))


def test_flutter_speed_is_the_linear_models(small_case) -> None:
    uf = run_flutter(small_case).flutter_speed_m_s
    env = {}
    for ratio in (0.96, 1.04):
        run = march_large_amplitude_3d(small_case, ratio * uf, 0.4, initial_amplitude=1e-5)
        w, t = run.tip_w_over_l, run.t
        env[ratio] = (np.max(np.abs(w[t > 0.3])), np.max(np.abs(w[(t > 0.1) & (t <= 0.2)])))
    # +-4 % of U_f: the growth rate of the flutter branch is a few 1/s, so over 0.2 s the
    # envelope changes by >~ 10 % either way (measured: decays below, grows above)
    assert env[0.96][0] < 0.95 * env[0.96][1]
    assert env[1.04][0] > 1.05 * env[1.04][1]


def test_in_vacuum_the_coupled_step_is_the_symplectic_plate() -> None:
    case = case_with(Case(), **SMALL, **{"flow.density": 1e-12, "plate.damping_ratio": 0.0})
    model = elastica(case.model.modes)
    energies = []
    for speed in (20.0, 40.0):  # halves dt
        run = march_large_amplitude_3d(case, speed, 0.06, initial_amplitude=0.4)
        e = np.array([sum(model.energy(a, v)) for a, v in zip(run.a, run.adot, strict=True)])
        energies.append(np.max(np.abs(e - e[0])) / e[0])
    # implicit midpoint: bounded O(dt^2) energy error, no drift (w_tip = 0.4 L, 20 m/s:
    # dt = 1.5e-3 s); halving dt divides it by ~4 (measured 1.38e-6 -> 3.5e-7)
    assert energies[0] < 1e-5
    assert energies[1] < 0.3 * energies[0]


def test_bad_input_names_the_field(small_case) -> None:
    with pytest.raises(InputError, match="speed"):
        march_large_amplitude_3d(small_case, -1.0, 0.1)
    with pytest.raises(InputError, match="aerodynamics"):
        march_large_amplitude(small_case, 20.0, 0.1, aerodynamics="potential")
    with pytest.raises(InputError, match="a0"):
        march_large_amplitude_3d(small_case, 20.0, 0.1, a0=np.zeros(7))
    with pytest.raises(InputError, match="interface"):
        march_large_amplitude_3d(small_case, 20.0, 0.1, interface="paper")
    two_d = case_with(small_case, **{"model.aerodynamics": "2d"})
    with pytest.raises(InputError, match="aerodynamics"):
        march_large_amplitude(two_d, 20.0, 0.1, aerodynamics="linear")
    for bad in (1.5, 0, 12, True):  # an integer in [1, 20], below lattice.wake_rows = 12
        with pytest.raises(InputError, match="time_step_ratio"):
            march_large_amplitude_3d(small_case, 20.0, 0.1, time_step_ratio=bad)
    for bad in (-1, 2.5, True):
        with pytest.raises(InputError, match="lumped_wake: must be an integer >= 0"):
            march_large_amplitude_3d(small_case, 20.0, 0.1, lumped_wake=bad)
    with pytest.raises(InputError, match="lumped_wake: needs a prescribed wake"):
        march_large_amplitude_3d(small_case, 20.0, 0.1, lumped_wake=4,
                                 wake=Wake3DOptions(free=True))
    for name, value in (("time_step_ratio", 2), ("lumped_wake", 4),  # 3D options in 2D
                        ("rest_shape", np.array([0.1, 0.0, 0.0]))):
        with pytest.raises(InputError, match=f"{name}: only in the 3D"):
            march_large_amplitude(two_d, 20.0, 0.1, **{name: value})


def test_longer_time_step_is_close_to_the_paper_lattice(small_case) -> None:
    # issue 14: dt = 2 dx / U (two wake rows shed a step) against the paper's dt = dx / U,
    # exact plate + nonlinear lattice from w_tip = 0.2 L at 28 m/s on this coarse lattice
    # (dt = 2.2 ms at k = 2): the same motion within
    # the coarser step's time error (measured 3.5 % of the peak |w| over 0.05 s, a transient
    # with the higher modes in it, their phase error second order in dt; bound 5 %). Half the
    # steps; 2.0 is accepted as the integer 2.
    one = march_large_amplitude_3d(small_case, 28.0, 0.05, initial_amplitude=0.2)
    two = march_large_amplitude_3d(small_case, 28.0, 0.05, initial_amplitude=0.2,
                                   time_step_ratio=2.0)
    assert two.dt_s == pytest.approx(2.0 * one.dt_s, rel=1e-12)
    assert abs(two.info["steps"] - one.info["steps"] / 2) <= 1  # rounded to whole steps
    w_one = np.interp(two.t, one.t, one.tip_w_over_l)
    err = np.max(np.abs(two.tip_w_over_l - w_one)) / np.max(np.abs(w_one))
    assert err < 0.05


def test_lumped_far_wake_is_a_small_change_and_off_when_every_row_is_kept(small_case) -> None:
    # issue 14: the far wake in rings doubling in length after every N rows. Kept rows >= the
    # wake's: the march is bitwise the unlumped one (the option reaches the lattice and
    # changes nothing else); N = 2 on this 12-row wake, from w_tip = 0.2 L at 28 m/s over
    # 0.1 s: the trailing-edge history within 0.5 % of its peak (measured 0.087 %; N = 4:
    # 0.017 %, the error falling with N)
    one = march_large_amplitude_3d(small_case, 28.0, 0.1, initial_amplitude=0.2)
    same = march_large_amplitude_3d(small_case, 28.0, 0.1, initial_amplitude=0.2,
                                    lumped_wake=100)
    assert np.array_equal(same.tip_w_over_l, one.tip_w_over_l)
    errors = []
    for keep in (2, 4):
        run = march_large_amplitude_3d(small_case, 28.0, 0.1, initial_amplitude=0.2,
                                       lumped_wake=keep)
        errors.append(np.max(np.abs(run.tip_w_over_l - one.tip_w_over_l))
                      / np.max(np.abs(one.tip_w_over_l)))
    assert 0.0 < errors[1] < errors[0] < 5e-3


def test_frozen_geometry_corrections_cost_one_lattice_step_and_move_little(small_case) -> None:
    # issue 14, lever 19: the coupling's corrections reuse the step's first lattice operators.
    # From w_tip = 0.2 L at 28 m/s, k = 2, over 0.1 s (45 steps): one full lattice step a step
    # (no Jacobian refresh in 45 steps; the corrections are the frozen ones), and the
    # trailing-edge history within 1e-3 of its peak of the exact corrections' (measured
    # 2.7e-5 at tol = 1e-6 and 1e-8 alike: the geometry's lag behind a correction, not the
    # tolerance). The planar lattice has nothing to freeze: bitwise the same march.
    kw = dict(initial_amplitude=0.2, time_step_ratio=2, tol=1e-6)
    exact = march_large_amplitude_3d(small_case, 28.0, 0.1, **kw)
    frozen = march_large_amplitude_3d(small_case, 28.0, 0.1, frozen_geometry=True, **kw)
    assert frozen.info["lattice_evaluations"] == frozen.info["steps"] == 45
    assert frozen.info["frozen_evaluations"] > frozen.info["steps"]  # the corrections
    assert exact.info["lattice_evaluations"] > 2 * exact.info["steps"]
    peak = np.max(np.abs(exact.tip_w_over_l))
    assert 0.0 < np.max(np.abs(frozen.tip_w_over_l - exact.tip_w_over_l)) / peak < 1e-3
    kw = dict(initial_amplitude=0.2, aerodynamics="linear")
    planar = march_large_amplitude_3d(small_case, 28.0, 0.03, **kw)
    same = march_large_amplitude_3d(small_case, 28.0, 0.03, frozen_geometry=True, **kw)
    assert np.array_equal(planar.tip_w_over_l, same.tip_w_over_l)
    assert same.info["frozen_evaluations"] == 0


@pytest.mark.parametrize("interface", ["paper", "paper-loads", "paper-downwash"])
def test_paper_interface_differs_only_at_third_order(small_case, linear_reference,
                                                     interface) -> None:
    h = linear_reference.history
    run = march_large_amplitude_3d(small_case, 25.0, 0.08, aerodynamics="linear",
                                   interface=interface, a0=h.q[0], adot0=h.qdot[0], tol=1e-11)
    # Eqs. 5 and 23 on the exact plate: the same linear model at 1e-6 amplitude
    assert np.max(np.abs(run.a - h.q)) <= 1e-9 * np.max(np.abs(h.q))


def test_generalised_force_is_the_virtual_work_of_the_panel_forces(small_case) -> None:
    from flagflutter.large_amplitude.march3d import Plate3D

    model = elastica(small_case.model.modes)
    plate = Plate3D(small_case, model)
    rng = np.random.default_rng(1)
    a = np.array([0.8, -0.3, 0.1])  # w_tip ~ 0.4 L: far from small slopes
    n = small_case.lattice.chordwise
    fv, fc = rng.standard_normal((n, 2)), rng.standard_normal((n, 2))
    stiff = small_case.plate.bending_stiffness
    q = plate.generalised_force(a, fv, fc, stiff)

    def work(x):  # work of the fixed forces through the exact positions (m x N)
        body = plate.body(x, np.zeros(3), 1.0)
        return float(np.sum(fv * body.stations[:-1]) + np.sum(fc * body.colloc))

    fd = np.array([(work(a + 1e-6 * e) - work(a - 1e-6 * e)) / 2e-6 for e in np.eye(3)])
    scale = small_case.plate.length / (stiff * small_case.plate.width)  # Q in D b / L^2 per L
    # Q_i = sum F . dr/da_i: central differences of the work, O(1e-12) truncation
    assert np.allclose(q, scale * fd, rtol=1e-7, atol=1e-9 * np.max(np.abs(q)))


def test_a_curved_plate_at_rest_in_still_air_stays_at_its_rest_shape(small_case) -> None:
    case = case_with(small_case, **{"flow.density": 1e-12})
    rest = np.array([0.3, -0.05, 0.01])
    run = march_large_amplitude_3d(case, 20.0, 0.03, rest_shape=rest, a0=rest)
    # the stress-free shape is an equilibrium: nothing moves (round-off of the Newton step)
    assert np.max(np.abs(run.a - rest)) <= 1e-12
    with pytest.raises(InputError, match="rest_shape"):
        march_large_amplitude_3d(case, 20.0, 0.01, rest_shape=np.zeros(2))


def test_linear_plate_planar_lattice_paper_coupling_is_eq24_at_any_amplitude(small_case) -> None:
    ref = run_lco(small_case, speed=25.0, aero="full", nonlinearity="none", duration=0.05,
                  initial_amplitude=0.3).history
    run = march_large_amplitude_3d(small_case, 25.0, 0.05, structure="linear",
                                   aerodynamics="linear", interface="paper", a0=ref.q[0],
                                   adot0=ref.qdot[0], tol=1e-12)
    # every part linear (modal plate, planar lattice, Eqs. 5 and 23): the paper's linear
    # model itself, at w_tip = 0.3 L as at 1e-6 (measured ~1e-12)
    assert np.max(np.abs(run.a - ref.q)) <= 1e-9 * np.max(np.abs(ref.q))


@pytest.mark.parametrize("density", [12.0, 60.0])  # mass ratio M* = 2.9 and 14.6
def test_light_plates_converge_and_match_the_linear_model(density) -> None:
    case = case_with(Case(), **SMALL, **{"flow.density": density})
    ref = run_lco(case, speed=5.0, aero="full", nonlinearity="none", duration=0.3,
                  initial_amplitude=1e-6).history
    run = march_large_amplitude_3d(case, 5.0, 0.3, a0=ref.q[0], adot0=ref.qdot[0], tol=1e-11)
    # the added mass (up to 15 times the plate's) is inside the Newton matrix, so the
    # monolithic step converges (measured at most 6 corrections, about 2 per step) and
    # stays the linear model's step (measured 2-3e-11)
    assert run.stopped is None
    assert run.coupling_iterations <= 10
    assert np.max(np.abs(run.a - ref.q)) <= 1e-9 * np.max(np.abs(ref.q))
    big = march_large_amplitude_3d(case, 5.0, 0.3, initial_amplitude=0.2)
    assert big.stopped is None and big.coupling_iterations <= 10
