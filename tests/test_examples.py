"""The files in examples/ run (a user's first copy-and-edit must work)."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

from flagflutter.case import load_case
from flagflutter.linear.flutter import run_flutter

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_example_case_file_loads_and_flutters():
    # A bare flag (no support): tracking from 1 m/s must survive the strongly warped low-speed
    # steps and a branch collision far above flutter; the flutter frequency of a flag lies
    # between its first two natural frequencies (second-mode-dominated coupling).
    case = load_case(EXAMPLES / "my_case.toml")
    assert case.support.length == 0.0
    r = run_flutter(case, speed_range=(1.0, 80.0), points=56)
    fn = r.natural_frequencies_hz
    assert r.flutter_speed_m_s is not None
    assert fn[0] < r.flutter_frequency_hz < fn[1]
    assert r.critical_branch == 1


@pytest.mark.slow
def test_example_scripts_run(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples write their figures to the working folder
    for script in sorted(EXAMPLES.glob("*.py")):
        runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    assert "strips" in out and "subcritical" in out and "supercritical" in out
