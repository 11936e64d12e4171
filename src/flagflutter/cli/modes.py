"""``flagflutter modes``: natural frequencies and mode shapes in vacuo."""

from __future__ import annotations

from flagflutter.cli.common import CaseArg, JsonOpt, SetOpt, emit, function, load, running, say


def modes(case: CaseArg = None, overrides: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Natural frequencies and mode shapes of the plate in vacuo."""
    c = load(case, overrides)
    run_modes = function("flagflutter.linear.natural_modes", "run_modes")
    say(f"modes: case '{c.name}', n_x = {c.model.modes}")
    with running():
        result = run_modes(c)
    emit(result, as_json, f"modes of case '{c.name}'")
