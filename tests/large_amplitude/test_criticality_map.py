"""The pieces of scripts/large_amplitude_criticality_map.py (issue 15): the case builder, the
resume logic and the refusals; the march itself only in the slow test (8 x 2, one point)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from flagflutter.case import Case
from flagflutter.case.numbers import nondimensional
from flagflutter.errors import InputError

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "large_amplitude_criticality_map.py"


@pytest.fixture(scope="module")
def cmap():
    spec = importlib.util.spec_from_file_location("large_amplitude_criticality_map", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("geometry", ["paper", "bare"])
@pytest.mark.parametrize(("mstar", "hstar"), [(0.2, 0.5), (2.0, 2.0), (0.7, 1.3)])
def test_case_builder_gives_the_requested_numbers(cmap, geometry, mstar, hstar) -> None:
    """M* and H* of the built case (as ``nondimensional`` computes them) are the requested
    ones to 1e-12 relative (rounding only); the plate is otherwise the paper's (length,
    thickness, material, damping to 1e-15), the support the paper's (``paper``) or none
    (``bare``), and the lattice as asked."""
    c = cmap.map_case(geometry, mstar, hstar, (12, 2), 12)
    nd = nondimensional(c)
    assert nd["mass_ratio"] == pytest.approx(mstar, rel=1e-12)
    assert nd["aspect_ratio"] == pytest.approx(hstar, rel=1e-12)
    p, q = c.plate, Case().plate
    for name in ("length", "thickness", "density", "youngs_modulus", "poisson_ratio",
                 "damping_ratio"):
        assert getattr(p, name) == pytest.approx(getattr(q, name), rel=1e-15)
    assert c.support.length == (Case().support.length if geometry == "paper" else 0.0)
    assert (c.lattice.chordwise, c.lattice.spanwise, c.lattice.wake_rows) == (12, 2, 12)
    assert c.lattice.wake_relaxation == Case().lattice.wake_relaxation


def test_paper_point_is_the_paper_case(cmap) -> None:
    """The grid's paper point (M* 0.2986, H* 0.4704) rebuilds Case()'s fluid density and width
    to 1e-12 relative: the map contains the paper's plate itself."""
    c = cmap.map_case("paper", cmap.PAPER_MASS_RATIO, cmap.PAPER_ASPECT_RATIO, (60, 5), 60)
    assert c.flow.density == pytest.approx(Case().flow.density, rel=1e-12)
    assert c.plate.width == pytest.approx(Case().plate.width, rel=1e-12)
    assert nondimensional(Case())["mass_ratio"] == pytest.approx(0.2986, abs=1e-4)


def test_bad_input_is_refused_by_name(cmap) -> None:
    """A geometry, M* or H* outside what is allowed is refused by its name."""
    with pytest.raises(InputError, match="geometry"):
        cmap.map_case("flag", 1.0, 1.0, (8, 2), 8)
    with pytest.raises(InputError, match="mass_ratio"):
        cmap.map_case("paper", 0.0, 1.0, (8, 2), 8)
    with pytest.raises(InputError, match="aspect_ratio"):
        cmap.map_case("paper", 1.0, float("nan"), (8, 2), 8)


def test_command_line_refusals_are_one_line_exit_2(cmap, capsys) -> None:
    """A bad lattice or a negative mass ratio: one ``error:`` line and exit status 2."""
    for argv in (["--lattice", "12by2"], ["--mass-ratios", "-1"]):
        with pytest.raises(SystemExit) as exc:
            cmap.main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error:")


