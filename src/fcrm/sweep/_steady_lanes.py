"""The compiled steady-state kernel of fcrm.simulate as a GIL-free lane (for steady_block).

The wrapper calls the very kernel steady_state calls; its results are bitwise the same
(tests/test_sweep_blocks.py), and lanes on separate threads do not interact.
"""

from __future__ import annotations

import numba
import numpy as np

from fcrm.simulate.steady import steady_kernel


@numba.njit(cache=True, nogil=True)
def steady_lane(mdl: tuple, exc: tuple, y: np.ndarray, period: float, spp: int, rtol: float,
                atol: float, tip_limit: float, min_periods: int, max_periods: int, tol: float,
                atol_q: float, nmax: int, res: np.ndarray) -> None:
    """steady_kernel (dopri5, first step chosen by the kernel) of one point, without the GIL,
    so lanes run on threads; arguments as fcrm.simulate.steady.steady_kernel's."""
    steady_kernel(mdl, exc, y, period, False, spp, rtol, atol, tip_limit, min_periods,
                  max_periods, tol, atol_q, nmax, -1.0, res)
