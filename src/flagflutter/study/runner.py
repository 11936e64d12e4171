"""Running a study: points in parallel on local processes or a Dask cluster, resumable.

:func:`sweep` plans every grid point, skips those whose result is already on disk (by content
key), runs the rest, and writes each finished point at once, atomically (:mod:`.store`). A
point that raises records its error and the study goes on. At the end it writes the Dataset
``DIR/results.nc`` and ``DIR/results.csv``.

Executors:

- one worker: in this process;
- ``workers = N``: a :class:`concurrent.futures.ProcessPoolExecutor` (``forkserver`` start
  method where the platform has it, else ``spawn``; never ``fork`` with live threads);
- ``scheduler = "tcp://host:port"``: an existing Dask distributed cluster (its workers need
  flagflutter installed; results come back here, so only this machine writes ``DIR``);
- ``scheduler = "local"``: a Dask ``LocalCluster`` of ``workers`` processes on 127.0.0.1.

At most about one point per worker is in flight, so a killed run loses at most those.
Local worker processes end when the process running the sweep ends, however it ends (also
SIGKILL of that process alone): each holds the reading end of a pipe whose only writing end is
in the main process, and a watchdog thread exits the worker when that pipe reads end-of-file.
With the workers gone, the forkserver and the resource tracker (whose pipes the workers hold)
end too.
Worker processes get ``OPENBLAS_NUM_THREADS=1`` (and OMP, MKL) unless set: one point per core
with single-threaded BLAS is the fast configuration for these small dense problems, and it
makes the results independent of the executor.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flagflutter.atomic import atomic_netcdf, atomic_write
from flagflutter.case import Case
from flagflutter.errors import InputError
from flagflutter.study.analyses import run_analysis
from flagflutter.study.spec import Point, Study, load_study, study_from_dict
from flagflutter.study.store import (
    PointStore,
    build_dataset,
    dataset_csv,
    lock,
)
from flagflutter.version import __version__

__all__ = ["Progress", "run_point", "sweep"]

_BLAS_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
_MAX_CRASHES = 2


@dataclass(frozen=True)
class Progress:
    """State of a running sweep, passed to the ``progress`` callback after every point.

    Attributes
    ----------
    total : int
        Distinct points of the study (points with equal content count once).
    skipped : int
        Points already on disk at the start (not run again).
    done : int
        Points finished in this run (ok or failed).
    failed : int
        Failed points, on disk and in this run.
    running : int
        Points in flight.
    elapsed_s : float
        Wall time of this run, s.
    rate_per_s : float
        Points finished per second in this run.
    remaining_s : float or None
        Estimated time left, s (None before the first point).
    """

    total: int
    skipped: int
    done: int
    failed: int
    running: int
    elapsed_s: float
    rate_per_s: float
    remaining_s: float | None

    @property
    def finished(self) -> int:
        """Points with a result, skipped or run now."""
        return self.skipped + self.done


def run_point(payload: Mapping[str, Any]) -> dict[str, Any]:
    """Run one point; the record written to disk. Never raises for a problem of the point.

    Parameters
    ----------
    payload
        ``{"key", "analysis", "case" (JSON dict), "options"}``.

    Returns
    -------
    dict
        The payload plus ``status`` ("ok" or ``"ErrorType: message"``), ``result`` (the
        analysis's JSON object, or None), ``seconds`` (wall time) and ``version``.
    """
    start = time.perf_counter()
    result: dict[str, Any] | None = None
    try:
        case = Case.model_validate(payload["case"])
        with contextlib.redirect_stdout(sys.stderr):
            result = run_analysis(payload["analysis"], case, dict(payload["options"]))
        status = "ok"
    except Exception as exc:  # a failing point is data, not the end of the study
        status = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        result = None
    return {**_payload_fields(payload), "status": status, "result": result,
            "seconds": round(time.perf_counter() - start, 6), "version": __version__}


def _payload_fields(payload: Mapping[str, Any]) -> dict[str, Any]:
    return {k: payload[k] for k in ("key", "analysis", "case", "options")}


def _payload(study: Study, p: Point) -> dict[str, Any]:
    return {"key": p.key, "analysis": study.analysis, "case": p.case, "options": p.options}


def sweep(
    study: Study | str | Path | Mapping[str, Any],
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress: Callable[[Progress], None] | None = None,
):
    """Run a parameter study, resuming from what is already in ``out``.

    Parameters
    ----------
    study
        A :class:`Study`, a study TOML file, or the study as a mapping.
    out
        The study folder (created if needed). Points already there are not run again.
    workers
        Worker processes (default: the number of cores); 1 runs in this process. With
        ``scheduler="local"`` the size of the Dask LocalCluster.
    scheduler
        ``None`` (local processes), ``"local"`` (a Dask LocalCluster on 127.0.0.1) or the
        address of a running Dask scheduler (``"tcp://host:8786"``).
    retry_failed
        Run again the points that failed before.
    progress
        Called with a :class:`Progress` after planning and after every finished point.

    Returns
    -------
    xarray.Dataset
        The study's results (also written to ``out/results.nc`` and ``out/results.csv``); see
        :func:`flagflutter.study.store.build_dataset`.

    Raises
    ------
    InputError
        For an invalid study, worker count or scheduler, or a folder in use by another sweep.
    """
    source: Path | None = None
    if isinstance(study, str | Path):
        source = Path(study)
        study = load_study(source)
    elif isinstance(study, Mapping):
        study = study_from_dict(study)
    workers = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"--workers: must be an integer >= 1 (got {workers!r})", field="workers")
    if scheduler is not None and not (scheduler == "local" or "://" in scheduler):
        raise InputError(f"--scheduler: must be 'local' or an address such as "
                         f"tcp://host:8786 (got {scheduler!r})", field="scheduler")
    out = Path(out)
    with lock(out):
        if source is not None:
            atomic_write(out / "study.toml", source.read_bytes())
        store = PointStore(out)
        records = store.load()
        points = list(study.points())
        todo: list[Point] = []
        seen: set[str] = set()
        for p in points:
            if p.key in seen:
                continue
            seen.add(p.key)
            rec = records.get(p.key)
            if rec is not None and (rec["status"] == "ok" or not retry_failed):
                continue
            if p.error is not None:  # not a valid case or options: recorded without running
                rec = {"key": p.key, "analysis": study.analysis, "case": None,
                       "options": p.options, "status": p.error, "result": None,
                       "seconds": 0.0, "version": __version__}
                records[p.key] = store.write(rec)
                continue
            todo.append(p)
        _run(study, todo, records, store, seen, workers, scheduler, progress)
        ds = build_dataset(study, points, records)
        atomic_netcdf(ds, out / "results.nc")
        atomic_write(out / "results.csv", dataset_csv(ds))
    return ds


def _run(study: Study, todo: list[Point], records: dict[str, dict[str, Any]], store: PointStore,
         keys: set[str], workers: int, scheduler: str | None,
         progress: Callable[[Progress], None] | None) -> None:
    """Run ``todo`` on the chosen executor, writing each record as it arrives."""
    total = len(keys)
    skipped = total - len(todo)
    start = time.perf_counter()
    done = 0
    failed = sum(1 for k in keys if k in records and records[k]["status"] != "ok")

    def report(running: int) -> None:
        if progress is None:
            return
        elapsed = time.perf_counter() - start
        rate = done / elapsed if elapsed > 0 and done else 0.0
        left = (len(todo) - done) / rate if rate > 0 else None
        progress(Progress(total, skipped, done, failed, running, elapsed, rate, left))

    def finish(record: dict[str, Any]) -> None:
        nonlocal done, failed
        record = store.write(record)
        if record["key"] in records and records[record["key"]]["status"] != "ok":
            failed -= 1  # a retried failure
        records[record["key"]] = record
        done += 1
        failed += record["status"] != "ok"

    report(0)
    if not todo:
        return
    if scheduler is None and (workers == 1 or len(todo) == 1):
        for p in todo:
            report(1)
            finish(run_point(_payload(study, p)))
        report(0)
        return
    queue = list(reversed(todo))
    crashes: dict[str, int] = {}
    executor = _executor(workers, scheduler)
    try:
        window = executor.slots
        running: dict[Any, Point] = {}
        while queue or running:
            while queue and len(running) < window:
                p = queue.pop()
                running[executor.submit(_payload(study, p))] = p
            report(len(running))
            for fut in executor.wait(list(running)):
                p = running.pop(fut)
                try:
                    record = fut.result()
                except cf.process.BrokenProcessPool:
                    crashes[p.key] = crashes.get(p.key, 0) + 1
                    if crashes[p.key] < _MAX_CRASHES:
                        queue.append(p)
                    else:
                        record = {**_payload(study, p), "status": "WorkerCrash: the worker "
                                  "process died running this point", "result": None,
                                  "seconds": 0.0, "version": __version__}
                        finish(record)
                    continue
                except Exception as exc:  # e.g. a Dask worker lost for good
                    record = {**_payload(study, p), "result": None, "seconds": 0.0,
                              "status": f"{type(exc).__name__}: {' '.join(str(exc).split())}",
                              "version": __version__}
                finish(record)
            if executor.broken:
                for p in running.values():  # innocent bystanders: run them again
                    crashes[p.key] = crashes.get(p.key, 0) + 1
                    queue.append(p)
                running.clear()
                executor.restart()
        report(0)
    finally:
        executor.close()


class _Executor:
    """Minimal common interface of the process pool and a Dask client."""

    slots: int
    broken: bool = False

    def submit(self, payload: dict[str, Any]) -> Any:  # pragma: no cover - interface
        raise NotImplementedError

    def wait(self, futures: list[Any]) -> Iterable[Any]:  # pragma: no cover - interface
        raise NotImplementedError

    def restart(self) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def close(self) -> None:  # pragma: no cover - interface
        raise NotImplementedError


def _exit_with_parent(alive: Any) -> None:
    """Worker initializer: end this worker when the main process has gone.

    Parameters
    ----------
    alive
        The reading end of a one-way pipe whose writing end only the main process holds:
        ``recv`` blocks while it lives and raises ``EOFError`` once it has died (the kernel
        closes its descriptors however it ends). The worker then exits at once; its result
        could not be written anyway, and the point stays to be run again on resume.
    """

    def watch() -> None:
        try:
            while True:
                alive.recv()
        except (EOFError, OSError):
            pass
        os._exit(1)

    threading.Thread(target=watch, name="flagflutter-parent-watch", daemon=True).start()


def _single_threaded_blas() -> None:
    for var in _BLAS_VARS:  # inherited by the worker processes started after this
        os.environ.setdefault(var, "1")


class _Pool(_Executor):
    def __init__(self, workers: int) -> None:
        _single_threaded_blas()
        methods = multiprocessing.get_all_start_methods()
        self._ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods
                                                else "spawn")
        self.slots = workers
        self._alive_r, self._alive_w = self._ctx.Pipe(duplex=False)
        self._pool = self._new_pool()

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(self.slots, mp_context=self._ctx,
                                      initializer=_exit_with_parent, initargs=(self._alive_r,))

    def submit(self, payload: dict[str, Any]) -> Any:
        try:
            return self._pool.submit(run_point, payload)
        except cf.process.BrokenProcessPool:
            self.broken = True
            fut: cf.Future = cf.Future()
            fut.set_exception(cf.process.BrokenProcessPool("pool broken"))
            return fut

    def wait(self, futures: list[Any]) -> Iterable[Any]:
        done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        if any(isinstance(f.exception(), cf.process.BrokenProcessPool) for f in done):
            self.broken = True
        return done

    def restart(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = self._new_pool()
        self.broken = False

    def close(self) -> None:
        try:
            self._pool.shutdown(wait=True, cancel_futures=True)
        finally:
            self._alive_w.close()  # any worker still there ends now
            self._alive_r.close()


class _Dask(_Executor):
    def __init__(self, workers: int, scheduler: str) -> None:
        try:
            import distributed
        except ImportError:
            raise InputError("--scheduler: needs Dask distributed: "
                             "pip install 'flagflutter[cluster]'", field="scheduler") from None
        self._distributed = distributed
        self._cluster = None
        if scheduler == "local":
            _single_threaded_blas()
            self._cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None,
            )
            self._client = distributed.Client(self._cluster)
        else:
            try:
                self._client = distributed.Client(scheduler, timeout="20s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise InputError(f"--scheduler: cannot connect to {scheduler} ({exc})",
                                 field="scheduler") from None
        threads = sum(self._client.nthreads().values()) or workers
        self.slots = max(1, threads)

    def submit(self, payload: dict[str, Any]) -> Any:
        return self._client.submit(run_point, payload, key=f"flagflutter-{payload['key']}",
                                   pure=False)

    def wait(self, futures: list[Any]) -> Iterable[Any]:
        return self._distributed.wait(futures, return_when="FIRST_COMPLETED").done

    def restart(self) -> None:  # pragma: no cover - Dask reschedules lost tasks itself
        self.broken = False

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def _executor(workers: int, scheduler: str | None) -> _Executor:
    return _Pool(workers) if scheduler is None else _Dask(workers, scheduler)
