"""``flagflutter reproduce``: every analysis of the paper on a case, as a report folder.

:func:`reproduce` runs the stages of :func:`flagflutter.report.stages.plan` (cached in
``OUT/cache``; an interrupted run started again reuses every finished stage), draws the figures
from the stages' data, and writes::

    OUT/index.html          the report (one self-contained page, readable offline)
    OUT/summary.json        every headline number, ours and the paper's, one flat object
    OUT/timings.json        seconds per stage (and whether it came from the cache)
    OUT/case.toml           the case that was run
    OUT/figures/*.png|svg   the figures
    OUT/data/*.nc|csv       every curve (NetCDF with units and descriptions; CSV)
    OUT/cache/              finished stages

Stages run in parallel worker processes (``jobs``, default: up to two). A stage that raises
does not stop the run: it is not cached (the next run computes it again), its error is in
``timings.json``, in the page's warning at the top and in :attr:`ReproduceResult.stages_failed`,
and the sections and figures that need it say that it did not run.

When the case is a bare flag (no rigid support: ``support.length = 0``,
:func:`flagflutter.report.flag_stages.is_bare_flag`) the plan gets the flag stages
(:func:`~flagflutter.report.stages.flag_specs`) and the page its "flag literature" section;
``flag=True`` / ``False`` forces it on or off.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from flagflutter.case import Case, case_to_toml
from flagflutter.report.cache import StageCache, StageOutput, jsonable, stage_key
from flagflutter.report.flag_stages import is_bare_flag
from flagflutter.report.reference import load_reference
from flagflutter.report.stages import StageSpec, flag_specs, plan, run_stage_function
from flagflutter.version import __version__

__all__ = ["ReproduceResult", "StageTiming", "reproduce"]

Progress = Callable[[str, str, dict[str, Any]], None]
"""``progress(event, name, info)``: event "plan" (info["stages"]: list of (id, title)),
"start" and "done" of a stage (info: "seconds", "cached"), "figures", "page"."""


@dataclass(frozen=True)
class StageTiming:
    """How long one stage took (``cached``: read from the cache instead of computed)."""

    stage: str
    title: str
    seconds: float
    cached: bool
    error: str = ""


@dataclass
class ReproduceResult:
    """What :func:`reproduce` wrote.

    Attributes
    ----------
    out : Path
        The report folder.
    summary : dict
        The contents of ``summary.json``.
    timings : list of StageTiming
        One entry per stage, in plan order, plus "figures" and "page".
    seconds : float
        Wall time of the whole run.
    figures_failed : dict
        Figure key -> error, for figures that could not be drawn (normally empty).
    stages_failed : dict
        Stage id -> error, for stages that raised (normally empty; not cached).
    """

    out: Path
    summary: dict[str, Any]
    timings: list[StageTiming] = field(default_factory=list)
    seconds: float = 0.0
    figures_failed: dict[str, str] = field(default_factory=dict)
    stages_failed: dict[str, str] = field(default_factory=dict)

    @property
    def index(self) -> Path:
        return self.out / "index.html"

    def to_dict(self) -> dict[str, Any]:
        """Exactly what ``flagflutter reproduce --json`` prints: the report's ``summary.json``
        (the timings are in ``timings`` and ``timings.json``)."""
        return dict(self.summary)


def _worker_env() -> None:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")


def _run_and_store(spec: StageSpec, case: Case, root: str, key: str) -> tuple[float, str]:
    """Worker: compute one stage and store it in the cache; returns the seconds taken and ""
    (or the error of a stage that raised: nothing is stored)."""
    _worker_env()
    t0 = time.perf_counter()
    try:
        out = run_stage_function(spec.function, case, spec.options)
    except Exception as exc:  # one failed analysis must not lose the others
        return time.perf_counter() - t0, f"{type(exc).__name__}: {exc}"
    seconds = time.perf_counter() - t0
    StageCache(root).save(spec.id, key, out, extra={"seconds": seconds, "title": spec.title,
                                                    "options": jsonable(spec.options)})
    return seconds, ""


def _draw(keys: list[str], entries: list[tuple[str, str]], root: str, out: str):
    """Worker: draw the figures ``keys`` from the cached stages ``entries``."""
    _worker_env()
    from flagflutter.report.figures import draw_all

    data, nums = _load_entries(StageCache(root), entries)
    return draw_all(data, nums, load_reference(), Path(out), keys=keys)


def _load_entries(cache: StageCache, entries: list[tuple[str, str]]):
    data: dict[str, Any] = {}
    nums: dict[str, Any] = {}
    for stage, key in entries:
        o = cache.load(stage, key)
        if o is None:
            continue
        data.update(o.datasets)
        nums.update(o.numbers)
    return data, nums


def _executor(jobs: int):
    """Worker processes: forked where the platform allows (no re-import of the caller's main
    module, so ``reproduce`` works from a script without a ``__main__`` guard), else spawned."""
    import multiprocessing as mp

    method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
    return ProcessPoolExecutor(max_workers=jobs, mp_context=get_context(method),
                               initializer=_worker_env)


def reproduce(
    case: Case | None = None,
    out: str | Path = "flagflutter-report",
    quick: bool = False,
    progress: Progress | None = None,
    *,
    stages: list[StageSpec] | None = None,
    jobs: int | None = None,
    large_amplitude: dict[str, Any] | None = None,
    flag: bool | None = None,
) -> ReproduceResult:
    """Run every analysis of the paper on ``case`` and write the report folder ``out``.

    Parameters
    ----------
    case : Case, optional
        Default: the built-in paper case.
    out : path
        Report folder (created; existing report files are replaced, the cache is kept).
    quick : bool
        Coarser settings (about a minute on two cores instead of several); see
        :func:`~flagflutter.report.stages.plan` and the report's "settings" section.
    progress : callable, optional
        ``progress(event, name, info)`` (see :data:`Progress`).
    stages : list of StageSpec, optional
        Replace the plan (tests use tiny settings); ``quick`` is then only a label.
    jobs : int, optional
        Worker processes (default: ``min(2, cpu count)``; 1 runs everything in this process).
    large_amplitude : dict, optional
        Settings of the large-amplitude sweeps (lattice, duration, speeds, variants, march
        options: :func:`~flagflutter.report.stages.large_amplitude_specs`); not with ``stages``.
    flag : bool, optional
        Add the bare-flag stages and section (default: when the case has no support,
        :func:`~flagflutter.report.flag_stages.is_bare_flag`); not with ``stages``.

    Returns
    -------
    ReproduceResult
    """
    from flagflutter.report.page import write_page
    from flagflutter.report.summary import write_summary

    t_start = time.perf_counter()
    case = case if case is not None else Case()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cache = StageCache(out / "cache")
    if stages is not None:
        specs = list(stages)
    else:
        specs = plan(quick) if large_amplitude is None else plan(quick, large_amplitude)
        if flag if flag is not None else is_bare_flag(case):
            specs += flag_specs(case, quick)
    jobs = jobs if jobs is not None else min(2, os.cpu_count() or 1)
    jobs = max(1, int(jobs))
    case_toml = case_to_toml(case)
    keys = {s.id: stage_key(s.id, case_toml, {"function": s.function, **s.options}, __version__)
            for s in specs}
    emit = progress or (lambda event, name, info: None)
    emit("plan", "", {"stages": [(s.id, s.title or s.id) for s in specs], "jobs": jobs})

    timings: dict[str, StageTiming] = {}
    todo = []
    for s in specs:
        if cache.has(s.id, keys[s.id]):
            timings[s.id] = StageTiming(s.id, s.title or s.id, 0.0, True)
            emit("done", s.id, {"seconds": 0.0, "cached": True,
                                "computed_seconds": _stored_seconds(cache, s.id, keys[s.id])})
        else:
            todo.append(s)
    todo.sort(key=lambda s: -s.cost)
    if jobs == 1 or len(todo) <= 1:
        for s in todo:
            emit("start", s.id, {})
            sec, error = _run_and_store(s, case, str(cache.root), keys[s.id])
            timings[s.id] = StageTiming(s.id, s.title or s.id, sec, False, error)
            emit("done", s.id, {"seconds": sec, "cached": False, "error": error})
    elif todo:
        with _executor(jobs) as pool:
            pending = {}
            queue = list(todo)
            while queue or pending:
                while queue and len(pending) < jobs:
                    s = queue.pop(0)
                    emit("start", s.id, {})
                    pending[pool.submit(_run_and_store, s, case, str(cache.root), keys[s.id])] = s
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    s = pending.pop(fut)
                    sec, error = fut.result()
                    timings[s.id] = StageTiming(s.id, s.title or s.id, sec, False, error)
                    emit("done", s.id, {"seconds": sec, "cached": False, "error": error})

    entries = [(s.id, keys[s.id]) for s in specs]
    # figures (in parallel too), data export, summary, page
    emit("start", "figures", {})
    t0 = time.perf_counter()
    fig_dir = out / "figures"
    if fig_dir.exists():
        shutil.rmtree(fig_dir)
    done, failed = _draw_figures(entries, cache, fig_dir, jobs)
    timings["figures"] = StageTiming("figures", "figures", time.perf_counter() - t0, False)
    emit("done", "figures", {"seconds": timings["figures"].seconds, "cached": False})

    emit("start", "page", {})
    t0 = time.perf_counter()
    data, nums = _load_entries(cache, entries)
    files = _export_data(cache, entries, out / "data")
    (out / "case.toml").write_text(case_toml, "utf-8")
    refs = load_reference()
    run_info = {"version": __version__, "quick": bool(quick), "case_name": case.name,
                "case_hash": stage_key("case", case_toml, {}, ""),
                "stages_failed": [s.id for s in specs if timings[s.id].error]}
    summary = write_summary(out / "summary.json", nums, refs, run_info)
    stage_info = [(s, _stored_meta(cache, s.id, keys[s.id])) for s in specs]
    timings["page"] = StageTiming("page", "data files, summary and page",
                                  time.perf_counter() - t0, False)
    ordered = [timings[s.id] for s in specs] + [timings["figures"], timings["page"]]
    total = time.perf_counter() - t_start
    (out / "timings.json").write_text(json.dumps(
        {"total_seconds": total, "jobs": jobs,
         "stages": [t.__dict__ for t in ordered]}, indent=1), "utf-8")
    stages_failed = {t.stage: t.error for t in ordered if t.error}
    write_page(out / "index.html", data=data, nums=nums, refs=refs, summary=summary,
               figures=done, failed=failed, files=files, case_toml=case_toml, quick=quick,
               stage_info=stage_info, timings=ordered, total_seconds=total,
               stages_failed=stages_failed)
    emit("done", "page", {"seconds": timings["page"].seconds, "cached": False})
    return ReproduceResult(out=out, summary=summary, timings=ordered, seconds=total,
                           figures_failed=failed, stages_failed=stages_failed)


def _stored_meta(cache: StageCache, stage: str, key: str) -> dict[str, Any]:
    path = cache.path(stage, key) / "numbers.json"
    try:
        meta = json.loads(path.read_text("utf-8"))
    except (OSError, ValueError):
        return {}
    return {k: meta.get(k) for k in ("seconds", "title", "options")}


def _stored_seconds(cache: StageCache, stage: str, key: str) -> float | None:
    return _stored_meta(cache, stage, key).get("seconds")


def _draw_figures(entries, cache: StageCache, fig_dir: Path, jobs: int):
    from flagflutter.report.figures import FIGURES

    keys = [k for k, _ in FIGURES]
    if jobs == 1:
        return _draw(keys, entries, str(cache.root), str(fig_dir))
    groups = [keys[i::jobs] for i in range(jobs)]
    done: dict[str, str] = {}
    failed: dict[str, str] = {}
    with _executor(jobs) as pool:
        futs = [pool.submit(_draw, g, entries, str(cache.root), str(fig_dir)) for g in groups]
        for f in futs:
            d, e = f.result()
            done.update(d)
            failed.update(e)
    order = {k: i for i, k in enumerate(keys)}
    return (dict(sorted(done.items(), key=lambda kv: order[kv[0]])), failed)


def _export_data(cache: StageCache, entries, folder: Path) -> dict[str, dict[str, Any]]:
    """Copy every dataset as NetCDF and write it as CSV (one file per group of dimensions)."""
    import xarray as xr

    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    files: dict[str, dict[str, Any]] = {}
    for stage, key in entries:
        o = cache.load(stage, key)
        if o is None:
            continue
        for name, ds in o.datasets.items():
            nc = folder / f"{name}.nc"
            shutil.copyfile(cache.dataset_file(stage, key, name), nc)
            csvs = []
            groups: dict[tuple, list[str]] = {}
            for v in ds.data_vars:
                groups.setdefault(tuple(ds[v].dims), []).append(v)
            for dims, names in groups.items():
                suffix = "" if len(groups) == 1 else "__" + "_".join(dims or ("scalar",))
                path = folder / f"{name}{suffix}.csv"
                sub = xr.Dataset({v: ds[v] for v in names})
                if dims:
                    frame = sub.to_dataframe()
                    units = {c: sub[c].attrs.get("units", "") for c in frame.columns}
                    frame.columns = [f"{c} [{units[c]}]" if units[c] else c for c in frame.columns]
                    frame.to_csv(path)
                else:
                    path.write_text("\n".join(f"{v},{float(sub[v])}" for v in names) + "\n")
                csvs.append(path.name)
            files[name] = {"stage": stage, "netcdf": nc.name, "csv": csvs,
                           "title": str(ds.attrs.get("title", ""))}
    return files


def load_stage(out: str | Path, stage: str) -> StageOutput | None:
    """Read one cached stage of a report folder (any key; the newest entry)."""
    root = Path(out) / "cache"
    found = sorted(root.glob(f"{stage}-*"), key=lambda p: p.stat().st_mtime)
    if not found:
        return None
    return StageCache(root).load(stage, found[-1].name.rsplit("-", 1)[1])
