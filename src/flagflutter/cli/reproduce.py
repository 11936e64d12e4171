"""``flagflutter reproduce``: every analysis of the paper, as a report folder."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from flagflutter.cli.common import (
    CaseArg,
    JsonOpt,
    SetOpt,
    check_output,
    function,
    load,
    no_default,
    print_json,
    progress_bar,
    require_at_least,
    stderr,
    stdout_to_stderr,
)


def reproduce(
    case: CaseArg = None,
    overrides: SetOpt = None,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Report folder (index.html, summary.json, "
                           "figures/, data/; cache/ keeps finished stages).")
    ] = Path("flagflutter-report"),
    quick: Annotated[
        bool, typer.Option("--quick", help="Coarser settings: about a minute on two cores.")
    ] = False,
    jobs: Annotated[int | None, no_default("Worker processes (default: up to 2).")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Run every analysis of the paper and write a report folder (open OUT/index.html)."""
    c = load(case, overrides)
    require_at_least("--jobs", jobs)
    check_output(out, "--out", folder=True)
    run = function("flagflutter.report", "reproduce")
    err = stderr()
    err.print(f"reproduce: case '{c.name}', {'quick' if quick else 'full'} run -> {out}")
    running: dict[str, str] = {}
    with progress_bar(err, "{task.description}") as bar:
        task = bar.add_task("stages", total=None)
        titles: dict[str, str] = {}

        def progress(event: str, name: str, info: dict) -> None:
            if event == "plan":
                titles.update(dict(info["stages"]))
                bar.update(task, total=len(info["stages"]) + 2)
            elif event == "start":
                running[name] = titles.get(name, name)
            elif event == "done":
                running.pop(name, None)
                how = "cached" if info.get("cached") else f"{info.get('seconds', 0.0):.1f} s"
                if info.get("error"):
                    how = f"[red]failed[/red]: {escape(info['error'])}"
                bar.console.print(f"  done  {titles.get(name, name)} ({how})")
                bar.advance(task)
            bar.update(task, description="running: " + (", ".join(running.values()) or "-"))

        with stdout_to_stderr():
            result = run(c, out=out, quick=quick, progress=progress, jobs=jobs)
    table = Table(title="stage timings", title_justify="left")
    table.add_column("stage")
    table.add_column("what")
    table.add_column("seconds", justify="right")
    for t in result.timings:
        table.add_row(t.stage, t.title, "cached" if t.cached else (
            f"failed, {t.seconds:.1f}" if t.error else f"{t.seconds:.1f}"))
    table.add_row("total", "", f"{result.seconds:.1f}")
    err.print(table)
    if result.stages_failed:
        err.print(f"[yellow]stages failed: {', '.join(result.stages_failed)}[/yellow]")
    if result.figures_failed:
        err.print(f"[yellow]figures not drawn: {', '.join(result.figures_failed)}[/yellow]")
    err.print(f"report: {result.index}")
    if as_json:
        print_json(result.to_dict())
    if result.stages_failed:  # the report is written, but a script must see it is incomplete
        raise typer.Exit(1)
