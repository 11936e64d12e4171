"""The report's live large-amplitude stage: its numbers, its conclusion rules, its section.

The rules are checked on synthetic sweeps whose answer is known by construction (a smooth
supercritical onset, and a jump with a hysteresis band); the stage itself on a tiny lattice
(6 x 1 rings, 6 wake rows, 2 Ritz coordinates, 0.05 s a speed), where only the bookkeeping is
checked: such short runs settle nothing.
"""

from __future__ import annotations

import math

import pytest

pytest.importorskip("xarray")

from flagflutter.case import Case, case_with  # noqa: E402
from flagflutter.large_amplitude.sweep_rules import (  # noqa: E402
    compare_up_down,
    conclusion,
    sweep_numbers,
)
from flagflutter.report.large_amplitude_stage import stage_large_amplitude, stage_speeds  # noqa: E402


def _run(u, direction, outcome, rms, growth=0.0, duration=2.0):
    return dict(speed_m_s=u, direction=direction, outcome=outcome, rms_tip_w_over_l=rms,
                final_rms_tip_w_over_l=rms, growth_rate_per_s=growth, duration_s=duration)


def _both(speeds, up, down):
    """Rows of a 'both' sweep: up over ``speeds``, down over them reversed without the top."""
    rows = [_run(u, "up", *up[u]) for u in speeds]
    rows += [_run(u, "down", *down[u]) for u in sorted(speeds, reverse=True)[1:]]
    return rows


SPEEDS = [26.0, 27.0, 28.0, 29.0, 30.0, 32.0]


def _supercritical():
    """One cycle per speed, growing like sqrt(U - 28.2) from U_f = 28.2 m/s, the same up and
    down within 0.5 %; the up run at 28.5 m/s still growing (not settled)."""
    up, down = {}, {}
    for u in SPEEDS:
        a = 0.08 * math.sqrt(max(u - 28.2, 0.0))
        up[u] = ("lco", a) if a else ("decay", 0.0, -2.0)
        down[u] = ("lco", 1.005 * a) if a else ("decay", 0.0, -2.0)
    up[28.0] = ("not_converged", 0.004, 0.2)  # slow growth near the onset
    down[28.0] = ("not_converged", 0.03, -0.1)
    return _both(SPEEDS, up, down)


def _jump_and_hysteresis():
    """Decay up to 28 m/s, a jump to r.m.s. 0.35 at 29 m/s, kept (irregular, not settled) on
    the way down to 26 m/s, the lowest speed run."""
    up = {26.0: ("decay", 0.0, -2.0), 27.0: ("decay", 0.0, -1.5),
          28.0: ("not_converged", 0.002, -0.5), 29.0: ("not_converged", 0.35, 0.6),
          30.0: ("not_converged", 0.38, 0.01), 32.0: ("lco", 0.40)}
    down = {30.0: ("not_converged", 0.37, 0.0), 29.0: ("not_converged", 0.36, -0.01),
            28.0: ("not_converged", 0.35, 0.005), 27.0: ("lco", 0.34),
            26.0: ("not_converged", 0.33, -0.01)}
    return _both(SPEEDS, up, down)


def test_rules_smooth_supercritical_onset_no_jump_no_hysteresis():
    rows = _supercritical()
    n = sweep_numbers(rows, floor=0.01)
    assert n["runs"] == 11 and n["onset_up_m_s"] == 29.0
    assert n["lowest_down_m_s"] == 28.0  # the 0.03 transient still above the seed
    assert n["up_down_hysteresis_m_s"] == [] and n["up_down_differ_m_s"] == []
    # the constructed 0.5 % (to 1e-9, rounding of the ratio)
    assert n["up_down_largest_difference"] == pytest.approx(0.005 / 1.005, rel=1e-9)
    assert n["up_down_compared_m_s"] == [26.0, 27.0, 29.0, 30.0]
    assert n["up_down_undecided_m_s"] == [28.0]
    assert n["unsettled_speeds_m_s"] == [28.0, 28.0]
    kind, text = conclusion({**n, "flutter_speed_m_s": 28.2})
    assert kind == "no_hysteresis"
    assert text.startswith("No jump and no hysteresis: up and down agree within 0.5 %")
    assert "29 m/s (1.028 U_f)" in text and "Not decided at 28 m/s" in text


