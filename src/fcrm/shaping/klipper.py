"""Klipper's shaper calibration, re-implemented from its published description: the estimator of
remaining vibrations on a measured PSD and the algorithm that picks a shaper (Klipper's
``shaper_calibrate.py`` / ``calibrate_shaper.py``), so that fcrm can say what Klipper would pick
for the same file and score every shaper by Klipper's own measure.

Definitions (frequencies in Hz, smoothing in mm, accelerations in mm/s^2):

* **Scored PSD.** The PSD summed over the axes (``psd_xyz``; for a time record Welch's PSD with
  Klipper's settings on each axis, summed), divided by f + 0.1 Hz and cut below 10 Hz by the
  factor exp(1 - (10 / (f + 0.1))^2) (``low_frequency="exp"``; ``"step"``: Klipper's older rule,
  zero below 5 Hz), kept up to 200 Hz.
* **Remaining vibrations** of a shaper at a test damping ratio zeta:
  R = sum max(V(f, zeta) P(f) - P_max / 20, 0) / sum max(P(f) - P_max / 20, 0), V the residual
  vibration of the pulse train (`fcrm.shaping.residual_vibration`); the largest R over the test
  damping ratios 0.075, 0.1 and 0.15.
* **Picking.** Per type (zv, mzv, ei, 2hump_ei, 3hump_ei): design damping 0.1, design frequency
  scanned from the type's lowest frequency (zv 21, mzv 23, zvd 29, ei 29, 2hump_ei 39, 3hump_ei
  48 Hz) to 150 Hz in 0.2 Hz steps; the least-R design is the type's best, and the one of least
  score = smoothing (R^1.5 + 0.2 R + 0.01) among those with R < 1.1 R_best + 0.0005 is the
  type's fit. Across the types (in that order) a fit replaces the pick when its score is 20 %
  lower, or 5 % lower with 10 % less smoothing; then a design of the same type that has both less
  R and less smoothing than the pick takes its place (walked from low to high frequency).
  Smoothing at 5000 mm/s^2 and square-corner velocity 5 mm/s.

On the two resonance PSDs of a Cartesian printer shared with the project this reproduces the
frequencies (to 0.2 Hz), remaining vibrations (to 0.1 percentage point) and smoothing (to 1e-3 mm)
of every type and the recommendation that Klipper's ``calibrate_shaper.py`` prints for them; the
"exp" and "step" low-frequency rules give the same figures there (every bin below 10 Hz lies under
P_max / 20).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.shapers import (
    SCV_MM_S,
    SMOOTHING_ACCEL_MM_S2,
    STANDARD_TYPES,
    Shaper,
    check_type,
    standard_shaper,
)

TEST_DAMPING_RATIOS = (0.075, 0.1, 0.15)
DESIGN_DAMPING_RATIO = 0.1
AUTOTUNE_TYPES = ("zv", "mzv", "ei", "2hump_ei", "3hump_ei")
MIN_FREQUENCY_HZ = {"zv": 21.0, "mzv": 23.0, "zvd": 29.0, "ei": 29.0, "2hump_ei": 39.0,
                    "3hump_ei": 48.0}
MAX_SHAPER_FREQUENCY_HZ = 150.0
MAX_FREQUENCY_HZ = 200.0
FREQUENCY_STEP_HZ = 0.2
VIBRATION_REDUCTION = 20.0  # a shaper cuts vibration at most this many times: P_max / 20
_CHUNK = 400_000  # shapers x bins x pulses per block of the vectorised estimator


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
    f = np.asarray(frequency_hz, float).ravel()
    p = np.asarray(psd, float).ravel()
    if f.shape != p.shape or f.size < 3:
        raise FcrmInputError("psd: need as many PSD values as frequencies (at least 3)")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(p))) or np.any(p < 0):
        raise FcrmInputError("psd: frequencies and PSD values must be finite, PSD >= 0")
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
    f = np.asarray(frequency_hz, float).ravel()
    p = np.asarray(psd, float).ravel()
    if f.shape != p.shape or f.size < 3:
        raise FcrmInputError("psd: need as many PSD values as frequencies (at least 3)")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(p))) or np.any(p < 0):
        raise FcrmInputError("psd: frequencies and PSD values must be finite, PSD >= 0")
    keep = f <= max_frequency_hz
    f, p = f[keep], p[keep]
    if f.size < 3 or not np.any(p > 0):
        raise FcrmInputError(f"psd: no power at or below {max_frequency_hz:g} Hz to shape")
    return f, p


def remaining_many(t: np.ndarray, a: np.ndarray, f: np.ndarray, p: np.ndarray,
                   damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS) -> np.ndarray:
    """Remaining vibrations (n,) of n pulse trains t, a (n, pulses) on the scored PSD p(f),
    pessimised (largest) over the damping ratios; vectorised form of
    `klipper_remaining_vibrations`."""
    t = np.atleast_2d(np.asarray(t, float))
    a = np.atleast_2d(np.asarray(a, float))
    a = a / a.sum(axis=1, keepdims=True)
    thr = float(p.max()) / VIBRATION_REDUCTION
    total = float(np.sum(np.maximum(p - thr, 0.0)))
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

    >>> import numpy as np
    >>> from fcrm.shaping import klipper_remaining_vibrations, standard_shaper
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> r = klipper_remaining_vibrations(standard_shaper("zv", 50.0, 0.1), f, p)
    >>> print(f"{100 * r:.1f} %")
    3.2 %
    """
    f, p = _prepare(frequency_hz, psd, max_frequency_hz)
    return float(remaining_many(shaper.t_s[None, :], shaper.a[None, :], f, p,
                                damping_ratios)[0])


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

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.shaping import klipper_pick
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> fit = klipper_pick(f, p).candidates[0]
    >>> fit.to_dict()["type"], fit.to_dict()["frequency_hz"]
    ('zv', 49.4)
    """

    shaper: Shaper
    remaining_vibrations: float
    smoothing_mm: float
    score: float
    max_accel_mm_s2: float

    def to_dict(self) -> dict:
        """Return type, frequency_hz [Hz], remaining_vibrations, smoothing_mm, score and
        max_accel_mm_s2 [mm/s^2] (Klipper rounds max_accel to 100 mm/s^2 in its output).

        Returns
        -------
        dict
            JSON-ready; frequency rounded to 0.1 Hz as Klipper prints and saves it.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import klipper_pick
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> sorted(klipper_pick(f, p).recommended.to_dict())[:3]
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
    >>> import numpy as np
    >>> from fcrm.shaping import klipper_score, standard_shaper
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> print(f"{klipper_score(standard_shaper('mzv', 50.0, 0.1), f, p).smoothing_mm:.4f}")
    0.0815
    """
    r = klipper_remaining_vibrations(shaper, frequency_hz, psd, damping_ratios)
    s = shaper.smoothing(scv_mm_s=scv_mm_s)
    return KlipperFit(shaper, r, s, float(score_of(r, s)), shaper.max_accel(scv_mm_s))


def _scan(kind: str, f: np.ndarray, p: np.ndarray, damping: float, scv_mm_s: float,
          damping_ratios: Sequence[float]) -> tuple[list, np.ndarray, np.ndarray]:
    """Designs of `kind` over Klipper's frequency grid, from the highest frequency down (as
    Klipper scans; each a function returning the Shaper), their remaining vibrations and
    smoothing."""
    end = MAX_SHAPER_FREQUENCY_HZ
    start = min(MIN_FREQUENCY_HZ[kind], end - 1e-7)
    grid = np.arange(start, end, FREQUENCY_STEP_HZ)[::-1]
    unit = standard_shaper(kind, 1.0, damping)  # at a fixed damping the times scale as 1 / f
    t = unit.t_s[None, :] / grid[:, None]
    a = np.broadcast_to(unit.a, t.shape)
    shapers = [lambda g=g: standard_shaper(kind, float(g), damping) for g in grid]
    return shapers, remaining_many(t, a, f, p, damping_ratios), smoothing_many(
        t, a, scv_mm_s=scv_mm_s)


def _fit(kind, f, p, damping, scv_mm_s, damping_ratios):
    """Klipper's fit of one type: (index of the fit, shapers, R, smoothing, score)."""
    shapers, r, s = _scan(kind, f, p, damping, scv_mm_s, damping_ratios)
    sc = score_of(r, s)
    best = 0
    for i in range(1, r.size):  # strictly less: ties keep the higher frequency
        if r[i] < r[best]:
            best = i
    limit = r[best] * 1.1 + 0.0005
    sel = best
    for i in range(r.size - 1, -1, -1):  # from the lowest frequency up
        if r[i] < limit and sc[i] < sc[sel]:
            sel = i
    return sel, shapers, r, s, sc


