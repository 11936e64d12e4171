"""The ``flagflutter`` command line: a thin layer over the public Python functions.

Every command takes an optional positional CASE file (default: the built-in paper case),
repeatable ``--set SECTION.FIELD=VALUE`` overrides and ``--json``. With ``--json`` exactly one
JSON object is printed on stdout and nothing else (anything an analysis prints goes to stderr;
non-finite numbers become ``null``, complex numbers ``{"real": .., "imag": ..}``); otherwise the
output is human-readable. Progress and log messages go to stderr.

Bad input (:class:`flagflutter.errors.InputError`, including
:class:`flagflutter.case.CaseError`) ends the command with a one-line ``error: ...`` on stderr
and exit status 2, without a traceback; so does a usage error (a bad choice, a missing or unknown
option: :mod:`flagflutter.cli.usage`). Analysis modules are imported inside the commands, so
this package imports without them.

Layout: :mod:`flagflutter.cli.common` holds the plumbing every command uses (option types, the
case with its overrides, output, errors, the lazy import of analyses);
:mod:`flagflutter.cli.tables` the human-readable tables; one module per command or group
(``case``, ``modes``, ``flutter``, ``lco``, ``branches``, ``forced``, ``sweep``, ``reproduce``,
``aero``, ``bench``; ``branches_la`` the large-amplitude half of ``branches``, with the options
it shares with ``lco`` in ``large_amplitude_options``) holds plain functions, registered on
:data:`app` here.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from flagflutter.cli import aero, bench, branches, case, flutter, forced, lco, modes, reproduce
from flagflutter.cli import sweep as sweep_cmd
from flagflutter.cli.common import EXIT_INPUT_ERROR, AeroModel, handles_input_errors, one_line
from flagflutter.cli.usage import OneLineGroup
from flagflutter.errors import InputError
from flagflutter.jsonable import dumps_json, to_jsonable
from flagflutter.version import __version__

__all__ = ["AeroModel", "app", "dumps_json", "main", "to_jsonable"]

app = typer.Typer(
    name="flagflutter",
    cls=OneLineGroup,
    help="Flutter and limit cycle oscillations of a cantilevered plate behind a rigid support "
    "(Tang, Yamamoto & Dowell 2003).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
)
case_app = typer.Typer(help="Show and check case files.", no_args_is_help=True)
aero_app = typer.Typer(
    help="Rigid-wing checks of the vortex lattice (steady lift slope, harmonic heave).",
    no_args_is_help=True,
)
app.add_typer(case_app, name="case")
app.add_typer(aero_app, name="aero")


def _version(value: bool) -> None:
    if value:
        typer.echo(f"flagflutter {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
) -> None:
    """Flutter and LCO of a cantilevered plate in axial flow (Tang, Yamamoto & Dowell 2003)."""


COMMANDS = {
    case_app: {"show": case.show, "check": case.check},
    app: {"modes": modes.modes, "flutter": flutter.flutter, "lco": lco.lco,
          "branches": branches.branches, "forced": forced.forced, "sweep": sweep_cmd.sweep,
          "reproduce": reproduce.reproduce, "bench": bench.bench},
    aero_app: {"steady": aero.steady, "heave": aero.heave},
}
"""The commands of each typer app, in the order of their help."""
for _group, _commands in COMMANDS.items():
    for _name, _command in _commands.items():
        _group.command(_name)(handles_input_errors(_command))
del _group, _commands, _name, _command


def main() -> None:
    """Console-script entry point (``flagflutter``, ``python -m flagflutter``)."""
    try:
        app(prog_name="flagflutter")
    except InputError as exc:  # backstop: the commands report their own input errors
        print(f"error: {one_line(exc)}", file=sys.stderr)
        sys.exit(EXIT_INPUT_ERROR)
