"""Where chunks run: in-process, local worker processes, or a Dask cluster.

Every executor is a context manager with `imap_unordered(fn, tasks)`, which yields results
as they complete; the caller (the client process) writes each one to the store on arrival.
At most `window` tasks are in flight, so memory stays bounded for huge grids.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from fcrm.errors import FcrmInputError
from fcrm.sweep.chunks import failed_chunk


class SerialExecutor:
    """Evaluate chunks one after another in this process (debugging, tiny sweeps).

    Examples
    --------
    >>> from fcrm.sweep import SerialExecutor, run_sweep
    >>> res = run_sweep("spec.toml", "out.zarr", executor=SerialExecutor())  # doctest: +SKIP
    """

    name = "serial"
    n_workers = 1

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def imap_unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        for t in tasks:
            yield fn(t)


class ProcessExecutor:
    """Local worker processes (spawned, so no inherited threads or locks).

    A worker that dies (killed, out of memory) breaks the pool; the pool is then rebuilt and
    the chunks that were in flight are rerun one at a time. A chunk that kills its worker when
    running alone more than `retries` times is recorded as FAILED and the sweep goes on.

    Parameters
    ----------
    workers : int, optional
        Worker processes, >= 1 (default: all cores).
    retries : int
        Runs alone of a chunk that killed its worker before it is recorded as FAILED.

    Examples
    --------
    >>> from fcrm.sweep import ProcessExecutor, run_sweep
    >>> ex = ProcessExecutor(workers=2)
    >>> res = run_sweep("spec.toml", "out.zarr", executor=ex)  # doctest: +SKIP
    """

    name = "processes"

    def __init__(self, workers: int | None = None, retries: int = 2) -> None:
        if workers is not None and workers < 1:
            raise FcrmInputError(f"workers: must be >= 1 (got {workers})")
        self.n_workers = workers or os.cpu_count() or 1
        self.retries = retries
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self) -> ProcessPoolExecutor:
        from fcrm.sweep.lifeline import pool_initializer

        # each worker dies with this process (SIGKILL included) and gets its share of cores
        threads = max(1, (os.cpu_count() or 1) // self.n_workers)
        return ProcessPoolExecutor(self.n_workers, mp_context=mp.get_context("spawn"),
                                   initializer=pool_initializer,
                                   initargs=(os.getpid(), threads))

    @property
    def worker_pids(self) -> list[int]:
        """PIDs of the current pool's worker processes (for tests and monitoring).

        Returns
        -------
        list of int
            Sorted PIDs; empty while no pool is open (outside ``with``) or before the pool
            has started a worker.

        Examples
        --------
        >>> from fcrm.sweep import ProcessExecutor
        >>> ProcessExecutor(workers=2).worker_pids  # no pool outside ``with``
        []
        """
        procs = getattr(self._pool, "_processes", None) or {}
        return sorted(int(p) for p in procs)

    def __enter__(self) -> ProcessExecutor:
        self._pool = self._new_pool()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def imap_unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        assert self._pool is not None, "use as a context manager"
        todo = iter(tasks)
        window = 4 * self.n_workers
        inflight: dict[Any, Any] = {}
        deaths: dict[int, int] = {}
        # after a crash every chunk in flight is a suspect; suspects run one at a time, so a
        # crash is charged to the chunk that caused it, never to its neighbours
        suspects: list = []

        def submit(t: Any) -> None:
            try:
                inflight[self._pool.submit(fn, t)] = t
            except BrokenProcessPool:  # broke since the last wait: what ran is a suspect
                suspects.extend(inflight.values())
                inflight.clear()
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()
                suspects.append(t)

        def submit_more() -> None:
            while not inflight and suspects:
                submit(suspects.pop(0))
            if suspects:
                return
            while len(inflight) < window:
                t = next(todo, None)
                if t is None:
                    return
                submit(t)
                if suspects:
                    return submit_more()

        submit_more()
        while inflight:
            done, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
            alone = len(inflight) == 1
            broken = False
            for fut in done:
                t = inflight.pop(fut)
                try:
                    res = fut.result()
                except BrokenProcessPool:
                    broken = True
                    if alone:
                        deaths[id(t)] = n = deaths.get(id(t), 0) + 1
                        if n > self.retries:  # it kills its worker: record, go on
                            yield failed_chunk(t, f"worker process died {n} times on this "
                                                  "chunk")
                            continue
                    suspects.append(t)
                    continue
                yield res
            if broken:
                # every pending future of a broken pool fails too
                suspects.extend(inflight.values())
                inflight.clear()
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()
            submit_more()


class DaskExecutor:
    """A Dask cluster: join one (`address`), use a `client`, or start a LocalCluster.

    Tasks are submitted with `retries`; a task whose worker dies is rescheduled by the
    scheduler on another worker.

    Parameters
    ----------
    address : str, optional
        Scheduler address, ``tcp://HOST:PORT`` (default: start a LocalCluster).
    n_workers : int, optional
        Workers of the LocalCluster, >= 1 (default: all cores).
    client : distributed.Client, optional
        An existing client to use.
    retries : int
        Dask retries of a task whose worker died.

    Examples
    --------
    >>> from fcrm.sweep import DaskExecutor, run_sweep
    >>> ex = DaskExecutor(address="tcp://127.0.0.1:8786")
    >>> res = run_sweep("spec.toml", "out.zarr", executor=ex)  # doctest: +SKIP
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_workers: int | None = None,
                 client: Any = None, retries: int = 2) -> None:
        if n_workers is not None and n_workers < 1:
            raise FcrmInputError(f"n_workers: must be >= 1 (got {n_workers})")
        if address is not None and not address.startswith(("tcp://", "tls://", "inproc://",
                                                            "ws://", "wss://", "ucx://")):
            raise FcrmInputError(f"address: expected an address like tcp://HOST:PORT "
                                 f"(got {address!r})")
        self.address, self._n, self.retries = address, n_workers, retries
        self.client, self._own_client, self._cluster = client, client is None, None

    @property
    def n_workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def __enter__(self) -> DaskExecutor:
        from distributed import Client, LocalCluster

        if self.client is None:
            if self.address is not None:
                try:
                    self.client = Client(self.address, timeout="10s")
                except OSError as exc:
                    raise FcrmInputError(f"address: cannot connect to {self.address} "
                                         f"({exc})") from None
            else:
                n = self._n or os.cpu_count() or 1
                # workers die with this process (lifeline preload) and share the cores
                self._cluster = LocalCluster(
                    n_workers=n, processes=True, threads_per_worker=1,
                    dashboard_address=None, host="127.0.0.1",
                    preload=["fcrm.sweep.lifeline"],
                    env={"NUMBA_NUM_THREADS": str(max(1, (os.cpu_count() or 1) // n))})
                self.client = Client(self._cluster)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._own_client and self.client is not None:
            self.client.close()
            self.client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def imap_unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        todo = iter(tasks)
        window = 4 * self.n_workers + 4
        owner: dict[Any, Any] = {}

        def submit(t: Any) -> Any:
            fut = self.client.submit(fn, t, retries=self.retries, pure=False)
            owner[fut.key] = t
            return fut

        first = [submit(t) for t in _take(todo, window)]
        if not first:
            return
        ac = as_completed(first)
        for fut in ac:
            t = owner.pop(fut.key)
            try:
                res = fut.result()
            except KilledWorker as exc:  # it killed every worker it ran on: record, go on
                res = failed_chunk(t, f"KilledWorker: {exc}")
            fut.release()
            nxt = next(todo, None)
            if nxt is not None:
                ac.add(submit(nxt))
            yield res


def _take(it: Iterator, n: int) -> list:
    out = []
    for _ in range(n):
        x = next(it, None)
        if x is None:
            break
        out.append(x)
    return out


def make_executor(kind: str | Any = "processes", **kw: Any) -> Any:
    """An executor from its name ('serial', 'processes', 'dask') or return an instance as is."""
    if not isinstance(kind, str):
        return kind
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(kw.get("workers"))
    if kind == "dask":
        return DaskExecutor(address=kw.get("address"), n_workers=kw.get("workers"))
    raise FcrmInputError(f"executor: unknown executor {kind!r} "
                         "(choose from serial, processes, dask)")
