"""Suite-wide hooks.

FCRM_NUMBA_COMPILE_LOG=DIR writes one line per numba compilation (pid, nesting depth, seconds,
function) to DIR/compile-<pid>.tsv: the suite's cold time is mostly compilation, and with two
xdist workers a kernel may be compiled twice; this shows which (a diagnosis aid, off by default).
"""

from __future__ import annotations

import os
import time

_LOG = os.environ.get("FCRM_NUMBA_COMPILE_LOG")

if _LOG:
    from numba.core import event

    class _CompileLog(event.Listener):
        def __init__(self) -> None:
            self._start: dict[int, tuple[float, int]] = {}
            self._depth = 0  # a callee compiles inside its caller: depth 0 lines sum to the total
            self._path = os.path.join(_LOG, f"compile-{os.getpid()}.tsv")

        def on_start(self, ev) -> None:
            self._start[id(ev.data["dispatcher"])] = (time.perf_counter(), self._depth)
            self._depth += 1

        def on_end(self, ev) -> None:
            disp = ev.data["dispatcher"]
            start = self._start.pop(id(disp), None)
            if start is None:
                return
            self._depth -= 1
            name = f"{disp.py_func.__module__}.{disp.py_func.__qualname__}"
            with open(self._path, "a", encoding="utf-8") as fh:
                fh.write(f"{os.getpid()}\t{start[1]}\t{time.perf_counter() - start[0]:.3f}\t"
                         f"{name}\n")

    os.makedirs(_LOG, exist_ok=True)
    event.register("numba:compile", _CompileLog())
