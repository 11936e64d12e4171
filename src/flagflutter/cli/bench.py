"""``flagflutter bench``: timings of the package's analyses (docs/performance.md)."""

from __future__ import annotations

from typing import Annotated

import typer

from flagflutter.cli.common import CaseArg, JsonOpt, SetOpt, emit, function, load, running, say


def bench(
    case: CaseArg = None,
    overrides: SetOpt = None,
    repeat: Annotated[int, typer.Option(help="Runs per benchmark (the median is shown).")] = 3,
    march_s: Annotated[
        float, typer.Option("--march-s", help="Simulated seconds of each nonlinear march.")
    ] = 20.0,
    direct_steps: Annotated[
        int, typer.Option(help="Steps of the direct (whole Eq. 24 per step) algorithm.")
    ] = 200,
    fine: Annotated[
        bool, typer.Option("--fine/--no-fine", help="Run the fine-lattice flutter solve.")
    ] = True,
    quick: Annotated[
        bool, typer.Option("--quick", help="Smoke test: one short run of each benchmark.")
    ] = False,
    as_json: JsonOpt = False,
) -> None:
    """Time the package's analyses on a case (medians of several runs; docs/performance.md)."""
    c = load(case, overrides)
    run_bench = function("flagflutter.bench", "run_bench")
    say(f"bench: case '{c.name}', repeat {1 if quick else repeat}{' (quick)' if quick else ''}")
    with running():
        result = run_bench(c, repeat=repeat, march_s=march_s, direct_steps=direct_steps,
                           fine=fine, quick=quick,
                           progress=None if as_json else (lambda name: say(f"  {name}")))
    emit(result, as_json, f"benchmarks of case '{c.name}'")
