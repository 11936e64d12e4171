"""``flagflutter branches``: the limit-cycle branch from the Hopf point (harmonic balance)."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Annotated

import typer

from flagflutter.cli.common import (
    PLOT_SUFFIXES,
    SAVE_SUFFIXES,
    AeroModel,
    CaseArg,
    JsonOpt,
    SetOpt,
    check_output,
    choices,
    emit,
    function,
    load,
    no_default,
    reject,
    require_at_least,
    running,
    save_result,
    say,
    write_rows_csv,
    writing,
)

BranchNonlinearity = choices(
    "BranchNonlinearity",
    "Structural nonlinearities of a branch (a linear system has none).",
    "full", "stiffness", "inertia",
)
SaveOpt = Annotated[Path | None, no_default("Write the branch to .nc (NetCDF) or .csv.")]
PlotOpt = Annotated[
    Path | None, no_default("Draw amplitude and frequency against speed (.png, .svg or .pdf).")
]


def branches(
    case: CaseArg = None,
    overrides: SetOpt = None,
    aero: Annotated[
        AeroModel, typer.Option(help="Aerodynamics in the harmonic balance: the full lattice "
                                "(exact, Eq. 24) or the reduced-order model (Eq. 25).")
    ] = AeroModel.FULL,
    rom_modes: Annotated[int | None, no_default(
        "Aerodynamic eigenmodes of the ROM (Ra), only with --aero rom [default: 11]."
    )] = None,
    harmonics: Annotated[int, typer.Option(help="Harmonics H of the Fourier series.")] = 5,
    nonlinearity: Annotated[
        BranchNonlinearity, typer.Option(help="Structural nonlinearities kept.")
    ] = BranchNonlinearity.FULL,
    speed_min: Annotated[
        float | None, no_default("Stop below this speed, m/s [default: 0.5 U_f].")
    ] = None,
    speed_max: Annotated[
        float | None, no_default("Stop above this speed, m/s [default: 1.5 U_f].")
    ] = None,
    amplitude_max: Annotated[
        float, typer.Option(help="Stop above this r.m.s. trailing-edge w/L.")
    ] = 0.3,
    max_points: Annotated[int, typer.Option(help="Branch points at most.")] = 120,
    stability: Annotated[
        bool, typer.Option(help="Floquet multipliers (Hill's method) at every point.")
    ] = True,
    save: SaveOpt = None,
    plot: PlotOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Limit-cycle branch from the flutter (Hopf) point: harmonic balance + continuation."""
    c = load(case, overrides)
    if aero is not AeroModel.ROM:
        reject({"--rom-modes": rom_modes}, "only with --aero rom")
    require_at_least("--rom-modes", rom_modes)
    rom_modes = 11 if rom_modes is None else rom_modes
    check_output(save, "--save", SAVE_SUFFIXES)
    check_output(plot, "--plot", PLOT_SUFFIXES)
    run_branches = function("flagflutter.cubic.branches", "run_branches")
    say(f"branches: case '{c.name}', aero {aero.value}, nonlinearity {nonlinearity.value}, "
        f"H = {harmonics}")
    with running("continuation", not as_json) as advance:
        result = run_branches(
            c, aero=aero.value, rom_modes=rom_modes, harmonics=harmonics,
            nonlinearity=nonlinearity.value, speed_min=speed_min, speed_max=speed_max,
            amplitude_max=amplitude_max, max_points=max_points, stability=stability,
            progress=advance,
        )
    save_result(save, result, lambda path: write_rows_csv(path, [p.to_dict()
                                                                 for p in result.points]))
    if plot is not None:
        figure = importlib.import_module("flagflutter.report.branch_figure")
        with writing("--plot", plot):
            figure.save_branch_figure(plot, [figure.branch_dict(result)])
        say(f"wrote {plot}")
    emit(result, as_json, f"limit-cycle branch of case '{c.name}'")
