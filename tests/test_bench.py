"""Smoke test of the benchmark suite (``flagflutter bench``); the real run is not part of the
default tests (it takes about a minute): see docs/performance.md and benchmarks/."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from flagflutter.bench import run_bench
from flagflutter.cli import app

KEYS = ("full_march_s_per_simulated_s", "rom_march_s_per_simulated_s", "direct_speedup",
        "direct_max_difference", "flutter_solve_s", "fine_lattice_flutter_s",
        "fine_lattice_peak_mib", "large_amplitude_s_per_step",
        "large_amplitude_s_per_simulated_s", "large_amplitude_lattice_evaluations_per_step",
        "large_amplitude_x_linear_step")


def test_bench_quick_json_has_the_brief_keys():
    # --quick runs every benchmark once with short settings (a 10 x 60 "fine" lattice): the
    # JSON must carry the brief's keys with meaningful values. Even in a 20-step comparison
    # the fast path must beat the direct algorithm (by far more than 1x: it skips a 366 x 366
    # LU per Newton iteration) and agree with it to 1e-8.
    result = CliRunner().invoke(app, ["bench", "--quick", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for key in KEYS:
        assert data[key] is not None and data[key] > 0, key
    assert data["direct_speedup"] > 10
    assert data["direct_max_difference"] < 1e-8
    assert data["flutter_speed_m_s"] == pytest.approx(27.72, abs=0.01)
    assert data["fine_lattice_vortices"] == 10 * (60 + 60)  # strips x (chordwise + wake)
    assert data["fine_lattice_peak_mib"] >= data["fine_lattice_baseline_mib"]
    assert data["quick"] is True and data["repeat"] == 1
    assert len(data["machine"]["load_average_before"]) == 3
    assert set(data["targets"]) and all(isinstance(v, bool) for v in data["targets"].values())
    # the large-amplitude section: the paper's lattice, its ratio to this run's linear step
    assert data["large_amplitude_lattice"].startswith("60 x 5, 60 wake rows (3d")
    assert data["large_amplitude_x_linear_step"] == pytest.approx(
        data["large_amplitude_s_per_step"] / (1e-6 * data["full_march_us_per_step"]), rel=1e-12)
    assert len(data["large_amplitude_load_average_before"]) == 3


def test_large_amplitude_section_numbers_are_consistent():
    # A tiny 3D lattice, ~50 steps. Per simulated second = per step x steps per simulated
    # second, and steps x dt = the simulated time (definitions: rel 1e-12). Every residual of
    # the march is one lattice step, so the counted evaluations are 1 + corrections per step
    # plus finite-difference Jacobians of `modes` lattice steps each: the excess over the
    # estimate is a whole number of Jacobians (to round-off of the means, 1e-9).
    from flagflutter.bench import large_amplitude_bench
    from flagflutter.case import Case, case_with

    case = case_with(Case(), **{"lattice.chordwise": 6, "lattice.spanwise": 1,
                                "lattice.wake_rows": 6, "model.modes": 2})
    la = large_amplitude_bench(case, duration=0.1, linear_step_s=1e-6)
    for key in ("s_per_step", "s_per_simulated_s", "steps_per_simulated_s", "dt_s",
                "lattice_evaluations_per_step", "lattice_evaluations_per_step_estimate",
                "x_linear_step", "simulated_s", "setup_s"):
        assert la[key] is not None and la[key] > 0, key
    assert la["s_per_simulated_s"] == pytest.approx(
        la["s_per_step"] * la["steps_per_simulated_s"], rel=1e-12)
    assert la["steps"] * la["dt_s"] == pytest.approx(la["simulated_s"], rel=1e-12)
    assert la["steps"] == round(0.1 / la["dt_s"]) and la["stopped"] is None
    assert la["lattice_evaluations_source"] in ("march info", "counted RingSheet3D.step calls")
    assert la["x_linear_step"] == pytest.approx(la["s_per_step"] / 1e-6, rel=1e-12)
    excess = (la["lattice_evaluations_per_step"] - la["lattice_evaluations_per_step_estimate"])
    jacobians = excess * la["steps"] / 2
    assert excess >= -1e-12 and jacobians == pytest.approx(round(jacobians), abs=1e-9)
    assert la["lattice_evaluations_per_step_estimate"] == pytest.approx(
        1.0 + la["mean_corrections_per_step"], rel=1e-12)


def test_bench_rejects_bad_options():
    # A clear InputError naming the option, exit 2 on the command line.
    from flagflutter.errors import InputError

    with pytest.raises(InputError, match="repeat"):
        run_bench(repeat=0)
    result = CliRunner().invoke(app, ["bench", "--direct-steps", "0"])
    assert result.exit_code == 2
    assert "direct_steps" in result.output
