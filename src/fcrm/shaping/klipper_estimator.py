"""Klipper's estimator of remaining vibrations on a measured PSD (the scored PSD, remaining
vibrations, smoothing and score; definitions in `fcrm.shaping.klipper`), vectorised over many
pulse trains for the picking there and the search of `fcrm.shaping.spectrum`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.shapers import SCV_MM_S, SMOOTHING_ACCEL_MM_S2, Shaper

TEST_DAMPING_RATIOS = (0.075, 0.1, 0.15)
MAX_FREQUENCY_HZ = 200.0
VIBRATION_REDUCTION = 20.0  # a shaper cuts vibration at most this many times: P_max / 20
_CHUNK = 400_000  # shapers x bins x pulses per block of the vectorised estimator


def _checked_psd(frequency_hz, psd) -> tuple[np.ndarray, np.ndarray]:
    """(frequency_hz, psd) as flat float arrays, checked: as many of each (at least 3), finite,
    PSD >= 0."""
    f = np.asarray(frequency_hz, float).ravel()
    p = np.asarray(psd, float).ravel()
    if f.shape != p.shape or f.size < 3:
        raise FcrmInputError("psd: need as many PSD values as frequencies (at least 3)")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(p))) or np.any(p < 0):
        raise FcrmInputError("psd: frequencies and PSD values must be finite, PSD >= 0")
    return f, p


def normalize_psd(frequency_hz, psd, low_frequency: str = "exp",
                  max_frequency_hz: float = MAX_FREQUENCY_HZ) -> tuple[np.ndarray, np.ndarray]:
    """Klipper's scored PSD from a PSD summed over the axes.

    Parameters
    ----------
    frequency_hz : array_like
        Bin frequencies [Hz], >= 0, increasing.
    psd : array_like
        PSD summed over the axes [(m/s^2)^2/Hz or (mm/s^2)^2/Hz: only ratios matter].
    low_frequency : {"exp", "step"}
        Below 10 Hz multiply by exp(1 - (10 / (f + 0.1))^2) ("exp"), or zero below 5 Hz
        ("step", Klipper's older rule).
    max_frequency_hz : float
        Bins above this frequency [Hz] are left out.

    Returns
    -------
    tuple of numpy.ndarray
        (frequency_hz [Hz], scored PSD) up to `max_frequency_hz`.

    Examples
    --------
    >>> from fcrm.shaping.klipper import normalize_psd
    >>> f, p = normalize_psd([0.0, 5.0, 10.0, 20.0, 300.0], [1.0, 1.0, 1.0, 1.0, 1.0])
    >>> f.tolist(), [round(float(x), 4) for x in p]
    ([0.0, 5.0, 10.0, 20.0], [0.0, 0.0114, 0.099, 0.0498])
    """
    f, p = _checked_psd(frequency_hz, psd)
    if f[0] < 0 or np.any(np.diff(f) <= 0):
        raise FcrmInputError("psd: frequencies must be >= 0 Hz and increasing")
    keep = f <= max_frequency_hz
    f, p = f[keep], p[keep] / (f[keep] + 0.1)
    if low_frequency == "exp":
        low = f < 10.0
        p = p.copy()
        p[low] *= np.exp(1.0 - (10.0 / (f[low] + 0.1)) ** 2)
    elif low_frequency == "step":
        p = np.where(f < 5.0, 0.0, p)
    else:
        raise FcrmInputError(f"low_frequency: 'exp' or 'step' (got {low_frequency!r})")
    return f, p


def klipper_psd(record, low_frequency: str = "exp",
                max_frequency_hz: float = MAX_FREQUENCY_HZ) -> tuple[np.ndarray, np.ndarray]:
    """The PSD Klipper scores shapers on, from a record (fcrm.measure.Record).

    A PSD record: its ``psd_xyz`` (or the sum of its axes); a time record: Welch's PSD with
    Klipper's settings (`fcrm.measure.welch_psd` with ``klipper=True``) of every axis, summed;
    then `normalize_psd`.

    Parameters
    ----------
    record : fcrm.measure.Record
        A record read by `fcrm.measure.read_record` (PSD or time record).
    low_frequency : {"exp", "step"}
        See `normalize_psd`.
    max_frequency_hz : float
        Highest bin kept [Hz].

    Returns
    -------
    tuple of numpy.ndarray
        (frequency_hz [Hz], scored PSD [(m/s^2)^2/Hz^2]).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.measure.record import record_from_arrays
    >>> from fcrm.shaping import klipper_psd
    >>> t = np.arange(3200) / 3200.0
    >>> rec = record_from_arrays(t, {"x": np.sin(2 * np.pi * 50.0 * t),
    ...                             "y": 0.1 * np.sin(2 * np.pi * 80.0 * t)})
    >>> f, p = klipper_psd(rec)
    >>> print(f"{f[np.argmax(p)]:.1f} Hz")
    50.0 Hz
    """
    if record.is_psd:
        ch = record.channels
        if "xyz" not in ch:  # the file's own psd_xyz column (the sum of its rounded columns
            ch = _with_xyz(record)  # differs from it in the 4th digit)
        total = ch["xyz"] if "xyz" in ch else sum(v for k, v in ch.items() if k in "xyz")
        return normalize_psd(record.frequency_hz, total, low_frequency, max_frequency_hz)
    from fcrm.measure import welch_psd

    spec = welch_psd(record, axis="xyz" if len(record.channels) > 1 else None, klipper=True)
    return normalize_psd(spec.frequency_hz, spec.psd, low_frequency, max_frequency_hz)


def _with_xyz(record) -> dict:
    """The channels of a PSD record with its psd_xyz column (read again with axis "xyz")."""
    from fcrm.measure import read_record

    try:
        return read_record(record.path, axis="xyz").channels
    except (FcrmInputError, OSError):
        return record.channels


def _prepare(frequency_hz, psd, max_frequency_hz: float) -> tuple[np.ndarray, np.ndarray]:
    f, p = _checked_psd(frequency_hz, psd)
    keep = f <= max_frequency_hz
    f, p = f[keep], p[keep]
    if f.size < 3 or not np.any(p > 0):
        raise FcrmInputError(f"psd: no power at or below {max_frequency_hz:g} Hz to shape")
    return f, p


def excess_threshold(p: np.ndarray) -> tuple[float, float]:
    """The level P_max / 20 of the scored PSD p that the estimator counts from, and the PSD's
    total excess over it (the remaining vibrations' denominator; 0 for a flat PSD)."""
    thr = float(p.max()) / VIBRATION_REDUCTION
    return thr, float(np.sum(np.maximum(p - thr, 0.0)))


def remaining_many(t: np.ndarray, a: np.ndarray, f: np.ndarray, p: np.ndarray,
                   damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS) -> np.ndarray:
    """Remaining vibrations (n,) of n pulse trains t, a (n, pulses) on the scored PSD p(f),
    pessimised (largest) over the damping ratios; vectorised form of
    `klipper_remaining_vibrations`."""
    t = np.atleast_2d(np.asarray(t, float))
    a = np.atleast_2d(np.asarray(a, float))
    a = a / a.sum(axis=1, keepdims=True)
    thr, total = excess_threshold(p)
    if total <= 0:  # a flat PSD: every bin is at the threshold, nothing to reduce
        return np.zeros(t.shape[0])
    out = np.zeros(t.shape[0])
    step = max(1, _CHUNK // max(1, f.size * t.shape[1]))
    w = 2.0 * np.pi * f
    for lo in range(0, t.shape[0], step):
        tt, aa = t[lo:lo + step, None, :], a[lo:lo + step, None, :]
        lag = tt[..., -1:] - tt
        for z in damping_ratios:
            wd = w * math.sqrt(1.0 - z * z)
            amp = aa * np.exp(-z * w[None, :, None] * lag)
            ph = wd[None, :, None] * tt
            v = np.hypot(np.sum(amp * np.sin(ph), -1), np.sum(amp * np.cos(ph), -1))
            r = np.sum(np.maximum(v * p - thr, 0.0), axis=-1) / total
            out[lo:lo + step] = np.maximum(out[lo:lo + step], r)
    return out


def remaining_one(shaper: Shaper, f: np.ndarray, p: np.ndarray,
                  damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS) -> float:
    """`remaining_many` of one shaper on the scored PSD p(f) (checked by the caller)."""
    return float(remaining_many(shaper.t_s[None, :], shaper.a[None, :], f, p,
                                damping_ratios)[0])


def smoothing_many(t: np.ndarray, a: np.ndarray, accel_mm_s2: float = SMOOTHING_ACCEL_MM_S2,
                   scv_mm_s: float = SCV_MM_S) -> np.ndarray:
    """Klipper's smoothing [mm] (n,) of n pulse trains t [s], a (n, pulses); vectorised
    `fcrm.shaping.shaper_smoothing`."""
    t = np.atleast_2d(np.asarray(t, float))
    w = np.atleast_2d(np.asarray(a, float))
    w = w / w.sum(axis=1, keepdims=True)
    dt = t - np.sum(w * t, axis=1, keepdims=True)
    half = 0.5 * accel_mm_s2
    late = dt >= 0
    off90 = math.sqrt(2.0) * np.sum(np.where(late, w * (scv_mm_s + half * dt) * dt, 0.0), 1)
    off180 = np.sum(w * half * dt * dt, axis=1)
    return np.maximum(off90, off180)


@doc
def klipper_remaining_vibrations(shaper: Shaper, frequency_hz, psd,
                                 damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS,
                                 max_frequency_hz: float = MAX_FREQUENCY_HZ) -> float:
    """Klipper's remaining vibrations [-] of a shaper on a scored PSD.

    Parameters
    ----------
    shaper : Shaper
        Any pulse train (standard, convolution, SI).
    frequency_hz, psd : array_like
        The scored PSD (`klipper_psd` or `normalize_psd`) and its bin frequencies [Hz].
    damping_ratios : sequence of float
        Test damping ratios [-]; the largest remaining vibration over them is returned.
    max_frequency_hz : float
        Bins above this frequency [Hz] are left out.

    Returns
    -------
    float
        Remaining vibrations, 0 (none) to 1 (as unshaped).

    Examples
    --------
    One peak at 50 Hz (damping ratio 0.1): a ZV shaper designed there at damping 0.1 still
    leaves 3 % over the test damping ratios 0.075 to 0.15.

    >>> from fcrm.shaping import klipper_remaining_vibrations, standard_shaper
    %(peak50)s
    >>> r = klipper_remaining_vibrations(standard_shaper("zv", 50.0, 0.1), f, p)
    >>> print(f"{100 * r:.1f} %")
    3.2 %
    """
    f, p = _prepare(frequency_hz, psd, max_frequency_hz)
    return remaining_one(shaper, f, p, damping_ratios)


@doc.result
class KlipperFit:
    """One shaper scored by Klipper's estimator (a type's fit in `klipper_pick`, or any shaper).

    Parameters
    ----------
    shaper : Shaper
        The pulse train.
    remaining_vibrations : float
        Remaining vibrations on the scored PSD [-], pessimised over the test damping ratios.
    smoothing_mm : float
        Smoothing at 5000 mm/s^2 and the square-corner velocity [mm].
    score : float
        Klipper's score smoothing (R^1.5 + 0.2 R + 0.01) [mm].
    max_accel_mm_s2 : float
        Largest acceleration with smoothing <= 0.12 mm [mm/s^2].

    %(ex_peak50_pick)s
    >>> fit = kp.candidates[0]
    >>> fit.to_dict()["type"], fit.to_dict()["frequency_hz"]
    ('zv', 49.4)
    """

    shaper: Shaper
    remaining_vibrations: float
    smoothing_mm: float
    score: float
    max_accel_mm_s2: float

    def to_dict(self) -> dict:
        """Return the fit as a plain dict (JSON-ready).

        Keys: type, frequency_hz [Hz], remaining_vibrations, smoothing_mm, score and
        max_accel_mm_s2 [mm/s^2] (Klipper rounds max_accel to 100 mm/s^2 in its output).

        Returns
        -------
        dict
            JSON-ready; frequency rounded to 0.1 Hz as Klipper prints and saves it.

        %(ex_peak50_pick)s
        >>> sorted(kp.recommended.to_dict())[:3]
        ['frequency_hz', 'label', 'max_accel_mm_s2']
        """
        f = self.shaper.frequencies_hz
        return {"type": self.shaper.type,
                "frequency_hz": round(f[0], 1) if len(f) == 1 else list(f),
                "label": self.shaper.label(),
                "remaining_vibrations": self.remaining_vibrations,
                "smoothing_mm": self.smoothing_mm, "score": self.score,
                "max_accel_mm_s2": self.max_accel_mm_s2}


def score_of(remaining: np.ndarray | float, smoothing: np.ndarray | float):
    """Klipper's score smoothing (R^1.5 + 0.2 R + 0.01) [mm]."""
    r = np.asarray(remaining, float)
    return np.asarray(smoothing, float) * (r ** 1.5 + 0.2 * r + 0.01)


@doc
def klipper_score(shaper: Shaper, frequency_hz, psd, scv_mm_s: float = SCV_MM_S,
                  damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS) -> KlipperFit:
    """Score any shaper by Klipper's estimator on a scored PSD.

    Parameters
    ----------
    shaper : Shaper
        The pulse train.
    frequency_hz, psd : array_like
        The scored PSD (`klipper_psd`) and its frequencies [Hz].
    scv_mm_s : float
        Square-corner velocity [mm/s].
    damping_ratios : sequence of float
        Test damping ratios [-].

    Returns
    -------
    KlipperFit
        Remaining vibrations, smoothing [mm], score, max_accel [mm/s^2].

    Examples
    --------
    >>> from fcrm.shaping import klipper_score, standard_shaper
    %(peak50)s
    >>> print(f"{klipper_score(standard_shaper('mzv', 50.0, 0.1), f, p).smoothing_mm:.4f}")
    0.0815
    """
    r = klipper_remaining_vibrations(shaper, frequency_hz, psd, damping_ratios)
    return fit_of(shaper, r, shaper.smoothing(scv_mm_s=scv_mm_s), scv_mm_s)


def fit_of(shaper: Shaper, remaining: float, smoothing_mm: float, scv_mm_s: float) -> KlipperFit:
    """The KlipperFit of a shaper from its remaining vibrations and smoothing [mm]: its score
    and max_accel [mm/s^2] at the square-corner velocity [mm/s]."""
    return KlipperFit(shaper, remaining, smoothing_mm, float(score_of(remaining, smoothing_mm)),
                      shaper.max_accel(scv_mm_s))


def vibration_dataset(frequency_hz: np.ndarray, psd: np.ndarray, dim: str,
                      labels: Sequence[str], shapers: Sequence[Shaper]):
    """The scored PSD and each shaper's V curve (largest over the test damping ratios) as an
    xarray.Dataset: psd (frequency_hz) and vibration (`dim`, frequency_hz) [-]."""
    import xarray as xr

    f = frequency_hz
    v = np.array([np.max([s.vibration(f, z) for z in TEST_DAMPING_RATIOS], 0) for s in shapers])
    return xr.Dataset(
        {"psd": ("frequency_hz", psd),
         "vibration": ((dim, "frequency_hz"), v, {"units": "1"})},
        coords={"frequency_hz": ("frequency_hz", f, {"units": "Hz"}),
                dim: list(labels)})


