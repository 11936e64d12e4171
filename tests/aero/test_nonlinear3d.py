"""The 3D nonlinear vortex-ring lattice (issue 8): kernel, equivalence with the paper's
lattice at small amplitude, steady lift, Kelvin's theorem, free wake.

Independent truths: the numpy Biot-Savart segment kernel of :mod:`flagflutter.aero.kernel`
(itself tested against closed forms), the square ring's closed-form centre velocity, the
linear discrete-time horseshoe model of :mod:`flagflutter.aero.uvlm` (Eqs. 1, 3, 4) and
Tuck's (1993) lifting-surface lift slope (as in tests/aero/test_aero_rigid.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flagflutter.aero.kernel import segment_velocity, semi_infinite_velocity
from flagflutter.aero.lattice import Lattice
from flagflutter.aero.nonlinear.ring_kernel import ring_velocities
from flagflutter.aero.nonlinear.rings3d import BodyPoints, RingSheet3D, Wake3DOptions
from flagflutter.aero.rigid import steady_lift_slope
from flagflutter.aero.uvlm import DiscreteAeroModel
from flagflutter.errors import InputError


def _reference_rings(points, corners, semi_infinite):
    rows, edges = corners.shape[:2]
    n_rings = rows if semi_infinite else rows - 1
    out = np.zeros((points.shape[0], n_rings, edges - 1, 3))
    ex = np.array([1.0, 0.0, 0.0])
    for k in range(n_rings):
        for j in range(edges - 1):
            a, b = corners[k, j], corners[k, j + 1]
            v = segment_velocity(points, a, b)
            if k + 1 < rows:
                c, d = corners[k + 1, j + 1], corners[k + 1, j]
                v = v + segment_velocity(points, b, c) + segment_velocity(points, c, d)
                v = v + segment_velocity(points, d, a)
            else:
                v = v + semi_infinite_velocity(points, b, ex)
                v = v - semi_infinite_velocity(points, a, ex)
            out[:, k, j] = v
    return out


@pytest.mark.parametrize("semi_infinite", [False, True])
def test_ring_kernel_equals_segment_sums_on_a_warped_grid(semi_infinite: bool) -> None:
    rng = np.random.default_rng(3)
    x, y = np.linspace(0, 1, 6), np.linspace(-0.4, 0.4, 5)
    corners = np.zeros((6, 5, 3))
    corners[..., 0], corners[..., 1] = x[:, None], y[None, :]
    corners[..., 2] = 0.2 * np.sin(3 * x)[:, None] + 0.03 * rng.standard_normal((6, 5))
    points = rng.standard_normal((9, 3))
    got = ring_velocities(points, corners, semi_infinite=semi_infinite)
    ref = _reference_rings(points, corners, semi_infinite)
    # same formula, different summation order: round-off
    assert np.max(np.abs(got - ref)) <= 1e-13 * np.max(np.abs(ref))


@pytest.mark.parametrize("semi_infinite", [False, True])
def test_ring_kernel_serial_and_parallel_paths_agree_bitwise(semi_infinite: bool) -> None:
    # issue 14: small calls run on one thread; both paths evaluate each field point alone, in
    # the same order, so they must give the same bits (any difference would be a race)
    from flagflutter.aero.nonlinear import ring_kernel

    rng = np.random.default_rng(5)
    corners = rng.standard_normal((7, 4, 3))
    points = rng.standard_normal((40, 3))
    args = (points, corners, semi_infinite, 0.05**4)
    shape = (40, 7 if semi_infinite else 6, 3, 3)
    serial, parallel = np.empty(shape), np.empty(shape)
    ring_kernel._ring_velocities_serial(*args, serial)
    ring_kernel._ring_velocities_parallel(*args, parallel)
    assert np.array_equal(serial, parallel)
    assert np.array_equal(serial, ring_velocities(points, corners, semi_infinite=semi_infinite,
                                                  core=0.05))


@pytest.mark.parametrize(("semi_infinite", "core"), [(False, 0.0), (True, 0.0), (True, 0.01)])
def test_spanwise_uniform_kernel_equals_the_general_one(semi_infinite: bool, core: float) -> None:
    # issue 14: the kernel that evaluates each strip offset once must give the same velocities
    # as the general kernel on the same spanwise-uniform grid and points (round-off only)
    from flagflutter.aero.nonlinear.ring_kernel import ring_velocities_uniform

    stations = np.stack([np.linspace(0.0, 0.3, 12), 0.03 * np.sin(np.linspace(0, 4, 12))], 1)
    y_edges = np.linspace(-0.05, 0.05, 6)
    xz = np.stack([np.linspace(0.01, 0.33, 9), 0.02 * np.cos(np.linspace(0, 4, 9))], 1)
    centres = 0.5 * (y_edges[:-1] + y_edges[1:])[:3]
    corners = np.empty((12, 6, 3))
    corners[..., 0], corners[..., 1] = stations[:, 0, None], y_edges[None]
    corners[..., 2] = stations[:, 1, None]
    points = np.empty((9, 3, 3))
    points[..., 0], points[..., 1] = xz[:, 0, None], centres[None]
    points[..., 2] = xz[:, 1, None]
    ref = ring_velocities(points.reshape(-1, 3), corners, semi_infinite=semi_infinite, core=core)
    got = ring_velocities_uniform(stations, y_edges, xz, 3, semi_infinite=semi_infinite,
                                  core=core)
    assert np.max(np.abs(got - ref)) <= 1e-14 * np.max(np.abs(ref))
    # the fused forms the lattice uses: induced velocity of given strengths, and the folded
    # normal-velocity matrix (half-span unknowns) -- same sums in another order: round-off
    from flagflutter.aero.nonlinear.ring_kernel import (
        ring_induced_uniform,
        ring_normal_influence_uniform,
    )

    rng = np.random.default_rng(7)
    gamma = rng.standard_normal(ref.shape[1:3])
    induced = ring_induced_uniform(stations, y_edges, xz, 3, gamma,
                                   semi_infinite=semi_infinite, core=core)
    want = np.einsum("pkjd,kj->pd", ref, gamma)
    assert np.max(np.abs(induced - want)) <= 1e-13 * np.max(np.abs(want))
    if not semi_infinite and core == 0.0:
        normals = rng.standard_normal((27, 3))
        fold = np.array([0, 1, 2, 1, 0])
        matrix = ring_normal_influence_uniform(stations, y_edges, xz, 3, normals, fold, 3)
        want = np.zeros(matrix.shape)
        for j, u in enumerate(fold):
            want[:, :, u] += np.einsum("pkd,pd->pk", ref[:, :, j], normals)
        assert np.max(np.abs(matrix - want)) <= 1e-13 * np.max(np.abs(want))


def test_square_ring_centre_velocity_closed_form() -> None:
    a = 0.3
    corners = np.zeros((2, 2, 3))
    corners[:, :, 0] = np.array([0.0, a])[:, None]
    corners[:, :, 1] = np.array([0.0, a])[None, :]
    v = ring_velocities(np.array([[a / 2, a / 2, 0.0]]), corners)[0, 0, 0]
    # four sides at distance a/2, each seen under +-45 deg: |v| = 2 sqrt(2) / (pi a); the
    # A->B segment runs along +y at x = 0, so the right-hand rule gives -z at the centre
    assert v[2] == pytest.approx(-2 * math.sqrt(2) / (math.pi * a), rel=1e-13)
    assert abs(v[0]) + abs(v[1]) <= 1e-13 / a


def test_core_is_finite_on_the_line_and_bare_outside() -> None:
    corners = np.zeros((2, 2, 3))
    corners[:, :, 0] = np.array([0.0, 1.0])[:, None]
    corners[:, :, 1] = np.array([0.0, 1.0])[None, :]
    on_line = np.array([[0.0, 0.5, 1e-9]])
    assert np.all(np.isfinite(ring_velocities(on_line, corners, core=0.05)))
    far = np.array([[0.5, 0.5, 5.0]])  # d >= 5 = 100 r_c from every side
    bare = ring_velocities(far, corners)
    cored = ring_velocities(far, corners, core=0.05)
    # Vatistas factor d^2 / sqrt(d^4 + rc^4) = 1 - O((rc/d)^4) ~ 5e-9 at d / rc = 100
    assert np.max(np.abs(cored - bare)) <= 1e-8 * np.max(np.abs(bare))


def _moving_plate(sheet: RingSheet3D, chord: float, eps: float, omega: float):
    n, dx = sheet.chordwise, sheet.dx
    xs, xc = (np.arange(n + 1) + 0.25) * dx, (np.arange(n) + 0.75) * dx

    def w(x, t):
        return eps * (x / chord) ** 2 * math.sin(omega * t)

    def wp(x, t):
        return eps * 2 * x / chord**2 * math.sin(omega * t)

    def wd(x, t):
        return eps * (x / chord) ** 2 * omega * math.cos(omega * t)

    def body(t):
        st = np.stack([xs, w(np.minimum(xs, chord), t)], axis=1)

        def nrm(x):
            v = np.stack([-wp(x, t), np.ones_like(x)], axis=1)
            return v / np.linalg.norm(v, axis=1)[:, None]

        def vel(x):
            return np.stack([np.zeros_like(x), wd(x, t)], axis=1)

        return BodyPoints(st, np.stack([xc, w(xc, t)], axis=1), nrm(xc), nrm(xs[:-1]),
                          vel(xc), vel(xs[:-1]))

    return body, xc, wp, wd


@pytest.mark.parametrize("planar", [True, False])
def test_small_motion_reproduces_the_linear_discrete_model(planar: bool) -> None:
    n, m, w_rows, alpha = 10, 4, 8, 0.992
    chord, span, speed, rho = 0.3, 0.15, 20.0, 1.2
    lat = Lattice(chord, n, w_rows, span, m, 0.0)
    lin = DiscreteAeroModel(lat, alpha, symmetric=False)
    sel, cum = lin.pressure
    sheet = RingSheet3D(n, span, m, w_rows, alpha, chord / n, speed, rho, planar=planar)
    body, xc, wp, wd = _moving_plate(sheet, chord, 1e-6, 2 * math.pi * 15)
    state = sheet.start(body(0.0))
    g = np.zeros(lat.n_gamma)
    worst_h, worst_lift = 0.0, 0.0
    for k in range(1, 50):
        t = k * sheet.dt
        state, loads = sheet.step(state, body(t))
        rhs = np.zeros(lat.n_gamma)
        rhs[lat.body_index.ravel()] = np.tile(-(wd(xc, t) + speed * wp(xc, t)) / speed, m)
        g1 = np.linalg.solve(lin.A, rhs - lin.B @ g)
        lift = rho * speed**2 * (sel @ (g1 + g) / 2 + cum @ (g1 - g)).sum() * sheet.dx * span / m
        g = g1
        h = np.diff(np.vstack([np.zeros((1, m)), state.gamma]), axis=0) / (speed * sheet.dx)
        h_lin = g.reshape(m, lat.rows)[:, :n].T
        worst_h = max(worst_h, np.max(np.abs(h - h_lin)) / np.max(np.abs(h_lin)))
        worst_lift = max(worst_lift, abs(loads.lift - lift) / abs(lift) if lift else 0.0)
    # ring strengths = cumulative horseshoe strengths; the only difference is the O(eps^2)
    # geometry (normal 1/sqrt(1 + w'^2), stations at z = w): measured 2.5e-11 at eps = 1e-6
    assert worst_h <= 1e-9
    assert worst_lift <= 1e-8


def _steady_lift(sheet: RingSheet3D, incidence: float, steps: int) -> float:
    n, dx = sheet.chordwise, sheet.dx
    xs, xc = (np.arange(n + 1) + 0.25) * dx, (np.arange(n) + 0.75) * dx
    ca, sa = math.cos(incidence), math.sin(incidence)
    st = np.stack([xs * ca, -xs * sa], axis=1)
    st[-1] = [n * dx * ca + 0.25 * dx, -n * dx * sa]  # trailing edge + dx/4 along +x
    nrm = np.tile([sa, ca], (n, 1))
    zero = np.zeros((n, 2))
    body = BodyPoints(st, np.stack([xc * ca, -xc * sa], axis=1), nrm, nrm, zero, zero)
    state = sheet.start(body)
    for _ in range(steps):
        state, loads = sheet.step(state, body)
    return loads.lift


def test_steady_lift_of_a_rectangular_wing_small_and_large_incidence() -> None:
    chord, span, n, m = 1.0, 4.0, 8, 8
    sheet = RingSheet3D(n, span, m, 40, 0.5, chord / n, 10.0, 1.0)
    q_s = 0.5 * 1.0 * 10.0**2 * chord * span
    small = math.radians(0.5)
    cl_small = _steady_lift(sheet, small, 200) / q_s / small
    horseshoe = steady_lift_slope(chord, span, n, m).lift_slope_per_rad
    # same lattice, ring form: equal to O(alpha^2) and the finite wake (40 dx behind,
    # relaxed) -- measured below 2e-3
    assert cl_small == pytest.approx(horseshoe, rel=5e-3)
    # (the horseshoe lattice against Tuck's lifting-surface slope: test_aero_rigid.py)
    # at 20 deg the lift falls below the linear value: the normal force scales with
    # sin(alpha) and is tilted by cos(alpha), the trend C_La sin a cos a of nonlinear
    # lattices with a wake along the free stream (Katz & Plotkin Sect. 12.3); measured
    # 0.885 of C_La alpha and 0.961 of C_La sin a cos a (the rest: the wake leaves the
    # trailing edge along +x, not along the plate)
    big = math.radians(20)
    cl_big = _steady_lift(sheet, big, 200) / q_s
    assert cl_big < 0.92 * horseshoe * big
    assert cl_big == pytest.approx(horseshoe * math.sin(big) * math.cos(big), rel=0.06)


def test_kelvin_shed_ring_takes_the_trailing_edge_ring_and_the_wake_convects() -> None:
    sheet = RingSheet3D(6, 0.2, 3, 5, 1.0, 0.05, 10.0, 1.2, wake=Wake3DOptions(free=True,
                                                                                   core=0.01))
    body, *_ = _moving_plate(sheet, 0.3, 0.05, 2 * math.pi * 10)
    state = sheet.start(body(0.0))
    for k in range(1, 40):
        prev = state
        state, _ = sheet.step(state, body(k * sheet.dt))
        # ring form of Kelvin's theorem: the shed ring is the trailing-edge ring of the
        # previous step, the others shift by one element (exact copies)
        assert np.array_equal(state.wake_gamma[0], prev.gamma[-1])
        assert np.array_equal(state.wake_gamma[1:-1], prev.wake_gamma[:-2])
        # alpha = 1: the far element never changes, so the spanwise vorticity of body and
        # wake in each strip sums to zero
        assert np.all(state.far_wake_circulation == 0.0)
        assert np.all(np.isfinite(state.wake_corners))
    # the free wake moved off the prescribed straight lines
    assert np.ptp(state.wake_corners[..., 2]) > 0


def _free_wake_run(eps: float, free: bool, track: bool = False):
    """29 steps of a small oscillation; the lifts, the final state and, with ``track``, the
    first-order free-wake displacement accumulated from the prescribed run's induced velocity."""
    sheet = RingSheet3D(8, 0.15, 3, 10, 0.992, 0.3 / 8, 20.0, 1.2,
                        wake=Wake3DOptions(free=free, core=0.002))
    body, *_ = _moving_plate(sheet, 0.3, eps, 2 * math.pi * 15)
    state = sheet.start(body(0.0))
    lifts, drift = [], np.zeros(state.wake_corners.shape[:2])
    for k in range(1, 30):
        if track:
            # where a corner of the free wake goes at first order: each step it moves by dt
            # times the normal velocity the body's and the wake's rings induce at it
            pts = state.wake_corners.reshape(-1, 3)
            v = np.einsum("pkjd,kj->pd", ring_velocities(pts, state.body_corners), state.gamma)
            v += np.einsum("pkjd,kj->pd", ring_velocities(pts, state.wake_corners,
                                                          semi_infinite=True, core=0.002),
                           state.wake_gamma)
            w = v[:, 2].reshape(drift.shape)
            drift = np.vstack([np.zeros((1, drift.shape[1])), drift[:-1] + sheet.dt * w[:-1]])
        state, loads = sheet.step(state, body(k * sheet.dt))
        lifts.append(loads.lift)
    return np.array(lifts), state, drift


