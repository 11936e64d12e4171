"""``flagflutter sweep``: a parameter study over a grid of cases (docs/studies.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.progress import TextColumn

from flagflutter.cli.common import (
    JsonOpt,
    check_output,
    function,
    no_default,
    print_json,
    progress_bar,
    reject,
    say,
    stderr,
    stdout_to_stderr,
)
from flagflutter.errors import InputError


def sweep(
    study: Annotated[
        Path | None,
        typer.Argument(metavar="STUDY", help="TOML study file (docs/studies.md).",
                       show_default=False),
    ] = None,
    out: Annotated[Path | None, no_default(
        "Study folder: points/, results.nc, results.csv; finished points found there are not "
        "run again.", "--out", "-o",
    )] = None,
    workers: Annotated[int | None, no_default(
        "Worker processes (default: the number of cores); the size of the cluster with "
        "--scheduler local."
    )] = None,
    scheduler: Annotated[str | None, no_default(
        "Run on Dask: 'local' (a LocalCluster on this machine) or a scheduler address "
        "tcp://host:port."
    )] = None,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="Run again the points that failed.")
    ] = False,
    plot: Annotated[Path | None, no_default(
        "Draw the pictures of the finished study in DIR (DIR/plots/*.png) and exit.", "--plot",
        metavar="DIR",
    )] = None,
    as_json: JsonOpt = False,
) -> None:
    """Run a parameter study over a grid of cases, resumable, on processes or Dask."""
    run_study = function("flagflutter.study", "sweep")
    if plot is not None:
        if study is not None or out is not None:
            raise InputError("--plot: give only the study folder (flagflutter sweep --plot DIR)")
        reject({"--workers": workers, "--scheduler": scheduler,
                "--retry-failed": retry_failed or None},
               "only when running a study, not with --plot DIR")
        check_output(plot / "plots", "--plot", folder=True)
        files = function("flagflutter.study", "plot_study")(plot)
        for f in files:
            say(f"wrote {f}")
        if as_json:
            print_json({"plots": [str(f) for f in files]})
        return
    if study is None:
        raise InputError("STUDY: give a study file (or --plot DIR)")
    if out is None:
        raise InputError("--out: give the study folder, e.g. --out results/my-study")
    if scheduler is not None and "://" in scheduler:
        reject({"--workers": workers}, "not with a running Dask scheduler (its workers are "
               "what it has; --workers sizes --scheduler local or the local processes)")
    check_output(out, "--out", folder=True)
    err = stderr()
    summary: dict[str, Any] = {}
    with progress_bar(err, "sweep", TextColumn("{task.fields[info]}")) as bar:
        task = bar.add_task("sweep", total=None, info="")
        last_line = [0.0]

        def progress(p: Any) -> None:
            left = "-" if p.remaining_s is None else f"{p.remaining_s:.0f} s left"
            rate = f"{60 * p.rate_per_s:.3g}/min" if p.rate_per_s else "-"
            info = f"failed {p.failed}, running {p.running}, {rate}, {left}"
            bar.update(task, total=p.total, completed=p.finished, info=info)
            if not err.is_terminal and p.elapsed_s - last_line[0] >= 10.0:  # logs of batch jobs
                last_line[0] = p.elapsed_s
                err.print(f"sweep: {p.finished}/{p.total} done, {info}", soft_wrap=True)
            summary.update(vars(p))

        with stdout_to_stderr():
            ds = run_study(study, out, workers=workers, scheduler=scheduler,
                           retry_failed=retry_failed, progress=progress)
    err.print(f"sweep: {summary.get('total', 0)} points: {summary.get('skipped', 0)} on disk, "
              f"{summary.get('done', 0)} run in {summary.get('elapsed_s', 0.0):.1f} s, "
              f"{ds.attrs['failed']} failed -> {out / 'results.nc'}, {out / 'results.csv'}",
              soft_wrap=True)
    if as_json:
        print_json({"out": str(out), "points": ds.attrs["points"], "failed": ds.attrs["failed"],
                    "skipped": summary.get("skipped"), "run": summary.get("done"),
                    "seconds": summary.get("elapsed_s")})
