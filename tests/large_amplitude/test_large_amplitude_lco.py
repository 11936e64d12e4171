"""Large-amplitude LCO runs and speed sweeps: measurement, continuation, checkpoints, CLI, figure.

The sweep logic is tested with an injected fake marcher (a closed-form history whose final state
encodes the speed and the start), the measurement on real tiny 2D runs of the exact plate in the
nonlinear lattice (12 elements, 2 Ritz coordinates: 5-10 ms per step).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from flagflutter.case import Case, case_with
from flagflutter.cli import app
from flagflutter.errors import InputError
from flagflutter.large_amplitude.common import LargeAmplitudeResult
from flagflutter.large_amplitude.limit_cycle import run_large_amplitude_lco
from flagflutter.large_amplitude.sweep import large_amplitude_sweep
from flagflutter.linear.eigen import dense_growth_rate
from flagflutter.linear.flutter import run_flutter
from flagflutter.linear.system import build_model

FREQ = 20.0  # Hz, of the fake histories
DT = 1e-3  # s


class FakeMarcher:
    """Closed-form stand-in for march_large_amplitude.

    Below 10 m/s the tip decays as exp(-20 t); from 10 m/s it is a steady sine of amplitude
    0.01 U / 10 + (a0[0] if continued); at 13 m/s the march stops (blow-up). The final state is
    a = (amplitude, U), adot = (2 U, starting amplitude), so the next call shows what it got.
    ``fail_at`` (call number) raises KeyboardInterrupt, as a killed run.
    """

    def __init__(self, fail_at: int | None = None) -> None:
        self.calls: list[tuple[float, np.ndarray | None, np.ndarray | None]] = []
        self.fail_at = fail_at

    def __call__(self, case, speed, duration, *, aerodynamics="nonlinear", structure="exact",
                 a0=None, adot0=None, initial_amplitude=0.01, progress=None, **kw):
        if self.fail_at is not None and len(self.calls) + 1 == self.fail_at:
            raise KeyboardInterrupt
        self.calls.append((speed, None if a0 is None else a0.copy(),
                           None if adot0 is None else adot0.copy()))
        t = np.arange(int(round(duration / DT)) + 1) * DT
        start = initial_amplitude if a0 is None else float(a0[0])
        if speed < 10.0:
            amp = start * np.exp(-20.0 * t)
        elif speed == 16.0:  # a small steady cycle, below the re-seeding floor
            amp = np.full_like(t, 1e-4)
        else:
            amp = np.full_like(t, 0.01 * speed / 10.0 + (0.0 if a0 is None else start))
        w = amp * np.sin(2 * np.pi * FREQ * t)
        stopped = None
        if speed == 13.0:
            t, w, amp = t[:50], w[:50], amp[:50]
            stopped = "trailing-edge |w/L| exceeded 1.5 at t = 0.05 s"
        a = np.zeros((t.size, 2))
        a[:, 0] = amp
        a[-1, 1] = speed
        adot = np.zeros((t.size, 2))
        adot[-1] = (2 * speed, start)
        if progress is not None:
            progress(0.5)
            progress(1.0)
        return LargeAmplitudeResult(t=t, a=a, adot=adot, tip_w_over_l=w,
                                    tip_x_over_l=1.0 - 0.5 * w**2, speed_m_s=speed, dt_s=DT,
                                    coupling_iterations=3, stopped=stopped)


def _comparable(results):
    """to_dict without the wall-clock fields (they differ from run to run)."""
    out = []
    for r in results:
        d = r.to_dict()
        d.pop("wall_time_s")
        d.pop("cost_per_step_s")
        out.append(d)
    return out


CASE = Case()
OPTS = dict(duration=1.0, window_s=0.1)


def test_both_runs_up_then_down_and_passes_the_state():
    """'both' = up, then down from the top without repeating it; each run after the first
    starts from exactly the previous final (a, adot) (bit-for-bit: it is passed, not
    recomputed)."""
    fake = FakeMarcher()
    res = large_amplitude_sweep(CASE, [12.0, 10.0, 11.0], direction="both", marcher=fake, **OPTS)
    assert [(r.speed_m_s, r.direction) for r in res] == [
        (10.0, "up"), (11.0, "up"), (12.0, "up"), (11.0, "down"), (10.0, "down")]
    assert fake.calls[0][1] is None and res[0].start == "seeded"
    for prev, call, r in zip(res[:-1], fake.calls[1:], res[1:], strict=True):
        np.testing.assert_array_equal(call[1], prev.final_a)
        np.testing.assert_array_equal(call[2], prev.final_adot)
        assert r.start == "continued"
    # the fake's steady sine: r.m.s. = amplitude / sqrt(2) to the window's sampling (1e-3)
    assert res[0].outcome == "lco"
    assert res[0].rms_tip_w_over_l == pytest.approx(0.01 / math.sqrt(2), rel=1e-3)
    assert res[0].frequency_hz == pytest.approx(FREQ, rel=1e-2)  # FFT peak interpolation


def test_reseeds_after_a_decay_and_after_a_stop():
    """A decayed run or a stopped one is followed by a seeded start (a0 None:
    initial_amplitude in the first Ritz coordinate); a steady cycle is continued, also a small
    one (1e-4 < initial_amplitude / 10 at 16 m/s)."""
    fake = FakeMarcher()
    speeds = [8.0, 9.0, 10.0, 13.0, 14.0, 15.0, 16.0, 17.0]
    res = large_amplitude_sweep(CASE, speeds, marcher=fake, **OPTS)
    assert [r.outcome for r in res] == ["decay", "decay", "lco", "diverged", "lco", "lco",
                                        "lco", "lco"]
    assert [r.start for r in res] == ["seeded", "seeded", "seeded", "continued", "seeded",
                                      "continued", "continued", "continued"]
    assert [c[1] is None for c in fake.calls] == [True, True, True, False, True, False, False,
                                                  False]
    assert res[3].rms_tip_w_over_l is None and res[3].stopped
    assert res[6].final_rms_tip_w_over_l < 1e-3
    np.testing.assert_array_equal(fake.calls[7][1], res[6].final_a)


def test_checkpoint_resume_after_interruption(tmp_path):
    """A run killed at its 4th speed and started again reads the 3 finished speeds back (no
    march), continues from the 3rd one's stored final state and returns the same list as an
    uninterrupted run (equal to the last bit: JSON keeps float64 exactly)."""
    speeds = [10.0, 11.0, 12.0]
    ref = large_amplitude_sweep(CASE, speeds, direction="both", marcher=FakeMarcher(), **OPTS)
    folder = tmp_path / "ck"
    with pytest.raises(KeyboardInterrupt):
        large_amplitude_sweep(CASE, speeds, direction="both", marcher=FakeMarcher(fail_at=4),
                              checkpoint=folder, **OPTS)
    again = FakeMarcher()
    seen = []
    res = large_amplitude_sweep(CASE, speeds, direction="both", marcher=again,
                                checkpoint=folder, on_result=seen.append, **OPTS)
    assert [c[0] for c in again.calls] == [11.0, 10.0]  # only the unfinished speeds
    np.testing.assert_array_equal(again.calls[0][1], ref[2].final_a)
    assert _comparable(res) == _comparable(ref)
    assert len(seen) == 5
    # a third call marches nothing
    third = FakeMarcher()
    assert _comparable(large_amplitude_sweep(CASE, speeds, direction="both", marcher=third,
                                             checkpoint=folder, **OPTS)) == _comparable(ref)
    assert third.calls == []
    # other options, other key: nothing reused
    other = FakeMarcher()
    large_amplitude_sweep(CASE, speeds, direction="up", marcher=other, checkpoint=folder,
                          **OPTS)
    assert len(other.calls) == 3


def test_corrupt_or_partial_checkpoint_file_is_ignored(tmp_path):
    """A truncated file of speed 2 (and a leftover temporary file) makes speeds 2.. run again,
    from the state of speed 1; the result is still that of an uninterrupted run."""
    speeds = [10.0, 11.0, 12.0, 14.0]
    ref = large_amplitude_sweep(CASE, speeds, marcher=FakeMarcher(), **OPTS)
    folder = tmp_path / "ck"
    large_amplitude_sweep(CASE, speeds, marcher=FakeMarcher(), checkpoint=folder, **OPTS)
    (run_dir,) = [p for p in folder.iterdir() if p.is_dir()]
    f2 = run_dir / "0002.json"
    f2.write_text(f2.read_text()[: len(f2.read_text()) // 2])
    (run_dir / ".0003.json.abc.tmp").write_text("{")
    again = FakeMarcher()
    res = large_amplitude_sweep(CASE, speeds, marcher=again, checkpoint=folder, **OPTS)
    assert [c[0] for c in again.calls] == [12.0, 14.0]
    assert _comparable(res) == _comparable(ref)
    assert not list(run_dir.glob(".*.tmp"))
    record = json.loads(f2.read_text())
    assert record["index"] == 2 and record["result"]["speed_m_s"] == 12.0


@pytest.mark.parametrize(("kwargs", "field"), [
    (dict(speeds=[10.0, -1.0]), "speeds"),
    (dict(speeds=[]), "speeds"),
    (dict(speeds=[10.0], duration=0.0), "duration"),
    (dict(speeds=[10.0], direction="sideways"), "direction"),
    (dict(speeds=[10.0], aerodynamics="cubic"), "aerodynamics"),
    (dict(speeds=[10.0], structure="cubic"), "structure"),
    (dict(speeds=[10.0], initial_amplitude=2.0), "initial_amplitude"),
])
def test_bad_input_names_the_field_and_range(kwargs, field):
    fake = FakeMarcher()
    speeds = kwargs.pop("speeds")
    with pytest.raises(InputError, match=field) as info:
        large_amplitude_sweep(CASE, speeds, marcher=fake, **kwargs)
    assert info.value.field == field
    assert fake.calls == []  # rejected before any march
    with pytest.raises(InputError, match=r"speed: must be in \(0, 1000\] m/s"):
        run_large_amplitude_lco(CASE, math.nan, marcher=fake)


def test_cost_per_step_from_the_marchers_info_when_given():
    """A marcher that reports its own step count and cost (set-up and JIT excluded, as the 3D
    one does in ``info``) is believed; without ``info`` the cost is wall time / steps."""
    from dataclasses import dataclass, field

    @dataclass(frozen=True)
    class WithInfo(LargeAmplitudeResult):
        info: dict = field(default_factory=dict)

    fake = FakeMarcher()

    def reporting(*args, **kwargs):
        r = fake(*args, **kwargs)
        return WithInfo(**{k: getattr(r, k) for k in LargeAmplitudeResult.__dataclass_fields__
                           if k != "info"}, info={"steps": 999, "cost_per_step_s": 0.125})

    r = run_large_amplitude_lco(CASE, 12.0, marcher=reporting, **OPTS)
    assert (r.steps, r.cost_per_step_s) == (999, 0.125)
    r = run_large_amplitude_lco(CASE, 12.0, marcher=FakeMarcher(), **OPTS)
    assert r.steps == 1000  # 1 s at 1 ms
    assert r.cost_per_step_s == pytest.approx(r.wall_time_s / 1000, rel=1e-12)


# --- real tiny 2D runs --------------------------------------------------------------------


def _tiny_2d(**changes):
    return case_with(Case(), **{"lattice.chordwise": 12, "model.aerodynamics": "2d",
                                "lattice.force_sampling": "vortex", "model.modes": 2,
                                "plate.damping_ratio": 0.05, **changes})


@pytest.fixture(scope="module")
def tiny_flutter():
    case = _tiny_2d()
    fl = run_flutter(case, aero="full", speed_range=(6.0, 40.0), points=18)
    assert fl.flutter_speed_m_s is not None
    return case, fl.flutter_speed_m_s


def test_real_2d_run_below_flutter_decays(tiny_flutter):
    """At half the linear flutter speed of the same tiny 2D case (15.8 m/s with zeta = 0.05)
    the exact plate in the nonlinear lattice, started at w/L = 0.01, decays: classified
    "decay" (last 0.1 s window below 1e-3 of the first, still falling) after 1.5 s. The wake
    is kept whole (wake_length = inf): the default far-wake merge at 10 chords disturbs the
    plate at ~1e-5 w/L when the starting vortex is merged, which is above the 1e-3 decay
    criterion of a 0.01 start."""
    from flagflutter.aero.nonlinear.sheet2d import WakeOptions

    case, u_f = tiny_flutter
    r = run_large_amplitude_lco(case, 0.5 * u_f, duration=1.5, window_s=0.1,
                                wake=WakeOptions(wake_length=math.inf))
    assert r.stopped is None
    assert r.outcome == "decay"
    assert r.final_rms_tip_w_over_l < 1e-4  # two decades below the 0.01 seed at least
    assert r.growth_rate_per_s < 0
    assert r.steps == round(1.5 / r.dt_s)
    assert r.cost_per_step_s > 0 and r.coupling_iterations >= 1


def test_real_2d_run_above_flutter_grows_at_the_linear_rate(tiny_flutter):
    """At 1.5 U_f from w/L = 1e-6 the tip amplitude grows at the rate and frequency of the
    linear model's flutter root s (Eq. 24, same 2D lattice and damping; measured 22.0 against
    21.9 1/s and 22.3 against 22.1 Hz): within 5 %, the error of a slope through two 0.1 s
    window r.m.s. values of a growing sine (2.2 periods a window) and of the FFT of one window;
    the amplitude stays below 0.01, so the nonlinear terms are O(1e-4)."""
    case, u_f = tiny_flutter
    u = 1.5 * u_f
    rate, s = dense_growth_rate(build_model(case).full(u))
    assert s.imag > 0  # an oscillatory (flutter) root
    r = run_large_amplitude_lco(case, u, duration=0.4, window_s=0.1, initial_amplitude=1e-6)
    assert r.stopped is None and r.peak_tip_w_over_l < 0.01
    assert r.outcome == "not_converged"  # still growing: neither steady nor decaying
    assert r.growth_rate_per_s == pytest.approx(rate, rel=0.05)
    assert r.frequency_hz == pytest.approx(s.imag / (2 * np.pi), rel=0.05)


# --- CLI ----------------------------------------------------------------------------------


@pytest.fixture
def runner():
    return CliRunner()


TINY_SET = ["--set", "model.aerodynamics=2d", "--set", "lattice.chordwise=12",
            "--set", "model.modes=2", "--set", "lattice.force_sampling=vortex"]


@pytest.mark.parametrize("args", [
    ["--speed", "10", "--aerodynamics", "linear"],
    ["--speed", "10", "--structure", "linear"],
    ["--speed", "10", "--checkpoint", "ck"],
    ["--speed", "10", "--model", "large-amplitude", "--aero", "rom"],
    ["--speed", "10", "--model", "large-amplitude", "--rom-modes", "5"],
    ["--speed", "10", "--model", "large-amplitude", "--nonlinearity", "stiffness"],
    ["--speed-ratio", "1.1", "--model", "large-amplitude"],
    ["--speeds", "10:5:1", "--model", "large-amplitude"],
    ["--speed", "10", "--model", "large-amplitude", "--duration", "-1"],
])
def test_cli_option_of_the_other_model_is_one_line_exit_2(runner, args):
    result = runner.invoke(app, ["lco", *args])
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr


def test_cli_single_run_json(runner, tmp_path):
    """One JSON object with the summary, the final state (2 Ritz coordinates) and the history
    (t, tip w/L, tip x/L of equal length; t from 0 to the duration within one step)."""
    csv = tmp_path / "h.csv"
    result = runner.invoke(app, ["lco", *TINY_SET, "--model", "large-amplitude", "--speed", "8",
                                 "--duration", "0.06", "--save", str(csv), "--json"])
    assert result.exit_code == 0, result.stderr
    d = json.loads(result.stdout)
    for key in ("speed_m_s", "outcome", "rms_tip_w_over_l", "peak_tip_w_over_l", "frequency_hz",
                "growth_rate_per_s", "aerodynamics", "structure", "dt_s", "duration_s", "steps",
                "wall_time_s", "cost_per_step_s", "coupling_iterations", "stopped",
                "final_state", "history"):
        assert key in d, key
    assert d["model"] == "large-amplitude" and d["lattice"] == "2d"
    assert (d["aerodynamics"], d["structure"]) == ("nonlinear", "exact")
    assert len(d["final_state"]["a"]) == 2
    h = d["history"]
    assert len(h["t_s"]) == len(h["tip_w_over_l"]) == len(h["tip_x_over_l"]) == d["steps"] + 1
    assert abs(h["t_s"][-1] - 0.06) <= d["dt_s"]
    # the seed: 0.01 to first order in the exact kinematics (the O(a^3) rest is ~1e-4)
    assert h["tip_w_over_l"][0] == pytest.approx(0.01, rel=1e-3)
    assert csv.read_text().splitlines()[0].startswith("time_s,tip_w_over_l,tip_x_over_l,a1")


def test_cli_sweep_csv_checkpoint_plot(runner, tmp_path):
    """A 'both' sweep of 2 speeds runs 3: CSV rows and JSON list in run order; run again with
    the checkpoint it marches nothing (the JSON is the same but for wall time)."""
    args = ["lco", *TINY_SET, "--model", "large-amplitude", "--speeds", "8:9:1", "--direction",
            "both", "--duration", "0.03", "--save", str(tmp_path / "s.csv"), "--checkpoint",
            str(tmp_path / "ck"), "--plot", str(tmp_path / "s.png"), "--json"]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.stderr
    rows = json.loads(first.stdout)
    assert [(r["speed_m_s"], r["direction"]) for r in rows] == [
        (8.0, "up"), (9.0, "up"), (8.0, "down")]
    assert len((tmp_path / "s.csv").read_text().splitlines()) == 4
    assert (tmp_path / "s.png").stat().st_size > 10_000
    second = runner.invoke(app, args)
    strip = [{k: v for k, v in r.items() if k not in ("wall_time_s", "cost_per_step_s")}
             for r in json.loads(second.stdout)]
    assert strip == [{k: v for k, v in r.items() if k not in ("wall_time_s", "cost_per_step_s")}
                     for r in rows]
    assert "%" not in second.stderr  # no march progress: all read back


# --- figure -------------------------------------------------------------------------------


def test_figure_markers_per_variant_and_leg(tmp_path):
    """Two variants x (up, down): one filled-^ and one open-v line each (4 data lines), one
    cross line for the variant with a stopped run, plus the experiment's two vertical lines and
    the flutter line; the PNG is written."""
    from matplotlib.figure import Figure

    from flagflutter.report.large_amplitude_figure import (
        draw_large_amplitude,
        save_large_amplitude_figure,
    )

    a = large_amplitude_sweep(CASE, [10.0, 11.0, 12.0], direction="both",
                              marcher=FakeMarcher(), **OPTS)
    b = large_amplitude_sweep(CASE, [12.0, 13.0], direction="both", marcher=FakeMarcher(),
                              **OPTS)
    variants = {"exact + nonlinear": a, "exact + linear": [r.to_dict() for r in b]}
    fig = Figure()
    ax_a, ax_f = fig.subplots(1, 2)
    draw_large_amplitude((ax_a, ax_f), variants, flutter_speed_m_s=11.5)
    markers = [ln.get_marker() for ln in ax_a.lines]
    assert markers.count("^") == 2 and markers.count("v") == 2 and markers.count("x") == 1
    up = [ln for ln in ax_a.lines if ln.get_marker() == "^"]
    assert [len(ln.get_xdata()) for ln in up] == [3, 1]  # b's 13 m/s up-run stopped
    from matplotlib.colors import same_color

    assert same_color(up[0].get_markerfacecolor(), up[0].get_markeredgecolor())  # filled
    down = [ln for ln in ax_a.lines if ln.get_marker() == "v"]
    assert all(ln.get_markerfacecolor() == "white" for ln in down)
    assert all(ln.get_alpha() in (None, 1.0) for ln in up + down)  # all steady: none faded
    # 4 joining lines (2 variants x 2 legs), then 27.3 m/s, 30.0 m/s and U_f (the hysteresis
    # and small-LCO bands are patches)
    assert sum(1 for ln in ax_a.lines if ln.get_marker() in ("None", "", None)) == 4 + 3
    # a run still decaying at its end is drawn faded
    rows = [dict(r.summary()) for r in a]
    rows[1]["outcome"] = "not_converged"
    fig2 = Figure()
    axes2 = fig2.subplots(1, 2)
    draw_large_amplitude(axes2, {"v": rows}, experiment={})
    faded = [ln for ln in axes2[0].lines if ln.get_alpha() is not None and ln.get_alpha() < 1]
    assert len(faded) == 2 and len(faded[0].get_xdata()) == 1  # the run, and its legend key
    out = save_large_amplitude_figure(tmp_path / "f.png", variants, flutter_speed_m_s=11.5)
    assert out.stat().st_size > 10_000


# --- the script (its data are the docs'; the report runs its own sweeps) ------------------


def test_script_writes_the_docs_sweep_file(tmp_path):
    """scripts/large_amplitude_sweep.py on a tiny 2D case writes {"meta", "variants"}: one
    variant, the 3 runs of a 'both' sweep of 2 speeds in run order (8, 9, 8 m/s)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "sweep.json"
    sets = [a for pair in zip(["--set"] * 4, [TINY_SET[i] for i in (1, 3, 5, 7)], strict=True)
            for a in pair]
    env = dict(os.environ, PYTHONPATH=str(root / "src"), OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run(
        [sys.executable, str(root / "scripts" / "large_amplitude_sweep.py"), "--speeds", "8:9:1",
         "--duration", "0.03", "--variants", "exact-nonlinear", "--no-flutter",
         "--checkpoint", str(tmp_path / "ck"), "--out", str(out), *sets],
        capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert list(doc["variants"]) == ["exact plate + nonlinear lattice"]
    assert doc["meta"]["command"].startswith("python scripts/large_amplitude_sweep.py")
    rows = doc["variants"]["exact plate + nonlinear lattice"]
    assert [r["speed_m_s"] for r in rows] == [8.0, 9.0, 8.0]
    assert [r["direction"] for r in rows] == ["up", "up", "down"]


def test_plan_runs_the_sweeps_itself():
    """The report's plan has one live sweep stage per variant that carries the argument (the
    full model and the paper's coupling), and the package ships no sweep file."""
    from importlib import resources

    from flagflutter.report.stages import plan

    for quick in (True, False):
        la = [s for s in plan(quick=quick) if s.function == "large_amplitude"]
        assert [s.options["variant"] for s in la] == ["full", "paper"]
        assert all(s.options["coarse"] is quick for s in la)
        assert not any("path" in s.options for s in la)
    assert not resources.files("flagflutter").joinpath("data/large_amplitude_sweep.json").is_file()


def test_cli_interface_paper_on_the_planar_3d_lattice(runner):
    tiny3d = ["--set", "lattice.chordwise=8", "--set", "lattice.spanwise=2",
              "--set", "lattice.wake_rows=8", "--set", "model.modes=2"]
    base = ["lco", *tiny3d, "--model", "large-amplitude", "--speed", "20", "--duration", "0.05",
            "--interface", "paper"]
    bad = runner.invoke(app, base)  # the paper's coupling needs the planar lattice
    assert bad.exit_code == 2 and "interface" in bad.output
    good = runner.invoke(app, [*base, "--aerodynamics", "linear", "--json"])
    assert good.exit_code == 0, good.output
    out = json.loads(good.stdout)
    # the choice is recorded with the result (a short run: only the labels are checked)
    assert out["interface"] == "paper" and out["aerodynamics"] == "linear"
