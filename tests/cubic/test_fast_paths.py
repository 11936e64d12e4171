"""The fast paths change no result: split march = direct algorithm, numba = pure Python,
factored F(z) = condensed F(z), fast flutter = tracked flutter."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import Case, case_with
from flagflutter.cubic import compiled
from flagflutter.cubic import march as march_mod
from flagflutter.cubic.direct import direct_march
from flagflutter.cubic.march import march
from flagflutter.cubic.split_step import split_step
from flagflutter.linear.factored import factored_system
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model
from flagflutter.structure.cubic_terms import Nonlinearity, NonlinearTerms

U_LCO = 28.2  # 1.017 x the full model's U_f = 27.72 m/s (paper lattice)


@pytest.fixture(scope="module")
def model():
    return build_model(Case())


def _theta0():
    th = np.zeros(6)
    th[:3] = [0.02, -0.3, 0.05]  # qdot (d/d(t/tau))
    th[3:] = [0.004, 0.02, 0.002]  # tip w/L ~ 0.05: the nonlinear terms matter
    return th


def test_split_finds_the_wake_delay_states(model):
    # The paper lattice in the symmetric subspace: 3 strips x 60 wake rows; rows 2..60 of
    # each strip are pure convection (177 delay states), the Kelvin rows stay implicit with the
    # bound circulations (3 x 60 + 3 = 183 core states). The next step needs 3 shed values,
    # 3 strip totals and the 3 force rows of the core: 9 functionals, not 183 states.
    sp = split_step(model.full(U_LCO))
    assert sp.n_delay == 177
    assert len(sp.core) == 183
    assert sp.n_y == 9
    assert not sp.uses_old_delay


def test_split_linear_march_is_the_transition_recursion(model):
    # Linear full model from a random aerodynamic and structural state: the split step with
    # its reduce/expand of the aerodynamic state must be x' = -L2^{-1} L1 x to round-off over
    # 200 steps (the recursion is stable below U_f, so round-off does not grow).
    system = model.full(20.0)
    rng = np.random.default_rng(7)
    a0 = rng.normal(size=system.n_aero) * 1e-3
    th0 = rng.normal(size=system.n_struct) * 1e-3
    r = march(system, None, th0, 200 * system.dt, time_scale=model.time_scale,
              tip_values=model.tensors.tip, aero0=a0)
    x = np.concatenate([a0, th0])
    t = system.transition()
    for _ in range(200):
        x = t @ x
    np.testing.assert_allclose(r.theta, x[system.n_aero:], rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(r.aero_state, x[: system.n_aero], rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize("variant", [Nonlinearity.STIFFNESS, Nonlinearity.FULL])
def test_fast_march_equals_direct_algorithm(model, variant):
    # The brief's check: the fast full-model march (split step, Newton on n unknowns, frozen-g
    # predictor) and the paper's direct algorithm (whole Eq. 24 assembled and Newton-solved at
    # every step) solve the same equations to the same Newton tolerance (1e-11), so their
    # trajectories must agree to 1e-8 relative over 60 steps at U = 1.017 U_f.
    system = model.full(U_LCO)
    nl = NonlinearTerms(model.tensors, variant)
    th0 = _theta0()
    ref = direct_march(system, nl, th0, 60, time_scale=model.time_scale)
    fast = march(system, nl, th0, 60 * system.dt, time_scale=model.time_scale,
                 tip_values=model.tensors.tip)
    scale = np.abs(ref.q).max()
    assert np.abs(fast.q - ref.q).max() <= 1e-8 * scale
    assert np.abs(fast.qdot - ref.qdot).max() <= 1e-8 * np.abs(ref.qdot).max()
    assert np.abs(fast.aero_state - ref.aero[-1]).max() <= 1e-8 * np.abs(ref.aero[-1]).max()
    assert ref.newton_iterations >= 2  # the nonlinear terms were active


def _pure_python(monkeypatch):
    """Make the split loop's helpers plain Python (their numba wrappers keep .py_func)."""
    if compiled.HAVE_NUMBA:
        for name in ("_lu_inplace", "_lu_solve_inplace"):
            monkeypatch.setattr(compiled, name, getattr(compiled, name).py_func)


