"""The report's bare-flag section: its stages on tiny settings, the checks, the literature list.

The tiny run uses the built-in ``flag`` (L = 1 m, m_p = 1 kg/m^2, D = 1 N m: U* is the speed in
m/s) with two mass ratios and short lattices, so that its thresholds can be compared with
``docs/data/flag_thresholds.json`` (written by ``scripts/flag_thresholds.py``, same refinement
method) on the same lattices; the report itself never reads that file.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

xr = pytest.importorskip("xarray")

from flagflutter.case import Case, builtin_case  # noqa: E402
from flagflutter.report import reproduce  # noqa: E402
from flagflutter.report.flag_literature import PUBLISHED, REFERENCES  # noqa: E402
from flagflutter.report.flag_section import flag_checks  # noqa: E402
from flagflutter.report.flag_stages import is_bare_flag  # noqa: E402
from flagflutter.report.stages import StageSpec, flag_specs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
THRESHOLDS = json.loads((ROOT / "docs" / "data" / "flag_thresholds.json").read_text())

TWO_D = dict(mass_ratios=[0.01, 1.0], grid_ratio=1.12, aspect_ratio=None, own_mass_ratio=1.0,
             survey=dict(chordwise=16, wake_chords=10.0, modes=8),
             refine=[dict(chordwise=n, wake_chords=20.0, modes=8) for n in (30, 60)])
THREE_D = dict(mass_ratios=[0.01, 1.0], grid_ratio=1.12, aspect_ratio=1.0, own_mass_ratio=1.0,
               survey=dict(chordwise=12, spanwise=3, wake_chords=5.0, modes=6),
               refine=[dict(chordwise=12, spanwise=3, wake_chords=10.0, modes=6),
                       dict(chordwise=20, spanwise=4, wake_chords=10.0, modes=6)])
LCO = dict(mass_ratio=1.0, chordwise=8, modes=2, wake_chords=10.0, speed_ratios=[1.2, 1.45],
           duration_tau=2.5, seed=0.05, window_tau=0.8, tol=1e-8)


def _tiny_specs() -> list[StageSpec]:
    return [StageSpec("flag_thresholds_2d", "flag_thresholds", TWO_D, 2, "2D"),
            StageSpec("flag_thresholds_3d", "flag_thresholds", THREE_D, 2, "3D"),
            StageSpec("flag_lco", "flag_lco", LCO, 3, "LCO")]


def _json_2d(mstar: float, chordwise: int) -> float:
    row = next(r for r in THRESHOLDS["two_d"] if abs(r["mass_ratio"] - mstar) < 1e-9)
    return next(x["ustar"] for x in row["lattices"] if x["chordwise"] == chordwise)


def _json_3d(mstar: float, h: str, chordwise: int) -> float:
    row = next(r for r in THRESHOLDS["three_d"][h] if abs(r["mass_ratio"] - mstar) < 1e-9)
    return next(x["ustar"] for x in row["lattices"] if x["chordwise"] == chordwise)


def _script_2d(mstar: float, chordwise: int) -> float:
    """U*_c of ``scripts/flag_thresholds.py``'s own functions at ``mstar`` on N = chordwise."""
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import flag_thresholds as ft
        from validate_2d_flag import refine
    finally:
        sys.path.pop(0)
    u, s = ft.first_crossing(ft.flag(mstar, **ft.LAT_2D["survey"]))
    return refine(ft.flag(mstar, chordwise=chordwise, wake_chords=20.0, modes=8), u, s)[0]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("flag") / "report"
    first = reproduce(builtin_case("flag"), out=out, quick=True, stages=_tiny_specs(), jobs=2)
    second = reproduce(builtin_case("flag"), out=out, quick=True, stages=_tiny_specs(), jobs=2)
    return out, first, second


def test_rule_bare_flag_adds_the_stages() -> None:
    """The section's rule: no support. The paper's case (L0 = 0.1 m) gets no flag stage."""
    assert is_bare_flag(builtin_case("flag")) and is_bare_flag(builtin_case("flag-2d"))
    assert not is_bare_flag(Case())
    ids = [s.id for s in flag_specs(builtin_case("flag"), quick=True)]
    assert ids == ["flag_thresholds_2d", "flag_thresholds_3d", "flag_lco"]
    # a 2D case has no finite span of its own: no 3D stage
    assert [s.id for s in flag_specs(builtin_case("flag-2d"))] == ["flag_thresholds_2d",
                                                                   "flag_lco"]
    # the case's own M* is added to the list: M* = 1 is not on the 19-point grid
    full = flag_specs(builtin_case("flag"))[0].options["mass_ratios"]
    assert len(full) == 20 and any(abs(m - 1.0) < 1e-12 for m in full)


def test_thresholds_match_the_script_on_the_same_lattice(tiny_run) -> None:
    """Same method, same lattice: the secant refinement converges to 1e-6 in U*, so the run and
    the thresholds script agree to 0.01 % although their survey lattices differ."""
    _, first, _ = tiny_run
    s = first.summary
    u2 = s["flag_literature.2d_ustar_c"]
    assert u2[0] == pytest.approx(_json_2d(0.01, 60), rel=1e-4)
    assert u2[1] == pytest.approx(_script_2d(1.0, 60), rel=1e-4)
    u3 = s["flag_literature.3d_ustar_c"]
    assert u3[0] == pytest.approx(_json_3d(0.01, "1", 20), rel=1e-4)
    # the 2D error is first order in 1/N: the change 30 -> 60 at M* = 1 is a few %, negative
    # (docs/flag_literature.md: -1.9 % from 120 to 240 near M* = 1, twice that per halving)
    rel = s["flag_literature.2d_relative_change_last_two"][1]
    assert -0.12 < rel < -0.02
    # Richardson (p = 1) of (30, 60) within 2 % of the script's converged value near M* = 1
    # (5.177 at 0.815, 6.308 at 1.216: 5.5 at M* = 1 within the interpolation's +-2 %)
    assert 5.3 < s["flag_literature.2d_richardson"][1] < 5.8
    # the flutter frequency of the lowest branch at M* = 1: omega* 17-18 (script: 17.5, 16.9)
    assert 16.0 < s["flag_literature.2d_omega_star_c"][1] < 18.5


