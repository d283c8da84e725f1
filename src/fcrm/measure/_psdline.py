"""The frequency of a peak narrower than a Welch bin from its three highest bins.

Such a peak is seen through the window's kernel only: the bins i - 1, i, i + 1 around it
hold K(-1 - delta), K(-delta), K(1 - delta) times its power, where delta [bins] is the line's
offset from bin i and K the kernel |W|^2. The log ratio of the two flanking bins,
log K(1 - delta) - log K(-1 - delta), rises monotonically with delta; it is tabulated from
the kernel itself (exact for a line, unbiased for any narrow symmetric peak at delta = 0)
and inverted (line_offset).

The bins also hold a broad part: the excitation, the mode's own forced response while the
sweep passes (its flanks, which stand well above the level two bins away) and, near 0 Hz,
the line's mirror image at -f (a one-sided PSD folds it). Over the main lobe's three bins
the broad part is taken as a constant b: y_j = h K_j(delta) + b, three equations in h, b and
delta. b drops out of the ratio of differences (y_1 - y_2) / (y_1 - y_0) = (K_0 - K_1) /
(K_0 - K_-1), which is again monotonic in delta (line_offset_background). Where the solution
would need b < 0 (the flanks below a line's, noise), b = 0 and the flank ratio are used.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

N_DELTA = 241  # tabulated offsets in [-0.6, 0.6] bins (line_offset)
N_MID = 201  # in [-0.5, 0.5] (line_offset_background: the middle bin is the highest)
_HALF = 6  # beyond +-6 bins the kernel's sidelobes are below -90 dB: the image is left out


def _kernel(d: np.ndarray, beta: float, segment: int) -> np.ndarray:
    w = np.kaiser(segment, beta)
    return np.abs(np.exp(-2j * np.pi * np.outer(d, np.arange(segment)) / segment) @ w) ** 2


@lru_cache(maxsize=4)
def _table(beta: float = 6.0, segment: int = 2048) -> tuple[np.ndarray, np.ndarray]:
    delta = np.linspace(-0.6, 0.6, N_DELTA)
    k = _kernel(np.concatenate([1 - delta, -1 - delta]), beta, segment)
    ratio = np.log(k[:delta.size]) - np.log(k[delta.size:])
    return ratio, delta


@lru_cache(maxsize=16)
def _bins(bin_index: int, beta: float = 6.0, segment: int = 2048) -> np.ndarray:
    """K at the bins i - 1, i, i + 1 (columns) for each tabulated delta (rows), the mirror
    image of a line at bin_index + delta [bins from 0 Hz] added."""
    delta = np.linspace(-0.5, 0.5, N_MID)
    j = np.array([-1.0, 0.0, 1.0])
    d = (j[None, :] - delta[:, None]).ravel()
    k = _kernel(d, beta, segment).reshape(N_MID, 3)
    if bin_index < _HALF:  # the image at -(i + delta) seen at bin i + j: distance 2i + j + delta
        img = (2 * bin_index + j[None, :] + delta[:, None]).ravel()
        k = k + _kernel(img, beta, segment).reshape(N_MID, 3)
    return k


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


def line_offset_background(y: np.ndarray, bin_index: int) -> float | None:
    """delta [bins] of a line on a locally constant background from the powers y (any unit,
    all positive) of the bins i - 1, i, i + 1, bin i the highest, bin_index = i counted from
    0 Hz (for the line's mirror image); None when y does not peak at its middle bin or the
    offset is beyond half a bin."""
    y = np.asarray(y, float)
    if y.size != 3 or not np.all(y > 0) or not (y[1] >= y[0] and y[1] >= y[2]):
        return None
    k = _bins(int(bin_index))
    if y[1] == y[0] or y[1] == y[2]:
        return line_offset(y[0], y[2])
    # (y1 - y2) / (y1 - y0) = (k1 - k2) / (k1 - k0): monotonic (falls) in delta
    r = np.log(y[1] - y[2]) - np.log(y[1] - y[0])
    delta = np.linspace(-0.5, 0.5, N_MID)
    ok = (k[:, 1] > k[:, 0]) & (k[:, 1] > k[:, 2])  # not at delta = -+0.5 (or beyond, image)
    k, delta = k[ok], delta[ok]
    rk = np.log(k[:, 1] - k[:, 2]) - np.log(k[:, 1] - k[:, 0])
    if not rk[-1] <= r <= rk[0]:
        return None
    d = float(np.interp(r, rk[::-1], delta[::-1]))
    h = (y[1] - y[0]) / np.interp(d, delta, k[:, 1] - k[:, 0])
    if y[1] - h * np.interp(d, delta, k[:, 1]) < 0:  # b < 0: no background, the flank ratio
        return line_offset(y[0], y[2])
    return d if abs(d) <= 0.5 else None
