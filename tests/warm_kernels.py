"""Compile the suite's heaviest numba kernels into the cache before the xdist workers start.

Run by ``make test`` before pytest: ``python tests/warm_kernels.py`` runs its parts in parallel
(one process per xdist worker) and always exits 0 (a failing part is a bug the tests report);
``python tests/warm_kernels.py PART`` runs one part in this process; FCRM_WARMUP=0 skips it.
Without it, two workers that reach the same kernel at the same time both compile it (a cold
run's compile log showed the Floquet polynomial kernel, the steady-state kernel, the shooting
period map and the sweep's point kernel each compiled by both workers). The workers then load
them from the cache. The calls are the cheapest public ones that reach each kernel with the
types the tests use (checked by signature: FCRM_NUMBA_COMPILE_LOG); a kernel no test uses
would only cost time, so nothing else is here. Checks nothing: the tests do.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time


def _floquet() -> None:
    import fcrm
    from fcrm.floquet import max_multiplier_grid

    rom = fcrm.build_rom(fcrm.load_config(), modes=2)
    max_multiplier_grid(rom, [13.0, 14.0], list(range(0, 400, 10)))


def _cubic() -> None:
    import fcrm
    from fcrm.simulate import frequency_sweep, steady_state

    rom = fcrm.build_rom(fcrm.load_config(), modes=1)
    steady_state(rom, 14.17, 25.0)
    frequency_sweep(rom, [13.5], 25.0, direction="up")


def _shooting() -> None:
    import fcrm
    from fcrm.continuation import Shooting, continue_branch

    rom = fcrm.build_rom(fcrm.load_config(), modes=1)
    continue_branch(rom, Shooting(), range=(14.0, 14.4), amplitude_m_s2=25.0)


# two parts of about equal compile time (measured: ~55 s and ~60 s of CPU on an idle machine)
PARTS = {"0": (_floquet,), "1": (_cubic, _shooting)}


def main(parts: list[str]) -> None:
    if parts:
        import conftest  # noqa: F401  (FCRM_NUMBA_COMPILE_LOG: the warm-up's compilations too)

        for part in parts:
            for fn in PARTS[part]:
                fn()
        return
    if os.environ.get("FCRM_WARMUP") == "0":  # e.g. to time the suite without it
        print("warm_kernels: skipped (FCRM_WARMUP=0)")
        return
    t0 = time.perf_counter()
    procs = {k: subprocess.Popen([sys.executable, __file__, k]) for k in PARTS}
    codes = {k: p.wait() for k, p in procs.items()}
    failed = [k for k, c in codes.items() if c]
    print(f"warm_kernels: {len(PARTS)} parts in {time.perf_counter() - t0:.0f} s"
          + (f" (part {', '.join(failed)} failed: the tests will say why)" if failed else ""))


if __name__ == "__main__":
    main(sys.argv[1:])
