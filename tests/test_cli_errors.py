"""Error paths of the command line: every one gives one line ``error: ...`` and exit status 2.

Each case below is a bad input a user can type: a bad choice or number (click's usage errors,
translated by :mod:`flagflutter.cli.usage`), an option that does not apply to the analysis
chosen, or an output path that cannot be written (checked by
:func:`flagflutter.cli.common.check_output` before any computation). The analyses are replaced
by stand-ins that fail the test if they are called, so each case also checks that the error
comes before the computation.
"""

from __future__ import annotations

import os
import sys
import types
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
from typer.testing import CliRunner

from flagflutter.cli import app
from flagflutter.cubic.advice import lco_advice

ANALYSES = {
    "flagflutter.linear.flutter": ("run_flutter",),
    "flagflutter.cubic.lco": ("run_lco", "lco_sweep"),
    "flagflutter.cubic.branches": ("run_branches",),
    "flagflutter.cubic.forced": ("run_forced",),
    "flagflutter.large_amplitude.limit_cycle": ("run_large_amplitude_lco",),
    "flagflutter.large_amplitude.sweep": ("large_amplitude_sweep",),
    "flagflutter.report": ("reproduce",),
    "flagflutter.bench": ("run_bench",),
}


@pytest.fixture
def no_analysis(monkeypatch: pytest.MonkeyPatch) -> None:
    """Stand-in analysis modules whose functions fail the test if called."""

    def ran(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the analysis ran before the input was checked")

    for name, funcs in ANALYSES.items():
        module = types.ModuleType(name)
        for func in funcs:
            setattr(module, func, ran)
        module.check_options = lambda *a, **k: None  # type: ignore[attr-defined]
        monkeypatch.setitem(sys.modules, name, module)


@pytest.fixture
def files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder with a file ``F``, a folder ``D``, a finished-looking study ``S``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "F").write_text("a file\n")
    (tmp_path / "D").mkdir()
    (tmp_path / "D.csv").mkdir()
    (tmp_path / "S").mkdir()
    (tmp_path / "S" / "plots").write_text("a file where the plots folder goes\n")
    (tmp_path / "study.toml").write_text('analysis = "modes"\n[grid]\n"plate.width" = [0.1]\n')
    return tmp_path


