"""Galerkin tensors: weak vs strong forms, gradient of V, Lagrange's equations from T, energy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flagflutter.structure import (
    StructuralTensors,
    assemble_tensors,
    composite_gauss_legendre,
    mode_shapes,
    structural_tensors,
)

N_MODES = 5
# An independent rule (different panel count and order) for the field-level references, so
# that agreement is not an artefact of sharing quadrature nodes with the tensor assembly.
REF_QUAD = composite_gauss_legendre(90, 12)


def _random_states(n: int, count: int, scale: float, seed: int) -> np.ndarray:
    """Random modal vectors with amplitude falling like 1/i (a plausible response shape)."""
    rng = np.random.default_rng(seed)
    return scale * rng.standard_normal((count, n)) / np.arange(1, n + 1)


def _field(n: int, k: int) -> np.ndarray:
    return mode_shapes(n, REF_QUAD.nodes, k)


def _potential_from_field(q: np.ndarray) -> float:
    """V / (D/L) = 1/2 int w''^2 (1 + w'^2) dx evaluated directly (Eq. 11)."""
    n = q.size
    w1, w2 = q @ _field(n, 1), q @ _field(n, 2)
    return float(0.5 * REF_QUAD.integrate(w2**2 * (1.0 + w1**2)))


def _kinetic_from_field(q: np.ndarray, qd: np.ndarray) -> float:
    """T / (D/L) = 1/2 int (u_t^2 + w_t^2), u = -1/2 int_0^x w'^2, evaluated directly."""
    n = q.size
    phi, d1 = _field(n, 0), _field(n, 1)
    u_t = -REF_QUAD.cumulative((q @ d1) * (qd @ d1))
    return float(0.5 * REF_QUAD.integrate(u_t**2 + (qd @ phi) ** 2))


@pytest.fixture(scope="module")
def tensors() -> StructuralTensors:
    return structural_tensors(N_MODES)


def test_literature_values_first_mode(tensors: StructuralTensors) -> None:
    # Crespo da Silva & Glynn (1978), inextensible cantilever, first mode (unit-mean-square
    # modes): curvature coefficient 40.44 and inertia coefficient 4.597, printed to four
    # significant figures. Compared at that precision: within half a unit of the last digit.
    assert abs(tensors.stiffness[0, 0, 0, 0] - 40.44) <= 0.005
    assert abs(tensors.inertia[0, 0, 0, 0] - 4.597) <= 0.0005


def test_first_mode_coefficients_regression_pin(tensors: StructuralTensors) -> None:
    # Regression pin of our own computed values (not a literature value): 40.44066345 and
    # 4.596772501, the same to 1e-15 for 1 to 8 modes. The literature's four figures cannot see
    # a quadrature or normalisation error below 1e-4; the default rule is accurate to ~1e-13,
    # so 1e-9 fails on any such change. An independent rule (REF_QUAD: other panels and
    # order) must give the same numbers, so the pin is not an artefact of one rule.
    assert tensors.stiffness[0, 0, 0, 0] == pytest.approx(40.44066345, rel=1e-9)
    assert tensors.inertia[0, 0, 0, 0] == pytest.approx(4.596772501, rel=1e-9)
    ref = assemble_tensors(1, REF_QUAD)
    assert ref.stiffness[0, 0, 0, 0] == pytest.approx(tensors.stiffness[0, 0, 0, 0], rel=1e-11)
    assert ref.inertia[0, 0, 0, 0] == pytest.approx(tensors.inertia[0, 0, 0, 0], rel=1e-11)


def test_symmetries_and_read_only(tensors: StructuralTensors) -> None:
    k, m = tensors.stiffness, tensors.inertia
    # K is the (n,r,s)-symmetrised gradient of a quartic form, hence fully symmetric; M is an
    # integral of G_in G_rs. Both exact up to round-off (1e-12 of the largest entry).
    for perm in ((1, 0, 2, 3), (0, 2, 1, 3), (0, 1, 3, 2), (3, 1, 2, 0)):
        assert np.max(np.abs(k - k.transpose(perm))) < 1e-12 * np.max(np.abs(k))
    for perm in ((1, 0, 2, 3), (0, 1, 3, 2), (2, 3, 0, 1)):
        assert np.max(np.abs(m - m.transpose(perm))) < 1e-12 * np.max(np.abs(m))
    assert structural_tensors(N_MODES) is tensors  # cached pure function
    with pytest.raises(ValueError):
        tensors.stiffness[0, 0, 0, 0] = 1.0


def test_quadrature_converged() -> None:
    # Default rule vs a much finer one: both at round-off (measured ~1e-15), tol 1e-12.
    base = structural_tensors(8)
    fine = assemble_tensors(8, composite_gauss_legendre(240, 20))
    for a, b in ((base.stiffness, fine.stiffness), (base.inertia, fine.inertia)):
        assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(b))


