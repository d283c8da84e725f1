"""The frequency of a peak narrower than a Welch bin from its three highest bins.

Such a peak is seen through the window's kernel only: the bins i - 1, i, i + 1 around it
hold K(-1 - delta), K(-delta), K(1 - delta) times its power, where delta [bins] is the line's
offset from bin i and K the kernel |W|^2. The log ratio of the two flanking bins,
log K(1 - delta) - log K(-1 - delta), rises monotonically with delta; it is tabulated from
the kernel itself (exact for a line, unbiased for any narrow symmetric peak at delta = 0)
and inverted.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=4)
def _table(beta: float = 6.0, segment: int = 2048) -> tuple[np.ndarray, np.ndarray]:
    w = np.kaiser(segment, beta)
    delta = np.linspace(-0.6, 0.6, 241)
    d = np.concatenate([1 - delta, -1 - delta])
    k = np.abs(np.exp(-2j * np.pi * np.outer(d, np.arange(segment)) / segment) @ w) ** 2
    ratio = np.log(k[:delta.size]) - np.log(k[delta.size:])
    return ratio, delta


def line_offset(lower: float, upper: float) -> float | None:
    """delta [bins] of a line from the powers (any unit) of the bins below and above its
    highest bin; None when either is not positive or the ratio is beyond half a bin."""
    if not (lower > 0 and upper > 0):
        return None
    ratio, delta = _table()
    r = float(np.log(upper) - np.log(lower))
    if not ratio[0] <= r <= ratio[-1]:
        return None
    d = float(np.interp(r, ratio, delta))
    return d if abs(d) <= 0.5 else None
