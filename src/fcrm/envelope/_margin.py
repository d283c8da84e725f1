"""Floquet under the ripple spectrum: the largest multiplier and the ripple margin ladder."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.envelope._roots import _illinois, _log_mu
from fcrm.rom_types import ReducedOrderModel


def max_multipliers(rom: ReducedOrderModel, periods_s: np.ndarray,
                    specs: Sequence[np.ndarray], scale: np.ndarray | float = 1.0) -> np.ndarray:
    """Largest Floquet multiplier [-] for each (period [s], spec rows (m, a [m/s^2], phase))
    with all amplitudes times `scale`; overflow within one period gives inf."""
    from fcrm.floquet import periodic_max_multiplier_batch

    periods_s = np.asarray(periods_s, float)
    sc = np.broadcast_to(np.asarray(scale, float), periods_s.shape)
    scaled = []
    for s, sp in zip(sc, specs, strict=True):
        sp = np.array(sp, float)
        sp[:, 1] *= s
        scaled.append(sp)
    mu = np.asarray(periodic_max_multiplier_batch(rom, periods_s, scaled), float)
    return np.where(np.isfinite(mu), mu, np.inf)



def ripple_margin(rom: ReducedOrderModel, periods_s: np.ndarray, specs: Sequence[np.ndarray],
                  mu1: np.ndarray | None = None, cap: float = 1e3) -> np.ndarray:
    """Factor [-] by which all axial amplitudes can be scaled before the largest multiplier
    reaches 1 (first crossing on the ladder 2^j, refined); inf above `cap` or with no ripple."""
    periods_s = np.asarray(periods_s, float)
    n = periods_s.size
    mu1 = max_multipliers(rom, periods_s, specs) if mu1 is None else np.asarray(mu1, float)
    out = np.full(n, np.inf)
    has = np.array([np.any(np.asarray(s, float)[:, 1] != 0) for s in specs], bool)
    y1 = _log_mu(mu1)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    ylo, yhi = np.full(n, np.nan), np.full(n, np.nan)
    # stable points: climb s = 2, 4, ... ; unstable: descend s = 1/2, 1/4, ...
    up = np.flatnonzero(has & (y1 < 0))
    lo[up], ylo[up] = 0.0, y1[up]
    for j in range(1, int(math.ceil(math.log2(cap))) + 1):
        if up.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[up], [specs[i] for i in up], 2.0**j))
        hit = y >= 0
        hi[up[hit]], yhi[up[hit]] = j * math.log(2), y[hit]
        lo[up[~hit]], ylo[up[~hit]] = j * math.log(2), y[~hit]
        up = up[~hit]
    down = np.flatnonzero(has & (y1 >= 0))
    hi[down], yhi[down] = 0.0, y1[down]
    for j in range(1, 60):
        if down.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[down], [specs[i] for i in down], 2.0**-j))
        hit = y < 0
        lo[down[hit]], ylo[down[hit]] = -j * math.log(2), y[hit]
        hi[down[~hit]], yhi[down[~hit]] = -j * math.log(2), y[~hit]
        down = down[~hit]
    br = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi))
    if br.size:
        def fun(x, idx):
            rows = br[idx]
            return _log_mu(max_multipliers(rom, periods_s[rows], [specs[i] for i in rows],
                                           np.exp(x)))
        out[br] = np.exp(_illinois(fun, lo[br], hi[br], ylo[br], yhi[br], rtol=1e-7))
    out[out > cap] = np.inf
    return out

