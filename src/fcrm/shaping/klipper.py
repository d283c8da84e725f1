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

from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.klipper_estimator import (  # noqa: F401  (re-exported)
    _CHUNK,
    MAX_FREQUENCY_HZ,
    TEST_DAMPING_RATIOS,
    VIBRATION_REDUCTION,
    KlipperFit,
    _prepare,
    _with_xyz,
    klipper_psd,
    klipper_remaining_vibrations,
    klipper_score,
    normalize_psd,
    remaining_many,
    score_of,
    smoothing_many,
    vibration_dataset,
)
from fcrm.shaping.shapers import (  # noqa: F401  (SMOOTHING_ACCEL_MM_S2, Shaper re-exported)
    SCV_MM_S,
    SMOOTHING_ACCEL_MM_S2,
    STANDARD_TYPES,
    Shaper,
    check_type,
    standard_shaper,
)

DESIGN_DAMPING_RATIO = 0.1
AUTOTUNE_TYPES = ("zv", "mzv", "ei", "2hump_ei", "3hump_ei")
MIN_FREQUENCY_HZ = {"zv": 21.0, "mzv": 23.0, "zvd": 29.0, "ei": 29.0, "2hump_ei": 39.0,
                    "3hump_ei": 48.0}
MAX_SHAPER_FREQUENCY_HZ = 150.0
FREQUENCY_STEP_HZ = 0.2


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

    %(ex_peak50_pick)s
    >>> print(kp.recommended.shaper.label())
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

        %(ex_peak50_pick)s
        >>> [c["type"] for c in kp.to_dict()["candidates"]]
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

        %(ex_peak50_pick)s
        >>> kp.to_xarray().vibration.shape
        (5, 200)
        """
        return vibration_dataset(self.frequency_hz, self.psd, "candidate",
                                 [c.shaper.label() for c in self.candidates],
                                 [c.shaper for c in self.candidates])

    def plot(self, ax=None):
        """Plot the scored PSD and the fits' V curves.

        %(plot_ax)s

        %(ex_peak50_pick)s
        >>> kp.plot().get_xlabel()
        'frequency [Hz]'
        """
        from fcrm.plots.shaping import plot_spectrum_shapers

        return plot_spectrum_shapers(self.frequency_hz, self.psd,
                                     [(c.shaper, c is self.recommended)
                                      for c in self.candidates], ax)


@doc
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

    %(ex_peak50_pick)s
    >>> rec = kp.recommended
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
