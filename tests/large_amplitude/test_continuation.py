"""Continuation of periodic orbits from a Hopf point (issue 15, item 2) on normal forms whose
branch, fold and stability are closed-form."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.errors import InputError
from flagflutter.large_amplitude.continuation import (
    continue_orbits,
    criticality_fit,
    fold_speeds,
    hopf_point,
)

U0, OMEGA, B, RATE = 10.0, 2.0 * np.pi, 0.3, 3.0
# r' = r (mu + sigma r^2 - r^4), theta' = omega + b r^2, z' = -c z + r^2 with mu = U - U0
# (z slaved to the cycle, z = r^2 / c on it): sigma = +1 subcritical with a fold at
# r^2 = 1/2, mu = -1/4; sigma = -1 supercritical, mu = r^2 + r^4.


def _family(sigma: float, fast=()):
    """RK4 flow family of the normal form; ``fast``: more slaved coordinates w_j' = -c_j w_j +
    r^2 with these rates (their multipliers exp(-c_j T))."""
    rates = np.concatenate([[RATE], np.asarray(fast, dtype=float)])

    def rhs(z, mu):
        x, y, w = z[0], z[1], z[2:]
        r2 = x * x + y * y
        g = mu + sigma * r2 - r2 * r2
        om = OMEGA + B * r2
        return np.concatenate([[g * x - om * y, g * y + om * x], -rates * w + r2])

    def flow(z, period, steps, u):
        h, mu = period / steps, u - U0
        for _ in range(steps):
            k1 = rhs(z, mu)
            k2 = rhs(z + 0.5 * h * k1, mu)
            k3 = rhs(z + 0.5 * h * k2, mu)
            k4 = rhs(z + h * k3, mu)
            z = z + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return z

    return flow


def _branch(sigma: float, amplitudes):
    flow = _family(sigma)
    hopf = hopf_point(flow, lambda u, dt: np.zeros(3), bracket=(U0 - 0.3, U0 + 0.2),
                      scale=lambda u: np.ones(3), steps=200, phase_index=1,
                      amplitude_index=0, xtol=1e-9)
    return hopf, continue_orbits(flow, hopf, amplitudes, scale=np.ones(3), phase_index=1,
                                 amplitude_index=0, multipliers=3, tol=1e-10, fd_step=1e-7)


def test_hopf_point_of_the_step_map():
    """The fixed point's step map (RK4, 200 steps per period) has mu = R((mu_c + i omega) dt):
    |mu| = 1 at mu_c = O((omega dt)^6 / dt) ~ 1e-9, so U_h = U0 to 1e-7 (brentq's xtol 1e-9),
    f_h = omega / 2 pi to the RK4 phase error 1e-8 relative (asserted 1e-6); the direction
    has no phase component and 1 in the amplitude component."""
    hopf, _ = _branch(-1.0, [])
    assert hopf.speed_m_s == pytest.approx(U0, abs=1e-7)
    assert hopf.frequency_hz == pytest.approx(1.0, rel=1e-6)
    assert abs(hopf.multiplier) == pytest.approx(1.0, abs=1e-9)
    assert hopf.dt_s * 200 == pytest.approx(1.0, rel=1e-6)
    assert abs(hopf.direction[1]) < 1e-12 and hopf.direction[0] == pytest.approx(1.0)


def test_supercritical_branch():
    """sigma = -1: U = U0 + A^2 + A^4, T = 2 pi / (omega + b A^2), the non-trivial multiplier
    exp(T dg/dr r) = exp(-T (2 A^2 + 4 A^4)) (stable), z's exp(-c T). RK4 at 200 steps per
    period is accurate to ~1e-8: speeds asserted to 1e-6 m/s, multipliers to 1e-5 (their
    difference products' error, step 1e-7); criticality from the first three points, fitted
    with an A^4 term as the branch has: c2 = 1 to the RK4 error (measured 1.6e-8, asserted
    1e-5)."""
    amps = [0.05, 0.1, 0.2, 0.3, 0.45, 0.6]
    hopf, br = _branch(-1.0, amps)
    assert [p.amplitude for p in br.points] == amps
    for p in br.points:
        a2 = p.amplitude**2
        period = 2 * np.pi / (OMEGA + B * a2)
        assert p.speed_m_s == pytest.approx(U0 + a2 + a2 * a2, abs=1e-6)
        assert p.period_s == pytest.approx(period, rel=1e-6)
        rho = np.exp(-period * (2 * a2 + 4 * a2 * a2))
        assert p.stable and p.max_multiplier == pytest.approx(max(rho, np.exp(-RATE * period)),
                                                              abs=1e-5)
    assert br.criticality == "supercritical"
    assert br.speed_coefficient_m_s == pytest.approx(1.0, abs=1e-5)
    assert br.fold_speeds_m_s == []


def test_subcritical_branch_with_a_fold():
    """sigma = +1: U = U0 - A^2 + A^4, unstable below the fold (multiplier exp(T 2 A^2 (1 -
    2 A^2)) > 1), stable above it; the fold at A^2 = 1/2, U = U0 - 1/4: located from the
    sampled branch (points every 0.1 in A, the cubic through the four nearest) to 2e-4 m/s
    (the cubic's interpolation error of U(A) = -A^2 + A^4 over [0.6, 0.9]; measured 1.4e-5).
    Criticality: c2 = -1 (measured to 3e-8, asserted 1e-5)."""
    amps = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    hopf, br = _branch(1.0, amps)
    assert len(br.points) == len(amps)
    for p in br.points:
        a2 = p.amplitude**2
        assert p.speed_m_s == pytest.approx(U0 - a2 + a2 * a2, abs=1e-6)
        period = 2 * np.pi / (OMEGA + B * a2)
        rho = np.exp(period * 2 * a2 * (1 - 2 * a2))
        if abs(a2 - 0.5) > 0.05:
            assert p.stable == (a2 > 0.5)
        if rho > 1:
            assert p.max_multiplier == pytest.approx(rho, rel=1e-5)
    assert br.criticality == "subcritical"
    assert br.speed_coefficient_m_s == pytest.approx(-1.0, abs=1e-5)
    assert len(br.fold_speeds_m_s) == 1
    assert br.fold_speeds_m_s[0] == pytest.approx(U0 - 0.25, abs=2e-4)
    d = br.to_dict()
    for key in ("hopf_speed_m_s", "criticality", "fold_speeds_m_s", "branch"):
        assert key in d
    assert {"speed_m_s", "frequency_hz", "stable", "max_multiplier"} <= set(d["branch"][0])


FAST = 40.0 + np.arange(30.0)  # z_j' = -c_j z_j + r^2: multipliers exp(-c_j T) < 1e-17


def test_newton_picard_continuation_through_the_fold():
    """sigma = +1 with 30 fast coordinates, continued by Newton-Picard on a range of m = 6
    (the map's rank is 3): the same closed-form branch as the Krylov solver's (speeds to
    1e-6 m/s), the projected multipliers' stability on both sides of the fold, the fold at
    U0 - 1/4 to 2e-4 m/s and c2 = -1 to 1e-5 (the reasons as in the test above); and a
    solver that cannot take the 2D march's constraint refuses it by name."""
    flow = _family(1.0, FAST)  # a 33-dimensional state whose monodromy map has rank 3
    n = 2 + 1 + FAST.size
    hopf = hopf_point(flow, lambda u, dt: np.zeros(n), bracket=(U0 - 0.3, U0 + 0.2),
                      scale=lambda u: np.ones(n), steps=200, phase_index=1,
                      amplitude_index=0, xtol=1e-9)
    amps = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    br = continue_orbits(flow, hopf, amps, scale=np.ones(n), phase_index=1,
                         amplitude_index=0, multipliers=3, tol=1e-10, fd_step=1e-7,
                         solver="newton-picard", subspace=6)
    assert len(br.points) == len(amps)
    for p in br.points:
        a2 = p.amplitude**2
        assert p.speed_m_s == pytest.approx(U0 - a2 + a2 * a2, abs=1e-6)
        if abs(a2 - 0.5) > 0.05:
            assert p.stable == (a2 > 0.5)
    assert br.criticality == "subcritical"
    assert br.speed_coefficient_m_s == pytest.approx(-1.0, abs=1e-5)
    assert br.fold_speeds_m_s[0] == pytest.approx(U0 - 0.25, abs=2e-4)
    # N per orbit from (T, U): 200 steps below U0 - 0.1, 240 above (RK4 exact to 1e-8 with
    # either): the same closed-form speeds, each orbit at its own N, solved again where the
    # prediction's N was not the orbit's
    br2 = continue_orbits(flow, hopf, [0.3, 0.6, 0.9], scale=np.ones(n), phase_index=1,
                          amplitude_index=0, multipliers=3, tol=1e-10, fd_step=1e-7,
                          solver="newton-picard", subspace=6,
                          steps_of=lambda t, u: 200 if u < U0 - 0.1 else 240)
    for p in br2.points:
        a2 = p.amplitude**2
        assert p.speed_m_s == pytest.approx(U0 - a2 + a2 * a2, abs=1e-6)
        assert p.steps == (200 if p.speed_m_s < U0 - 0.1 else 240)
    assert {p.steps for p in br2.points} == {200, 240}
    with pytest.raises(InputError, match="steps_of"):
        continue_orbits(flow, hopf, amps, scale=np.ones(n), phase_index=1, amplitude_index=0,
                        steps_of=lambda t, u: 200)
    with pytest.raises(InputError, match="solver"):
        continue_orbits(flow, hopf, amps, scale=np.ones(n), phase_index=1, amplitude_index=0,
                        solver="newton-picard", slaved=[2])
    with pytest.raises(InputError, match="solver"):
        continue_orbits(flow, hopf, amps, scale=np.ones(n), phase_index=1, amplitude_index=0,
                        solver="picard")


def test_fit_helpers():
    """criticality_fit and fold_speeds on exact samples: U = 2 + 3 A^2 - A^4 (c2 = 3 exactly
    with three points or more) and U = -(A - 1)^2 (a fold at U = 0 from the cubic: exact)."""
    a = np.array([0.1, 0.2, 0.3])
    crit, c2, c4 = criticality_fit(a, 2 + 3 * a**2 - a**4, 2.0)
    assert crit == "supercritical" and c2 == pytest.approx(3.0, abs=1e-10)
    a = np.linspace(0, 2, 9)
    assert fold_speeds(a, -(a - 1) ** 2) == pytest.approx([0.0], abs=1e-12)


def _model_2d(rows: int):
    from flagflutter.case import Case, case_with
    from flagflutter.large_amplitude.branch2d import Model2D

    case = case_with(Case(), **{"lattice.chordwise": 20, "model.aerodynamics": "2d",
                                "lattice.force_sampling": "vortex"})
    return case, Model2D(case, rows)


def _linear_eigenvalues(case, speed: float, wake_rows: int) -> np.ndarray:
    import scipy.linalg as sl

    from flagflutter.case import case_with
    from flagflutter.linear.system import build_model

    c = case_with(case, **{"lattice.wake_rows": wake_rows, "lattice.wake_relaxation": 1e-9})
    l2, l1 = build_model(c).full(speed).pencil()
    z = sl.eigvals(-l1, l2)
    z = z[np.isfinite(z)]
    return z[np.argsort(-np.abs(z))]


def test_2d_step_map_is_the_linear_lattice():
    """The 2D march's step map linearised at the flat fixed point (20 panels, a wake of 30
    vortices, dt = dx / U, 9.2 m/s) has the eigenvalues of the linear discrete-time model
    (Eq. 24, 2D, forces at the vortices) with 31 wake rows and the last row's relaxation
    -> 0: its 8 leading ones to 1e-6 (measured 1.9e-7: the differences' error, step 1e-6,
    and the coupling's 1e-12). With 30 rows they differ by 5e-4: ``WakeOptions(rows=K)``
    induces like ``lattice.wake_rows = K + 1``. The wake positions are inert there (zero
    strength): left out of the Jacobian, the eigenvalues are the same."""
    from flagflutter.large_amplitude.continuation import step_eigenvalues

    case, m = _model_2d(30)
    u = 9.2
    dt = m.dx / u
    vals, _, _ = step_eigenvalues(m.flow, m.fixed_point(u, dt), u, dt, scale=m.scale(u),
                                  constrain=m.constrain, slaved=[m.far],
                                  inert=m.wake_positions)
    same = _linear_eigenvalues(case, u, 31)
    assert max(np.min(np.abs(same - v)) for v in vals[:8]) < 1e-6
    other = _linear_eigenvalues(case, u, 30)
    assert np.min(np.abs(other - vals[0])) > 1e-4


@pytest.mark.slow
def test_2d_hopf_point_is_the_linear_flutter_speed():
    """The march's own Hopf point at dt = dx / U (a wake of 30 vortices) against
    ``run_flutter`` of the same lattice (31 rows, relaxation -> 0; 7.15308 m/s): to 1e-4 m/s
    (measured 1.4e-5 with brentq's xtol 1e-7; the issue asks 0.01), frequency to 1e-5
    relative (measured 3e-8)."""
    from flagflutter.case import case_with
    from flagflutter.large_amplitude.branch2d import hopf_2d
    from flagflutter.linear.flutter import run_flutter

    case, m = _model_2d(30)
    lin = run_flutter(case_with(case, **{"lattice.wake_rows": 31,
                                         "lattice.wake_relaxation": 1e-9}),
                      speed_range=(6.0, 14.0), tolerance=1e-7)
    h = hopf_2d(m, (lin.flutter_speed_m_s - 0.03, lin.flutter_speed_m_s + 0.03), xtol=1e-7)
    assert abs(h.speed_m_s - lin.flutter_speed_m_s) < 1e-4
    assert h.frequency_hz == pytest.approx(lin.flutter_frequency_hz, rel=1e-5)


@pytest.mark.slow
def test_2d_branch_starts_supercritical():
    """The 2D march's branch from its Hopf point at N = 15 steps per period (a wake of 30
    vortices, 20 panels; N near T U / dx, the lattice's own step: a wake of fixed row count
    is K U dt long, so with 30 rows the onset moves with dt, measured ln|mu| -3.7e-4 per
    step at 7.1 m/s and N = 26 against -8.9e-5 at dx / U): two orbits at a_1 = 0.004 and
    0.008 converge (scaled residual 1e-8) above the Hopf speed, U - U_h in the ratio of the
    amplitudes squared (4) to the A^4 term (asserted 4 +- 0.4), the trailing-edge r.m.s.
    growing with a_1 (ratio measured 1.874: proportional only to leading order, the modes'
    mix changes with the amplitude; asserted 1.87 +- 0.05): supercritical, as the paper case
    with 200 rows (docs/large_amplitude_branches.md)."""
    from flagflutter.large_amplitude.branch2d import branch_2d, hopf_2d

    _, m = _model_2d(30)
    hopf = hopf_2d(m, (7.2, 7.45), steps=15, dt_guess=2.6e-3)
    br = branch_2d(m, hopf, [0.004, 0.008], floquet_every=0)
    assert len(br.points) == 2 and all(p.residual <= 1e-8 for p in br.points)
    du = [p.speed_m_s - hopf.speed_m_s for p in br.points]
    assert du[0] > 0 and du[1] / du[0] == pytest.approx(4.0, abs=0.4)
    r = [p.measures["rms_tip_w_over_l"] for p in br.points]
    assert r[1] / r[0] == pytest.approx(1.87, abs=0.05)
    assert br.criticality == "supercritical"


def test_hopf_search_follows_the_complex_pair_not_a_leading_real_eigenvalue():
    """Below the onset a real eigenvalue (the far wake's relaxation, 0.992) can lead the
    flutter pair in modulus; the Hopf search must take the complex pair (arg mu = 0 of the
    real one made the fixed-N iteration divide by zero on the criticality map at M* = 2),
    and a map with no complex eigenvalue is refused by name."""
    from flagflutter.large_amplitude.hopf_march import _leading

    vals = np.array([0.992 + 0j, 0.95 + 0.2j, 0.95 - 0.2j, 0.5 + 0j])
    assert _leading(vals) == 1
    with pytest.raises(InputError, match="bracket"):
        _leading(np.array([0.992 + 0j, 0.5 + 0j]))
