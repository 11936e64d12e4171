"""Nonlinear time marching (Eqs. 22-25): exactness of the linear step, energy, growth rates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flagflutter import post
from flagflutter.case import Case, case_with
from flagflutter.cubic.march import march
from flagflutter.linear.eigen import newton_root
from flagflutter.linear.system import build_model
from flagflutter.structure.cubic_terms import Nonlinearity, NonlinearTerms


def test_linear_march_is_the_transition_recursion(model):
    # With the nonlinearity off, one march step must be x' = -L2^{-1} L1 x exactly (the same
    # linear system the flutter analysis diagonalises): round-off over 300 steps.
    system = model.rom(25.0, 11)
    rng = np.random.default_rng(3)
    a0 = rng.normal(size=system.n_aero) * 1e-3
    th0 = rng.normal(size=system.n_struct) * 1e-3
    steps = 300
    r = march(system, None, th0, steps * system.dt, time_scale=model.time_scale,
              tip_values=model.tensors.tip, aero0=a0)
    x = np.concatenate([a0, th0])
    t = system.transition()
    for _ in range(steps):
        x = t @ x
    np.testing.assert_allclose(r.theta, x[system.n_aero:], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(r.aero_state, x[: system.n_aero], rtol=1e-9, atol=1e-15)


def test_linear_growth_rate_equals_flutter_eigenvalue(model, rom_flutter):
    # Above U_f a small disturbance in the flutter mode grows at Re(s) of the critical branch
    # (the other branches decay). Fitted over 1-4 s from windows of 0.25 s: 2 % covers the
    # fit of a slightly modulated envelope.
    u = 1.04 * rom_flutter.flutter_speed_m_s
    system = model.rom(u, 11)
    th0 = 1e-5 * rom_flutter.mode_vector.real
    r = march(system, NonlinearTerms(model.tensors, Nonlinearity.NONE), th0, 4.0,
              time_scale=model.time_scale, tip_values=model.tensors.tip)
    s_guess = 1j * 2 * math.pi * rom_flutter.flutter_frequency_hz
    s = newton_root(system, np.exp(s_guess * system.dt)).s
    keep = r.t >= 1.0
    centres, wrms, _ = post.envelope_amplitudes(r.t[keep], r.tip[keep], 0.25)
    slope = np.polyfit(centres, np.log(wrms), 1)[0]
    assert s.real > 0
    assert slope == pytest.approx(s.real, rel=0.02)


@pytest.mark.parametrize("variant", list(Nonlinearity))
def test_undamped_structure_conserves_energy(variant):
    # Undamped, unforced: T + V is an invariant of the ODE. The implicit midpoint step keeps it
    # to O(h^2) without drift: its fluctuation must be small and fall ~4x when dt halves.
    case = case_with(Case(), **{"plate.damping_ratio": 0.0})
    model = build_model(case)
    nl = NonlinearTerms(model.tensors, variant)
    th0 = np.zeros(6)
    th0[3:] = [0.02, 0.03, 0.004]  # tip w/L ~ 0.1
    t = model.tensors

    def energy(dt):
        r = march(model.structure_only(dt), nl, th0, 0.5, time_scale=model.time_scale,
                  tip_values=t.tip)
        kin = 0.5 * np.einsum("ki,kij,kj->k", r.qdot, np.eye(3) + np.array(
            [nl.mass_increment(q) for q in r.q]), r.qdot)
        pot = 0.5 * np.sum(t.omega**2 * r.q**2, axis=1)
        if variant.stiffness:
            pot = pot + 0.25 * np.sum(r.q * t.stiffness_force(r.q), axis=1)
        e = kin + pot
        return (e.max() - e.min()) / e.mean()

    e1, e2 = energy(1 / 4096), energy(1 / 8192)
    if variant is Nonlinearity.NONE:
        assert e1 < 1e-12  # the trapezoidal rule conserves a quadratic energy exactly
    else:
        assert e1 < 5e-4
        assert e2 < e1 / 3.0


def test_divergence_is_reported_not_nan(model, rom_flutter):
    # The linear structure above flutter grows without bound: the march must stop and say
    # when, at what amplitude and why; the LCO result carries no NaN.
    import json

    from flagflutter.cubic.lco import run_lco

    r = run_lco(Case(), speed_ratio=1.1, nonlinearity="none", duration=10.0, model=model,
                flutter=rom_flutter)
    assert r.outcome == "diverged"
    assert r.divergence["time_s"] < 10.0
    assert abs(r.divergence["tip_w_over_l"]) > 1.0
    assert "exceeded" in r.divergence["cause"]
    json.dumps(r.to_dict(), allow_nan=False)


def test_rom_resampled_step(model):
    # dt = dx/U reproduces Eq. 25 exactly; a halved step (bilinear re-sampling of the aero
    # states, trapezoidal structure) keeps the structural eigenvalues within 1 %.
    u = 27.0
    base = model.rom(u, 11)
    same = model.rom(u, 11, dt=base.dt)
    for name in ("a2", "a1", "e2", "e1", "c2", "c1", "d2", "d1"):
        np.testing.assert_allclose(getattr(same, name), getattr(base, name), rtol=0, atol=0)
    half = model.rom(u, 11, dt=base.dt / 2)
    for z0 in (0.99 + 0.03j, 0.97 + 0.2j):
        s1 = newton_root(base, z0).s
        s2 = newton_root(half, np.exp(s1 * half.dt)).s
        assert abs(s2 - s1) < 0.01 * abs(s1)


def test_compiled_kernel_equals_python_fallback(model, monkeypatch):
    # The numba kernel and the same loop run as plain Python (with the plain-Python residual)
    # must give the same trajectory to round-off; and both equal the reference Stepper loop.
    from flagflutter.cubic import compiled
    from flagflutter.cubic import march as march_mod

    system = model.rom(29.0, 11)
    nl = NonlinearTerms(model.tensors, Nonlinearity.FULL)
    th0 = np.zeros(6)
    th0[3:] = [0.002, 0.01, 0.001]
    kw = dict(time_scale=model.time_scale, tip_values=model.tensors.tip)
    fast = march(system, nl, th0, 400 * system.dt, **kw)
    stepper = march_mod.Stepper(system, nl, model.time_scale)
    if compiled.HAVE_NUMBA:
        monkeypatch.setattr(compiled, "_residual", compiled._residual.py_func)
        monkeypatch.setattr(compiled, "_contract", compiled._contract.py_func)
        monkeypatch.setattr(compiled, "_solve_small", compiled._solve_small.py_func)
    slow = march_mod._march_compiled(stepper, th0, 400 * system.dt, model.tensors.tip, None,
                                     None, 1, 1.0, 0.0, None,
                                     kernel=compiled.march_loop_python)
    np.testing.assert_allclose(slow.q, fast.q, rtol=1e-10, atol=1e-14)
    a, th = np.zeros(system.n_aero), th0.copy()
    for _ in range(400):
        a, th, _it = stepper.step(a, th)
    np.testing.assert_allclose(fast.theta, th, rtol=1e-9, atol=1e-14)


def test_harmonic_forcing_kernel_equals_callable_forcing(model):
    # The compiled harmonic forcing (vector cos(omega t + phase)) must equal the general
    # callable forcing of the Python loop, sampled at the same half steps (round-off).
    system = model.structure_only(1 / 2048)
    nl = NonlinearTerms(model.tensors, Nonlinearity.FULL)
    vec, om, ph = 0.05 * model.tensors.tip, 2 * np.pi * 28.0, 0.3
    kw = dict(time_scale=model.time_scale, tip_values=model.tensors.tip, t0=0.5)
    slow = march(system, nl, np.zeros(6), 1.0, forcing=lambda t: vec * np.cos(om * t + ph), **kw)
    fast = march(system, nl, np.zeros(6), 1.0, harmonic=(vec, om, ph), **kw)
    np.testing.assert_allclose(fast.q, slow.q, rtol=1e-9, atol=1e-15)
    assert np.abs(fast.tip).max() > 1e-3  # the force did something
