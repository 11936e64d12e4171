"""``flagflutter bench``: timings of the package's analyses (docs/performance.md)."""

from __future__ import annotations

from typing import Annotated

import typer

from flagflutter.cli.common import (
    CaseArg,
    JsonOpt,
    SetOpt,
    emit,
    function,
    load,
    no_default,
    reject,
    running,
    say,
)


def bench(
    case: CaseArg = None,
    overrides: SetOpt = None,
    repeat: Annotated[int | None, no_default(
        "Runs per benchmark (the median is shown) [default: 3]."
    )] = None,
    march_s: Annotated[float | None, no_default(
        "Simulated seconds of each nonlinear march [default: 20].", "--march-s"
    )] = None,
    direct_steps: Annotated[int | None, no_default(
        "Steps of the direct (whole Eq. 24 per step) algorithm [default: 200]."
    )] = None,
    fine: Annotated[
        bool, typer.Option("--fine/--no-fine", help="Run the fine-lattice flutter solve.")
    ] = True,
    quick: Annotated[
        bool, typer.Option("--quick", help="Smoke test: one short run of each benchmark.")
    ] = False,
    large_amplitude: Annotated[
        bool, typer.Option("--large-amplitude/--no-large-amplitude",
                           help="Time the large-amplitude march (0.03 s at 30 m/s).")
    ] = True,
    as_json: JsonOpt = False,
) -> None:
    """Time the package's analyses on a case (medians of several runs; docs/performance.md)."""
    c = load(case, overrides)
    if quick:
        reject({"--repeat": repeat, "--march-s": march_s, "--direct-steps": direct_steps},
               "not with --quick (it runs each benchmark once, 1 s marches, 20 direct steps)")
    repeat = 3 if repeat is None else repeat
    march_s = 20.0 if march_s is None else march_s
    direct_steps = 200 if direct_steps is None else direct_steps
    run_bench = function("flagflutter.bench", "run_bench")
    say(f"bench: case '{c.name}', repeat {1 if quick else repeat}{' (quick)' if quick else ''}")
    with running():
        result = run_bench(c, repeat=repeat, march_s=march_s, direct_steps=direct_steps,
                           fine=fine, quick=quick, large_amplitude=large_amplitude,
                           progress=None if as_json else (lambda name: say(f"  {name}")))
    emit(result, as_json, f"benchmarks of case '{c.name}'")
