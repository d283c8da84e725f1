"""fcrm.sweep on a real distributed.LocalCluster: equality with serial, a worker killed mid-run."""

from __future__ import annotations

import os
import signal
import time

import distributed
import numpy as np
import pytest

from fcrm.sweep import DaskExecutor, parse_spec, register_quantity, run_sweep


def slow_probe(config, delay: float = 0.0):
    """[m_t, L] of the point [kg, m] after sleeping `delay` s (so chunks are in flight)."""
    time.sleep(delay)
    return np.array([config.payload.mass, config.beam.length])


register_quantity("test_slow_probe", slow_probe, {"component": [1, 2]},
                  params={"delay": 0.0})


def spec(delay: float):
    return parse_spec({"axes": {"payload.mass": [0.0, 0.01, 0.02, 0.03, 0.04, 0.05],
                                "beam.length": [0.3, 0.35, 0.4, 0.45]},
                       "quantity": {"name": "test_slow_probe", "delay": delay},
                       "chunk_points": 2})


def values(path):
    import xarray as xr

    ds = xr.open_zarr(str(path), consolidated=False).load()
    return ds["test_slow_probe"].values, ds["error"].values, ds["done"].values


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                       dashboard_address=":0")
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_killed_worker_sweep_completes(client, tmp_path):
    s = spec(delay=0.05)
    m, L = np.meshgrid([0.0, 0.01, 0.02, 0.03, 0.04, 0.05], [0.3, 0.35, 0.4, 0.45],
                       indexing="ij")
    want = np.stack([m, L], axis=-1)
    killed = {}

    def kill_busy_worker(res, n, total):
        if killed:
            return
        busy = {w: ts for w, ts in client.processing().items() if ts}
        if not busy:
            return
        pids = client.run(os.getpid)
        addr = sorted(busy)[0]
        killed["pid"], killed["tasks"] = pids[addr], len(busy[addr])
        os.kill(pids[addr], signal.SIGKILL)

    ex = DaskExecutor(client=client)
    res = run_sweep(s, tmp_path / "d.zarr", executor=ex, progress=False,
                    on_chunk=kill_busy_worker)
    assert killed and killed["tasks"] >= 1  # a worker holding work really died
    assert res.chunks_computed == s.n_chunks and res.n_errors == 0
    v, err, done = values(tmp_path / "d.zarr")
    assert done.all() and (err == 0).all()
    np.testing.assert_array_equal(v, want)
    # the nanny restarted the worker: the cluster still runs, the killed pid is gone
    client.wait_for_workers(2, timeout=120)  # a deadline on a condition (slow restarts under load)
    assert killed["pid"] not in client.run(os.getpid).values()


def test_dask_equals_serial_bitwise(client, tmp_path):
    s = parse_spec({"axes": {"payload.mass": [0.0, 0.05], "beam.length": [0.3, 0.4, 0.5]},
                    "quantity": {"name": "natural_frequencies", "modes": 3},
                    "chunk_points": 2})
    run_sweep(s, tmp_path / "ser.zarr", executor="serial", progress=False)
    res = run_sweep(s, tmp_path / "dask.zarr", executor=DaskExecutor(client=client),
                    progress=False)
    assert res.executor == "dask" and res.chunks_computed == s.n_chunks
    import xarray as xr

    a = xr.open_zarr(str(tmp_path / "ser.zarr"), consolidated=False).load()
    b = xr.open_zarr(str(tmp_path / "dask.zarr"), consolidated=False).load()
    for k in ("natural_frequencies", "error", "done"):
        assert a[k].values.tobytes() == b[k].values.tobytes(), k


def test_cli_joins_existing_scheduler(client, tmp_path, capsys):
    import json

    from fcrm.cli import main

    spec_file = tmp_path / "s.toml"
    spec_file.write_text('chunk_points = 2\n[axes]\n"payload.mass" = [0.0, 0.05, 0.1]\n'
                         '[quantity]\nname = "natural_frequencies"\nmodes = 1\n')
    addr = client.scheduler.address
    assert addr.startswith("tcp://")
    with pytest.raises(SystemExit) as exc:
        main(["sweep", str(spec_file), "--out", str(tmp_path / "r.zarr"), "--scheduler", addr,
              "--quiet", "--json"])
    assert exc.value.code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["executor"] == "dask" and summary["chunks_computed"] == 2
    f = values_nf(tmp_path / "r.zarr")
    # bare arm (payload 0): f1 = 1.8751^2 / (2 pi L^2) sqrt(EI / rho A), L = 0.4 m
    want = 1.875104068711961**2 / (2 * np.pi * 0.16) * np.sqrt(25e9 * 4.5e-11 / (2030 * 1.35e-4))
    np.testing.assert_allclose(f[0, 0], want, rtol=1e-9)
    assert f[1, 0] < f[0, 0] and f[2, 0] < f[1, 0]
    assert len(client.scheduler_info()["workers"]) == 2  # the cluster is still there


def values_nf(path):
    import xarray as xr

    return xr.open_zarr(str(path), consolidated=False)["natural_frequencies"].values