@doc.result
class KlipperPick:
    """What Klipper's calibration picks for a PSD: every type's fit and the recommendation.

    Made by `klipper_pick`.

    Parameters
    ----------
    recommended : KlipperFit
        The shaper Klipper recommends.
    candidates : tuple of KlipperFit
        Each type's fit, in Klipper's order.
    frequency_hz : numpy.ndarray
        Bin frequencies of the scored PSD [Hz].
    psd : numpy.ndarray
        The scored PSD.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.shaping import klipper_pick
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> print(klipper_pick(f, p).recommended.shaper.label())
    mzv @ 49.4 Hz
    """

    recommended: KlipperFit
    candidates: tuple[KlipperFit, ...]
    frequency_hz: np.ndarray
    psd: np.ndarray

    def to_dict(self) -> dict:
        """Return {"recommended": ..., "candidates": [...]} (see `KlipperFit.to_dict`).

        Returns
        -------
        dict
            JSON-ready.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import klipper_pick
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> [c["type"] for c in klipper_pick(f, p).to_dict()["candidates"]]
        ['zv', 'mzv', 'ei', '2hump_ei', '3hump_ei']
        """
        return {"recommended": self.recommended.to_dict(),
                "candidates": [c.to_dict() for c in self.candidates]}

    def to_xarray(self):
        """Return the scored PSD and every fit's V curve (largest over the test damping ratios).

        Returns
        -------
        xarray.Dataset
            Variables psd (frequency_hz) and vibration (candidate, frequency_hz) [-].

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import klipper_pick
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> klipper_pick(f, p).to_xarray().vibration.shape
        (5, 200)
        """
        import xarray as xr

        f = self.frequency_hz
        v = np.array([np.max([c.shaper.vibration(f, z) for z in TEST_DAMPING_RATIOS], 0)
                      for c in self.candidates])
        return xr.Dataset(
            {"psd": ("frequency_hz", self.psd), "vibration": (("candidate", "frequency_hz"),
                                                              v, {"units": "1"})},
            coords={"frequency_hz": ("frequency_hz", f, {"units": "Hz"}),
                    "candidate": [c.shaper.label() for c in self.candidates]})

    def plot(self, ax=None):
        """Plot the scored PSD and the fits' V curves.

        %(plot_ax)s

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import klipper_pick
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> klipper_pick(f, p).plot().get_xlabel()
        'frequency [Hz]'
        """
        from fcrm.plots.shaping import plot_spectrum_shapers

        return plot_spectrum_shapers(self.frequency_hz, self.psd,
                                     [(c.shaper, c is self.recommended)
                                      for c in self.candidates], ax)