def test_checks_from_the_run(tiny_run) -> None:
    """Finite span (H* = 1) more stable at M* = 1 (docs: ratio 1.48 at 0.68 on 40 x 8); at
    M* = 0.01 H* = 1 is also more stable (docs: 1.055), so the low-M* failure is not seen."""
    _, first, _ = tiny_run
    s = first.summary
    assert s["flag_literature.check_hold_verdict"] == "holds"
    assert s["flag_literature.check_hold_ratios"][0] > 1.2
    assert s["flag_literature.check_fail_verdict"] == "not seen"
    assert s["flag_literature.published_values"] == []
    assert len(s["flag_literature.references_searched"]) == len(REFERENCES)
    page = (first.index).read_text()
    assert "No published U*_c" in page and "Eloy, Souilliez" in page


def test_lco_above_onset(tiny_run) -> None:
    """The 8-panel, 2-mode lattice's onset (4.147 measured by the dense survey; the secant of
    Brent's method to 1e-6) and cycles above it: oscillating at 1.2 and 1.45 U*_c, near the linear
    flutter frequency (within 10 %: docs/flag_2d_nonlinear.md finds +4.8 % at 1.46 U*_c)."""
    _, first, _ = tiny_run
    s = first.summary
    uc, wc = s["flag_literature.lco_ustar_c"], s["flag_literature.lco_omega_star_c"]
    assert uc == pytest.approx(4.147, rel=2e-3)
    assert wc == pytest.approx(17.43, rel=5e-3)
    assert s["flag_literature.lco_up_ustar"] == [round(uc * 1.2, 3), round(uc * 1.45, 3)]
    rms = s["flag_literature.lco_up_rms"]
    assert rms[1] > 0.05, "above onset from the seed 0.05: grows"
    for w in s["flag_literature.lco_up_omega_star"]:
        assert w == pytest.approx(wc, rel=0.10)
    assert s["flag_literature.lco_compared_ustar"] == [round(uc * 1.2, 3)]
    assert "Linear onset of this lattice" in s["flag_literature.lco_conclusion"]


def test_second_run_from_the_cache(tiny_run) -> None:
    """Resumable: the second run reads every flag stage from the cache, same numbers."""
    out, first, second = tiny_run
    assert all(t.cached for t in second.timings if t.stage.startswith("flag_"))
    keys = [k for k in first.summary if k.startswith("flag_literature.")]
    assert keys and all(first.summary[k] == second.summary[k] for k in keys)
    assert (out / "figures" / "flag_thresholds.png").stat().st_size > 10000
    assert (out / "figures" / "flag_lco.png").stat().st_size > 10000
    assert not first.stages_failed


def test_checks_on_synthetic_numbers() -> None:
    """The verdict rules: a ratio below 1 by more than the 3D lattice change is a failure beyond
    the lattice error; within it, a failure within the error."""
    nums = {"flag_2d_mass_ratios": [0.01, 0.02, 0.5], "flag_2d_ustar_c": [40.0, 30.0, 5.0],
            "flag_3d_mass_ratios": [0.01, 0.02, 0.5], "flag_3d_ustar_c": [36.0, 29.7, 7.0],
            "flag_3d_relative_change_last_two": [-0.02, -0.02, 0.01], "flag_3d_aspect_ratio": 2.0}
    c = flag_checks(nums)
    assert c["hold_verdict"] == "holds" and c["hold_ratios"] == [pytest.approx(1.4)]
    assert c["fail_verdicts"] == ["fails beyond the lattice error",
                                  "fails within the lattice error"]
    nums["flag_3d_aspect_ratio"] = None
    assert flag_checks(nums)["hold_verdict"] == "not evaluated"


def test_literature_list_is_the_docs_table() -> None:
    """flag_literature.py transcribes docs/flag_literature.md's table: every reference of the
    table's first column (the flag literature: not the code search, not the project's own paper)
    is in REFERENCES and the other way round, and neither side has a published U*_c."""
    text = (ROOT / "docs" / "flag_literature.md").read_text()
    table = text.split("## Published values")[1].split("\n\n")[2]
    rows = [line.split("|")[1:-1] for line in table.splitlines()
            if line.startswith("| ") and "---" not in line][1:]
    doc = set()
    for cells in rows:
        first = cells[0].strip()
        if first.startswith(("code repositories", "Tang, Yamamoto")):
            continue
        last = cells[-1].strip()
        assert last == "-" or "not available here" in last or last.startswith("none"), last
        for item in first.split(";"):
            doc.add(item.strip().split(",")[0].split(" ")[0])
    ours = {r.citation.split(",")[0].split(" ")[0] for r in REFERENCES}
    assert doc == ours
    assert PUBLISHED == () and all(not r.values for r in REFERENCES)
