"""``flagflutter aero steady`` and ``flagflutter aero heave``: rigid-wing lattice checks.

Options not given come from the case: chord c = L0 + L, span = ``plate.width``, the lattice
and ``model.aerodynamics``.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from flagflutter.case import Aerodynamics, Case
from flagflutter.cli.common import CaseArg, JsonOpt, SetOpt, emit, function, load, running

ChordOpt = Annotated[
    float | None,
    typer.Option(help="Wing chord, m; default: the case's c = L0 + L.", show_default=False),
]
SpanOpt = Annotated[
    float | None,
    typer.Option(help="Wing span, m; default: the case's plate.width.", show_default=False),
]
ChordwiseOpt = Annotated[
    int | None,
    typer.Option(help="Chordwise elements; default: lattice.chordwise.", show_default=False),
]
SpanwiseOpt = Annotated[
    int | None,
    typer.Option(help="Spanwise strips; default: lattice.spanwise.", show_default=False),
]
AerodynamicsOpt = Annotated[
    Aerodynamics | None,
    typer.Option(help="3d or 2d (infinite span); default: model.aerodynamics.", show_default=False),
]


def _wing(c: Case, **given: Any) -> dict[str, Any]:
    """The wing's keyword arguments: each value given, or else the case's."""
    defaults = {
        "chord": c.chord,
        "span": c.plate.width,
        "chordwise": c.lattice.chordwise,
        "spanwise": c.lattice.spanwise,
        "wake_rows": c.lattice.wake_rows,
        "wake_relaxation": c.lattice.wake_relaxation,
        "aerodynamics": c.model.aerodynamics,
    }
    return {key: defaults[key] if value is None else value for key, value in given.items()}


def steady(
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Steady lift-curve slope of a rigid flat rectangular wing by the vortex lattice."""
    c = load(case, overrides)
    steady_lift_slope = function("flagflutter.aero.rigid", "steady_lift_slope")
    with running():
        result = steady_lift_slope(**_wing(c, chord=chord, span=span, chordwise=chordwise,
                                           spanwise=spanwise, aerodynamics=aerodynamics))
    emit(result, as_json, "steady lift slope")


def heave(
    reduced_frequency: Annotated[
        float,
        typer.Option(help="Reduced frequency k = omega c / (2 U).", show_default=False),
    ],
    case: CaseArg = None,
    overrides: SetOpt = None,
    chord: ChordOpt = None,
    span: SpanOpt = None,
    chordwise: ChordwiseOpt = None,
    spanwise: SpanwiseOpt = None,
    wake_rows: Annotated[
        int | None,
        typer.Option(help="Wake rows; default: lattice.wake_rows.", show_default=False),
    ] = None,
    wake_relaxation: Annotated[
        float | None,
        typer.Option(
            help="Relaxation of the last wake row; default: lattice.wake_relaxation (0.992).",
            show_default=False,
        ),
    ] = None,
    aerodynamics: AerodynamicsOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Lift of a rigid flat wing in harmonic heave, compared with Theodorsen's function."""
    c = load(case, overrides)
    heave_response = function("flagflutter.aero.rigid", "heave_response")
    with running():
        result = heave_response(
            reduced_frequency=reduced_frequency,
            **_wing(c, chord=chord, span=span, chordwise=chordwise, spanwise=spanwise,
                    wake_rows=wake_rows, wake_relaxation=wake_relaxation,
                    aerodynamics=aerodynamics),
        )
    emit(result, as_json, "harmonic heave")
