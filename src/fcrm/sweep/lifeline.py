"""Worker processes that die with the process that started them.

A sweep's worker (process pool or LocalCluster worker) must not outlive the CLI, whatever
kills it (SIGKILL included, where no cleanup code runs). On Linux the worker asks the kernel
for SIGKILL when its parent dies (prctl PR_SET_PDEATHSIG): this acts even while a compiled
kernel holds the GIL, which a Python watchdog thread could not. Elsewhere a daemon thread
polls the parent pid (effective between GIL-holding kernel calls).

Also a Dask preload module: `LocalCluster(preload=["fcrm.sweep.lifeline"])` runs
`dask_setup` in every worker process.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1


def bind_to_parent(parent_pid: int | None = None) -> str:
    """Kill this process when its parent dies; returns the mechanism used.

    parent_pid: the pid the parent had when it started us; if it is already gone (we were
    re-parented before the call), exit at once."""
    expected = os.getppid() if parent_pid is None else int(parent_pid)
    how = "watchdog"
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
                how = "pdeathsig"
        except (OSError, AttributeError):
            pass
    if os.getppid() != expected:  # the parent died before the kernel could watch it
        os._exit(1)
    if how == "watchdog":
        threading.Thread(target=_watch, args=(expected,), daemon=True,
                         name="fcrm-lifeline").start()
    return how


def _watch(parent_pid: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent_pid:
            os._exit(1)


def pool_initializer(parent_pid: int, numba_threads: int) -> None:
    """Initializer of the sweep's process-pool workers: die with the parent, and give numba
    this worker's share of the cores (set before numba is imported here)."""
    n = max(1, int(numba_threads))
    os.environ["NUMBA_NUM_THREADS"] = str(n)
    if "numba" in sys.modules:  # already imported (and its thread count read): set it here
        sys.modules["numba"].set_num_threads(n)
    bind_to_parent(parent_pid)


def dask_setup(worker) -> None:  # noqa: ANN001 - Dask's preload hook
    """Dask preload hook: a LocalCluster worker dies with the client process (its parent)."""
    bind_to_parent()
