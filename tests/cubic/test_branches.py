"""Limit-cycle branches: continuation against time marching, the Hopf normal form, stability."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import Case
from flagflutter.cubic.branches import limit_cycle_at_speed, run_branches
from flagflutter.cubic.lco import run_lco
from flagflutter.errors import InputError
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model


@pytest.fixture(scope="module")
def paper():
    case = Case()
    model = build_model(case)
    flutter = run_flutter(case, aero="rom", model=model)
    return case, model, flutter


@pytest.fixture(scope="module")
def stiffness_branch(paper):
    case, model, flutter = paper
    return run_branches(case, aero="rom", nonlinearity="stiffness", harmonics=3, model=model,
                        flutter=flutter, max_points=40, amplitude_max=0.15)


@pytest.fixture(scope="module")
def full_branch(paper):
    case, model, flutter = paper
    return run_branches(case, aero="rom", nonlinearity="full", harmonics=3, model=model,
                        flutter=flutter, max_points=40, amplitude_max=0.15)


def test_branch_starts_at_the_flutter_point(paper, stiffness_branch):
    """The refined Hopf point is the flutter analysis's (tolerance 1e-3 m/s of its bracket)."""
    _, _, flutter = paper
    assert stiffness_branch.hopf.speed_m_s == pytest.approx(flutter.flutter_speed_m_s, abs=2e-3)
    assert stiffness_branch.hopf.frequency_hz == pytest.approx(flutter.flutter_frequency_hz,
                                                               rel=1e-4)


@pytest.mark.parametrize("ratio", [1.005, 1.017, 1.04])
def test_stiffness_branch_agrees_with_time_marching(paper, stiffness_branch, ratio):
    """Issue 7: amplitude within 1 %, frequency within 0.2 % of the marched LCO (the march's
    own error: a 40 s run leaves a transient of ~0.1 % at 1.005 U_f; FFT peak interpolation
    ~1e-4)."""
    case, model, flutter = paper
    u = ratio * flutter.flutter_speed_m_s
    hb = limit_cycle_at_speed(stiffness_branch, u, model=model)
    lco = run_lco(case, aero="rom", speed_ratio=ratio, nonlinearity="stiffness", duration=40.0,
                  model=model, flutter=flutter)
    assert lco.outcome == "lco"
    assert hb.rms_tip_w_over_l == pytest.approx(lco.rms_tip_w_over_l, rel=0.01)
    assert hb.frequency_hz == pytest.approx(lco.frequency_hz, rel=0.002)


def test_amplitude_converges_in_harmonics(paper, stiffness_branch):
    """H = 3 is converged: r.m.s. within 1e-4 of H = 7 at 1.04 U_f (cubic terms: harmonics
    fall by ~(amplitude)^2 per order); H = 1 is within 1 %."""
    _, model, flutter = paper
    u = 1.04 * flutter.flutter_speed_m_s
    a = {h: limit_cycle_at_speed(stiffness_branch, u, model=model, harmonics=h).rms_tip_w_over_l
         for h in (1, 3, 7)}
    assert a[3] == pytest.approx(a[7], rel=1e-4)
    assert a[1] == pytest.approx(a[7], rel=0.01)


def test_normal_form_predicts_the_small_amplitude_branch(stiffness_branch, full_branch):
    """U - U_h = mu2 A^2 (A the first-harmonic trailing-edge amplitude) at the first points:
    the normal-form coefficient within 3 % of the branch's secant slope (O(A^2) correction)."""
    for br in (stiffness_branch, full_branch):
        p = br.points[2]
        n = p.coefficients.shape[0] // 2
        del n
        a1 = np.sqrt(2.0) * p.rms_tip_w_over_l  # one harmonic dominates at this amplitude
        slope = (p.speed_m_s - br.hopf.speed_m_s) / a1**2
        assert slope == pytest.approx(br.hopf.speed_coefficient, rel=0.03)