def test_free_wake_equals_prescribed_at_small_amplitude() -> None:
    # Tip amplitude eps = 1e-5 m on a 0.3 m chord (eps / c = 3.3e-5). The free wake moves
    # off the prescribed one by O(eps) in z only (a planar sheet induces no in-plane velocity
    # at first order), and the normal velocity a planar sheet induces in its own plane is even
    # in that displacement: the lift changes by O(eps^2) relative, measured 1.69e-10 at eps
    # and 1.69e-8 at 10 eps. So the bound 1e-8 fails on any error of first order in the
    # amplitude (the old bound, 1e-3, could not fail), and the factor 100 between the two
    # amplitudes (within 2 %) shows the difference is this physical O(eps^2) effect, not
    # round-off and not zero (a "free" wake that does not move would give 0).
    rel = []
    for eps in (1e-5, 1e-4):
        prescribed, *_ = _free_wake_run(eps, free=False)
        free, *_ = _free_wake_run(eps, free=True)
        rel.append(np.max(np.abs(free - prescribed)) / np.max(np.abs(prescribed)))
    assert rel[0] <= 1e-8
    assert rel[1] / rel[0] == pytest.approx(100.0, rel=0.02)


def test_free_wake_moves_with_the_induced_velocity() -> None:
    # The shape of the free wake against its first-order prediction, built outside the
    # march from the prescribed run: each corner moves by dt times the normal velocity induced
    # there by the body's and the wake's rings (the ring kernel is checked against segment
    # sums above). The displacement is of the plate's own size (1.4 eps); the two agree to
    # 7.2e-9 of it (higher order in the amplitude, measured to scale as eps^2). A wake
    # convected with the wrong sign, without the body's or the wake's induction, or with a
    # wrong step would miss by order one: the bound is 1e-6.
    eps = 1e-5
    _, prescribed, drift = _free_wake_run(eps, free=False, track=True)
    _, free, _ = _free_wake_run(eps, free=True)
    moved = free.wake_corners[..., 2] - prescribed.wake_corners[..., 2]
    assert np.max(np.abs(drift)) > eps
    assert np.max(np.abs(moved - drift)) <= 1e-6 * np.max(np.abs(drift))


