"""Shapers designed against a measured PSD (beside the modal design of fcrm.shaping.design).

Every family fcrm has is searched on the scored PSD of `fcrm.shaping.klipper` (the PSD summed
over the axes, divided by f + 0.1): each standard type (ZV ... 3-hump EI) at design damping
ratios 0.05, 0.1 and 0.15 over design frequencies from 0.6 x the lowest to 1.6 x the highest
frequency of the significant band (where the PSD exceeds max / 20) in 0.2 Hz steps; multi-mode
convolutions of two shapers (zv, mzv, ei) at two frequencies over the band, on a grid of 2.5 %
steps refined to 0.5 %; an SI shaper that keeps V <= 5 % over the significant band at the test
damping ratios 0.075, 0.1 and 0.15; Klipper's own per-type fits and its pick; and any shaper
given (the modal design's candidates). Each one is scored by Klipper's estimator (remaining
vibrations pessimised over the test damping ratios, smoothing at 5000 mm/s^2).

Recommendation: among the candidates with no more smoothing than Klipper's pick and no more
remaining vibration than it beyond 0.05 percentage points (the difference Klipper's own fit
treats as none: it accepts 1.1 R_best + 0.0005), the one of least Klipper score (smoothing
(R^1.5 + 0.2 R + 0.01)). Klipper's pick is one of them, so the recommendation is never worse
than it beyond that on either figure, and better wherever a shaper of another family (a
convolution that cuts two peaks, a design at another damping) beats it. Klipper's pick and the
best two convolutions are also refined continuously (Nelder-Mead in frequency and damping).
"""


from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fcrm.shaping._docs import doc
from fcrm.shaping.klipper import KlipperPick, klipper_pick
from fcrm.shaping.klipper_estimator import (
    TEST_DAMPING_RATIOS,
    KlipperFit,
    _prepare,
    fit_of,
    remaining_one,
    score_of,
    vibration_dataset,
)
from fcrm.shaping.shapers import SCV_MM_S, Shaper
from fcrm.shaping.spectrum_candidates import (  # noqa: F401  (re-exported)
    CONVOLVED_TYPES,
    DESIGN_DAMPING,
    INDIFFERENCE,
    SI_TOLERANCE,
    _Family,
    _pairs,
    _Pool,
    _refine,
    _remaining,
    _si,
    _standard,
    _unit_curve,
    significant_band,
)

_MAX_LISTED = 12
_RESCORE = 60  # candidates scored again exactly before the choice