def test_rules_jump_and_hysteresis():
    rows = _jump_and_hysteresis()
    n = sweep_numbers(rows, floor=0.01)
    assert n["onset_up_m_s"] == 29.0 and n["lowest_down_m_s"] == 26.0
    # the rise from the 0.002 run at 28 m/s is taken from the seed's size: 0.35 / 0.01
    assert n["largest_rise_up_m_s"] == 29.0
    assert n["largest_rise_up_ratio"] == pytest.approx(35.0, rel=1e-12)
    # 26 and 27 m/s: the up run decayed and the down run is kept (27: settled; 26: growth
    # -0.01 1/s, above the -0.053 1/s of a 10 % loss over 2 s); 28 m/s: up shrinking below
    # the seed, down kept
    assert n["up_down_hysteresis_m_s"] == [26.0, 28.0]
    assert n["up_down_differ_down_larger_m_s"] == [27.0]
    kind, text = conclusion(n)
    assert kind == "hysteresis"
    assert text.startswith("A jump at U = 29 m/s (r.m.s. x 35 from 28 m/s) and hysteresis down "
                           "to 26 m/s (the lowest speed run")


def test_rules_two_runs_approaching_one_state_are_not_hysteresis():
    """Up growing and down decaying towards each other is undecided, not hysteresis; a
    down run that decays (losing more than 10 % over its run) is not kept either."""
    rows = [_run(28.0, "up", "not_converged", 0.004, 0.2),
            _run(28.0, "down", "not_converged", 0.05, -0.07)]
    assert compare_up_down(rows, 0.01)[0]["verdict"] == "undecided"
    rows = [_run(28.0, "up", "decay", 0.0, -1.0),
            _run(28.0, "down", "not_converged", 0.05, -0.2, duration=2.0)]
    assert compare_up_down(rows, 0.01)[0]["verdict"] == "undecided"
    # both below the seed and shrinking: both decay (short runs end before "decay" is settled)
    rows = [_run(26.0, "up", "not_converged", 0.003, -0.5),
            _run(26.0, "down", "not_converged", 0.002, -0.6)]
    assert compare_up_down(rows, 0.01)[0]["verdict"] == "decay"
    n = sweep_numbers([_run(26.0, "up", "decay", 0.0, -2.0)], 0.01)
    assert conclusion(n)[0] == "no_oscillation"


def test_speeds_follow_the_flutter_speed():
    assert stage_speeds(28.0, [0.93, 1.0, 1.3]) == [26.04, 28.0, 36.4]