def test_bad_input_names_the_field() -> None:
    with pytest.raises(InputError, match="wake_rows"):
        RingSheet3D(4, 0.1, 2, 1, 0.9, 0.01, 10.0, 1.0)
    with pytest.raises(InputError, match="relaxation"):
        RingSheet3D(4, 0.1, 2, 4, 1.5, 0.01, 10.0, 1.0)
    with pytest.raises(InputError, match="wake.core"):
        Wake3DOptions(core=-1.0)
    for bad in (-1, 1.5, True):
        with pytest.raises(InputError, match="wake.lumped_beyond"):
            Wake3DOptions(lumped_beyond=bad)
    with pytest.raises(InputError, match="wake.lumped_beyond: needs a prescribed"):
        Wake3DOptions(free=True, lumped_beyond=4)
    with pytest.raises(InputError, match="wake.free"):
        RingSheet3D(4, 0.1, 2, 4, 0.9, 0.01, 10.0, 1.0, wake=Wake3DOptions(free=True),
                    planar=True)


def _heave_lift(rows_per_step: int, reduced_frequency: float = 1.0) -> tuple[float, float]:
    """Amplitude (N) and phase (rad) of the lift on the 20 x 3 planar lattice heaving at
    w = A sin(omega t), omega c / U = ``reduced_frequency``, over the last 2 of 6 cycles."""
    n, m, chord, speed = 20, 3, 0.37, 30.0
    sheet = RingSheet3D(n, 0.127, m, 40, 1.0, chord / n, speed, 1.225, planar=True,
                        rows_per_step=rows_per_step)
    omega = reduced_frequency * speed / chord
    steps = int(round(6 * 2 * math.pi / omega / sheet.dt))
    ref, amp = sheet.reference, 0.002
    state = sheet.start(ref)
    times, lift = [], []
    for i in range(1, steps + 1):
        t = i * sheet.dt
        vel = np.zeros((n, 2))
        vel[:, 1] = amp * omega * math.cos(omega * t)
        state, loads = sheet.step(state, BodyPoints(ref.stations, ref.colloc, ref.normal_colloc,
                                                    ref.normal_vortex, vel, vel))
        times.append(t - 0.5 * sheet.dt)  # the loads are at t + 1/2
        lift.append(loads.lift)
    t, f = np.array(times), np.array(lift)
    last = t >= t[-1] - 4 * math.pi / omega
    basis = np.stack([np.sin(omega * t[last]), np.cos(omega * t[last]), np.ones(last.sum())], 1)
    c = np.linalg.lstsq(basis, f[last], rcond=None)[0]
    return math.hypot(c[0], c[1]), math.atan2(c[1], c[0])


