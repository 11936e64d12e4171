"""A study on a Dask LocalCluster (127.0.0.1) gives the same Dataset as on local processes.

Needs the ``cluster`` extra (Dask distributed); skipped where it is absent.
"""

from __future__ import annotations

import pytest

from flagflutter.study import sweep

pytest.importorskip("distributed")
xr = pytest.importorskip("xarray")

STUDY = {
    "analysis": "flutter",
    "set": {"lattice.chordwise": 20, "lattice.spanwise": 2, "lattice.wake_rows": 20},
    "options": {"aero": "rom"},
    "grid": {"plate.width": [0.1, 0.2], "plate.thickness": [0.3e-3, 0.39e-3]},
}


def test_local_processes_and_dask_local_cluster_agree(tmp_path):
    # ``scheduler="local"``: the sweep starts (and stops) its own LocalCluster on 127.0.0.1.
    # Same code, same inputs, single-threaded BLAS in every worker: the results must be
    # bit-identical (assert_identical), not merely close; the flutter speeds must be those of
    # a flag that flutters (thinner and wider plates are less stable: U_f rises with h and
    # falls with b at this aspect ratio).
    local = sweep(STUDY, tmp_path / "local", workers=2)
    dask = sweep(STUDY, tmp_path / "dask", workers=2, scheduler="local")
    xr.testing.assert_identical(local, dask)
    on_disk = [xr.open_dataset(tmp_path / d / "results.nc").load() for d in ("local", "dask")]
    xr.testing.assert_identical(*on_disk)
    u = local["flutter_speed_m_s"].values
    assert (local["status"].values == "ok").all()
    assert (u[:, 1] > u[:, 0]).all() and (u[1] < u[0]).all()


def test_an_existing_cluster_by_its_tcp_address(tmp_path):
    # ``--scheduler tcp://host:port``: a cluster that is already running (here a LocalCluster
    # on 127.0.0.1 started by the test, as a user would with ``dask scheduler`` and
    # ``dask worker``). The sweep must leave it running and give the serial run's numbers.
    import distributed

    study = {**STUDY, "grid": {"plate.width": [0.1, 0.2]}}
    serial = sweep(study, tmp_path / "serial", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        remote = sweep(study, tmp_path / "remote", scheduler=address)
        with distributed.Client(address) as client:  # still there after the sweep
            assert len(client.nthreads()) == 2
    xr.testing.assert_identical(serial, remote)
