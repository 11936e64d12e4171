"""A sweep killed with SIGKILL part-way through and resumed equals an uninterrupted run.

The sweep runs as ``python -m flagflutter sweep`` in its own process group with two worker
processes; once some points are on disk the whole group (the runner and its workers) is
killed with SIGKILL, as a batch system or the OOM killer would. Every file left in the study
folder must be complete, and the resumed run must skip those points and end with a Dataset
identical to that of a run never interrupted.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import flagflutter
from flagflutter.study import sweep

xr = pytest.importorskip("xarray")

STUDY = textwrap.dedent("""
    analysis = "flutter"
    [set]
    "lattice.chordwise" = 20
    "lattice.spanwise" = 2
    "lattice.wake_rows" = 20
    [grid]
    "plate.width" = [0.08, 0.1, 0.127, 0.15, 0.2, 0.25]
    "plate.thickness" = [0.3e-3, 0.39e-3]
""")


def _env() -> dict[str, str]:
    src = str(Path(flagflutter.__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    return env


def _run(study: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "flagflutter", "sweep", str(study), "--out", str(out),
         "--workers", "2", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=_env(), start_new_session=True,
    )


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted serial run of STUDY: (Dataset read back from results.nc, CSV text)."""
    folder = tmp_path_factory.mktemp("reference")
    study = folder / "study.toml"
    study.write_text(STUDY)
    ds = sweep(study, folder / "out", workers=1)
    assert (ds["status"].values == "ok").all()
    return (xr.open_dataset(folder / "out" / "results.nc").load(),
            (folder / "out" / "results.csv").read_text())


def test_sigkill_then_resume_equals_uninterrupted(tmp_path, reference):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    out = tmp_path / "killed"
    points = out / "points"
    proc = _run(study, out)
    deadline = time.monotonic() + 120.0
    done = 0
    while time.monotonic() < deadline and proc.poll() is None:
        done = len(list(points.glob("*.json"))) if points.is_dir() else 0
        if done >= 3:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the sweep ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    on_disk = sorted(points.glob("*.json"))
    assert 3 <= len(on_disk) < 12 and not (out / "results.nc").exists()
    for file in on_disk:  # every point file is whole: it parses and names its own key
        record = json.loads(file.read_text())
        assert record["key"] == file.stem and record["status"] == "ok"

    resumed = _run(study, out)
    stdout, _ = resumed.communicate(timeout=300)
    assert resumed.returncode == 0
    summary = json.loads(stdout)
    assert summary["skipped"] >= len(on_disk) and summary["skipped"] + summary["run"] == 12
    assert not list(points.glob(".*.tmp")) and len(list(points.glob("*.json"))) == 12

    result = xr.open_dataset(out / "results.nc").load()
    xr.testing.assert_identical(result, reference[0])
    assert (out / "results.csv").read_text() == reference[1]


def test_a_worker_killed_mid_run_is_replaced_and_its_points_rerun(tmp_path, reference):
    # A worker process dying (segfault, OOM killer) breaks the process pool; the runner must
    # start a new pool, run the points that were in flight again, and finish with every point
    # "ok" and the same numbers as an uninterrupted run.
    psutil = pytest.importorskip("psutil")
    import threading

    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    out = tmp_path / "out"
    killed: list[int] = []

    def kill_one_worker() -> None:
        me = psutil.Process()
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline:
            points = out / "points"
            if points.is_dir() and len(list(points.glob("*.json"))) >= 2:
                servers = [c for c in me.children() if "forkserver" in " ".join(c.cmdline())]
                workers = [w for s in servers for w in s.children()] or \
                    [c for c in me.children() if c.name().startswith("python")]
                if workers:
                    os.kill(workers[0].pid, signal.SIGKILL)
                    killed.append(workers[0].pid)
                    return
            time.sleep(0.02)

    thread = threading.Thread(target=kill_one_worker, daemon=True)
    thread.start()
    ds = sweep(study, out, workers=2)
    thread.join(timeout=5)
    assert killed, "no worker was killed"
    assert (ds["status"].values == "ok").all(), ds["status"].values
    xr.testing.assert_identical(xr.open_dataset(out / "results.nc").load(), reference[0])


def _alive(process) -> bool:
    """A process still running (a zombie waiting for its parent to reap it has ended)."""
    psutil = pytest.importorskip("psutil")
    try:
        return process.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_sigkill_of_the_main_process_alone_ends_every_process_of_the_sweep(tmp_path):
    # SIGKILL of the main process alone (not its group: a user's `kill -9 PID`, or a job
    # runner that signals one pid) used to leave the forkserver, the resource tracker and two
    # workers running, idle, for ever. Each worker now watches a pipe whose only writing end is
    # in the main process; the forkserver and the tracker end when the workers have. All the
    # sweep's processes must be gone within 10 s (measured: about 0.1 s on an idle machine;
    # the margin is for a loaded CI runner).
    psutil = pytest.importorskip("psutil")
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    out = tmp_path / "out"
    proc = _run(study, out)
    try:
        main = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120.0
        family: list = []
        while time.monotonic() < deadline and proc.poll() is None:
            family = main.children(recursive=True)
            done = len(list((out / "points").glob("*.json"))) if (out / "points").is_dir() else 0
            if done >= 1 and len(family) >= 4:  # forkserver, resource tracker, two workers
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        family = main.children(recursive=True)
        assert len(family) >= 4, [p.cmdline() for p in family]
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        killed_at = time.monotonic()
        while time.monotonic() - killed_at < 10.0 and any(_alive(p) for p in family):
            time.sleep(0.05)
        left = [p.pid for p in family if _alive(p)]
        assert not left, f"processes of the sweep still running 10 s after: {left}"
    finally:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)  # clean up whatever a failure left
        proc.stdout.close()