LA = ["lco", "--model", "large-amplitude"]
CASES: list[tuple[list[str], str]] = [
    # a bad choice for an enumerated option
    (["flutter", "--aero", "bogus"], "--aero: must be one of full, rom (got 'bogus')"),
    (["lco", "--speed", "30", "--nonlinearity", "cubic"],
     "--nonlinearity: must be one of full, stiffness, inertia, none (got 'cubic')"),
    (["lco", "--speeds", "28:29:1", "--direction", "sideways"],
     "--direction: must be one of up, down, both (got 'sideways')"),
    (["lco", "--model", "bogus", "--speed", "30"],
     "--model: must be one of paper, large-amplitude (got 'bogus')"),
    ([*LA, "--speed", "30", "--structure", "rigid"],
     "--structure: must be one of exact, linear (got 'rigid')"),
    ([*LA, "--speed", "30", "--interface", "glue"],
     "--interface: must be one of exact, paper, paper-loads, paper-downwash (got 'glue')"),
    (["forced", "--amplitude", "1", "--direction", "both"],
     "--direction: must be one of up, down (got 'both')"),
    (["branches", "--nonlinearity", "none"],
     "--nonlinearity: must be one of full, stiffness, inertia (got 'none')"),
    (["aero", "steady", "--aerodynamics", "4d"],
     "--aerodynamics: must be one of 3d, 2d (got '4d')"),
    # other click usage errors
    (["forced"], "--amplitude: required (Trailing-edge line force F as F L^2 / D"),
    (["aero", "heave"], "--reduced-frequency: required (Reduced frequency k = omega c / (2 U))"),
    (["flutter", "--speed-min", "abc"], "--speed-min: must be a number (got 'abc')"),
    (["branches", "--rom-modes", "1.5"], "--rom-modes: must be an integer (got '1.5')"),
    (["sweep", "study.toml", "--workers", "x"], "--workers: must be an integer (got 'x')"),
    (["flutter", "--bogus"], "--bogus: no such option of 'flagflutter flutter'"),
    (["flutter", "--sped-min", "1"], "did you mean --speed-max or --speed-min?"),
    (["flutter", "--speed-min"], "--speed-min: needs a value"),
    (["bench", "--fine=3"], "--fine: does not take a value"),
    (["nocmd"], "nocmd: no such command of 'flagflutter' (commands: modes, flutter, lco,"),
    (["aero", "nope"], "nope: no such command of 'flagflutter aero' (commands: steady, heave)"),
    (["modes", "a.toml", "b.toml"], "b.toml: unexpected extra argument of 'flagflutter modes'"),
    # options that do not apply to the analysis chosen
    (["flutter", "--aero", "full", "--rom-modes", "30"], "--rom-modes: only with --aero rom"),
    (["flutter", "--rom-modes", "30"], "--rom-modes: only with --aero rom"),
    (["branches", "--rom-modes", "5"], "--rom-modes: only with --aero rom"),
    (["lco", "--speed", "30", "--aero", "full", "--rom-modes", "5"],
     "--rom-modes: only with --aero rom"),
    (["lco", "--speed", "30", "--direction", "down"], "--direction: only for a sweep (--speeds)"),
    ([*LA, "--speed", "30", "--interface", "paper"],
     "--interface: only with --aerodynamics linear"),
    ([*LA, "--speed", "30", "--aerodynamics", "linear", "--set", "model.aerodynamics=2d"],
     "--aerodynamics: 'linear' needs model.aerodynamics = '3d'"),
    ([*LA, "--speed", "30", "--tol", "0.5"], "--tol: must be in (0, 0.01] (got 0.5)"),
    ([*LA, "--speed", "30", "--lumped-wake", "-1"],
     "--lumped-wake: must be an integer >= 0 (got -1)"),
    ([*LA, "--speed", "30", "--lumped-wake", "8", "--set", "model.aerodynamics=2d"],
     "--lumped-wake: only for model.aerodynamics = '3d'"),
    ([*LA, "--speed", "30", "--frozen-geometry", "--set", "model.aerodynamics=2d"],
     "--frozen-geometry: only for model.aerodynamics = '3d'"),
    (["lco", "--speed", "30", "--frozen-geometry"],
     "--frozen-geometry: only with --model large-amplitude"),
    (["lco", "--speed", "30", "--tol", "1e-4"], "--tol: only with --model large-amplitude"),
    (["sweep", "--plot", "D", "--workers", "2"],
     "--workers: only when running a study, not with --plot DIR"),
    (["sweep", "--plot", "D", "--retry-failed"],
     "--retry-failed: only when running a study, not with --plot DIR"),
    (["sweep", "study.toml", "--out", "o", "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"],
     "--workers: not with a running Dask scheduler"),
    (["bench", "--quick", "--repeat", "5"], "--repeat: not with --quick"),
    (["bench", "--quick", "--march-s", "5"], "--march-s: not with --quick"),
    # output paths, checked before the analysis runs
    (["flutter", "--save", "F/out.csv"], "--save: cannot write F/out.csv: F is not a folder"),
    (["flutter", "--save", "F/deeper/out.nc"],
     "--save: cannot write F/deeper/out.nc: F is not a folder"),
    (["flutter", "--save", "D.csv"], "--save: cannot write D.csv: it is a folder"),
    (["flutter", "--save", "out.txt"], "--save: the file must end in .nc or .csv (got 'out.txt')"),
    (["branches", "--plot", "F/b.png"], "--plot: cannot write F/b.png: F is not a folder"),
    (["branches", "--plot", "b.gif"], "--plot: the file must end in .png, .svg or .pdf"),
    (["forced", "--amplitude", "1", "--save", "F/x.nc"],
     "--save: cannot write F/x.nc: F is not a folder"),
    (["lco", "--speed", "30", "--save", "D.csv"], "--save: cannot write D.csv: it is a folder"),
    (["lco", "--speeds", "28:29:1", "--save", "F/s.csv"],
     "--save: cannot write F/s.csv: F is not a folder"),
    (["lco", "--speeds", "28:29:1", "--save", "s.nc"], "--save: a sweep is saved as .csv"),
    ([*LA, "--speeds", "28:29:1", "--checkpoint", "F"],
     "--checkpoint: cannot write in F: it is a file, not a folder"),
    ([*LA, "--speeds", "28:29:1", "--plot", "F/la.png"],
     "--plot: cannot write F/la.png: F is not a folder"),
    (["reproduce", "--out", "F"], "--out: cannot write in F: it is a file, not a folder"),
    (["reproduce", "--out", "F/report"], "--out: cannot write in F/report: F is not a folder"),
    (["sweep", "study.toml", "--out", "F"], "--out: cannot write in F: it is a file, not a folder"),
    (["sweep", "--plot", "S"], "--plot: cannot write in S/plots: it is a file, not a folder"),
]


