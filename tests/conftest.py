"""Suite-wide hooks.

FCRM_NUMBA_COMPILE_LOG=DIR writes one line per numba compilation (pid, nesting depth, seconds,
function, a tag of the signature) to DIR/compile-<pid>.tsv, the signatures in full to
compile-<pid>.sig: the suite's cold time is mostly compilation, and with two xdist workers a
kernel may be compiled twice; this shows which (a diagnosis aid, off by default).
"""

from __future__ import annotations

import os
import time
import zlib

_LOG = os.environ.get("FCRM_NUMBA_COMPILE_LOG")

if _LOG:
    from numba.core import event

    class _CompileLog(event.Listener):
        def __init__(self) -> None:
            # a stack, not a dict: one dispatcher may compile a second signature inside the first
            self._stack: list[float] = []
            self._path = os.path.join(_LOG, f"compile-{os.getpid()}.tsv")

        def on_start(self, ev) -> None:
            self._stack.append(time.perf_counter())

        def on_end(self, ev) -> None:
            t0 = self._stack.pop()
            py = ev.data["dispatcher"].py_func
            # a checksum names the signature: a model tuple's type is kilobytes long
            text = str(ev.data.get("args", ""))
            sig = zlib.crc32(text.encode()) & 0xFFFFFF
            with open(self._path[:-4] + ".sig", "a", encoding="utf-8") as fh:
                fh.write(f"{sig:06x}\t{text}\n")
            with open(self._path, "a", encoding="utf-8") as fh:
                fh.write(f"{os.getpid()}\t{len(self._stack)}\t{time.perf_counter() - t0:.3f}\t"
                         f"{py.__module__}.{py.__qualname__}\t{sig:06x}\n")

    os.makedirs(_LOG, exist_ok=True)
    event.register("numba:compile", _CompileLog())
