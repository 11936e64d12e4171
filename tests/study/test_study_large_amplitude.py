"""The ``large-amplitude`` analysis of a study: one run or one up/down speed sweep a point.

A tiny 3D lattice (6 x 1 rings, 6 wake rows, 2 Ritz modes) and 0.1 s per speed keep a point
near 0.2 s; the physics of the numbers is checked elsewhere (tests/large_amplitude), here the
study's plumbing: validation, the per-point numbers, executors and resume.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from flagflutter.case import Case, case_with
from flagflutter.cli import app
from flagflutter.study import StudyError, study_from_dict, sweep
from flagflutter.study.analyses import ANALYSES

xr = pytest.importorskip("xarray")

TINY = {"lattice.chordwise": 6, "lattice.spanwise": 1, "lattice.wake_rows": 6,
        "model.modes": 2}
ONE_SPEED = {"analysis": "large-amplitude", "set": TINY, "options": {"duration": 0.1},
             "grid": {"plate.thickness": [0.35e-3, 0.39e-3], "speed": [30.0, 40.0]}}
SWEEP = {"analysis": "large-amplitude", "set": TINY,
         "options": {"speeds": [20, 30, 40, 50], "direction": "both", "duration": 0.1},
         "grid": {"plate.thickness": [0.35e-3, 0.39e-3]}}
TIMING = ("wall_time_s", "cost_per_step_s")
"""Wall-clock variables: the only ones that differ between two runs of the same point."""


def _physics(ds):
    return ds.drop_vars([v for v in TIMING if v in ds.data_vars])


def _counter():
    seen: list = []
    return seen, seen.append


@pytest.mark.parametrize(("options", "message"), [
    ({}, "options.speed: 'large-amplitude' needs exactly one of speed or speeds, in [options] "
         "or [grid] (got 0)"),
    ({"speed": 30, "speeds": [30, 32]}, "needs exactly one of speed or speeds"),
    ({"speed": 30, "direction": "up"},
     "options.direction: only with speeds (an up/down sweep as one point) (got 'up')"),
    ({"speeds": 30}, "options.speeds: must be a list of 1 to 1000 numbers in m/s (got 30)"),
    ({"speeds": []}, "options.speeds: must be a list of 1 to 1000 numbers in m/s (got [])"),
    ({"speeds": [20, -1]}, "options.speeds[1]: must be > 0 m/s (got -1.0)"),
    ({"speeds": [20, 2000]}, "options.speeds[1]: must be <= 1000 m/s (got 2000.0)"),
    ({"speeds": [20, "30"]}, "options.speeds[1]: must be a number in m/s (got '30')"),
    ({"speeds": [20, 30, 20]}, "options.speeds: values must be distinct (got [20, 30, 20])"),
    ({"speeds": [20, 30], "direction": "sideways"},
     "options.direction: must be one of 'up', 'down', 'both' (got 'sideways')"),
    ({"speed": 30, "aerodynamics": "planar"},
     "options.aerodynamics: must be one of 'nonlinear', 'linear' (got 'planar')"),
    ({"speed": 30, "interface": "paper"},
     "options.interface: 'paper' needs aerodynamics = 'linear'"),
    ({"speed": 30, "duration": 1.0, "window": 2.0},
     "options.window: must be <= duration = 1 s (got 2)"),
    ({"speed": 30, "duration": 0.0}, "options.duration: must be > 0 s (got 0.0)"),
    ({"speed": 30, "initial-amplitude": 0.6},
     "options.initial-amplitude: must be <= 0.5 (got 0.6)"),
    ({"speed": 30, "frozen-geometry": 1},
     "options.frozen-geometry: must be true or false (got 1)"),
    ({"speed": 30, "durration": 1.0},
     "options.durration: unknown option of 'large-amplitude' (did you mean 'duration'?)"),
])
def test_options_are_checked_before_anything_runs(options, message):
    # One line naming the option, as for the other analyses (exact text: it is the contract).
    with pytest.raises(StudyError) as info:
        study_from_dict({"analysis": "large-amplitude", "options": options,
                         "grid": {"plate.thickness": [0.39e-3]}})
    assert message in str(info.value) and "\n" not in str(info.value)


def test_speeds_are_not_a_grid_axis_and_the_cli_says_so_in_one_line(tmp_path):
    with pytest.raises(StudyError, match=r"grid.speeds\[0\]: must be a single value"):
        study_from_dict({"analysis": "large-amplitude", "grid": {"speeds": [[20, 30]]}})
    path = tmp_path / "bad.toml"
    path.write_text(textwrap.dedent("""
        analysis = "large_amplitude"
        [options]
        speeds = [20, 0]
        [grid]
        "plate.thickness" = [0.39e-3]
    """))
    result = CliRunner().invoke(app, ["sweep", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.output.strip() == "error: options.speeds[1]: must be > 0 m/s (got 0.0)"


def test_option_table_matches_the_large_amplitude_functions():
    # The study's choices, defaults and ranges are those of run_large_amplitude_lco and
    # large_amplitude_sweep (a drift would let a study accept what the run refuses).
    from flagflutter.large_amplitude import limit_cycle, sweep
    from flagflutter.large_amplitude.march import AERODYNAMICS, STRUCTURES
    from flagflutter.large_amplitude.march3d import INTERFACES

    opts = ANALYSES["large-amplitude"].options
    assert opts["aerodynamics"].choices == AERODYNAMICS
    assert opts["structure"].choices == STRUCTURES
    assert opts["interface"].choices == INTERFACES
    assert opts["direction"].choices == sweep.DIRECTIONS
    assert opts["duration"].default == limit_cycle.DEFAULT_DURATION_S
    assert opts["rtol"].default == limit_cycle.DEFAULT_RTOL
    assert (opts["speed"].low, opts["speed"].high) == limit_cycle.SPEED_RANGE
    assert (opts["duration"].low, opts["duration"].high) == limit_cycle.DURATION_RANGE


def test_one_speed_grid_on_local_processes_and_a_dask_local_cluster_agree(tmp_path):
    # 2 x 2 grid over a case field and the speed. The same deterministic computation with
    # single-threaded BLAS in every worker: equal to the last bit (assert_identical) but for
    # the wall-clock variables.
    pytest.importorskip("distributed")
    local = sweep(ONE_SPEED, tmp_path / "local", workers=2)
    dask = sweep(ONE_SPEED, tmp_path / "dask", workers=2, scheduler="local")
    assert (local["status"].values == "ok").all()
    xr.testing.assert_identical(_physics(local), _physics(dask))
    # each point is what run_large_amplitude_lco computes for its case (same code: exact)
    from flagflutter.large_amplitude.limit_cycle import run_large_amplitude_lco

    case = case_with(Case(), **TINY, **{"plate.thickness": 0.39e-3})
    one = run_large_amplitude_lco(case, 40.0, duration=0.1)
    point = local.sel({"plate.thickness": 0.39e-3, "speed": 40.0})
    assert float(point["rms_tip_w_over_l"]) == one.rms_tip_w_over_l
    assert float(point["frequency_hz"]) == one.frequency_hz
    assert float(point["peak_tip_w_over_l"]) == one.peak_tip_w_over_l
    # above the onset of this coarse lattice everywhere (growing), and more so for the faster
    # flow and the thinner plate (D ~ h^3: its onset is lower): an O(1) ordering, no tolerance
    rms, growth = local["rms_tip_w_over_l"].values, local["growth_rate_per_s"].values
    assert (growth > 0).all()
    assert (rms[:, 1] > rms[:, 0]).all() and (rms[0] > rms[1]).all()


def test_a_sweep_is_one_point_with_its_onset_and_hysteresis_numbers(tmp_path):
    # The derived numbers follow from the per-speed lists by the report's definitions
    # (sweep_numbers): exact, they are the same floats. The up- and down-legs are aligned with
    # speeds_m_s; the top speed of a "both" sweep is run once (up).
    ds = sweep(SWEEP, tmp_path / "out", workers=1)
    assert (ds["status"].values == "ok").all()
    assert ds["speeds_m_s"].values[0].tolist() == [20.0, 30.0, 40.0, 50.0]
    floor = 0.01  # the seed amplitude (initial-amplitude's default)
    for i in range(ds.sizes["plate.thickness"]):
        up = ds["up_final_rms_tip_w_over_l"].values[i]
        down = ds["down_final_rms_tip_w_over_l"].values[i]
        speeds = ds["speeds_m_s"].values[i]
        assert np.isnan(down[-1]) and ds["down_outcome"].values[i].endswith("not run")
        onset = speeds[np.argmax(up >= floor)] if (up >= floor).any() else np.nan
        assert float(ds["onset_up_m_s"].values[i]) == onset
        low = speeds[:-1][down[:-1] >= floor].min()  # this sweep never falls back below floor
        assert float(ds["lowest_down_m_s"].values[i]) == low
        assert float(ds["hysteresis_width_m_s"].values[i]) == onset - low
        top = np.nanmax([ds["up_rms_tip_w_over_l"].values[i],
                         ds["down_rms_tip_w_over_l"].values[i]])
        assert float(ds["largest_rms"].values[i]) == top
        assert ds["up_start"].values[i].startswith("seeded")
    # the continued down-leg of these short, unsettled runs keeps oscillating below the
    # up-sweep's onset: a hysteresis band of at least one speed step (10 m/s) at every h
    assert (ds["hysteresis_width_m_s"].values >= 10.0).all()
    assert int(ds["runs"].values[0]) == 7  # 4 up + 3 down


def test_resume_after_an_interruption_runs_only_the_missing_points(tmp_path):
    # Interrupted (Ctrl-C) after two of the four points: the rerun must run two and read two
    # back untouched (their files, wall times included, as the first run wrote them), and the
    # Dataset equals an uninterrupted run's but for the wall times.
    out = tmp_path / "out"

    def interrupt(p):
        if p.done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(ONE_SPEED, out, workers=1, progress=interrupt)
    first = {f.name: f.read_text() for f in (out / "points").glob("*.json")}
    assert len(first) == 2
    events, progress = _counter()
    resumed = sweep(ONE_SPEED, out, workers=1, progress=progress)
    assert events[-1].done == 2 and events[-1].skipped == 2
    assert {f.name: f.read_text() for f in (out / "points").glob("*.json")
            if f.name in first} == first  # finished points untouched
    fresh = sweep(ONE_SPEED, tmp_path / "fresh", workers=1)
    xr.testing.assert_identical(_physics(resumed), _physics(fresh))
    assert not np.array_equal(resumed["wall_time_s"].values, fresh["wall_time_s"].values)


def test_the_example_hysteresis_study_is_valid():
    # examples/studies/large_amplitude_hysteresis.toml (docs/studies.md): it must load, with
    # one sweep point a thickness and the sweep's options resolved as documented.
    from pathlib import Path

    from flagflutter.study import load_study

    path = Path(__file__).parents[2] / "examples" / "studies" / "large_amplitude_hysteresis.toml"
    study = load_study(path)
    points = list(study.points())
    assert study.analysis == "large-amplitude" and study.size == 3
    assert [p.case["plate"]["thickness"] for p in points] == [0.35e-3, 0.39e-3, 0.43e-3]
    assert points[0].options["speeds"] == [22.0, 25.0, 28.0, 31.0, 34.0]
    assert points[0].options["direction"] == "both" and points[0].options["duration"] == 1.5
