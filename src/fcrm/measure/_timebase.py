"""Time base of a record: the sampling rate from the time stamps, jitter, gaps, clipping.

- The rate: every sample is given its slot on a uniform grid t = c + h k (consecutive samples
  one slot apart, a gap as many slots as it spans, counted from local medians of the stamps on
  either side so that jitter does not miscount it); then h and c by least squares through all
  the stamps (again after leaving out stamps off their slot by more than 5 robust SDs). Gaps
  thus do not bias the rate (a polyfit through the sample numbers would), a clock that runs
  slow or fast gives its own rate, and random jitter averages out.
- Gaps (time stamps missing: dropped samples, a bus that stalls for a few ms) are bridged:
  the missing slots get the values of the cubic spline through the measured samples (its
  error over a gap of length L on a mode of angular frequency w is about (w L)^4 / 384 of the
  amplitude, 1e-4 for 8 ms at 9 Hz), ``mask`` is False there and ``gaps_s`` lists them.
  Whether a gap is short enough for the band asked (a fraction of the highest mode's period)
  is for the analysis to judge from ``gaps_s``; reading refuses only what no band can
  trust: one gap longer than MAX_GAP_FRACTION of the record (it is two records), or more
  bridged slots than MAX_BRIDGED_FRACTION of the grid (most of it would be interpolated,
  not measured).
- Jitter (stamps off the grid, no slot missing) beyond the tolerance: resampled onto the grid
  by a cubic spline, as before.
- Clipping: a run of at least MIN_CLIP_RUN samples stuck at a channel's largest (or smallest)
  value, where the samples either side of the run bend towards a peak beyond it (a parabola
  through them rises more than two quantisation steps above the run): the sensor's range cut
  the peak off. A smooth peak held at one quantisation step (ADXL345: 3.9 mg steps) bends back
  within the run and is not clipping.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcrm.measure._read_common import RecordError, num

# Reading needs only enough samples for any analysis: 64 samples hold a 16-mode (32-pole)
# least-squares model twice over and the shortest FFT segment the spectral methods use; the
# floor that depends on the band (cycles of the lowest mode searched) is the identification's.
MIN_SAMPLES = 64
GAP_INTERVALS = 1.5  # an interval longer than this many nominal intervals may hold a gap
MAX_GAP_FRACTION = 0.25  # one gap longer than this fraction of the record: refused
MAX_BRIDGED_FRACTION = 0.5  # more bridged slots than this fraction of the grid: refused
MIN_CLIP_RUN = 3  # samples stuck at an extreme that can be clipping
_WINDOW = 32  # stamps each side of a gap whose median places the samples on the grid


@dataclass
class TimeBase:
    """The uniform grid a record was put on (internal: read_record copies it into Record)."""

    channels: dict[str, np.ndarray]
    rate_hz: float
    resampled: bool
    max_jitter: float
    slots: np.ndarray  # grid slot of each sample of the file
    notes: list[str] = field(default_factory=list)
    mask: np.ndarray | None = None
    gaps_s: tuple[tuple[float, float], ...] = ()


def _where(i: int, lines: np.ndarray | None) -> str:
    s = f"data row {i + 1}"
    return s + (f" (line {int(lines[i])})" if lines is not None and i < len(lines) else "")


def _slot_steps(t: np.ndarray, h0: float) -> np.ndarray:
    """Slots between consecutive samples: 1, or the number a gap spans.

    Each interval longer than GAP_INTERVALS nominal ones is judged from the medians of the
    stamps either side (the grid time of the sample before it, from up to _WINDOW samples
    whose slots are known; of the sample after it, from up to _WINDOW samples up to the next
    interval that is surely a gap), so that stamp jitter of up to half an interval is not
    taken for a dropped sample."""
    dt = np.diff(t)
    steps = np.ones(dt.size, dtype=np.int64)
    cand = np.flatnonzero(dt > GAP_INTERVALS * h0)
    sure = np.append(np.flatnonzero(dt > 2.5 * h0), t.size - 1)
    for i in cand:
        lo = max(0, i - _WINDOW + 1)
        rel = -np.concatenate([np.cumsum(steps[lo:i][::-1])[::-1], [0]])  # slots - slot of i
        hi = min(i + _WINDOW, int(sure[np.searchsorted(sure, i, side="right")]))
        left = np.median(t[lo:i + 1] - h0 * rel)
        right = np.median(t[i + 1:hi + 1] - h0 * np.arange(hi - i))
        steps[i] = max(1, int(np.rint((right - left) / h0)))
    return steps


def _line(k: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """Least-squares t = c + h k (centred, so that large time offsets lose no digits)."""
    km, tm = k.mean(), t.mean()
    dk = k - km
    h = float(np.dot(dk, t - tm) / np.dot(dk, dk))
    return h, float(tm - h * km)


def uniform_grid(path: Path | str, tname: str, t: np.ndarray, acc: dict[str, np.ndarray],
                 tolerance: float, lines: np.ndarray | None = None) -> TimeBase:
    """Check the time stamps and put the channels on a uniform grid (see the module text)."""
    n = t.size
    if n < MIN_SAMPLES:
        raise RecordError(f"{path}: {n} samples; at least {MIN_SAMPLES} are needed (the fewest "
                          f"any analysis of a record takes)")
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = int(bad[0])
        what = "repeated" if dt[i] == 0 else "going back"
        raise RecordError(f"{path}: column {tname}: time not strictly increasing at "
                          f"{_where(i + 1, lines)}: {what} ({num(t[i])} then {num(t[i + 1])})")
    h0 = float(np.median(dt))
    steps = _slot_steps(t, h0)
    k = np.concatenate([[0], np.cumsum(steps)])
    total = int(k[-1]) + 1
    longest = int(np.argmax(steps))
    if steps[longest] > 1 and steps[longest] * h0 > MAX_GAP_FRACTION * total * h0:
        raise RecordError(
            f"{path}: column {tname}: gap of {num(dt[longest], 4)} s ({steps[longest] - 1} "
            f"samples missing) after {_where(longest, lines)}, longer than "
            f"{MAX_GAP_FRACTION:g} of the record: bridging cannot be trusted; split the record")
    if total - n > MAX_BRIDGED_FRACTION * total:
        raise RecordError(f"{path}: column {tname}: {total - n} of {total} samples are missing "
                          f"in gaps, more than {MAX_BRIDGED_FRACTION:g} of the record: bridging "
                          f"cannot be trusted")
    h, c = _line(k, t)
    r = t - (c + h * k)
    mad = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    keep = np.abs(r) <= max(5.0 * mad, 1e-9 * h)
    if mad > 0 and 2 <= keep.sum() < n and np.ptp(k[keep]) > 0:
        h, c = _line(k[keep], t[keep])
        r = t - (c + h * k)
    jitter = float(np.max(np.abs(r)) / h)
    gaps = np.flatnonzero(steps > 1)
    if gaps.size == 0 and jitter <= tolerance:
        return TimeBase(acc, 1.0 / h, False, jitter, k)
    from scipy.interpolate import CubicSpline

    notes = []
    grid = np.arange(total)
    mask = np.ones(total, dtype=bool)
    for i in gaps:
        mask[k[i] + 1:k[i + 1]] = False
    if jitter <= tolerance:  # measured samples stay as they are, in their slots
        out = {}
        for name, v in acc.items():
            u = np.empty(total)
            u[k] = v
            u[~mask] = CubicSpline(k, v)(grid[~mask])
            out[name] = u
    else:
        tu = c + h * grid
        out = {name: CubicSpline(t, v)(tu) for name, v in acc.items()}
        notes.append(f"non-uniform sampling (time stamps deviate up to {jitter:.2f} intervals "
                     f"from a uniform grid, tolerance {tolerance:g}): resampled by cubic spline "
                     f"at {num(1 / h, 6)} Hz")
    gaps_s = tuple((float(k[i] * h), float(steps[i] * h)) for i in gaps)
    if gaps.size:
        lengths = steps[gaps] * h
        notes.append(f"{gaps.size} gap{'s' if gaps.size > 1 else ''} in the time stamps "
                     f"(dropped samples or bus stalls), longest {num(lengths.max(), 3)} s "
                     f"({int(steps[gaps].max()) - 1} samples missing), "
                     f"{num(lengths.sum(), 3)} s in all: {total - n} samples bridged by "
                     f"cubic-spline interpolation (mask False) on the {num(1 / h, 9)} Hz grid")
    return TimeBase(out, 1.0 / h, True, jitter, k, notes, mask if gaps.size else None, gaps_s)


def _quantum(v: np.ndarray) -> float:
    u = np.unique(v)
    d = np.diff(u)
    d = d[d > 1e-12 * max(abs(u[0]), abs(u[-1]), 1e-300)]
    return float(d.min()) if d.size else 0.0


def _cut_peak(v: np.ndarray, s: int, e: int, sign: float, q: float) -> bool:
    """Whether the samples either side of the run v[s..e] bend towards a peak beyond it."""
    w = max(3, min(e - s + 1, _WINDOW))
    idx = np.concatenate([np.arange(max(0, s - w), s), np.arange(e + 1, min(v.size, e + 1 + w))])
    left, right = s - max(0, s - w), min(v.size, e + 1 + w) - (e + 1)
    if left < 2 or right < 2:  # at the record's edge: a run stuck at the extreme is clipping
        return True
    x = idx - 0.5 * (s + e)
    y = sign * (v[idx] - v[s])
    a, b, c0 = np.polyfit(x, y, 2)
    xs = np.array([-(e - s) / 2, (e - s) / 2])
    if a < 0 and abs(b / (2 * a)) <= (e - s) / 2:
        xs = np.append(xs, -b / (2 * a))
    return bool(np.max(a * xs ** 2 + b * xs + c0) > 2.0 * q)


def clipped_runs(v: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) sample of each run cut off at the channel's largest or smallest value."""
    lo, hi = float(np.min(v)), float(np.max(v))
    if not hi > lo:
        return []  # a constant channel (an axis that did not move) is not clipped
    q = _quantum(v)
    runs = []
    for value, sign in ((hi, 1.0), (lo, -1.0)):
        at = np.concatenate([[False], v == value, [False]])
        edges = np.flatnonzero(np.diff(at.astype(np.int8)))
        for s, e in zip(edges[::2], edges[1::2] - 1, strict=True):
            if e - s + 1 >= MIN_CLIP_RUN and _cut_peak(v, int(s), int(e), sign, q):
                runs.append((int(s), int(e)))
    return sorted(runs)