def test_criticality_and_stability(stiffness_branch, full_branch):
    """Curvature alone: supercritical, stable cycles above U_f. With the inertia terms:
    subcritical (l1 > 0), unstable cycles below U_f, no fold up to r.m.s. w/L = 0.15."""
    s, f = stiffness_branch, full_branch
    assert s.criticality == "supercritical" and s.hopf.lyapunov_coefficient < 0
    assert all(p.stable for p in s.points[1:])
    assert all(p.speed_m_s > s.hopf.speed_m_s for p in s.points[1:])
    assert f.criticality == "subcritical" and f.hopf.lyapunov_coefficient > 0
    assert not any(p.stable for p in f.points[1:])
    assert all(p.speed_m_s < f.hopf.speed_m_s for p in f.points[1:])
    assert f.fold_speeds_m_s == []
    for br in (s, f):  # Hill check: the phase multiplier is 1
        assert max(p.phase_multiplier_error for p in br.points) < 1e-4


def test_unstable_cycle_separates_decay_from_growth(paper, full_branch):
    """Below U_f the unstable cycle is the edge of the equilibrium's basin: a march started at
    0.7 of its amplitude decays, one at 1.4 of it grows (the subcritical jump, by marching)."""
    case, model, flutter = paper
    ratio = 0.97
    u = ratio * flutter.flutter_speed_m_s
    cyc = limit_cycle_at_speed(full_branch, u, model=model)
    peak = cyc.peak_tip_w_over_l
    small = run_lco(case, aero="rom", speed_ratio=ratio, nonlinearity="full", duration=6.0,
                    initial_amplitude=0.7 * peak, model=model, flutter=flutter)
    large = run_lco(case, aero="rom", speed_ratio=ratio, nonlinearity="full", duration=6.0,
                    initial_amplitude=1.4 * peak, model=model, flutter=flutter)
    hs, hl = small.history, large.history
    last = hs.t > hs.t[-1] - 1.0
    assert np.max(np.abs(hs.tip[last])) < 0.5 * 0.7 * peak
    assert large.outcome == "diverged" or np.max(np.abs(hl.tip)) > 2 * peak


def test_tracked_multipliers_equal_dense_hill_on_the_rom(paper):
    """The full model's stability method (Newton on the aerodynamics-eliminated Hill problem)
    gives the ROM's dense-Hill largest multiplier to 1e-5 along a branch (per-period
    multipliers raise the per-step ones to the ~200th power, so a 1e-8 eigen-solver error in
    the dense Hill problem shows as 1e-6)."""
    case, model, flutter = paper
    kw = dict(aero="rom", nonlinearity="full", harmonics=3, model=model, flutter=flutter,
              max_points=8)
    dense = run_branches(case, hill="dense", **kw)
    tracked = run_branches(case, hill="tracked", **kw)
    for a, b in zip(dense.points[1:], tracked.points[1:], strict=True):
        assert a.max_multiplier == pytest.approx(b.max_multiplier, abs=1e-5)


def test_unresolved_hill_multipliers_leave_stability_unknown_with_a_note(paper, monkeypatch):
    """Where the dense Hill problem cannot tell the exponents' copies apart (seen on the bare
    flag's ROM: every eigenvector centred on an edge harmonic), the branch is still returned:
    those points' stability is None, and a note says where and what to use instead (it used to
    raise ValueError from inside numpy)."""
    import flagflutter.cubic.branches as branches
    from flagflutter.cubic.floquet import HillError

    case, model, flutter = paper

    def fail(*args, **kwargs):
        raise HillError("copies not separated")

    monkeypatch.setattr(branches, "hill_multipliers", fail)
    res = run_branches(case, aero="rom", nonlinearity="full", harmonics=3, model=model,
                       flutter=flutter, max_points=4, hill="dense")
    assert res.points and all(p.stable is None and p.max_multiplier is None for p in res.points)
    assert any(f"stability unknown at {len(res.points)} of {len(res.points)} points" in note
               for note in res.notes)


def test_bad_input_names_the_field(paper):
    case, model, flutter = paper
    with pytest.raises(InputError, match="harmonics"):
        run_branches(case, harmonics=0, model=model, flutter=flutter, aero="rom")
    with pytest.raises(InputError, match="nonlinearity"):
        run_branches(case, nonlinearity="none", model=model, flutter=flutter, aero="rom")
    with pytest.raises(InputError, match="amplitude_max"):
        run_branches(case, amplitude_max=2.0, model=model, flutter=flutter, aero="rom")


