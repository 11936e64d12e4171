"""Harmonic balance: the equations against the time step, closed-form backbones, Hill's method."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipk

from flagflutter.case import Case, case_with
from flagflutter.cubic.continuation import solve_periodic
from flagflutter.cubic.floquet import hill_multipliers
from flagflutter.cubic.harmonic_balance import (
    FourierBasis,
    HarmonicBalance,
    _local_terms,
)
from flagflutter.linear.system import build_model
from flagflutter.structure.backbone import backbone_frequency_ratio
from flagflutter.structure.cubic_terms import Nonlinearity, NonlinearTerms
from flagflutter.structure.tensors import structural_tensors


@pytest.fixture(scope="module")
def tensors3():
    return structural_tensors(3)


@pytest.mark.parametrize("variant", ["stiffness", "inertia", "full"])
def test_local_terms_are_the_march_step_residual(tensors3, variant):
    """g and dg/dtheta' of the AFT samples = NonlinearTerms.step_residual (same formula, 1e-13)."""
    rng = np.random.default_rng(1)
    nl = NonlinearTerms(tensors3, variant)
    th1, th0, h = 0.1 * rng.normal(size=6), 0.1 * rng.normal(size=6), 0.01
    g, jac = nl.step_residual(th1, th0, h)
    q, v, dv = (th1[3:] + th0[3:]) / 2, (th1[:3] + th0[:3]) / 2, th1[:3] - th0[:3]
    loc = _local_terms(tensors3, Nonlinearity(variant), h, q[:, None], v[:, None], dv[:, None])
    jn = np.concatenate([0.5 * loc.dv + loc.ddv, 0.5 * loc.dq], axis=1)[:, :, 0]
    assert np.max(np.abs(loc.g[:, 0] - g)) < 1e-13
    assert np.max(np.abs(jn - jac)) < 1e-12


def test_nonlinear_jacobian_matches_finite_differences(tensors3):
    """Analytic AFT Jacobian = central differences (1e-6 relative: O(eps^2) truncation)."""
    rng = np.random.default_rng(2)
    hb = HarmonicBalance(tensors3, "full", 3, 0.12)
    c = 0.05 * rng.normal(size=(6, 7))
    _, jac = hb.nonlinear(c, 140.0, 2e-4)
    eps = 1e-6
    fd = np.zeros_like(jac)
    for k in range(6):
        for b in range(7):
            cp, cm = c.copy(), c.copy()
            cp[k, b] += eps
            cm[k, b] -= eps
            fd[:, :, k, b] = (hb.nonlinear(cp, 140.0, 2e-4)[0]
                              - hb.nonlinear(cm, 140.0, 2e-4)[0]) / (2 * eps)
    assert np.max(np.abs(jac - fd)) < 1e-6 * np.max(np.abs(jac))


def test_fourier_basis_round_trip():
    """Analysis inverts synthesis exactly (N > 2H) and the complex form is c - i s."""
    b = FourierBasis(4)
    c = np.random.default_rng(3).normal(size=b.size)
    assert np.allclose(b.analysis @ (b.synthesis @ c), c, atol=1e-14)
    x = b.complex_harmonics(c)
    assert x[1] == pytest.approx(c[1] - 1j * c[2])
    assert np.allclose(b.real_coefficients(x), c)


def _one_mode_structure(dt: float = 1e-6):
    """Undamped one-mode structure; dt = 1e-6 s puts the Tustin warping (omega dt)^2 / 12 at
    1e-10, the continuous limit."""
    case = case_with(Case(), model={"modes": 1}, plate={"damping_ratio": 0.0})
    model = build_model(case)
    return model, model.structure_only(dt)


def test_duffing_backbone_matches_the_elliptic_closed_form():
    """One mode, curvature only: q'' + W^2 q + K q^3 = 0, whose exact frequency is
    pi sqrt(W^2 + K A^2) / (2 K(m)), m = K A^2 / (2 (W^2 + K A^2)). HB with H = 9 reproduces
    it to 1e-8 relative at amplitudes where the cubic term shifts the frequency by up to 40 %
    (harmonics decay geometrically; the residual error is the Tustin step, ~1e-10)."""
    model, system = _one_mode_structure()
    t = model.tensors
    w2, k = float(t.omega[0]) ** 2, float(t.stiffness[0, 0, 0, 0])
    hb = HarmonicBalance(t, "stiffness", 9, model.time_scale)
    for a1 in (0.05, 0.2, 0.4):
        c0 = np.zeros((2, hb.basis.size))
        c0[1, 1] = a1
        om0 = math.sqrt(w2) / model.time_scale
        c0[0, 2] = -om0 * model.time_scale * a1  # qdot = dq/d(t/tau)
        c, om = solve_periodic(hb, system, c0, om0, amplitude_index=(1, 1))
        amp = float(np.sum(c[1, 1::2]) + c[1, 0])  # q(phi = 0): the cosine series' maximum
        m = k * amp**2 / (2 * (w2 + k * amp**2))
        exact = math.pi * math.sqrt(w2 + k * amp**2) / (2 * ellipk(m)) / model.time_scale
        assert om == pytest.approx(exact, rel=1e-8)


@pytest.mark.parametrize("variant", ["stiffness", "inertia", "full"])
def test_one_harmonic_reproduces_the_single_mode_backbone(variant):
    """H = 1 on one mode is the first-harmonic backbone of structure.backbone
    (sqrt((1 + 3 K a^2 / 4 W^2) / (1 + M a^2 / 2))), inertia terms included, to 1e-8."""
    model, system = _one_mode_structure()
    t = model.tensors
    hb = HarmonicBalance(t, variant, 1, model.time_scale)
    om0 = float(t.omega[0]) / model.time_scale
    for a in (0.05, 0.15):
        c0 = np.zeros((2, 3))
        c0[1, 1] = a
        c0[0, 2] = -float(t.omega[0]) * a
        _, om = solve_periodic(hb, system, c0, om0, amplitude_index=(1, 1))
        v = Nonlinearity(variant)
        ratio = backbone_frequency_ratio(t, 1, a * t.tip[0], stiffness=v.stiffness,
                                         inertia=v.inertia)
        assert om / om0 == pytest.approx(float(ratio), rel=1e-8)


def test_hill_phase_multiplier_is_one_on_a_cycle_of_the_structure():
    """On a conservative cycle every multiplier lies on the unit circle and the phase one is 1.
    Conservative: phase and amplitude multipliers form a Jordan block at 1, whose eigenvalues
    are sensitive as sqrt(eps): tolerance 1e-6 (dt = 1e-4 s, 1,700 steps a period)."""
    model, system = _one_mode_structure(1e-4)
    hb = HarmonicBalance(model.tensors, "full", 5, model.time_scale)
    c0 = np.zeros((2, hb.basis.size))
    c0[1, 1] = 0.1
    om0 = float(model.tensors.omega[0]) / model.time_scale
    c, om = solve_periodic(hb, system, c0, om0, amplitude_index=(1, 1))
    rho, _, triv = hill_multipliers(hb, c, om, system)
    assert abs(rho[triv] - 1) < 1e-6
    assert np.max(np.abs(np.abs(rho) - 1)) < 1e-6