@pytest.mark.parametrize(("args", "expected"), CASES, ids=[" ".join(a) for a, _ in CASES])
def test_error_path_is_one_line_with_exit_status_2(
    args: list[str], expected: str, files: Path, no_analysis: None
) -> None:
    """The whole of stderr is one line ``error: ...`` containing ``expected``; exit 2; stdout
    empty; no traceback; the analysis not started (its stand-in would fail the test)."""
    result = CliRunner().invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and expected in lines[0], lines[0]


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_no_permission_is_refused_before_the_analysis(files: Path, no_analysis: None) -> None:
    (files / "ro").mkdir(mode=0o500)
    result = CliRunner().invoke(app, ["flutter", "--save", "ro/new/out.csv"])
    assert result.exit_code == 2
    assert result.stderr.strip() == ("error: --save: cannot write ro/new/out.csv: no permission "
                                     "to write in ro")


def test_help_is_unchanged_by_the_one_line_errors() -> None:
    """``--help`` still prints the usage and exits 0 (the translation is for errors only)."""
    result = CliRunner().invoke(app, ["flutter", "--help"])
    assert result.exit_code == 0 and "Usage: flagflutter flutter" in result.stdout


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")
def test_an_io_error_while_writing_is_one_line(
    files: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A write that fails after the computation (here: a full disk, /dev/full) names the option,
    the file and the reason in one line, exit 2, instead of a traceback."""
    result_obj = SimpleNamespace(branches_csv=lambda: "speed\n1\n", to_dict=lambda: {"a": 1})
    module = types.ModuleType("flagflutter.linear.flutter")
    module.run_flutter = lambda *a, **k: result_obj  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "flagflutter.linear.flutter", module)
    (files / "full.csv").symlink_to("/dev/full")
    result = CliRunner().invoke(app, ["flutter", "--save", "full.csv"])
    assert result.exit_code == 2, result.stderr
    assert result.stderr.strip().splitlines()[-1] == (
        "error: --save: cannot write full.csv: No space left on device")


def _lco(nonlinearity: str, ratio: float, outcome: str = "diverged") -> SimpleNamespace:
    return SimpleNamespace(outcome=outcome, nonlinearity=nonlinearity, speed_m_s=30.0,
                           speed_ratio=ratio, flutter_speed_m_s=30.0 / ratio, duration_s=20.0,
                           divergence={"cause": "trailing-edge |w/L| exceeded 1"})


@pytest.mark.parametrize(("nonlinearity", "ratio", "says"), [
    ("full", 1.064, ["subcritical", "bends back", "no bounded cycle",
                     "flagflutter lco --model large-amplitude --speed 30",
                     "--nonlinearity stiffness, which is supercritical"]),
    ("inertia", 1.064, ["with the inertia terms the cubic model is subcritical"]),
    ("full", 0.97, ["below flutter", "stable only for disturbances smaller than the unstable "
                    "cycle", "initial amplitude (0.2)"]),
    ("stiffness", 1.3, ["supercritical", "beyond the range of the cubic expansion"]),
    ("none", 1.064, ["linear", "grows without bound"]),
])
def test_a_diverged_run_says_why_and_what_to_run(nonlinearity: str, ratio: float,
                                                  says: list[str]) -> None:
    """The advice matches docs/branches.md and docs/validation.md for each variant: inertia
    terms -> subcritical (no bounded cycle beyond U_f), curvature alone -> supercritical."""
    text = lco_advice(_lco(nonlinearity, ratio), initial_amplitude=0.2)
    assert text is not None
    for fragment in says:
        assert fragment in text, (fragment, text)
    if nonlinearity == "stiffness":
        assert "subcritical" not in text


def test_no_advice_for_a_limit_cycle_and_run_longer_when_not_converged() -> None:
    assert lco_advice(_lco("stiffness", 1.017, outcome="lco")) is None
    assert lco_advice(_lco("stiffness", 1.017, outcome="decay")) is None
    assert "--duration 40" in lco_advice(_lco("full", 1.0, outcome="not_converged"))