def test_stiffness_force_is_gradient_of_potential(tensors: StructuralTensors) -> None:
    # V is a quartic polynomial in q, for which the 5-point central difference is exact; with
    # h = 1e-3 only rounding remains, ~ eps * omega_n^2 q^2 / h relative to the (much smaller)
    # cubic force, i.e. ~1e-9. The brief's rel tol 1e-6 is comfortably above that. (A 3-point
    # difference needs h ~ 1e-5 to keep its truncation small, and then rounding reaches 1e-6.)
    h = 1e-3
    worst = 0.0
    for q in _random_states(N_MODES, 6, 0.05, seed=1):
        grad = np.empty(N_MODES)
        for j in range(N_MODES):
            e = np.zeros(N_MODES)
            e[j] = h
            v = [tensors.potential_energy(q + k * e) for k in (-2, -1, 1, 2)]
            grad[j] = (v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * h)
        nonlinear_fd = grad - tensors.omega**2 * q
        force = tensors.stiffness_force(q)
        worst = max(worst, np.max(np.abs(nonlinear_fd - force)) / np.max(np.abs(force)))
    assert worst < 1e-6


def test_potential_energy_matches_field_integral(tensors: StructuralTensors) -> None:
    # Tensor energy vs direct quadrature of Eq. (11): same integral, two rules; 1e-12 relative.
    for q in _random_states(N_MODES, 4, 0.08, seed=2):
        assert tensors.potential_energy(q) == pytest.approx(_potential_from_field(q), rel=1e-12)


def test_stiffness_matches_strong_form(tensors: StructuralTensors) -> None:
    # Paper's K_inrs with misprint 4 fixed: int phi_i [phi_n'''' phi_r' phi_s'
    # + 4 phi_n' phi_r'' phi_s''' + phi_n'' phi_r'' phi_s'''] -- equal to the weak form after two
    # integrations by parts (boundary terms vanish by the BCs). Contracted at random q; the
    # integrand involves lam^4 terms, so 1e-8 relative is a round-off-safe tolerance.
    n = N_MODES
    phi, d1, d2, d3, d4 = (_field(n, k) for k in range(5))
    worst = 0.0
    for q in _random_states(n, 6, 0.05, seed=3):
        w1, w2, w3, w4 = q @ d1, q @ d2, q @ d3, q @ d4
        strong = REF_QUAD.integrate(phi * (w4 * w1**2 + 4 * w1 * w2 * w3 + w2**3))
        force = tensors.stiffness_force(q)
        worst = max(worst, np.max(np.abs(strong - force)) / np.max(np.abs(force)))
    assert worst < 1e-8
    # The strong tensor symmetrised over (n, r, s) is the unique symmetric cubic form, so it
    # must equal the stored (symmetrised) K entry by entry.
    wq = REF_QUAD.weights
    s = np.einsum("iq,nq,rq,sq,q->inrs", phi, d4, d1, d1, wq)
    s += 4 * np.einsum("iq,nq,rq,sq,q->inrs", phi, d1, d2, d3, wq)
    s += np.einsum("iq,nq,rq,sq,q->inrs", phi, d2, d2, d2, wq)
    perms = ((1, 2, 3), (1, 3, 2), (2, 1, 3), (2, 3, 1), (3, 1, 2), (3, 2, 1))
    s_sym = sum(s.transpose((0,) + p) for p in perms) / 6
    assert np.max(np.abs(s_sym - tensors.stiffness)) < 1e-8 * np.max(np.abs(tensors.stiffness))


def test_inertia_matches_strong_form(tensors: StructuralTensors) -> None:
    # Paper's M_inrs with misprints 3 and 5 fixed:
    #   int phi_i phi_n' G_rs dx - int phi_i phi_n'' (int_x^1 G_rs dxi) dx,
    # equal entry by entry to int G_in G_rs (one integration by parts, phi_i(0) = 0).
    n = N_MODES
    phi, d1, d2 = _field(n, 0), _field(n, 1), _field(n, 2)
    g = REF_QUAD.cumulative(d1[:, None, :] * d1[None, :, :])
    h_tail = REF_QUAD.cumulative_from_end(g)
    wq = REF_QUAD.weights
    strong = np.einsum("iq,nq,rsq,q->inrs", phi, d1, g, wq) - np.einsum(
        "iq,nq,rsq,q->inrs", phi, d2, h_tail, wq
    )
    scale = np.max(np.abs(tensors.inertia))
    assert np.max(np.abs(strong - tensors.inertia)) < 1e-8 * scale


