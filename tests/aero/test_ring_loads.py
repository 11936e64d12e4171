"""The compiled loads of the deformed ring lattice (issue 14) against their NumPy form.

The reference below is the NumPy code the compiled pass replaced in ``RingSheet3D.step``
(the formulas of rings3d's module docstring); on random data they must agree to round-off,
with and without time-centring, for odd and even strip counts (the fold's middle strip).
"""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.aero.nonlinear.ring_loads import surface_loads


def _numpy_loads(gamma, gamma0, v_wake_v, v_wake_c, vsv, nv, nc, previous, speed, rho,
                 strip, dx, dt, mult):
    n, m = gamma.shape
    half = mult.size
    tau = np.stack([nv[:, 1], -nv[:, 0]], axis=1)
    v_rel = (v_wake_v[:, [0, 2]] + np.array([speed, 0.0])[None, :]
             - np.repeat(vsv, half, axis=0)).reshape(n, half, 2)
    vt = np.einsum("khd,kd->kh", v_rel, tau)
    vy = v_wake_c[:, 1].reshape(n, half)
    out_vt, out_vy = vt, vy
    if previous is not None:
        vt0, vy0, nv0, nc0 = previous
        vt, vy = 0.5 * (vt + vt0), 0.5 * (vy + vy0)
        nv, nc = 0.5 * (nv + nv0), 0.5 * (nc + nc0)
    g_avg = 0.5 * (gamma + gamma0)[:, :half]
    h_avg = np.diff(np.vstack([np.zeros((1, half)), g_avg]), axis=0)
    padded = np.hstack([np.zeros((n, 1)), 0.5 * (gamma + gamma0), np.zeros((n, 1))])
    dg = 0.5 * (padded[:, 2:] - padded[:, :-2])[:, :half]
    steady = rho * vt * h_avg * strip
    unsteady = rho * (gamma - gamma0)[:, :half] / dt * dx * strip + rho * vy * dg * dx
    return out_vt, out_vy, (steady @ mult)[:, None] * nv, (unsteady @ mult)[:, None] * nc


@pytest.mark.parametrize("m", [4, 5])
@pytest.mark.parametrize("centred", [True, False])
def test_compiled_loads_equal_the_numpy_form(m: int, centred: bool) -> None:
    rng = np.random.default_rng(m)
    n, half = 7, (m + 1) // 2
    j = np.arange(m)
    fold = np.minimum(j, m - 1 - j)
    mult = np.bincount(fold, minlength=half).astype(float)
    g = rng.standard_normal((n, half))[:, fold]  # spanwise-symmetric strengths
    g0 = rng.standard_normal((n, half))[:, fold]
    vwv, vwc = rng.standard_normal((n * half, 3)), rng.standard_normal((n * half, 3))
    vsv = rng.standard_normal((n, 2))

    def unit(k):
        a = rng.uniform(-0.5, 0.5, k)
        return np.stack([-np.sin(a), np.cos(a)], axis=1)

    nv, nc = unit(n), unit(n)
    prev = ((rng.standard_normal((n, half)), rng.standard_normal((n, half)), unit(n), unit(n))
            if centred else None)
    kw = dict(speed=30.0, density=1.2, strip=0.05, dx=0.01, dt=2e-4)
    got = surface_loads(g, g0, vwv, vwc, vsv, nv, nc, prev, multiplicity=mult, **kw)
    ref = _numpy_loads(g, g0, vwv, vwc, vsv, nv, nc, prev, 30.0, 1.2, 0.05, 0.01, 2e-4, mult)
    for a, b in zip(got, ref, strict=True):  # round-off of sums of ~10 terms of size ~1e4
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) <= 1e-12 * max(1.0, np.max(np.abs(b)))