def test_longer_time_step_converges_at_second_order() -> None:
    # issue 14: dt = k dx / U with k wake rows shed a step, their strengths interpolated in
    # time. Truth: the paper's lattice (k = 1). The lift of a heaving plate at omega c / U = 1
    # moves by 0.12 % (k = 2) and 0.53 % (k = 4) in amplitude, 0.9 and 3.8 mrad in phase when
    # measured: second order in dt (error ratio 4.4; 4 for an exact second-order scheme). The
    # bounds leave 1.5x margin on the errors and accept ratios 3-6 (first order would be 2).
    a1, p1 = _heave_lift(1)
    a2, p2 = _heave_lift(2)
    a4, p4 = _heave_lift(4)
    e2, e4 = abs(a2 / a1 - 1.0), abs(a4 / a1 - 1.0)
    assert e2 < 1.8e-3 and e4 < 8e-3
    assert abs(p2 - p1) < 1.4e-3 and abs(p4 - p1) < 6e-3
    assert 3.0 < e4 / e2 < 6.0


def test_rows_per_step_is_checked() -> None:
    # a one-line error naming the field and its range, never a deep traceback
    with pytest.raises(InputError, match="rows_per_step"):
        RingSheet3D(10, 0.1, 2, 4, 1.0, 0.01, 10.0, 1.2, rows_per_step=4)
    with pytest.raises(InputError, match="free wake"):
        RingSheet3D(10, 0.1, 2, 8, 1.0, 0.01, 10.0, 1.2, rows_per_step=2,
                    wake=Wake3DOptions(free=True))


