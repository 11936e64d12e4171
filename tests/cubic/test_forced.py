"""Forced response in vacuo (paper Section 4.1.1, Fig. 3): linear FRF, peak shifts, hysteresis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flagflutter.cubic.forced import linear_tip_response, run_forced, sweep_frequencies
from flagflutter.errors import InputError

DT = 1.0 / 2048.0


def test_tustin_warping_size(model):
    # The trapezoidal step maps i Omega to i (2/h) tan(Omega h / 2): a relative frequency warp
    # of (Omega h)^2 / 12 = 6.4e-4 at 28.6 Hz and dt = 1/2048 s, i.e. 0.018 Hz. That is small
    # against the frequency step (0.1 Hz) but not against the half-power bandwidth 2 zeta f =
    # 0.29 Hz: on the flanks of the resonance it moves the amplitude by several per cent.
    f2 = model.natural_frequencies_hz[1]
    assert f2 == pytest.approx(28.586, abs=1e-3)
    f = np.linspace(f2 - 0.4, f2 + 0.4, 8001)
    cont = np.abs(linear_tip_response(model, f, 1.0))
    disc = np.abs(linear_tip_response(model, f, 1.0, dt=DT))
    warp = (2 * math.pi * f2 * DT) ** 2 / 12
    assert f[np.argmax(cont)] - f[np.argmax(disc)] == pytest.approx(warp * f2, abs=2e-4)
    assert abs(disc[np.argmax(cont)] / cont.max() - 1) < 0.01  # at the peak: < 1 %
    assert np.max(np.abs(disc / cont - 1)) > 0.03  # on the flanks: not negligible


@pytest.mark.parametrize("frequency", [28.3, 28.586, 28.8])
def test_linear_amplitude_from_rest_matches_modal_response(model, frequency):
    # From rest, 20 s at one frequency: the mode-2 start-up transient has decayed by
    # exp(-19 / 1.11 s) and the slower mode-1 one (7 s) to ~0.1 % of the response; the half
    # peak-to-peak of the sampled sine is low by at most 1 - cos(pi f dt) = 1e-3. Against the
    # exact steady state of the discrete step (the warped modal response): 0.5 %. Against the
    # continuous modal response the warping adds up to 6 % on the flanks; at the natural
    # frequency it is 0.65 %, inside the 1 % asked for.
    amp = 0.01
    r = run_forced(amplitude=amp, start_hz=frequency, stop_hz=frequency, dwell_s=20.0,
                   nonlinearity="none", initial="rest", model=model)
    measured = r.tip_amplitude_w_over_l[0]
    disc = abs(linear_tip_response(model, frequency, amp, dt=DT))
    assert measured == pytest.approx(disc, rel=5e-3)
    if frequency == 28.586:
        assert measured == pytest.approx(abs(linear_tip_response(model, frequency, amp)),
                                         rel=0.01)


def test_linear_sweep_peak_and_amplitudes(model):
    # A default (5 s dwell) up-sweep through the second resonance. Each frequency continues
    # from the last state, so the window [4 s, 5 s] still carries exp(-4 / 1.11) = 3 % of the
    # change of the complex response between neighbouring frequencies (up to 30 % of it near
    # the peak): 1 % bounds it. The peak lies on the 0.1 Hz grid next to 28.586 Hz.
    amp = 0.01
    r = run_forced(amplitude=amp, start_hz=28.0, stop_hz=29.2, nonlinearity="none",
                   model=model)
    assert r.dwell_s == 5.0 and r.measure_s == 1.0 and r.dt_s == DT
    assert abs(r.peak_frequency_hz - model.natural_frequencies_hz[1]) < 0.1
    disc = np.abs(linear_tip_response(model, r.frequencies_hz, amp, dt=DT))
    np.testing.assert_allclose(r.tip_amplitude_w_over_l, disc, rtol=0.01)
    assert r.jump_frequencies_hz.size == 0  # a linear resonance has no jump
    # the Fig. 3(b) history: last second of every dwell, end to end
    m = round(1.0 / DT)
    assert r.history_tip_w_over_l.shape == (len(r.frequencies_hz) * m,)
    assert np.all(np.diff(r.history_t_s) > 0)
    assert r.history_t_s[-1] == pytest.approx(len(r.frequencies_hz) - DT)
    d = r.to_dict()
    for key in ("frequencies_hz", "tip_amplitude_w_over_l", "peak_frequency_hz",
                "peak_tip_w_over_l", "jump_frequencies_hz"):
        assert key in d
    assert d["frequencies_hz"] == pytest.approx(list(r.frequencies_hz))


def test_sweep_frequencies():
    up = sweep_frequencies(25.0, 35.0, 0.1)
    assert len(up) == 101 and up[0] == 25.0 and up[-1] == 35.0
    assert up[1] == 25.1  # rounded, no 25.100000000000001
    np.testing.assert_array_equal(sweep_frequencies(25.0, 35.0, 0.1, "down"), up[::-1])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"amplitude": -0.1}, "amplitude"),
        ({"amplitude": math.nan}, "amplitude"),
        ({"amplitude": 0.1, "start_hz": 30.0, "stop_hz": 29.0}, "stop_hz"),
        ({"amplitude": 0.1, "start_hz": 0.0}, "start_hz"),
        ({"amplitude": 0.1, "step_hz": 0.0}, "step_hz"),
        ({"amplitude": 0.1, "step_hz": -0.1}, "step_hz"),
        ({"amplitude": 0.1, "direction": "sideways"}, "direction"),
        ({"amplitude": 0.1, "nonlinearity": "quadratic"}, "nonlinearity"),
        ({"amplitude": 0.1, "dwell_s": 0.5}, "dwell_s"),
        ({"amplitude": 0.1, "measure_s": 0.0}, "measure_s"),
        ({"amplitude": 0.1, "dt": 0.01}, "dt"),
        ({"amplitude": 0.1, "initial": "somewhere"}, "initial"),
        ({"amplitude": 0.1, "phase": "random"}, "phase"),
    ],
)
def test_bad_input_names_the_field(model, kwargs, name):
    with pytest.raises(InputError, match=rf"^{name}:") as info:
        run_forced(model=model, **kwargs)
    assert info.value.field == name


# --- nonlinear variants (paper Fig. 3a) -------------------------------------------------------

# F L^2 / D = 0.13: trailing-edge w/L about 0.1 at the linear peak, where the paper's peak shifts
# are visible in this model (the stiffness-only up-sweep peaks at 29.3 Hz, as in the paper; see
# scripts/forced_peaks.py). Short bands around the jumps and 2 s dwells (measured over the last
# 0.5 s) keep the cost down: amplitudes then carry up to exp(-1.5 / 1.11) = 26 % of the change
# between neighbouring frequencies, so only shifts of >= 0.3 Hz (3 grid steps) and the presence
# of jumps and hysteresis are asserted, not amplitudes.
NL_AMPLITUDE = 0.13
NL_OPTIONS = {"dwell_s": 2.0, "measure_s": 0.5}
SOFT_BAND = (27.6, 28.2)
STIFF_BAND = (28.6, 29.6)  # starts below the bistable band (from 29.0 the linear state
# lies in the basin of the lower branch)


@pytest.fixture(scope="module")
def sweeps(model):
    def run(variant, band, direction="up"):
        return run_forced(amplitude=NL_AMPLITUDE, start_hz=band[0], stop_hz=band[1],
                          nonlinearity=variant, direction=direction, model=model, **NL_OPTIONS)

    return {
        "stiffness": run("stiffness", STIFF_BAND),
        "inertia": run("inertia", SOFT_BAND),
        "full": run("full", SOFT_BAND),
        "full_down": run("full", SOFT_BAND, "down"),
    }


def test_stiffness_hardens_inertia_softens(model, sweeps):
    # Curvature (stiffness) nonlinearity: hardening, the up-sweep follows the upper branch past
    # the linear peak and drops at a jump; axial inertia: softening, the up-sweep jumps up below
    # the linear peak; both together: softening (inertia dominates for mode 2), jump a little
    # higher than inertia alone because the curvature term hardens.
    f2 = model.natural_frequencies_hz[1]
    stiff, inert, full = sweeps["stiffness"], sweeps["inertia"], sweeps["full"]
    assert stiff.peak_frequency_hz >= f2 + 0.3
    assert inert.peak_frequency_hz <= f2 - 0.3
    assert full.peak_frequency_hz <= f2 - 0.3
    for r in (stiff, inert, full):
        assert r.jump_frequencies_hz.size == 1, r.nonlinearity
        assert r.divergence is None and r.newton_iterations <= 5
    # hardening: a drop just above the peak; softening: a rise just below it
    k = np.searchsorted(stiff.frequencies_hz, stiff.jump_frequencies_hz[0])
    assert stiff.tip_amplitude_w_over_l[k] < 0.5 * stiff.tip_amplitude_w_over_l[k - 1]
    assert stiff.jump_frequencies_hz[0] > stiff.peak_frequency_hz
    for r in (inert, full):
        k = np.searchsorted(r.frequencies_hz, r.jump_frequencies_hz[0])
        assert r.tip_amplitude_w_over_l[k] > 2.0 * r.tip_amplitude_w_over_l[k - 1]
    assert full.jump_frequencies_hz[0] >= inert.jump_frequencies_hz[0]


def test_softening_sweep_hysteresis(sweeps):
    # Full model, same band up and down: below the up-sweep's jump the up-sweep stays on the
    # lower branch while the down-sweep, coming from above, stays on the upper branch (its own
    # jump down lies below the band): more than twice the amplitude at every such frequency.
    up, down = sweeps["full"], sweeps["full_down"]
    assert down.direction == "down" and down.frequencies_hz[0] == SOFT_BAND[1]
    np.testing.assert_allclose(np.sort(down.frequencies_hz), up.frequencies_hz)
    a_up = dict(zip(up.frequencies_hz, up.tip_amplitude_w_over_l, strict=True))
    a_down = dict(zip(down.frequencies_hz, down.tip_amplitude_w_over_l, strict=True))
    below = [f for f in up.frequencies_hz if f < up.jump_frequencies_hz[0]]
    assert len(below) >= 3
    for f in below:
        assert a_down[f] > 2.0 * a_up[f], f
    assert down.jump_frequencies_hz.size == 0


def test_divergence_stops_the_sweep(model):
    # A force far beyond the model's range drives |w/L| past max_tip: the sweep stops and says
    # where, keeping the frequencies completed before.
    r = run_forced(amplitude=0.05, start_hz=28.4, stop_hz=28.8, nonlinearity="none",
                   dwell_s=1.0, max_tip=0.03, model=model)
    assert r.diverged and r.divergence["frequency_hz"] > 28.4
    assert len(r.frequencies_hz) >= 1 and np.all(r.tip_amplitude_w_over_l <= 0.03)
    assert "max" in r.divergence["cause"] or "exceeded" in r.divergence["cause"]


def test_cli_forced_json_and_bad_input():
    # The CLI conventions: one JSON object on stdout; InputError -> exit 2 naming the field.
    import json

    from typer.testing import CliRunner

    from flagflutter.cli import app

    runner = CliRunner()
    res = runner.invoke(app, ["forced", "--amplitude", "0.01", "--start", "28.5", "--stop",
                              "28.6", "--dwell", "1", "--nonlinearity", "none", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["frequencies_hz"] == [28.5, 28.6] and data["nonlinearity"] == "none"
    assert data["peak_frequency_hz"] == 28.6
    bad = runner.invoke(app, ["forced", "--amplitude", "0.01", "--step", "0", "--json"])
    assert bad.exit_code == 2 and bad.stdout == ""
    assert "step_hz" in bad.stderr


@pytest.mark.slow
def test_paper_like_sweeps_order_of_peaks(model):
    # Paper-like up-sweeps (0.1 Hz, default 5 s dwell) over 26-31 Hz: stiffness-only peak above
    # the linear one, inertia-only and full below, full between inertia and linear; each
    # nonlinear variant has exactly one jump, the linear one none.
    peaks, jumps = {}, {}
    for v in ("none", "stiffness", "inertia", "full"):
        r = run_forced(amplitude=NL_AMPLITUDE, start_hz=26.0, stop_hz=31.0, nonlinearity=v,
                       model=model)
        peaks[v], jumps[v] = r.peak_frequency_hz, r.jump_frequencies_hz
    assert peaks["stiffness"] > peaks["none"] > peaks["full"] >= peaks["inertia"]
    assert abs(peaks["none"] - model.natural_frequencies_hz[1]) < 0.1
    assert jumps["none"].size == 0
    for v in ("stiffness", "inertia", "full"):
        assert jumps[v].size == 1, v


def test_dataset_and_csv(model, tmp_path):
    xr = pytest.importorskip("xarray")
    r = run_forced(amplitude=0.01, start_hz=28.5, stop_hz=28.7, dwell_s=1.0,
                   nonlinearity="none", model=model)
    ds = r.to_dataset()
    assert ds.sizes == {"frequency": 3, "time": 3 * round(1.0 / DT)}
    np.testing.assert_array_equal(ds["tip_amplitude"].values, r.tip_amplitude_w_over_l)
    path = tmp_path / "forced.nc"
    ds.to_netcdf(path)
    with xr.open_dataset(path) as back:
        assert back.attrs["nonlinearity"] == "none"
        np.testing.assert_allclose(back["history_tip"].values, r.history_tip_w_over_l)
    rows = r.rows_csv().splitlines()
    assert rows[0].startswith("frequency_hz,tip_amplitude_w_over_l") and len(rows) == 4
