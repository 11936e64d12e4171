"""Coupled discrete-time system (Eqs. 22-25): full model, ROM, symmetric and condensed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sla

from flagflutter.case import Case, case_with
from flagflutter.errors import InputError
from flagflutter.linear.eigen import dense_growth_rate, in_vacuo_guesses, newton_root
from flagflutter.linear.system import build_model

SMALL = {"lattice.chordwise": 16, "lattice.wake_rows": 11, "lattice.spanwise": 3}


@pytest.fixture(scope="module")
def small():
    return build_model(case_with(Case(), **SMALL))


def _structural(system, n_top=6):
    """The n_top eigenvalues of largest real part (the structural ones at moderate speed)."""
    s = system.continuous(system.eigenvalues())
    s = s[np.isfinite(s)]
    return np.sort_complex(s[np.argsort(-s.real)[:n_top]])


def test_rom_with_every_mode_is_the_full_model(small):
    # Eq. 25 with all aerodynamic eigenmodes is a similarity transform of Eq. 24: the
    # spectra must agree to the accuracy of the (non-normal) eigen-decomposition, ~1e-8.
    full = _structural(small.full(25.0))
    rom = _structural(small.rom(25.0, small.aero.size))
    np.testing.assert_allclose(rom, full, rtol=1e-8)


def test_rom_converges_with_the_number_of_modes(small):
    # More aerodynamic eigenmodes (with the static correction) can only approach the full
    # model; with a few it must already be close (the paper: Ra = 11 "virtually identical").
    full = _structural(small.full(25.0), 2)
    errs = [np.abs(_structural(small.rom(25.0, r), 2) - full).max() for r in (3, 11, 41)]
    assert errs[2] < errs[0]
    assert errs[1] / np.abs(full).max() < 0.02


def test_symmetric_subspace_is_exact():
    # The spanwise-uniform structure neither excites nor feels antisymmetric circulation, so
    # the structural eigenvalues must be identical with and without the reduction (round-off).
    case = case_with(Case(), **SMALL)
    model = build_model(case, symmetric=True)
    sym = model.full(20.0)
    full = build_model(case, symmetric=False).full(20.0)
    for z0 in in_vacuo_guesses(model.tensors.omega, 0.005, case.plate.time_scale, sym.dt):
        a = newton_root(sym, z0).z
        b = newton_root(full, z0).z
        assert abs(a - b) < 1e-11


@pytest.mark.parametrize(
    "changes",
    [SMALL, {**SMALL, "lattice.spanwise": 4, "lattice.wake_rows": 1},
     {**SMALL, "model.aerodynamics": "2d"}],
)
def test_condensed_transfer_equals_dense_pencil(changes):
    # Eliminating the wake analytically must reproduce F(z) of the dense pencil exactly
    # (same algebra, different order of operations: round-off only).
    model = build_model(case_with(Case(), **changes))
    for z in (0.93 + 0.21j, 0.4 - 0.3j):
        f_dense, df_dense = model.full(22.0).structural_matrix_and_derivative(z)
        f_cond, df_cond = model.condensed(22.0).structural_matrix_and_derivative(z)
        assert np.abs(f_cond - f_dense).max() < 1e-11 * np.abs(f_dense).max()
        assert np.abs(df_cond - df_dense).max() < 1e-11 * np.abs(df_dense).max()


def test_schur_resolvent_equals_lu(small):
    # The Schur-coordinate resolvent is an exact rewriting of (z A + B)^{-1}.
    sysu = small.full(30.0)
    plain = type(sysu)(**{**sysu.__dict__, "aero_schur": None})
    for z in (0.99 + 0.05j, 0.7 + 0.6j):
        a = sysu.structural_matrix_and_derivative(z)
        b = plain.structural_matrix_and_derivative(z)
        assert np.abs(a[0] - b[0]).max() < 1e-10 * np.abs(b[0]).max()
        assert np.abs(a[1] - b[1]).max() < 1e-10 * np.abs(b[1]).max()


def test_newton_roots_are_eigenvalues_of_the_pencil(small):
    # Each converged root of det F(z) must be an eigenvalue of the whole pencil (dense QR).
    sysu = small.full(28.0)
    z_all = sysu.eigenvalues()
    for z0 in in_vacuo_guesses(small.tensors.omega, 0.005, small.time_scale, sysu.dt):
        z = newton_root(sysu, z0).z
        assert np.min(np.abs(z_all - z)) < 1e-9


def test_vanishing_air_density_recovers_the_structure():
    # With rho -> 0 the aerodynamic forces vanish: the coupled roots are the in-vacuo Tustin
    # eigenvalues (the density enters only through rho U^2 L^3 / D; 1e-9 kg/m^3 leaves a
    # perturbation ~1e-9 relative).
    case = case_with(Case(), **{**SMALL, "flow.density": 1e-9})
    model = build_model(case)
    sysu = model.full(20.0)
    z0 = in_vacuo_guesses(model.tensors.omega, case.plate.damping_ratio, model.time_scale, sysu.dt)
    for z in z0:
        assert abs(newton_root(sysu, z).z - z) < 1e-7


def test_tustin_structure_frequency_warping():
    # The trapezoidal step maps s to z = (1 + s dt/2)/(1 - s dt/2); ln(z)/dt then equals
    # (2/dt) i atan(omega dt / 2) for an undamped mode: check the discrete D2, D1 reproduce it.
    case = case_with(Case(), **{**SMALL, "plate.damping_ratio": 0.0})
    model = build_model(case)
    speed = 10.0
    d2, d1 = model.structural_blocks(speed)
    z = np.linalg.eigvals(-np.linalg.solve(d2, d1))
    dt = model.time_step(speed)
    omega = model.tensors.omega / model.time_scale
    expect = 2.0 / dt * np.arctan(omega * dt / 2.0)
    got = np.sort(np.abs(np.angle(z[np.angle(z) > 0]))) / dt
    np.testing.assert_allclose(got, np.sort(expect), rtol=1e-10)
    np.testing.assert_allclose(np.abs(z), 1.0, atol=1e-12)  # undamped: on the unit circle


def test_dense_growth_rate_is_max_over_spectrum(small):
    # Against an independent spectrum: the QZ eigenvalues of the pencil (z L2 + L1) x = 0
    # (scipy), not those of the transition matrix that dense_growth_rate uses. The two agree
    # to the conditioning of the non-normal pencil: measured 1e-16 of the spectral radius in s
    # (|s| up to 1.8e4 1/s from the wake's z near 0), checked to 1e-10 of it.
    sysu = small.full(10.0)
    g, s = dense_growth_rate(sysu)
    l2, l1 = sysu.pencil()
    z = sla.eigvals(-l1, l2)
    z = z[np.isfinite(z) & (np.abs(z) > 0)]
    s_qz = np.log(z) / sysu.dt
    scale = np.max(np.abs(s_qz))
    assert g == pytest.approx(np.max(s_qz.real), abs=1e-10 * scale)
    # the returned eigenvalue attains it and is one of the pencil's: z = exp(s dt) makes
    # z L2 + L1 singular (smallest singular value at round-off of the largest)
    assert g == s.real
    assert np.min(np.abs(s_qz - s)) <= 1e-10 * scale
    sv = sla.svdvals(np.exp(s * sysu.dt) * l2 + l1)
    assert sv[-1] <= 1e-10 * sv[0]
    # every structural root found by Newton from the in-vacuo guesses is in that spectrum, at
    # or below the maximum; well below flutter every mode is damped
    z0 = in_vacuo_guesses(small.tensors.omega, small.case.plate.damping_ratio,
                          small.time_scale, sysu.dt)
    for root in (newton_root(sysu, zg) for zg in z0):
        s_root = np.log(root.z) / sysu.dt
        assert np.min(np.abs(s_qz - s_root)) <= 1e-10 * scale
        assert s_root.real <= g + 1e-10 * scale
    assert g < 0


def test_bad_speed_and_rom_size_raise_input_errors(small):
    with pytest.raises(InputError, match="speed"):
        small.full(-1.0)
    with pytest.raises(InputError, match="rom_modes"):
        small.rom(20.0, 0)
    with pytest.raises(InputError, match="aero"):
        small.system(20.0, aero="bogus")


def test_time_step_is_dx_over_u(small):
    assert small.time_step(20.0) == pytest.approx(small.lattice.dx / 20.0)
    assert small.lattice.dx == pytest.approx(0.37 / 16)
    assert math.isclose(small.dynamic_pressure_parameter(20.0),
                        1.225 * 400 * 0.27**3 / small.case.plate.bending_stiffness)
