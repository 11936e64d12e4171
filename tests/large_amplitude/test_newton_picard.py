"""Newton-Picard shooting (issue 15) on a cycle known in closed form whose monodromy map has
a small range: the Stuart-Landau oscillator with slow and fast slaved coordinates."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.errors import InputError
from flagflutter.large_amplitude.newton_picard import newton_picard, projected_multipliers

MU, OMEGA, B = 0.5, 2.0 * np.pi, 0.3  # r' = r (mu - r^2), theta' = omega + b r^2
SLOW = np.array([3.0, 4.0, 5.0])  # s_j' = -c_j s_j + r^2 - mu: multipliers exp(-c_j T)
FAST = 40.0 + np.arange(200.0)  # multipliers below exp(-40 T) ~ 1e-15: the range is 5-dim


def _rhs(z: np.ndarray) -> np.ndarray:
    x, y, s = z[0], z[1], z[2:]
    r2 = x * x + y * y
    w = OMEGA + B * r2
    rates = np.concatenate([SLOW, FAST])
    return np.concatenate([[MU * x - w * y - r2 * x, w * x + MU * y - r2 * y],
                           -rates * s + (r2 - MU)])


def _flow(z: np.ndarray, period: float, steps: int = 400) -> np.ndarray:
    """RK4, N steps of T / N (stable for the fastest rate: h c = 0.52)."""
    h = period / steps
    for _ in range(steps):
        k1 = _rhs(z)
        k2 = _rhs(z + 0.5 * h * k1)
        k3 = _rhs(z + 0.5 * h * k2)
        k4 = _rhs(z + h * k3)
        z = z + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return z


def test_newton_picard_finds_the_cycle_and_its_multipliers():
    """From 20 % off in r and 5 % in T, with a subspace of m = 8 for a state of 205: the
    cycle r = sqrt(mu), s = 0 (to the RK4 error at 400 steps a period, ~1e-10; asserted
    1e-8), T to 1e-8, in fewer marches than one dense Jacobian (205 columns): measured 8
    chord steps on 2 bases, 65 marches with the multipliers' rebuild (asserted < 100). The
    projected
    multipliers: 1, exp(-2 mu T), exp(-c_j T) for the slow c_j, to the products' error
    (forward differences of 1e-7: ~1e-7, asserted 1e-5); the fast ones' (1e-15) are not in
    the range: the range finder's tail sigma_min / sigma_max is below 1e-6."""
    period = 2 * np.pi / (OMEGA + B * MU)
    n = 2 + SLOW.size + FAST.size
    z0 = np.concatenate([[1.2 * np.sqrt(MU), 0.0], np.full(n - 2, 0.1)])
    res = newton_picard(lambda z, lam: _flow(z, lam[0] * period), z0, [1.05], held=[1],
                        subspace=8, tol=1e-11, fd_step=1e-7, multipliers=True)
    assert res.converged and res.residual < 1e-11
    assert abs(res.z[0] - np.sqrt(MU)) < 1e-8
    assert np.max(np.abs(res.z[2:])) < 1e-8
    assert res.lam[0] == pytest.approx(1.0, abs=1e-8)
    assert len(res.history) <= 10
    assert res.marches < 100
    flo = projected_multipliers(res.basis, res.image)
    expected = np.sort(np.concatenate([[1.0, np.exp(-2 * MU * period)],
                                       np.exp(-SLOW * period)]))[::-1]
    assert np.abs(flo["multipliers"][:5]) == pytest.approx(expected, abs=1e-5)
    assert np.max(np.abs(flo["multipliers"][5:])) < 1e-5
    assert flo["nearest_to_one"][1] < 1e-5 and flo["stable"]


def test_newton_picard_reuses_a_basis_and_checks_its_input():
    """A second solve seeded with the first's basis (the continuation's use) converges from a
    perturbed start to the same cycle; bad arguments name the field."""
    period = 2 * np.pi / (OMEGA + B * MU)
    n = 2 + SLOW.size + FAST.size
    flow = lambda z, lam: _flow(z, lam[0] * period)  # noqa: E731
    z0 = np.concatenate([[1.1 * np.sqrt(MU), 0.0], np.zeros(n - 2)])
    first = newton_picard(flow, z0, [1.0], held=[1], subspace=8, tol=1e-10, fd_step=1e-7)
    z1 = first.z + 0.01 * np.sin(np.arange(n))
    z1[1] = 0.0
    second = newton_picard(flow, z1, [1.01], held=[1], subspace=8, tol=1e-10, fd_step=1e-7,
                           basis=first.basis)
    assert second.converged
    assert np.max(np.abs(second.z - first.z)) < 1e-8
    with pytest.raises(InputError, match="held"):
        newton_picard(flow, z0, [1.0], held=[1, 2])
    with pytest.raises(InputError, match="subspace"):
        newton_picard(flow, z0, [1.0], held=[1], subspace=n)


def test_phase_multiplier_is_picked_by_its_eigenvector():
    """Near a Hopf point the amplitude's multiplier (0.999) can be nearer 1 than the phase one
    as computed (1.002: its error). With the orbit's direction given, the phase multiplier is
    the one whose eigenvector is along it, and the cycle is stable; "nearest 1" alone would
    take 0.999 as the phase one and call the cycle unstable."""
    rot = np.linalg.qr(np.random.default_rng(3).standard_normal((3, 3)))[0]
    m = rot @ np.diag([1.002, 0.999, 0.5]) @ rot.T
    basis = np.eye(3)
    by_vector = projected_multipliers(basis, m, tangent=rot[:, 0])
    assert by_vector["nearest_to_one"][0] == pytest.approx(1.002)
    assert by_vector["stable"] and by_vector["phase_alignment"] == pytest.approx(1.0)
    by_value = projected_multipliers(basis, m)
    assert by_value["nearest_to_one"][0] == pytest.approx(0.999)
    assert not by_value["stable"]