def test_concurrent_step_is_bitwise_the_serial_one() -> None:
    # issue 14: the deformed lattice's step shares its kernels with a helper thread; the same
    # arithmetic in the same order, so the same numbers to the last bit (no tolerance)
    n, m = 12, 3
    sheets = [RingSheet3D(n, 0.127, m, 10, 0.99, 0.37 / n, 30.0, 1.225, concurrent=c,
                          rows_per_step=2) for c in (False, True)]
    ref = sheets[0].reference
    xi = ref.stations[:, 0]
    stations = np.stack([xi, 0.01 * np.sin(8.0 * xi)], axis=1)
    colloc = np.stack([ref.colloc[:, 0], 0.01 * np.sin(8.0 * ref.colloc[:, 0])], axis=1)
    slope = 0.08 * np.cos(8.0 * ref.colloc[:, 0])
    nrm = np.stack([-slope, np.ones(n)], axis=1) / np.hypot(slope, 1.0)[:, None]
    vel = np.tile([0.0, 0.3], (n, 1))
    body = BodyPoints(stations, colloc, nrm, nrm, vel, vel)
    out = []
    for sheet in sheets:
        state = sheet.start(body)
        for _ in range(3):
            state, loads = sheet.step(state, body)
        out.append((state.gamma, state.wake_gamma, loads.force_vortex, loads.force_colloc))
    for a, b in zip(*out, strict=True):
        assert np.array_equal(a, b)