def test_fold_is_found_where_stability_changes(paper):
    """A constructed case with a fold: the inertia tensor scaled by 0.3 (the curvature terms
    then win at small amplitude, supercritical, and lose at larger ones). The branch turns
    once; cycles before the fold are stable, after it unstable (a saddle-node of cycles), and
    the fold speed is the branch's highest speed within the parabola's error (0.02 m/s)."""
    import dataclasses

    case, model, flutter = paper
    t = dataclasses.replace(model.tensors, inertia=0.3 * model.tensors.inertia)
    weak = dataclasses.replace(model, tensors=t)
    br = run_branches(case, aero="rom", nonlinearity="full", harmonics=3, model=weak,
                      flutter=flutter, max_points=60, amplitude_max=0.3)
    assert br.criticality == "supercritical"
    assert len(br.fold_speeds_m_s) == 1
    speeds = np.array([p.speed_m_s for p in br.points])
    top = int(np.argmax(speeds))
    assert br.fold_speeds_m_s[0] == pytest.approx(speeds[top], abs=0.02)
    assert br.fold_speeds_m_s[0] >= speeds[top] - 1e-9
    assert all(p.stable for p in br.points[1:top])
    assert not any(p.stable for p in br.points[top + 1:])


def test_cli_branches_json(tmp_path):
    """`flagflutter branches --json` prints the issue's keys; --save and --plot write files."""
    import json

    from typer.testing import CliRunner

    from flagflutter.cli import app

    out = tmp_path / "b.csv"
    png = tmp_path / "b.png"
    res = CliRunner().invoke(app, ["branches", "--aero", "rom", "--nonlinearity", "stiffness",
                                   "--harmonics", "2", "--max-points", "5", "--save", str(out),
                                   "--plot", str(png), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    for key in ("hopf_speed_m_s", "criticality", "fold_speeds_m_s", "branch"):
        assert key in data
    assert data["criticality"] == "supercritical"
    assert {"speed_m_s", "rms_tip_w_over_l", "frequency_hz", "stable"} <= set(data["branch"][0])
    assert out.is_file() and png.is_file()
    bad = CliRunner().invoke(app, ["branches", "--harmonics", "0", "--aero", "rom"])
    assert bad.exit_code == 2 and "harmonics" in bad.output


@pytest.mark.slow
def test_full_model_branch_agrees_with_time_marching_and_dense_hill():
    """Full lattice model (360 aerodynamic states): stiffness-only cycle at 1.017 U_f within
    1 % / 0.2 % of time marching (measured 0.02 % / 1e-7), and the tracked multipliers against
    the dense Hill problem of the whole state (2,562 unknowns at H = 3) to 1e-5 (about ten
    minutes: the dense eigen-solve)."""
    from flagflutter.cubic.floquet import hill_multipliers
    from flagflutter.cubic.harmonic_balance import HarmonicBalance

    case = Case()
    model = build_model(case)
    fl = run_flutter(case, aero="full", model=model)
    br = run_branches(case, aero="full", nonlinearity="stiffness", harmonics=3, model=model,
                      flutter=fl, amplitude_max=0.12)
    u = 1.017 * fl.flutter_speed_m_s
    hb = limit_cycle_at_speed(br, u, model=model)
    lco = run_lco(case, aero="full", speed_ratio=1.017, nonlinearity="stiffness",
                  duration=30.0, model=model, flutter=fl)
    assert hb.rms_tip_w_over_l == pytest.approx(lco.rms_tip_w_over_l, rel=0.01)
    assert hb.frequency_hz == pytest.approx(lco.frequency_hz, rel=0.002)
    p = br.points[len(br.points) // 2]
    eq = HarmonicBalance(model.tensors, "stiffness", 3, model.time_scale)
    rho, _, triv = hill_multipliers(eq, p.coefficients, 2 * np.pi * p.frequency_hz,
                                    model.full(p.speed_m_s))
    dense = float(np.delete(np.abs(rho), triv).max())
    assert dense == pytest.approx(p.max_multiplier, abs=1e-5)
