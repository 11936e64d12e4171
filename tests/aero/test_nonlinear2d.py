"""2D nonlinear vortex lattice: Kelvin, steady inclined plate, Wagner, the linear limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flagflutter.aero.nonlinear.sheet2d import VortexSheet2D, WakeOptions, induced
from flagflutter.aero.rigid import heave_response
from flagflutter.errors import InputError

C, U, RHO = 1.0, 10.0, 1.2


def _plate(n: int, alpha: float = 0.0, h: float = 0.0) -> np.ndarray:
    s = np.linspace(0.0, C, n + 1)
    return np.stack([s * math.cos(alpha), h - s * math.sin(alpha)], axis=1)


def test_point_vortex_velocity_and_core():
    """Clockwise-positive vortex: at (0, 1) above a unit vortex the flow is +x, 1/(2 pi); the
    core changes nothing far away (1e-6 at r = 10 r_c) and vanishes at the centre."""
    v = induced(np.array([[0.0, 1.0], [0.0, 0.0]]), np.zeros((1, 2)), np.ones(1))
    assert v[0] == pytest.approx([1 / (2 * math.pi), 0.0])
    assert np.all(v[1] == 0)
    far = induced(np.array([[0.0, 1.0]]), np.zeros((1, 2)), np.ones(1), core=0.1)
    assert far[0, 0] == pytest.approx(1 / (2 * math.pi), rel=1e-4)


@pytest.mark.parametrize("alpha_deg", [5.0, 20.0])
def test_steady_inclined_plate(alpha_deg):
    """100 chords after an impulsive start: Gamma = pi c U sin(alpha) / (1 + c / (2 d)), the
    lumped-vortex plate's exact value less the downwash of the starting vortex at distance d
    (0.5 % here; what remains, O((c/d)^2) and Wagner's tail, is ~3e-4: tolerance 1e-3), and
    the pressure-integrated normal force is rho U cos(alpha) Gamma (the tangential flow over
    the panels; a flat plate's leading-edge suction is not a pressure on them) within 2e-3 (the
    starting vortex's velocity along the plate, ~c/d sin(alpha))."""
    n = 10
    a = math.radians(alpha_deg)
    sheet = VortexSheet2D(n, U, RHO, C / n / U)
    nodes = _plate(n, a)
    st = sheet.start(nodes)
    for _ in range(1000):
        st, loads = sheet.step(st, nodes, np.zeros_like(nodes))
    d = st.wake_xy[0, 0] - 0.75 * C * math.cos(a)
    expected = math.pi * C * U * math.sin(a) / (1 + C / (2 * d))
    assert st.gamma.sum() == pytest.approx(expected, rel=1e-3)
    normal = math.hypot(loads.lift, loads.drag)
    assert normal == pytest.approx(RHO * U * math.cos(a) * st.gamma.sum(), rel=2e-3)


def test_kelvin_holds_to_round_off_with_free_wake_and_merging():
    """sum Gamma_body + sum Gamma_wake = 0 at every step (start from rest), free wake with a
    core and far-wake merging included."""
    n = 8
    dt = C / n / U
    sheet = VortexSheet2D(n, U, RHO, dt, WakeOptions(free=True, core=0.02, wake_length=2.0))
    nodes0 = _plate(n)
    st = sheet.start(nodes0)
    worst = 0.0
    for k in range(1, 200):
        t = k * dt
        alpha = 0.3 * math.sin(2 * math.pi * 2.0 * t)
        nodes = _plate(n, alpha, 0.2 * math.sin(2 * math.pi * 2.0 * t))
        vel = (nodes - st.nodes) / dt
        st, _ = sheet.step(st, nodes, vel)
        worst = max(worst, abs(st.total_circulation) / max(1e-30, np.max(np.abs(st.gamma))))
    assert worst < 1e-13
    assert len(st.wake_gamma) < 199  # merged


def test_impulsive_start_follows_wagner():
    """Lift after an impulsive start at a small angle against Jones's approximation of Wagner's
    function, 1 - 0.165 e^{-0.0455 s} - 0.335 e^{-0.3 s} (s = 2 U t / c), within 0.02 for
    s >= 4 (the discrete start and Jones's fit each differ from the exact function by ~1 %)."""
    n = 20
    dt = C / n / U
    a = math.radians(2.0)
    sheet = VortexSheet2D(n, U, RHO, dt)
    nodes = _plate(n, a)
    st = sheet.start(nodes)
    steady = 2 * math.pi * math.sin(a) * math.cos(a) ** 2 * 0.5 * RHO * U**2 * C
    for k in range(1, 401):
        st, loads = sheet.step(st, nodes, np.zeros_like(nodes))
        s = 2 * U * (k - 0.5) * dt / C
        if s >= 4:
            wagner = 1 - 0.165 * math.exp(-0.0455 * s) - 0.335 * math.exp(-0.3 * s)
            assert loads.lift / steady == pytest.approx(wagner, abs=0.02)


def test_small_heave_reproduces_the_linear_discrete_model():
    """Heave of amplitude 1e-4 c at k = 0.5: the first harmonic of the lift equals the linear
    discrete-time lattice's (same elements, shed vortex where its first wake row is) within
    1e-4 of the quasi-steady lift (measured 1e-5: the plate's 1e-4 c displacement and the
    linear model's finite relaxed wake), and Theodorsen's function within 0.02 (first order in
    the element size: 0.013 with 20 elements, 0.0065 with 40 in tests/aero)."""
    n, k = 20, 0.5
    dt = C / n / U
    omega = 2 * k * U / C
    h0 = 1e-4 * C
    sheet = VortexSheet2D(n, U, RHO, dt)
    st = sheet.start(_plate(n))
    steps_per_period = 2 * math.pi / omega / dt
    total = int(round(12 * steps_per_period))
    lift, times = [], []
    for j in range(1, total + 1):
        t = j * dt
        nodes = _plate(n, 0.0, h0 * math.sin(omega * t))
        vel = np.zeros_like(nodes)
        vel[:, 1] = h0 * omega * math.cos(omega * t)
        st, loads = sheet.step(st, nodes, vel)
        lift.append(loads.lift)
        times.append(t - 0.5 * dt)
    t = np.array(times[-int(4 * steps_per_period):])
    y = np.array(lift[-len(t):])
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t), np.ones_like(t)])
    cc, ss, _ = np.linalg.lstsq(basis, y, rcond=None)[0]
    l_hat = cc - 1j * ss
    hdot_hat = h0 * omega  # h_dot = Re(h0 omega e^{i omega t})
    deficiency = l_hat / (-math.pi * RHO * U * C * hdot_hat) - 0.5j * k
    linear = heave_response(C, chordwise=n, wake_rows=4000, reduced_frequency=k,
                            wake_relaxation=0.999, aerodynamics="2d")
    assert abs(deficiency - linear.lift_deficiency) < 1e-4
    assert abs(deficiency - linear.theodorsen) < 0.02