def klipper_pick(frequency_hz, psd, types: Sequence[str] = AUTOTUNE_TYPES,
                 scv_mm_s: float = SCV_MM_S, damping: float = DESIGN_DAMPING_RATIO,
                 damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS,
                 max_frequency_hz: float = MAX_FREQUENCY_HZ) -> KlipperPick:
    """The shaper Klipper's calibration picks for a scored PSD, and every type's fit.

    Parameters
    ----------
    frequency_hz, psd : array_like
        The scored PSD (`klipper_psd` or `normalize_psd`) and its frequencies [Hz].
    types : sequence of str
        Types tried, in this order (Klipper's default: zv, mzv, ei, 2hump_ei, 3hump_ei).
    scv_mm_s : float
        Square-corner velocity [mm/s] of the smoothing.
    damping : float
        Design damping ratio [-] of the shapers.
    damping_ratios : sequence of float
        Test damping ratios [-] of the estimator.
    max_frequency_hz : float
        Bins above this frequency [Hz] are left out.

    Returns
    -------
    KlipperPick
        ``recommended`` and ``candidates`` (each a KlipperFit).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.shaping import klipper_pick
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> rec = klipper_pick(f, p).recommended
    >>> print(f"{rec.shaper.label()}: {100 * rec.remaining_vibrations:.1f} %, "
    ...       f"{rec.smoothing_mm:.3f} mm")
    mzv @ 49.4 Hz: 0.0 %, 0.083 mm
    """
    f, p = _prepare(frequency_hz, psd, max_frequency_hz)
    types = [check_type("types", t, STANDARD_TYPES) for t in types]
    if not types:
        raise FcrmInputError("types: need at least one shaper type")
    fits: list[KlipperFit] = []
    best: KlipperFit | None = None
    for kind in types:
        sel, shapers, r, s, sc = _fit(kind, f, p, damping, scv_mm_s, damping_ratios)

        def make(i: int, shapers=shapers, r=r, s=s, sc=sc) -> KlipperFit:
            sh = shapers[i]()
            return KlipperFit(sh, float(r[i]), float(s[i]), float(sc[i]), sh.max_accel(scv_mm_s))

        fit = make(sel)
        if (best is None or fit.score * 1.2 < best.score
                or (fit.score * 1.05 < best.score and fit.smoothing_mm * 1.1 < best.smoothing_mm)):
            best = fit
        # a design of this type with both less remaining vibration and less smoothing than
        # the pick takes its place (walked from the lowest frequency up)
        walked = None
        for i in range(r.size - 1, -1, -1):
            ref = best if walked is None else walked
            if r[i] < ref.remaining_vibrations and s[i] < ref.smoothing_mm:
                walked = make(i)
        if walked is not None:
            best = fit = walked
        fits.append(fit)
    return KlipperPick(best, tuple(fits), f, p)