def test_resume_skips_done_points(cmap, tmp_path, monkeypatch) -> None:
    """A point already in the output (done or skipped) is not recomputed; ``--retry`` redoes
    only the skipped one; the file is rewritten after each point, so a new point is there."""
    calls: list[float] = []

    def fake(case, **kw):
        calls.append(nondimensional(case)["mass_ratio"])
        return {"status": "done", "speed_coefficient_m_s": 1.0}

    monkeypatch.setattr(cmap, "run_point", fake)
    out = tmp_path / "map.json"
    k_done = cmap.point_key("paper", 0.5, 1.0, (8, 2), 8)
    k_skip = cmap.point_key("paper", 1.0, 1.0, (8, 2), 8)
    cmap.save({"meta": {}, "points": {k_done: {"status": "done"},
                                      k_skip: {"status": "skipped", "reason": "test"}}}, out)
    argv = ["--lattice", "8x2", "--geometries", "paper", "--mass-ratios", "0.5", "1", "2",
            "--aspect-ratios", "1", "--out", str(out)]
    assert cmap.main(argv) == 0
    assert calls == [pytest.approx(2.0, rel=1e-12)]
    saved = json.loads(out.read_text())["points"]
    assert set(saved) == {k_done, k_skip, cmap.point_key("paper", 2.0, 1.0, (8, 2), 8)}
    assert saved[k_skip]["status"] == "skipped"
    calls.clear()
    assert cmap.main([*argv, "--retry"]) == 0
    assert calls == [pytest.approx(1.0, rel=1e-12)]
    assert json.loads(out.read_text())["points"][k_skip]["status"] == "done"


@pytest.mark.slow
def test_one_point_on_8x2_is_supercritical(cmap) -> None:
    """The paper's point on 8 x 2 (8 wake rows): U_h at dx / U is the linear flutter speed to
    1e-4 m/s (the same lattice), and the branch's first orbits (a_1 0.005-0.02: r.m.s. 0.011-
    0.043 measured) are supercritical (c2 44.9 m/s measured; asserted within 10 %) and stable.
    """
    c = cmap.map_case("paper", cmap.PAPER_MASS_RATIO, cmap.PAPER_ASPECT_RATIO, (8, 2), 8)
    rec = cmap.run_point(c, amplitudes=[0.005, 0.01, 0.02], subspace=16, max_flutter=100.0,
                         log=lambda s: None)
    assert rec["status"] == "done"
    assert abs(rec["hopf_lattice_minus_flutter_m_s"]) < 1e-4
    assert rec["criticality"] == "supercritical"
    assert rec["speed_coefficient_m_s"] == pytest.approx(44.9, rel=0.1)
    assert all(rec["first_stable"])
    assert 0.005 < rec["first_rms_tip_w_over_l"][0] < 0.05


def test_table_has_a_row_per_point(cmap) -> None:
    """``--table``'s Markdown: a header, a rule and one row per point with the header's 18
    columns, c2 and c2 / U_h signed, the phase multiplier's error (|mu - 1| of the one nearest
    1, the largest over the orbits: 3e-3 here), the cubic model's 2 mu2 where given, a skipped
    point's reason in the criticality column."""
    done = {"geometry": "paper", "mass_ratio": 0.3, "aspect_ratio": 0.47, "lattice": [12, 2],
            "wake_rows": 12, "status": "done", "flutter_speed_m_s": 27.9,
            "hopf_speed_m_s": 27.88, "hopf_frequency_hz": 21.5, "steps_per_period": 56,
            "speed_coefficient_m_s": 53.4, "speed_coefficient_over_hopf_speed": 53.4 / 27.88,
            "criticality": "supercritical", "first_rms_tip_w_over_l": [0.012, 0.025],
            "first_stable": [True, True], "first_max_multiplier": [0.998, 0.995],
            "wall_s": {"total": 50.0},
            "branch": {"branch": [{"multipliers": [[1.001, 0.0], [0.99, 0.0]]},
                                  {"multipliers": [[0.997, 0.0], [0.5, 0.1]]}]}}
    skip = {**done, "status": "skipped", "reason": "no linear flutter in 16-100 m/s",
            "wall_s": {"flutter": 1.0}}
    cubic = {"a": {"status": "done", "speed_coefficient_rms_m_s": -152.0,
                   "speed_coefficient_rms_over_hopf_speed": -152.0 / 27.72,
                   "criticality": "subcritical"}}
    assert cmap.phase_error(done) == pytest.approx(3e-3, rel=1e-9)
    lines = cmap.table({"points": {"a": done, "b": skip}}, cubic).splitlines()
    assert len(lines) == 4
    assert all(line.count("|") == 19 for line in lines)
    assert "+53.4" in lines[2] and "+1.915" in lines[2] and "supercritical" in lines[2]
    assert "(phase 3e-03)" in lines[2] and "-152.0 | -5.483 | subcritical" in lines[2]
    assert "skipped: no linear flutter" in lines[3]