@pytest.mark.parametrize("aero", ["rom", "full"])
def test_split_kernel_equals_pure_python_fallback(model, monkeypatch, aero):
    # The numba kernel and the same loop run as plain Python (what runs without numba) give
    # the same trajectory to round-off; both nonlinearities on.
    system = model.rom(29.0, 11) if aero == "rom" else model.full(U_LCO)
    steps = 150 if aero == "rom" else 30
    nl = NonlinearTerms(model.tensors, Nonlinearity.FULL)
    args = (system, nl, _theta0(), steps * system.dt, model.time_scale, model.tensors.tip,
            None, None, 1, 1.0, 0.0, None)
    fast = march_mod._march_split(*args)
    _pure_python(monkeypatch)
    slow = march_mod._march_split(*args, kernel=compiled.split_loop_python)
    np.testing.assert_allclose(slow.q, fast.q, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(slow.aero_state, fast.aero_state, rtol=1e-11, atol=1e-15)
    assert slow.newton_iterations == fast.newton_iterations


def test_specialised_kernel_source_equals_generic_loop(model, monkeypatch):
    # The per-n kernel is generated from the generic loop's source with n fixed: run the
    # generated source as plain Python (no numba needed) and compare with the generic loop on
    # a short ROM march, both nonlinearities: equal to round-off (the same operations).
    _pure_python(monkeypatch)
    namespace: dict = {}
    src = compiled._specialised_source(3)
    assert "n = 3  # specialised" in src
    code = src.split("\n\nsplit_loop = numba.njit")[0]
    exec(compile(code.replace("import numba\n", ""), "<specialised>", "exec"), namespace)
    namespace["_lu_inplace"] = compiled._lu_inplace
    namespace["_lu_solve_inplace"] = compiled._lu_solve_inplace
    system = model.rom(29.0, 11)
    nl = NonlinearTerms(model.tensors, Nonlinearity.FULL)
    args = (system, nl, _theta0(), 100 * system.dt, model.time_scale, model.tensors.tip,
            None, None, 1, 1.0, 0.0, None)
    gen = march_mod._march_split(*args, kernel=namespace["split_loop_python"])
    ref = march_mod._march_split(*args, kernel=compiled.split_loop_python)
    np.testing.assert_allclose(gen.q, ref.q, rtol=1e-13, atol=1e-16)


def test_structure_only_through_the_split_kernel(model):
    # No aerodynamic states: the split kernel must still be the dense Stepper loop (forced
    # response path), here free vibration with both nonlinearities, to round-off.
    system = model.structure_only(1 / 2048)
    nl = NonlinearTerms(model.tensors, Nonlinearity.FULL)
    th0 = _theta0()
    r = march(system, nl, th0, 300 / 2048, time_scale=model.time_scale,
              tip_values=model.tensors.tip)
    stepper = march_mod.Stepper(system, nl, model.time_scale)
    a, th = np.zeros(0), th0.copy()
    for _ in range(300):
        a, th, _it = stepper.step(a, th)
    np.testing.assert_allclose(r.theta, th, rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("two_d", [False, True])
def test_factored_matrix_equals_condensed(two_d):
    # Woodbury on the low-rank wake term is an identity: F(z) and dF/dz of the factored form
    # equal the condensed form (one body LU per z) to round-off, at low and flutter speeds,
    # near the unit circle and inside it, in 3D (rank 3) and 2D (rank 1).
    case = case_with(Case(), **{"model.aerodynamics": "2d"}) if two_d else Case()
    m = build_model(case)
    for u in (10.0, 27.7):
        cond, fact = m.condensed(u), factored_system(m, u)
        assert fact.dt == cond.dt
        for z in (0.99 + 0.1j, 0.8 + 0.5j, 0.05 + 0.99j):
            f1, d1 = cond.structural_matrix_and_derivative(z)
            f2, d2 = fact.structural_matrix_and_derivative(z)
            assert np.abs(f1 - f2).max() <= 1e-12 * np.abs(f1).max()
            assert np.abs(d1 - d2).max() <= 1e-12 * np.abs(d1).max()


def test_compiled_factored_matrix_equals_numpy_form(model):
    # The compiled loop of FactoredSystem (numba) and its NumPy form: same F(z), dF/dz to
    # round-off near the unit circle, where flutter roots live (the powers z^-k of the wake
    # transfer are taken by recurrence in the loop: ~k ulp).
    from flagflutter.linear import factored

    fs = factored_system(model, 27.7)
    for z in (0.999 + 0.04j, 0.95 + 0.3j, 0.3 + 0.95j):
        a = fs.structural_matrix_and_derivative(z)
        b = fs.structural_matrix_and_derivative_numpy(z)
        loops = factored._f_and_df_loops(fs.kernel.pw, fs.pe, fs.force, fs.d2, fs.d1, z,
                                         fs.kernel.relaxation, fs.kernel.n)
        for x, y, w in zip(a, b, loops, strict=True):
            assert np.abs(x - y).max() <= 1e-13 * np.abs(y).max()
            assert np.abs(w - y).max() <= 1e-13 * np.abs(y).max()


def test_wake_projection_equals_condensed_kernel():
    # The BLAS form of the wake influence rows must be CondensedKernel.wake (the einsum) to
    # round-off, 3D and 2D, odd and even strip counts (the mirrored-strip fold).
    from flagflutter.linear.factored import wake_projection

    for over in ({}, {"lattice.spanwise": 4}, {"model.aerodynamics": "2d"}):
        ck = build_model(case_with(Case(), **over)).condensed_kernel
        ref = ck.wake
        assert np.abs(wake_projection(ck) - ref).max() <= 1e-13 * np.abs(ref).max()


def test_fast_flutter_equals_tracked_flutter():
    # run_flutter through the factored F(z) and through the condensed one (the tracking used
    # before): same U_f to 0.01 m/s (the brief; in fact to the 1e-3 m/s root tolerance) and
    # the same frequency and branch; the paper-lattice numbers stay 27.72 m/s, 22.14 Hz.
    opts = {"speed_range": (15.0, 45.0), "points": 16}
    m = build_model(Case())
    fast = run_flutter(Case(), model=m, **opts)
    slow = run_flutter(Case(), model=m, solver="condensed", **opts)
    assert abs(fast.flutter_speed_m_s - slow.flutter_speed_m_s) < 0.01
    assert abs(fast.flutter_frequency_hz - slow.flutter_frequency_hz) < 1e-3
    assert fast.critical_branch == slow.critical_branch
    assert fast.flutter_speed_m_s == pytest.approx(27.72, abs=0.01)
    assert fast.flutter_frequency_hz == pytest.approx(22.14, abs=0.01)
    np.testing.assert_allclose(fast.eigenvalues, slow.eigenvalues, rtol=1e-8)
