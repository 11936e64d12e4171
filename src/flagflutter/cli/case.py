"""``flagflutter case show`` and ``flagflutter case check``: the case file itself."""

from __future__ import annotations

import typer

from flagflutter.case import case_to_toml
from flagflutter.cli.common import CaseArg, JsonOpt, SetOpt, load, print_json


def show(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Print the case (after --set overrides) as commented TOML that reloads unchanged."""
    c = load(case, overrides)
    if as_json:
        print_json(c.model_dump(mode="json"))
    else:
        typer.echo(case_to_toml(c), nl=False)


def check(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Validate a case file and print "ok" (or the first problem, with exit status 2)."""
    c = load(case, overrides)
    if as_json:
        print_json({"ok": True, "name": c.name})
    else:
        typer.echo("ok")
