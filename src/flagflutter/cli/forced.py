"""``flagflutter forced``: the forced response in vacuo, swept in frequency (paper Fig. 3)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from flagflutter.cli.common import (
    SAVE_SUFFIXES,
    CaseArg,
    JsonOpt,
    NonlinearityOpt,
    SetOpt,
    check_output,
    choices,
    emit,
    function,
    load,
    no_default,
    running,
    save_result,
    say,
)

SweepDirection = choices("SweepDirection", "Order of a frequency sweep (``forced``).", "up", "down")
SaveOpt = Annotated[Path | None, no_default(
    "Write the swept curve and the last-second histories (.nc) or the swept curve "
    "(.csv)."
)]


def forced(
    amplitude: Annotated[
        float, no_default("Trailing-edge line force F as F L^2 / D (F in N per metre of span).")
    ],
    case: CaseArg = None,
    overrides: SetOpt = None,
    start: Annotated[float, typer.Option(help="First excitation frequency, Hz.")] = 25.0,
    stop: Annotated[float, typer.Option(help="Last excitation frequency, Hz.")] = 35.0,
    step: Annotated[float, typer.Option(help="Frequency step, Hz.")] = 0.1,
    dwell: Annotated[
        float, typer.Option(help="Simulated time per frequency, s (the paper used 20).")
    ] = 5.0,
    nonlinearity: Annotated[
        NonlinearityOpt, typer.Option(help="Structural nonlinearities kept.")
    ] = NonlinearityOpt.FULL,
    direction: Annotated[
        SweepDirection, typer.Option(help="Sweep order; each frequency starts from the last state.")
    ] = SweepDirection.UP,
    save: SaveOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Forced response in vacuo: harmonic trailing-edge force swept in frequency (paper Fig. 3)."""
    c = load(case, overrides)
    check_output(save, "--save", SAVE_SUFFIXES)
    run_forced = function("flagflutter.cubic.forced", "run_forced")
    say(f"forced: case '{c.name}', amplitude {amplitude:g}, {start:g}-{stop:g} Hz step {step:g}, "
        f"{direction.value}, nonlinearity {nonlinearity.value}, dwell {dwell:g} s")
    with running("frequency sweep", not as_json) as advance:
        result = run_forced(c, amplitude=amplitude, start_hz=start, stop_hz=stop, step_hz=step,
                            dwell_s=dwell, nonlinearity=nonlinearity.value,
                            direction=direction.value, progress=advance)
    if result.divergence is not None:
        say(f"forced: stopped at {result.divergence['frequency_hz']:g} Hz: "
            f"{result.divergence['cause']}")
    save_result(save, result, lambda path: path.write_text(result.rows_csv()))
    emit(result, as_json, f"forced response of case '{c.name}'")