def test_stage_on_a_tiny_lattice_gives_datasets_numbers_and_section(tmp_path):
    from flagflutter.report.figures import draw_all
    from flagflutter.report.page import Page, _sec_large_amplitude
    from flagflutter.report.reference import load_reference

    case = case_with(Case(), **{"model.modes": 2})
    out = stage_large_amplitude(case, variant="paper", speed_ratios=[0.9, 1.1, 1.3],
                                duration=0.05, chordwise=6, spanwise=1, wake_rows=6,
                                coarse=True)
    nums, ds = out.numbers, out.datasets["large_amplitude_paper"]
    p = "large_amplitude_paper_"
    # the stage's own lattice, not the case's 60 x 5
    assert (nums[p + "chordwise"], nums[p + "spanwise"], nums[p + "wake_rows"]) == (6, 1, 6)
    u_f = nums[p + "flutter_speed_m_s"]
    assert 15.0 < u_f < 40.0  # the linear flutter speed of that lattice (paper lattice 27.7)
    speeds = [round(q * u_f, 2) for q in (0.9, 1.1, 1.3)]
    # a 'both' sweep: 3 up, 2 down, in run order
    assert list(ds["speed"].values) == speeds + speeds[1::-1]
    assert list(ds["direction"].values) == ["up"] * 3 + ["down"] * 2
    assert nums[p + "runs"] == 5 and nums[p + "speeds_m_s"] == speeds
    for var in ds.data_vars.values():
        assert var.attrs["units"] and var.attrs["long_name"]
    assert nums[p + "conclusion_kind"] in ("no_oscillation", "hysteresis", "differ",
                                           "no_hysteresis", "undecided")
    # every run that did not settle is named with its speed
    unsettled = [u for u, o in zip(ds["speed"].values, ds["outcome"].values, strict=True)
                 if o not in ("lco", "decay")]
    assert sorted(nums[p + "unsettled_speeds_m_s"]) == sorted(float(u) for u in unsettled)
    refs = load_reference()
    done, failed = draw_all(out.datasets, nums, refs, tmp_path, keys=["large_amplitude"])
    assert failed == {} and "large_amplitude" in done
    pg = Page(nums, refs, done, failed)
    _sec_large_amplitude(pg, out.datasets)
    html = " ".join("".join(pg.parts).split())
    assert nums[p + "conclusion"].split(":")[0] in html
    assert "Coarse lattice" in html and "6 x 1 rings with 6 wake rows" in html
    # no fixed claims left on the page
    assert "supercritical" not in html and "Precomputed" not in html


def test_settings_choose_variants_and_reject_unknown_keys():
    from flagflutter.errors import InputError
    from flagflutter.report.stages import large_amplitude_specs

    specs = large_amplitude_specs(False, {"variants": ["full", "planar", "linear_plate"],
                                          "duration": 3.0, "march_options": {"tol": 1e-9}})
    assert [s.id for s in specs] == ["large_amplitude_full", "large_amplitude_planar",
                                     "large_amplitude_linear_plate"]
    assert all(s.options["duration"] == 3.0 and s.options["march_options"] == {"tol": 1e-9}
               for s in specs)
    quick = large_amplitude_specs(True)
    assert (quick[0].options["chordwise"], quick[0].options["spanwise"]) == (10, 2)
    assert "coarse" in quick[0].title
    with pytest.raises(InputError, match="large_amplitude: settings .*got \\['lattice'\\]"):
        large_amplitude_specs(False, {"lattice": 5})
    with pytest.raises(InputError, match="large_amplitude.variants"):
        large_amplitude_specs(False, {"variants": ["cubic"]})


def test_rules_on_the_docs_sweeps_of_the_paper_plate():
    """The docs' 20 x 3 sweeps (docs/large_amplitude.md, 4 s a speed): the rules give the
    docs' reading -- the full model one cycle up and down (within 1.1 % where both settled),
    the paper's coupling a jump at 28.5 m/s kept down to the lowest speed run, 26 m/s."""
    import json
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "docs" / "data" / "large_amplitude_sweep.json"
    if not path.is_file():
        pytest.skip("not a source checkout")
    variants = json.loads(path.read_text("utf-8"))["variants"]
    full = sweep_numbers(variants["exact plate + nonlinear lattice"], 0.01)
    assert conclusion(full)[0] == "no_hysteresis"
    assert full["up_down_largest_difference"] < 0.011  # 1.03 % at 31 m/s in the file
    assert full["up_down_undecided_m_s"] == [28.0, 28.5]  # the slow runs near the onset
    paper = sweep_numbers(
        variants["exact plate + linear lattice, paper's coupling (Eqs. 5, 23)"], 0.01)
    assert conclusion(paper)[0] == "hysteresis"
    assert (paper["largest_rise_up_m_s"], paper["lowest_down_m_s"]) == (28.5, 26.0)
