"""Linear flutter of the paper case (Section 4.1.2, Figs. 4-5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flagflutter.case import Case, case_with
from flagflutter.errors import InputError
from flagflutter.linear.eigen import dense_growth_rate
from flagflutter.linear.flutter import refine_flutter, run_flutter
from flagflutter.linear.system import build_model

FAST = {"speed_range": (15.0, 45.0), "points": 16}
PAPER_UF, PAPER_FF = 29.5, 22.5  # paper Section 4.1.2


@pytest.fixture(scope="module")
def paper_full():
    return run_flutter(Case(), **FAST)


@pytest.fixture(scope="module")
def paper_rom():
    return run_flutter(Case(), aero="rom", rom_modes=11, **FAST)


def test_flutter_of_paper_case_near_paper(paper_full):
    # The paper's 29.5 m/s / 22.5 Hz come from the same lattice but unstated choices (force
    # sampling, clamp placement); our force-sampling alternatives alone span 26.3-28.5 m/s at
    # this lattice (docs/validation.md). 10 % on speed and 3 % on frequency bound what such
    # choices do; a sign or scaling error moves U_f by far more (2D theory: 13 m/s).
    u, f = paper_full.flutter_speed_m_s, paper_full.flutter_frequency_hz
    assert abs(u - PAPER_UF) / PAPER_UF < 0.10
    assert abs(f - PAPER_FF) / PAPER_FF < 0.03


def test_flutter_is_a_second_mode_flutter(paper_full):
    # The paper: the flutter mode is dominated by the second bending mode (Figs. 4b, 16),
    # and it is the branch that starts from the second natural frequency that goes unstable.
    assert paper_full.critical_branch == 1
    p = paper_full.mode_participation
    assert p[1] == p.max()
    assert np.sum(p**2) == pytest.approx(1.0, rel=1e-12)
    # the flutter frequency lies between the first two natural frequencies (coalescence-like)
    fn = paper_full.natural_frequencies_hz
    assert fn[0] < paper_full.flutter_frequency_hz < fn[1]


def test_flutter_speed_is_a_root_to_the_tolerance(paper_full):
    # Brent's method brackets U_f to 1e-3 m/s: the dense spectrum at U_f -/+ 0.01 m/s (ten
    # tolerances) must be stable / unstable; the dense max Re(s) at U_f is ~0.
    model = build_model(Case())
    u = paper_full.flutter_speed_m_s
    below, _ = dense_growth_rate(model.full(u - 0.01))
    above, _ = dense_growth_rate(model.full(u + 0.01))
    assert below < 0 < above
    omega = 2 * math.pi * paper_full.flutter_frequency_hz
    assert abs(paper_full.dense_growth_rate_per_s) < 1e-4 * omega


def test_rom_ra11_close_to_full(paper_rom, paper_full):
    # Paper: Ra = 11 with static correction gives "virtually identical" U_f and f_f. Ours
    # differ by 1.7 % in U_f (documented); 3 % / 2 % bounds a correct ROM of this size.
    du = abs(paper_rom.flutter_speed_m_s - paper_full.flutter_speed_m_s)
    df = abs(paper_rom.flutter_frequency_hz - paper_full.flutter_frequency_hz)
    assert du / paper_full.flutter_speed_m_s < 0.03
    assert df / paper_full.flutter_frequency_hz < 0.02
    assert paper_rom.rom_modes == 11


def test_flutter_speed_scales_with_sqrt_of_stiffness(paper_full):
    # Similarity: the nondimensional groups (mass ratio, U*, L0/L, b/L, lattice) do not change
    # when D is scaled at fixed m_p, so U_f and f_f scale with sqrt(D) exactly (to the root
    # tolerance, 1e-3 m/s -> 1e-4 relative).
    base = paper_full
    stiff = run_flutter(case_with(Case(), **{"plate.youngs_modulus": 4 * 72e9}),
                        speed_range=(30.0, 90.0), points=16)
    assert stiff.flutter_speed_m_s == pytest.approx(2 * base.flutter_speed_m_s, rel=1e-4)
    assert stiff.flutter_frequency_hz == pytest.approx(2 * base.flutter_frequency_hz, rel=1e-4)
    assert stiff.reduced_flutter_velocity == pytest.approx(base.reduced_flutter_velocity, rel=1e-4)


def test_two_dimensional_theory_flutters_much_earlier(paper_full):
    # Conclusions: 2D theory does not agree with the experiment for the onset of flutter. An
    # infinite span has no tip relief, so its loads are larger and U_f lower; ours is about
    # half the 3D value.
    two_d = run_flutter(case_with(Case(), **{"model.aerodynamics": "2d"}),
                        speed_range=(5.0, 30.0), points=26)
    assert two_d.flutter_speed_m_s < 0.7 * paper_full.flutter_speed_m_s


def test_more_modes_change_flutter_little(paper_full):
    # Paper Fig. 5: U_f converges for n_x >= 3 (rises slightly with n_x). 0.5 %.
    u3 = paper_full.flutter_speed_m_s
    u4 = run_flutter(case_with(Case(), **{"model.modes": 4}), **FAST).flutter_speed_m_s
    assert u4 >= u3 - 1e-3
    assert abs(u4 - u3) / u3 < 0.005


def test_refinement_from_predictor_matches_tracking(paper_full):
    # The secant corrector on the wake-condensed full model must land on the tracked root.
    model = build_model(Case())
    s0 = 1j * 2 * math.pi * paper_full.flutter_frequency_hz
    u, s = refine_flutter(model.condensed, 27.0, s0, tolerance=1e-5)
    assert u == pytest.approx(paper_full.flutter_speed_m_s, abs=2e-3)
    assert s.imag / (2 * math.pi) == pytest.approx(paper_full.flutter_frequency_hz, abs=1e-3)


def test_no_flutter_in_range_is_reported_not_raised():
    r = run_flutter(Case(), speed_range=(5.0, 20.0), points=6)
    assert r.flutter_speed_m_s is None
    assert r.to_dict()["flutter_speed_m_s"] is None
    assert r.notes


def test_bad_options_raise_input_errors():
    with pytest.raises(InputError, match="speed_range"):
        run_flutter(Case(), speed_range=(30.0, 10.0))
    with pytest.raises(InputError, match="aero"):
        run_flutter(Case(), aero="cfd")
    with pytest.raises(InputError, match="speed_range"):
        run_flutter(Case(), speed_range=(35.0, 45.0), points=5)


def test_cli_flutter_rom_json_and_save(tmp_path):
    # The real command end to end: one JSON object equal to the API result, and --save files
    # that reload (NetCDF through xarray, CSV with one row per speed and branch).
    from typer.testing import CliRunner

    from flagflutter.cli import app

    runner = CliRunner()
    nc, csv = tmp_path / "f.nc", tmp_path / "f.csv"
    args = ["flutter", "--aero", "rom", "--speed-min", "15", "--speed-max", "45", "--json"]
    out = runner.invoke(app, [*args, "--save", str(nc)])
    assert out.exit_code == 0, out.output
    import json

    data = json.loads(out.stdout)
    api = run_flutter(Case(), aero="rom", speed_range=(15.0, 45.0))
    assert data["flutter_speed_m_s"] == pytest.approx(api.flutter_speed_m_s, abs=1e-9)
    xr = pytest.importorskip("xarray")
    ds = xr.open_dataset(nc)
    assert ds["damping"].shape == (56, 3)
    assert ds.attrs["flutter_speed_m_s"] == pytest.approx(api.flutter_speed_m_s)
    ds.close()
    out = runner.invoke(app, [*args, "--save", str(csv)])
    assert out.exit_code == 0
    rows = csv.read_text().strip().splitlines()
    assert rows[0] == "speed_m_s,branch,damping_per_s,frequency_hz"
    assert len(rows) == 1 + 56 * 3
    bad = runner.invoke(app, [*args, "--save", str(tmp_path / "f.txt")])
    assert bad.exit_code == 2


def test_flutter_beyond_a_branch_collision_by_dense_eigenvalues():
    """A heavy-fluid bare flag (M* = 2): the structural branches meet (coalescence) before
    flutter and the tracking cannot tell them apart; the search goes on with dense eigenvalues
    and finds U_f where the largest real part over the whole pencil changes sign (checked
    0.05 m/s either side)."""
    from flagflutter.linear.flutter import _dense_system

    base = case_with(Case(), **{"support.length": 0.0, "model.modes": 6,
                                "lattice.chordwise": 40, "lattice.spanwise": 6,
                                "lattice.wake_rows": 40})
    p = base.plate
    case = case_with(base, **{"flow.density": 2.0 * p.density * p.thickness / p.length})
    model = build_model(case)
    r = run_flutter(case, speed_range=(2.0, 100.0), model=model)
    assert r.flutter_speed_m_s is not None
    assert any("dense eigenvalues" in n for n in r.notes)
    u = r.flutter_speed_m_s
    below = dense_growth_rate(_dense_system(model, u - 0.05, "full", 11))[0]
    above = dense_growth_rate(_dense_system(model, u + 0.05, "full", 11))[0]
    assert below < 0 < above


@pytest.mark.slow
def test_coarsely_sampled_first_speed_starts_by_coupling_homotopy():
    """A wide heavy-fluid flag from 2 m/s: the step dx/U resolves the sixth mode by
    omega dt ~ 8 rad and Newton from the in-vacuo guesses fails there (this used to be an
    InputError). The start roots now come from a homotopy in the aerodynamic coupling, so the
    run from 2 m/s gives the flutter point of a run from 8 m/s (measured 20.985116 and
    20.985111 m/s): within twice the bracketing tolerance, 2e-3 m/s. Slow: ~50 s."""
    base = case_with(Case(), **{"support.length": 0.0, "model.modes": 6,
                                "lattice.chordwise": 40, "lattice.spanwise": 6,
                                "lattice.wake_rows": 40, "plate.width": 0.54})
    p = base.plate
    mstar = 0.05 * 200 ** (10 / 13)
    case = case_with(base, **{"flow.density": mstar * p.density * p.thickness / p.length})
    low = run_flutter(case, speed_range=(2.0, 100.0))
    high = run_flutter(case, speed_range=(8.0, 100.0))
    assert abs(low.flutter_speed_m_s - high.flutter_speed_m_s) < 2e-3
    assert low.flutter_frequency_hz > 1.0


def test_dense_fallback_takes_an_oscillation_of_the_plate_not_the_neutral_wake_mode():
    """Relaxation 1 keeps the wake's total circulation: the pencil has the eigenvalue z = 1,
    s ~ 4e-12 1/s by round-off, the largest real part below flutter (issue 16: the dense
    fallback took it for flutter at 0 Hz). The fallback's choice leaves it out and takes the
    plate's least stable oscillation: below flutter (10 m/s) the damped second branch
    (measured -2.387 + 159.14i 1/s, structural share 0.96), above (17 m/s) the unstable one,
    which is then also the largest real part of the pencil."""
    from flagflutter.linear.eigen import structural_share
    from flagflutter.linear.factored import factored_system
    from flagflutter.linear.flutter import _dense_system, _plate_oscillation

    case = case_with(Case(), **{"model.aerodynamics": "2d", "lattice.chordwise": 20,
                                "lattice.spanwise": 3, "lattice.wake_rows": 60,
                                "lattice.wake_relaxation": 1.0})
    model = build_model(case)
    for u, unstable in ((10.0, False), (17.0, True)):
        dense = _dense_system(model, u, "full", 11)
        z = dense.eigenvalues()
        s = dense.continuous(z)
        top = np.nanmax(np.where(np.isfinite(s), s.real, -np.inf))
        k = _plate_oscillation(factored_system(model, u), s, z, dense.dt)
        assert k is not None
        f1, f2 = model.natural_frequencies_hz[:2]
        # an oscillation between the first two natural frequencies (the flutter branch)
        assert f1 < s[k].imag / (2 * np.pi) < f2
        assert structural_share(factored_system(model, u), z[k]) > 0.5
        if unstable:
            assert s[k].real > 0 and s[k].real == top
        else:
            # the neutral mode is the pencil's largest real part (|s| dt < 1e-9), not chosen
            assert abs(top) * dense.dt < 1e-9 and s[k].real < -1.0
