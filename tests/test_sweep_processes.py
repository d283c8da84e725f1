"""Worker lifetime and external clusters: `fcrm sweep` as a subprocess.

* SIGKILL the CLI mid-run: every process it started (process-pool workers, LocalCluster
  workers) is gone within 10 s; `--resume` then completes the store bit for bit equal to an
  uninterrupted run (at the block quantities' real chunk sizes).
* A Dask scheduler and `dask worker --nworkers 2 --nthreads 1` started as subprocesses on
  127.0.0.1: `fcrm sweep --scheduler` writes the same bytes as a local run, and the tasks of a
  killed client are released by the scheduler.
Every wait is on a condition with a time-out, never a fixed sleep.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

from fcrm.sweep import load_spec, run_sweep

CLI = [sys.executable, "-c", "from fcrm.cli import main; main()"]
SPEC = """
[axes]
"payload.mass" = [0.0, 0.03, 0.06, 0.09, 0.12, 0.15]
"excitation.axial_frequency" = { start = 1.0, stop = 30.0, num = 24 }
"excitation.axial_amplitude" = { start = 1.0, stop = 200.0, num = 33, log = true }
[chunks]
"payload.mass" = 1
[quantity]
name = "max_multiplier"
"""


def wait_for(cond, timeout: float, what: str, step: float = 0.02):
    """Poll cond() until it returns a truthy value; fail naming `what` after `timeout` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = cond()
        if v:
            return v
        time.sleep(step)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def _stat(pid: int) -> list[str] | None:
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rindex(")") + 2:].split()  # fields from 'state' on


def descendants(root: int) -> dict[int, str]:
    """{pid: start time} of every live process below `root` (from /proc)."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            st = _stat(int(d.name))
            if st is not None and st[0] not in "ZX":
                parent[int(d.name)] = (int(st[1]), st[19])
    out, todo = {}, [root]
    while todo:
        p = todo.pop()
        for c, (pp, start) in parent.items():
            if pp == p and c not in out:
                out[c] = start
                todo.append(c)
    return out


def running(procs: dict[int, str]) -> list[int]:
    """The pids of `procs` still running (same start time, not a zombie)."""
    alive = []
    for pid, start in procs.items():
        st = _stat(pid)
        if st is not None and st[0] not in "ZX" and st[19] == start:
            alive.append(pid)
    return alive


def n_done(out: Path) -> int:
    try:
        return int(np.count_nonzero(zarr.open_array(str(out / "done"), mode="r")[...]))
    except Exception:  # noqa: BLE001 - store not created yet
        return 0


def load(path: Path) -> xr.Dataset:
    return xr.open_zarr(str(path)).load()


def assert_stores_equal(a: Path, b: Path) -> None:
    x, y = load(a), load(b)
    assert set(x.variables) == set(y.variables)
    for k in x.variables:
        if x[k].dtype.kind in "fiub":
            assert x[k].values.tobytes() == y[k].values.tobytes(), k
        else:
            assert np.array_equal(x[k].values, y[k].values), k


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    (d / "spec.toml").write_text(SPEC)
    run_sweep(load_spec(d / "spec.toml"), d / "ref.zarr", executor="serial", progress=False)
    return d / "spec.toml", d / "ref.zarr"


def kill_mid_run(args: list[str], out: Path, n_workers: int) -> dict[int, str]:
    """Start the CLI, SIGKILL it once a chunk is stored and its workers run; their pids."""
    proc = subprocess.Popen([*CLI, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        wait_for(lambda: n_done(out) >= 1 or proc.poll() is not None, 120, "a stored chunk")
        kids = descendants(proc.pid)
        workers = [p for p in kids if "python" in _cmdline(p)]
        assert proc.poll() is None, proc.stderr.read().decode()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    assert len(workers) >= n_workers, kids
    return kids


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


@pytest.mark.heavy
def test_sigkill_process_pool_leaves_no_worker_then_resume_is_bitwise(tmp_path, reference):
    spec, ref = reference
    out = tmp_path / "pool.zarr"
    kids = kill_mid_run(["sweep", str(spec), "--out", str(out), "--workers", "2", "--quiet"],
                        out, 2)
    wait_for(lambda: not running(kids), 10, f"workers {running(kids)} to exit", step=0.1)
    at_kill = n_done(out)
    n = load_spec(spec).n_chunks
    assert 1 <= at_kill < n
    # resumed in this process (its imports are warm; `fcrm sweep --resume` is this call, and
    # tests/test_sweep_cli.py runs it as a subprocess)
    res = run_sweep(load_spec(spec), out, executor="serial", resume=True, progress=False)
    assert (res.chunks_skipped, res.chunks_computed) == (at_kill, n - at_kill)
    assert_stores_equal(ref, out)


@pytest.mark.heavy
def test_sigkill_leaves_no_local_cluster_worker(tmp_path, reference):
    spec, _ = reference
    out = tmp_path / "dask.zarr"
    kids = kill_mid_run(["sweep", str(spec), "--out", str(out), "--dask-workers", "2",
                         "--quiet"], out, 2)
    wait_for(lambda: not running(kids), 10, f"workers {running(kids)} to exit", step=0.1)


# -- an external cluster -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    d = tmp_path_factory.mktemp("cluster")
    sf = d / "scheduler.json"
    dask = [str(Path(sys.executable).with_name("dask"))]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    sched = subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                              "--no-dashboard", "--scheduler-file", str(sf)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                             start_new_session=True)
    procs = [sched]
    try:
        wait_for(lambda: sf.exists() and sf.stat().st_size > 0, 60, "the scheduler file")
        address = json.loads(sf.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen(
            [*dask, "worker", "--scheduler-file", str(sf), "--nworkers", "2", "--nthreads",
             "1", "--host", "127.0.0.1", "--no-dashboard"], stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, env=env, start_new_session=True))
        import distributed

        with distributed.Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=3)
            except subprocess.TimeoutExpired:  # its own session: the nannies' workers too
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)


@pytest.mark.heavy
def test_external_cluster_equals_the_local_run(tmp_path, reference, cluster):
    spec, ref = reference
    out = tmp_path / "ext.zarr"
    r = subprocess.run([*CLI, "sweep", str(spec), "--out", str(out), "--scheduler", cluster,
                        "--json"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["executor"] == "dask"
    assert_stores_equal(ref, out)


def test_killed_client_tasks_are_released(tmp_path, reference, cluster):
    import distributed

    spec, _ = reference
    out = tmp_path / "gone.zarr"
    proc = subprocess.Popen([*CLI, "sweep", str(spec), "--out", str(out), "--scheduler",
                             cluster, "--quiet"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        wait_for(lambda: n_done(out) >= 1 or proc.poll() is not None, 120, "a stored chunk")
        assert proc.poll() is None
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert n_done(out) < load_spec(spec).n_chunks

    def n_tasks(dask_scheduler):
        return len(dask_scheduler.tasks), len(dask_scheduler.clients)

    with distributed.Client(cluster, timeout="30s") as c:
        # only this client is left, with no tasks: the dead client's tasks were released
        wait_for(lambda: c.run_on_scheduler(n_tasks) == (0, 2), 30,
                 "the scheduler to release the killed client's tasks", step=0.2)