def _pitching_loads(rows_per_step: int, centred: bool) -> tuple[float, float]:
    """Mean drag and r.m.s. lift (N) of the 20 x 3 deformed lattice on a flat plate pitching
    about its leading edge, theta = 0.3 sin(omega t), a period of 120 dx / U (omega c / U =
    1.05: whole periods of 120 / k steps), over the last 2 of 5 periods."""
    n, chord, speed, amp = 20, 0.37, 30.0, 0.3
    sheet = RingSheet3D(n, 0.127, 3, 40, 1.0, chord / n, speed, 1.225,
                        rows_per_step=rows_per_step, centred=centred)
    omega = 2.0 * math.pi * speed / (120 * chord / n)
    ref = sheet.reference
    xs, xc = ref.stations[:, 0], ref.colloc[:, 0]

    def body(t: float) -> BodyPoints:
        th, thd = amp * math.sin(omega * t), amp * omega * math.cos(omega * t)
        c, s = math.cos(th), math.sin(th)
        nrm = np.tile([s, c], (n, 1))
        return BodyPoints(np.stack([xs * c, -xs * s], 1), np.stack([xc * c, -xc * s], 1), nrm,
                          nrm, np.stack([-xc * s * thd, -xc * c * thd], 1),
                          np.stack([-xs[:-1] * s * thd, -xs[:-1] * c * thd], 1))

    steps = 5 * 120 // rows_per_step
    state = sheet.start(body(0.0))
    drag, lift = [], []
    for i in range(1, steps + 1):
        state, loads = sheet.step(state, body(i * sheet.dt))
        drag.append(loads.drag)
        lift.append(loads.lift)
    last = slice(steps - 2 * 120 // rows_per_step, None)
    return float(np.mean(drag[last])), float(np.sqrt(np.mean(np.square(lift[last]))))


def test_time_centred_loads_are_second_order_in_dt() -> None:
    # issue 14: the loads at t + 1/2 formed with the surface's terms (normals, tangential
    # velocity) of t + 1 lag by dt / 2: the mean drag of a plate pitching by 0.3 rad (a
    # second-order load, the one most sensitive to the normal's direction) then converges
    # at first order (ratio of successive differences over k = 1, 2, 4: 1.90 measured; 2 for
    # first order) and moves by 7.8 % from k = 1 to 2. Time-centred (the mean of t and t + 1):
    # ratio 3.38 (4 for second order), 0.50 %. Bounds: the orders told apart, 1.5x margins.
    def ratio(centred: bool) -> tuple[float, float]:
        d = [_pitching_loads(k, centred)[0] for k in (1, 2, 4)]
        return (d[2] - d[1]) / (d[1] - d[0]), abs(d[1] / d[0] - 1.0)

    end, end_step = ratio(False)
    mid, mid_step = ratio(True)
    assert 1.5 < end < 2.5 and end_step > 0.05
    assert 2.8 < mid < 5.0 and mid_step < 0.0075


def test_lumped_far_wake_keeps_the_moments_and_converges() -> None:
    # issue 14: the far wake in rings doubling in length level by level. Checks: (a) keep
    # >= the rows: unchanged; (b) each level keeps the circulation-length sum of every strip
    # (the chordwise legs' dipole moment), exactly; (c) the velocity it induces at a body
    # upstream is the full wake's within 2e-3 of the largest velocity (measured 1.0e-3, 2.5e-4,
    # 3.1e-5 for 4, 8, 16 rows kept) for a wake whose strength and shape vary over a
    # wavelength of 60 rows (the paper's cycle sheds ~230 rows a wavelength at 30 m/s on
    # 60 x 5: smoother), the error falling as more rows are kept
    from flagflutter.aero.nonlinear.ring_kernel import ring_induced_uniform
    from flagflutter.aero.nonlinear.rings3d import lumped_wake

    dx, w = 0.01, 60
    x = 0.2 + dx * np.arange(w)
    stations = np.stack([x, 0.01 * np.sin(2 * np.pi * x / (60 * dx))], axis=1)
    rows = np.arange(w)
    gamma = np.outer(np.cos(2 * np.pi * rows / 60.0) + 0.3, [0.6, 1.0, 1.0, 0.6])
    same = lumped_wake(stations, gamma, w)
    assert np.array_equal(same[0], stations) and np.array_equal(same[1], gamma)

    def moment(st, g):  # sum over the finite rings of g * length, per strip
        return (np.diff(st[:, 0])[:, None] * g[:-1]).sum(axis=0)

    flat = np.stack([x, np.zeros(w)], axis=1)
    for keep in (2, 4, 8):
        st, g = lumped_wake(flat, gamma, keep)
        assert st.shape[0] < w and np.allclose(moment(st, g), moment(flat, gamma), rtol=1e-13)
    y_edges = np.linspace(-0.1, 0.1, 5)
    body = np.stack([np.linspace(0.0, 0.19, 20), np.zeros(20)], axis=1)
    full = ring_induced_uniform(stations, y_edges, body, 2, gamma, semi_infinite=True)
    errors = []
    for keep in (4, 8, 16):
        st, g = lumped_wake(stations, gamma, keep)
        got = ring_induced_uniform(st, y_edges, body, 2, g, semi_infinite=True)
        errors.append(np.max(np.abs(got - full)) / np.max(np.abs(full)))
    assert errors[0] < 2e-3 and errors[2] < errors[1] < errors[0]


def _frozen_loads(shift: float) -> tuple[float, float]:
    """Loads of one step of a deformed lattice (k = 2 rows a step, a wake made by 6 steps of a
    flapping plate) with the operators of the surface ``shift`` s earlier, and their largest
    difference from the exact step's, relative to the largest load."""
    n, m = 12, 3
    sheet = RingSheet3D(n, 0.2, m, 14, 1.0, 0.4 / n, 20.0, 1.2, rows_per_step=2)
    body, *_ = _moving_plate(sheet, 0.4, 0.04, 60.0)
    state = sheet.start(body(0.0))
    for i in range(1, 7):
        state, _ = sheet.step(state, body(i * sheet.dt))
    t1 = 7 * sheet.dt
    _, exact = sheet.step(state, body(t1))
    _, frozen = sheet.step(state, body(t1), sheet.operators(state, body(t1 - shift)))
    ref = np.concatenate([exact.force_vortex.ravel(), exact.force_colloc.ravel()])
    got = np.concatenate([frozen.force_vortex.ravel(), frozen.force_colloc.ravel()])
    return float(np.max(np.abs(got - ref)) / np.max(np.abs(ref))), sheet.dt


def test_frozen_operators_are_exact_at_their_surface_and_first_order_away() -> None:
    # issue 14, lever 19: a step with the influence operators (LU, wake velocities) of its own
    # surface is the exact step (an LU solve against LAPACK's gesv: round-off, bound 1e-12);
    # with those of a surface moved by the motion over a time d the loads' error is first order
    # in d (halving d halves it: ratio 2 within 10 %, the second-order part), and small for the
    # coupling's corrections (d ~ 1e-4 dt moves the loads by less than 1e-4 of their size)
    same, dt = _frozen_loads(0.0)
    assert same < 1e-12
    coarse, _ = _frozen_loads(0.02 * dt)
    fine, _ = _frozen_loads(0.01 * dt)
    assert 1.8 < coarse / fine < 2.2
    tiny, _ = _frozen_loads(1e-4 * dt)
    assert 0.0 < tiny < 1e-4


def test_operators_of_a_planar_lattice_are_refused() -> None:
    sheet = RingSheet3D(4, 0.2, 2, 6, 1.0, 0.1, 20.0, 1.2, planar=True)
    with pytest.raises(InputError, match="operators: a planar lattice"):
        sheet.operators(sheet.start(sheet.reference), sheet.reference)