@doc.result
class SpectrumDesign:
    """Shapers designed against a measured PSD, scored by Klipper's estimator.

    Made by `design_for_spectrum`.

    Parameters
    ----------
    recommended : KlipperFit
        The recommended shaper and its Klipper figures.
    family : str
        The family it comes from (e.g. ``"mzv (damping 0.1)"``, ``"zv*mzv"``, ``"si"``,
        ``"klipper"``).
    klipper : KlipperPick
        What Klipper's calibration picks for the same PSD.
    candidates : tuple of (str, KlipperFit)
        The best of each family and the Pareto front (remaining vibrations against smoothing).
    band_hz : tuple of float
        The significant band [Hz].
    frequency_hz, psd : numpy.ndarray
        The scored PSD and its frequencies [Hz].
    standard : tuple of (str, KlipperFit)
        The recommendation by the same rule among the standard shapers alone (one type at one
        frequency and damping: what a firmware config such as Klipper's expresses).

    %(ex_peak50_design)s
    >>> d.recommended.smoothing_mm <= d.klipper.recommended.smoothing_mm
    True
    """

    recommended: KlipperFit
    family: str
    klipper: KlipperPick
    candidates: tuple[tuple[str, KlipperFit], ...]
    band_hz: tuple[float, float]
    frequency_hz: np.ndarray
    psd: np.ndarray
    standard: tuple[str, KlipperFit] | None = None

    @property
    def wins(self) -> str:
        """Whose shaper is recommended: ``"fcrm"`` or ``"klipper"`` (Klipper's pick itself).

        Returns
        -------
        str
            ``"klipper"`` when no candidate dominates Klipper's pick.

        %(ex_peak50_design)s
        >>> d.wins in ("fcrm", "klipper")
        True
        """
        return "klipper" if self.family == "klipper" else "fcrm"

    def comparison(self) -> dict:
        """Recommended against Klipper's pick, by Klipper's score.

        Returns
        -------
        dict
            The wins, remaining_vibrations_change (percentage points, < 0: less), smoothing_ratio
            (recommended / Klipper's), score_ratio.

        %(ex_peak50_design)s
        >>> d.comparison()["smoothing_ratio"] <= 1.0
        True
        """
        k, r = self.klipper.recommended, self.recommended
        return {"wins": self.wins, "family": self.family,
                "remaining_vibrations_change_pp": 100.0 * (r.remaining_vibrations
                                                           - k.remaining_vibrations),
                "smoothing_ratio": r.smoothing_mm / k.smoothing_mm if k.smoothing_mm else None,
                "score_ratio": r.score / k.score if k.score else None}

    def to_dict(self) -> dict:
        """Return recommended, family, comparison, band_hz, candidates and klipper.

        Returns
        -------
        dict
            JSON-ready (`KlipperFit.to_dict` for each shaper, with its pulses).

        %(ex_peak50_design)s
        >>> sorted(d.to_dict())[:4]
        ['band_hz', 'candidates', 'comparison', 'family']
        """
        def one(fam, c):
            d = c.to_dict()
            d.update(family=fam, pulses=c.shaper.to_dict()["pulses"],
                     damping=list(c.shaper.damping))
            return d

        std = None if self.standard is None else one(*self.standard)
        return {"recommended": one(self.family, self.recommended), "family": self.family,
                "standard": std,
                "comparison": self.comparison(), "band_hz": list(self.band_hz),
                "candidates": [one(fam, c) for fam, c in self.candidates],
                "klipper": self.klipper.to_dict()}

    def to_xarray(self):
        """Return the scored PSD and the V curves of the recommendation and Klipper's pick.

        Returns
        -------
        xarray.Dataset
            The psd (frequency_hz) and vibration (shaper, frequency_hz) [-], the largest over the
            test damping ratios.

        %(ex_peak50_design)s
        >>> d.to_xarray().vibration.shape
        (2, 200)
        """
        return vibration_dataset(self.frequency_hz, self.psd, "shaper", ["recommended", "klipper"],
                                 [self.recommended.shaper, self.klipper.recommended.shaper])

    def plot(self, ax=None):
        """Plot the scored PSD with the V curves of the recommendation and of Klipper's pick.

        %(plot_ax)s

        %(ex_peak50_design)s
        >>> d.plot().get_ylabel()
        'PSD / max [-]'
        """
        from fcrm.plots.shaping import plot_spectrum_shapers

        r, k = self.recommended, self.klipper.recommended
        return plot_spectrum_shapers(self.frequency_hz, self.psd, [
            (r.shaper, True, f"fcrm: {r.shaper.label()} ({100 * r.remaining_vibrations:.1f} %,"
                             f" {r.smoothing_mm:.3f} mm)"),
            (k.shaper, False, f"Klipper: {k.shaper.label()} ({100 * k.remaining_vibrations:.1f}"
                              f" %, {k.smoothing_mm:.3f} mm)")], ax)