def test_bad_input_names_the_field():
    with pytest.raises(InputError, match="panels"):
        VortexSheet2D(0, U, RHO, 0.01)
    with pytest.raises(InputError, match="shed_fraction"):
        WakeOptions(shed_fraction=0.0)
    sheet = VortexSheet2D(4, U, RHO, 0.01)
    with pytest.raises(InputError, match="nodes"):
        sheet.start(np.zeros((3, 2)))


def _heave_lift_ratio(h0: float, free: bool, panels: int = 20, periods: int = 5) -> float:
    """First-harmonic lift of a rigid plate in heave h0 c sin(omega t), k = 0.5, over the
    Theodorsen value (scipy's Hankel functions, independent of the code)."""
    import math

    from scipy.special import jv, yv

    c, speed, rho, k = 1.0, 10.0, 1.0, 0.5
    b, dx = c / 2, c / panels
    omega, dt = k * speed / b, dx / speed
    sheet = VortexSheet2D(panels, speed, rho, dt,
                          WakeOptions(free=free, core=0.002 * c if free else 0.0))
    x = np.linspace(0.0, c, panels + 1)
    state = sheet.start(np.stack([x, np.zeros_like(x)], axis=1))
    period = 2 * math.pi / omega
    ts, lift = [], []
    for n in range(1, int(round(periods * period / dt)) + 1):
        t = n * dt
        nodes = np.stack([x, np.full_like(x, h0 * c * math.sin(omega * t))], axis=1)
        vel = np.stack([np.zeros_like(x), np.full_like(x, h0 * c * omega * math.cos(omega * t))],
                       axis=1)
        state, loads = sheet.step(state, nodes, vel)
        ts.append(t - 0.5 * dt)
        lift.append(loads.lift)
    ts, lift = np.array(ts), np.array(lift)
    keep = ts > 2 * period
    amp = 2 * abs(np.mean(lift[keep] * np.exp(-1j * omega * ts[keep])))
    h1, h0k = jv(1, k) - 1j * yv(1, k), jv(0, k) - 1j * yv(0, k)
    ck = h1 / (h1 + 1j * h0k)
    theodorsen = abs(math.pi * rho * b * b * omega**2 * h0 * c
                     - 2 * math.pi * rho * speed * b * ck * 1j * omega * h0 * c)
    return amp / theodorsen


def test_large_heave_lift_trend_against_theodorsen() -> None:
    small = _heave_lift_ratio(0.01, free=False)
    big = _heave_lift_ratio(0.5, free=False)
    big_free = _heave_lift_ratio(0.5, free=True)
    # small amplitude: Theodorsen to the lattice's O(dx) error (measured +1.4 % at 20 panels,
    # +0.8 % at 40); at h = 0.5 c the wake shed where the trailing edge is raises the first
    # harmonic by a further few per cent (measured +6.1 % at 20 panels, +6.5 % at 40; no
    # published value compared), and a free wake with a small core (0.1 dx) changes it by
    # 0.15 % (a core of 0.8 dx would change the lift by 6 %, even at small amplitude)
    assert abs(small - 1) < 0.025
    assert 1.02 < big / small < 1.10
    assert abs(big_free / big - 1) < 5e-3
