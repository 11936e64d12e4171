"""Limit cycles by time marching (paper Section 4.2.2) and speed sweeps."""

from __future__ import annotations

import numpy as np
import pytest

from flagflutter.case import Case
from flagflutter.cubic.lco import lco_sweep, run_lco
from flagflutter.errors import InputError
from flagflutter.report.reference import load_reference

RATIO = 1.05  # fast transient (growth ~2/s) so that 6 s of marching reach the limit cycle


@pytest.fixture(scope="module")
def stiffness_lco(model, rom_flutter):
    return run_lco(Case(), speed_ratio=RATIO, nonlinearity="stiffness", duration=6.0,
                   model=model, flutter=rom_flutter)


def test_stiffness_only_limit_cycle(stiffness_lco, rom_flutter):
    # Paper Fig. 18 / Sect. 4.2.2: with the curvature nonlinearity alone the flutter mode
    # saturates in a steady LCO whose frequency is slightly above the linear flutter frequency
    # (hardening). The amplitude is a few per cent of L (paper: rms 0.065 at 1.017 U_f).
    r = stiffness_lco
    assert r.outcome == "lco"
    # The branch is supercritical and its amplitude grows with the speed: at 1.05 U_f it lies
    # between the documented r.m.s. at 1.017 U_f (0.0733) and at 30 m/s = 1.064 U_f (0.1496)
    # (docs/validation.md, 20 s marches); measured 0.1298 after 6 s.
    assert 0.0733 < r.rms_tip_w_over_l < 0.1496
    # Regression pin of our own value (not a literature value): 0.1298 to 1 %, the time-step
    # error bounded by the step-halving test below.
    assert r.rms_tip_w_over_l == pytest.approx(0.1298, rel=0.01)
    assert r.peak_tip_w_over_l == pytest.approx(np.sqrt(2) * r.rms_tip_w_over_l, rel=0.05)
    assert r.frequency_hz > rom_flutter.flutter_frequency_hz
    # r.m.s. along the chord (Fig. 16): zero at the clamp, largest at the trailing edge
    assert r.chord_rms[0] == pytest.approx(0.0, abs=1e-12)
    assert r.chord_rms[-1] == pytest.approx(r.rms_tip_w_over_l, rel=1e-6)
    assert np.argmax(r.chord_rms) == len(r.chord_rms) - 1


def test_halving_the_step_changes_the_lco_by_less_than_one_percent(stiffness_lco, model,
                                                                     rom_flutter):
    # Issue requirement: the LCO amplitude is converged in time step to 1 %.
    half = run_lco(Case(), speed_ratio=RATIO, nonlinearity="stiffness", duration=6.0,
                   dt=stiffness_lco.dt_s / 2, model=model, flutter=rom_flutter)
    assert half.outcome == "lco"
    rel = abs(half.rms_tip_w_over_l - stiffness_lco.rms_tip_w_over_l)
    assert rel / stiffness_lco.rms_tip_w_over_l < 0.01
    assert half.frequency_hz == pytest.approx(stiffness_lco.frequency_hz, rel=0.005)


def test_documented_lco_at_1_017_flutter_speed(model, rom_flutter):
    # docs/validation.md, "LCO of the paper case against Section 4.2.2": ROM Ra = 11, stiffness
    # nonlinearity, U = 1.017 U_f (the paper's 30 / 29.5), 20 s from the flutter mode at
    # w_tip/L = 0.01: U = 28.67 m/s, r.m.s. w_tip/L = 0.0733, 22.02 Hz, each checked to half a
    # unit of its printed last digit; against the paper's 0.065 that is the documented +10 to
    # +13 %, and the frequency the documented 0.9 % above the linear flutter frequency
    # (paper: 0.8 %). The 20 s march takes about 0.3 s.
    paper = load_reference()["lco_rms_stiffness"].value
    assert paper == 0.065
    r = run_lco(Case(), speed_ratio=1.017, nonlinearity="stiffness", duration=20.0,
                initial_amplitude=0.01, model=model, flutter=rom_flutter)
    assert r.outcome == "lco"
    assert abs(r.speed_m_s - 28.67) <= 0.005
    assert abs(r.rms_tip_w_over_l - 0.0733) <= 0.00005
    assert abs(r.frequency_hz - 22.02) <= 0.005
    assert 1.10 <= r.rms_tip_w_over_l / paper <= 1.13
    shift = 100.0 * (r.frequency_hz / rom_flutter.flutter_frequency_hz - 1.0)
    assert abs(shift - 0.9) <= 0.05


@pytest.mark.slow
def test_rom_lco_approaches_full_model_as_ra_grows(model):
    # At the same U / U_f of each model, the ROM's LCO must approach the full model's as Ra
    # grows (the ROM with every mode is the full model).
    full = run_lco(Case(), speed_ratio=RATIO, aero="full", nonlinearity="stiffness",
                   duration=6.0, model=model)
    errs = []
    for ra in (11, 41):
        rom = run_lco(Case(), speed_ratio=RATIO, aero="rom", rom_modes=ra,
                      nonlinearity="stiffness", duration=6.0, model=model)
        errs.append(abs(rom.rms_tip_w_over_l - full.rms_tip_w_over_l))
    assert full.outcome == "lco"
    assert errs[1] < errs[0]
    assert errs[1] / full.rms_tip_w_over_l < 0.03


def test_sweep_continues_from_the_previous_state(model):
    # Each speed starts from the final state of the one before (paper Figs. 17, 19-20), in
    # the order up then down.
    res = lco_sweep(Case(), [28.8, 29.4], direction="both", nonlinearity="stiffness",
                    duration=2.0)
    assert [r.direction for r in res] == ["up", "up", "down"]
    assert [r.speed_m_s for r in res] == [28.8, 29.4, 28.8]
    for prev, nxt in zip(res, res[1:], strict=False):
        np.testing.assert_array_equal(nxt.history.q[0], prev.history.theta[3:])


def test_bad_lco_input_is_rejected(model, rom_flutter):
    with pytest.raises(InputError, match="speed"):
        run_lco(Case(), speed=30.0, speed_ratio=1.0, model=model, flutter=rom_flutter)
    with pytest.raises(InputError, match="nonlinearity"):
        run_lco(Case(), speed=30.0, nonlinearity="quadratic", model=model, flutter=rom_flutter)
    with pytest.raises(InputError, match="dt"):
        run_lco(Case(), speed=30.0, aero="full", dt=1e-4, model=model)
    with pytest.raises(InputError, match="duration"):
        run_lco(Case(), speed=30.0, duration=-1.0, model=model, flutter=rom_flutter)
    with pytest.raises(InputError, match="direction"):
        lco_sweep(Case(), [30.0], direction="sideways")