def design_for_spectrum(frequency_hz, psd, *, klipper: KlipperPick | None = None,
                        extra: Sequence[tuple[str, Shaper]] = (), scv_mm_s: float = SCV_MM_S,
                        damping_ratios: Sequence[float] = TEST_DAMPING_RATIOS,
                        convolutions: bool = True, si: bool = True) -> SpectrumDesign:
    """Design shapers against a scored PSD and recommend one (see the module rule).

    Parameters
    ----------
    frequency_hz, psd : array_like
        The scored PSD (`fcrm.shaping.klipper_psd`) and its frequencies [Hz].
    klipper : KlipperPick, optional
        Klipper's pick for this PSD (computed when not given).
    extra : sequence of (str, Shaper)
        Further candidates (family name, shaper), e.g. the modal design's.
    scv_mm_s : float
        Square-corner velocity [mm/s] of the smoothing.
    damping_ratios : sequence of float
        Test damping ratios [-] of the estimator.
    convolutions, si : bool
        Search the two-shaper convolutions / the SI shaper too.

    Returns
    -------
    SpectrumDesign
        The recommendation, the family it comes from, Klipper's pick and the candidates.

    Examples
    --------
    Two peaks, at 45 and 60 Hz:

    >>> import numpy as np
    >>> from fcrm.shaping import design_for_spectrum
    >>> f = np.arange(0.0, 200.0, 1.5)
    >>> peak = lambda f0, z: 1.0 / ((1 - (f / f0) ** 2) ** 2 + (2 * z * f / f0) ** 2)
    >>> d = design_for_spectrum(f, peak(45.0, 0.08) + 0.8 * peak(60.0, 0.06), si=False)
    >>> c = d.comparison()
    >>> bool(c["remaining_vibrations_change_pp"] <= 0 and c["smoothing_ratio"] <= 1)
    True
    """
    f, p = _prepare(frequency_hz, psd, np.inf)
    kp = klipper if klipper is not None else klipper_pick(f, p, scv_mm_s=scv_mm_s,
                                                          damping_ratios=damping_ratios)
    lo, hi = significant_band(f, p)
    pool = _Pool(f, p, scv_mm_s, tuple(damping_ratios))
    _standard(pool, lo, hi)
    if convolutions:
        _pairs(pool, lo, hi)
    if si:
        _si(pool)
    kref = kp.recommended
    # refine Klipper's pick and the best convolution of each type pair continuously
    starts = [(f"{kref.shaper.type} (refined)", ((kref.shaper.type,),
                                                 (np.log(kref.shaper.frequencies_hz[0]), 0.1)))]
    best_pair: dict[str, int] = {}
    for i, (_, fm, ri, si_) in enumerate(pool.items):
        if "*" in fm and (fm not in best_pair or score_of(ri, si_) < score_of(
                *pool.items[best_pair[fm]][2:])):
            best_pair[fm] = i
    pairs = sorted(best_pair.items(), key=lambda kv: float(score_of(*pool.items[kv[1]][2:])))
    for fm, i in pairs[:2]:
        sh = pool.items[i][0]()
        starts.append((fm + " (refined)", (tuple(fm.split("*")), (
            *np.log(sh.frequencies_hz), *sh.damping))))
    _refine(pool, kref, starts)
    for fam, sh in extra:
        pool.add(fam, sh)
    pool.add("klipper", kref.shaper)
    for c in kp.candidates:
        pool.add(f"klipper {c.shaper.type}", c.shaper)
    r = np.array([x[2] for x in pool.items])
    s = np.array([x[3] for x in pool.items])
    sc = score_of(r, s)
    # the grid families' remaining vibrations are interpolated: the leading candidates near
    # the bound are scored again exactly before one is chosen
    bound = kref.remaining_vibrations + INDIFFERENCE
    near = (r <= bound * 1.01 + 1e-4) & (s <= kref.smoothing_mm * 1.001)
    lead = np.flatnonzero(near)[np.argsort(sc[near])][:_RESCORE]
    for i in lead:
        sh = pool.items[i][0]()
        r[i] = remaining_one(sh, f, p, damping_ratios)
        pool.items[i] = pool.items[i][:2] + (float(r[i]), pool.items[i][3])
    sc = score_of(r, s)
    exact = np.zeros(r.size, bool)
    exact[lead] = True
    exact[-1 - len(kp.candidates):] = True  # scored exactly when added
    ok = exact & (r <= bound * (1 + 1e-9) + 1e-12) & (
        s <= kref.smoothing_mm * (1 + 1e-9))
    ok[-1 - len(kp.candidates)] = True  # Klipper's pick itself
    kidx = len(pool.items) - 1 - len(kp.candidates)
    idx = np.flatnonzero(ok)
    win = int(idx[np.argmin(sc[idx])])
    if sc[win] >= kref.score * (1 - 1e-9):
        win = kidx  # nothing better: Klipper's own pick
    std = [i for i in idx if "*" not in pool.items[i][1] and pool.items[i][1] != "si"
           and not pool.items[i][1].startswith("modal")]
    win_std = int(min(std, key=lambda i: sc[i])) if std else kidx
    if sc[win_std] >= kref.score * (1 - 1e-9):
        win_std = kidx

    def fit(i: int) -> tuple[str, KlipperFit]:
        mk, fam, ri, si_ = pool.items[i]
        return fam, fit_of(mk(), ri, si_, scv_mm_s)

    fam, rec = fit(win)
    # listed: the best of each family and the Pareto front of remaining against smoothing
    listed: dict[int, None] = {win: None}
    fams: dict[str, int] = {}
    for i, (_, fm, _, _) in enumerate(pool.items):
        if fm not in fams or sc[i] < sc[fams[fm]]:
            fams[fm] = i
    order = np.lexsort((r, s))
    front, best_r = [], np.inf
    for i in order:
        if r[i] < best_r - 1e-6:
            front.append(int(i))
            best_r = r[i]
    step = max(1, len(front) // _MAX_LISTED)
    for i in list(fams.values()) + front[::step]:
        listed.setdefault(int(i), None)
    cands = tuple(fit(i) for i in listed)
    std_fit = fit(win_std)
    if not std_fit[1].shaper.is_standard:  # an extra given as standard-looking but not one
        std_fit = ("klipper", kref)
    return SpectrumDesign(rec, fam, kp, cands, (lo, hi), f, p, std_fit)