def test_inertia_terms_are_lagranges_equations(tensors: StructuralTensors) -> None:
    # T from the field (u = -1/2 int w'^2) is exactly quadratic in qdot and in q (u_t is
    # bilinear), so central differences of any step are exact for dT/dqd and dT/dq; the only
    # truncation is the 5-point time difference of p(t) = dT/dqd along q(t) = q0 + v t +
    # a t^2/2, a degree-5 polynomial in t: relative error ~ dt^4 a^2 / q^2 ~ 1e-10 for
    # dt = 2e-4, rounding ~ eps / dt ~ 1e-11. Tolerance 1e-6 (brief) on the nonlinear part
    # (the linear part qdd is removed from both sides).
    n = N_MODES
    eye = np.eye(n)
    rng = np.random.default_rng(4)

    def dT_dqd(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.array(
            [(_kinetic_from_field(q, qd + e) - _kinetic_from_field(q, qd - e)) / 2 for e in eye]
        )

    def dT_dq(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.array(
            [(_kinetic_from_field(q + e, qd) - _kinetic_from_field(q - e, qd)) / 2 for e in eye]
        )

    worst = 0.0
    dt = 2e-4
    for q0 in _random_states(n, 3, 0.08, seed=5):
        v = 2.0 * rng.standard_normal(n) / np.arange(1, n + 1)
        a = 20.0 * rng.standard_normal(n) / np.arange(1, n + 1)
        p = [dT_dqd(q0 + v * t + 0.5 * a * t**2, v + a * t) for t in dt * np.array([-2, -1, 1, 2])]
        dpdt = (p[0] - 8 * p[1] + 8 * p[2] - p[3]) / (12 * dt)
        lagrange_nonlinear = dpdt - dT_dq(q0, v) - a
        model_nonlinear = tensors.mass_matrix(q0) @ a + tensors.inertia_force(q0, v) - a
        err = np.max(np.abs(lagrange_nonlinear - model_nonlinear))
        worst = max(worst, err / np.max(np.abs(model_nonlinear)))
        # Kinetic energy of the tensors vs the field integral: same integral, 1e-12 relative.
        assert tensors.kinetic_energy(q0, v) == pytest.approx(_kinetic_from_field(q0, v), rel=1e-12)
    assert worst < 1e-6


def test_batched_evaluation_matches_single(tensors: StructuralTensors) -> None:
    # Vectorised paths are algebraically identical: agreement to round-off (1e-13).
    qs = _random_states(N_MODES, 4, 0.1, seed=6)
    vs = _random_states(N_MODES, 4, 1.0, seed=7)
    batched = (
        tensors.stiffness_force(qs),
        tensors.mass_matrix(qs),
        tensors.inertia_force(qs, vs),
        tensors.total_energy(qs, vs),
    )
    for j in range(len(qs)):
        single = (
            tensors.stiffness_force(qs[j]),
            tensors.mass_matrix(qs[j]),
            tensors.inertia_force(qs[j], vs[j]),
            tensors.total_energy(qs[j], vs[j]),
        )
        for b, s in zip(batched, single, strict=True):
            np.testing.assert_allclose(b[j], s, rtol=1e-13, atol=1e-13)
    # dM(q) = int g g^T is symmetric positive semi-definite (it is a kinetic-energy metric).
    dm = tensors.inertia_matrix_increment(qs[0])
    np.testing.assert_allclose(dm, dm.T, rtol=0, atol=1e-14)
    assert np.min(np.linalg.eigvalsh(dm)) > -1e-14
    # The tangent stiffness is the derivative of the cubic force (central difference, h^2).
    h, q = 1e-6, qs[0]
    jac_fd = np.column_stack(
        [
            (tensors.stiffness_force(q + h * e) - tensors.stiffness_force(q - h * e)) / (2 * h)
            for e in np.eye(N_MODES)
        ]
    )
    jac = tensors.stiffness_jacobian(q)
    assert np.max(np.abs(jac_fd - jac)) < 1e-7 * np.max(np.abs(jac))


def test_energy_conservation_three_modes() -> None:
    # Undamped, unforced nonlinear structure (3 modes, the paper's n_x) at w_tip/L ~ 0.1. The
    # equations come from a Lagrangian, so T + V is exactly conserved; DOP853 at rtol 1e-10
    # keeps the drift well below the 1e-8 relative tolerance over four first-mode periods.
    st = structural_tensors(3)
    q0 = np.array([0.04, 0.008, 0.002])  # w_tip / L = 2 * sum(q0) = 0.1
    v0 = np.array([0.0, 0.3, -0.2])

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        q, v = y[:3], y[3:]
        return np.concatenate([v, st.acceleration(q, v)])

    period1 = 2 * np.pi / st.omega[0]
    sol = solve_ivp(
        rhs, (0.0, 4 * period1), np.concatenate([q0, v0]), method="DOP853",
        rtol=1e-10, atol=1e-13, dense_output=False, t_eval=np.linspace(0, 4 * period1, 400),
    )  # fmt: skip
    assert sol.success
    energy = st.total_energy(sol.y[:3].T, sol.y[3:].T)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-8
    # The test is not trivially linear: the quartic part is ~1.7 % of V at the start (> 1 %),
    # so the nonlinear terms are exercised: an inconsistency between the equations of motion and
    # the energies drifts by far more than 1e-8 (measured: misprint 1's factor 1/2 on F_M gives
    # 3e-2, a 1 % error in the K of the equations of motion 2e-4).
    v_lin = 0.5 * np.sum(st.omega**2 * q0**2)
    assert (st.potential_energy(q0) - v_lin) / st.potential_energy(q0) > 1e-2
