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

import functools
import math
from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.klipper import (
    TEST_DAMPING_RATIOS,
    KlipperFit,
    KlipperPick,
    _prepare,
    klipper_pick,
    remaining_many,
    score_of,
    smoothing_many,
)
from fcrm.shaping.shapers import SCV_MM_S, STANDARD_TYPES, Shaper, convolve, standard_shaper

DESIGN_DAMPING = (0.05, 0.1, 0.15)
CONVOLVED_TYPES = ("zv", "mzv", "ei")
SI_TOLERANCE = 0.05
INDIFFERENCE = 0.0005  # remaining vibrations Klipper's own fit treats as equal (0.05 pp)
_MAX_LISTED = 12
_RESCORE = 60  # candidates scored again exactly before the choice


def significant_band(frequency_hz, psd) -> tuple[float, float]:
    """(lowest, highest) frequency [Hz] where the scored PSD exceeds max / 20 (the bins
    Klipper's estimator counts).

    Parameters
    ----------
    frequency_hz, psd : array_like
        The scored PSD and its frequencies [Hz].

    Returns
    -------
    tuple of float
        Band [Hz].

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.shaping.spectrum import significant_band
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> significant_band(f, p)
    (17.0, 68.0)
    """
    f = np.asarray(frequency_hz, float)
    p = np.asarray(psd, float)
    on = np.flatnonzero(p > p.max() / 20.0)
    return float(f[on[0]]), float(f[on[-1]])


@functools.lru_cache(maxsize=256)
def _unit_curve(kind: str, z: float, zt: float, top: float) -> tuple[np.ndarray, np.ndarray]:
    """V of the unit (1 Hz) design of `kind` at damping z on 8192 ratios 0 .. top, at the
    test damping zt."""
    x = np.linspace(0.0, top, 8192)
    return x, standard_shaper(kind, 1.0, z).vibration(x, zt)


class _Family:
    """One standard type at one design damping over a frequency grid g. At a fixed damping the
    pulse times scale as 1 / g, so V(f) of the design at g is U(f / g), U the unit design's
    V: U is computed once on a fine ratio grid (8192 points, linear interpolation
    error < 1e-3; the candidates near the choice are scored again exactly) and V (grid, bins)
    read from it at each test damping."""

    def __init__(self, kind: str, z: float, grid: np.ndarray, f: np.ndarray,
                 zetas: Sequence[float]):
        unit = standard_shaper(kind, 1.0, z)
        self.kind, self.z, self.grid = kind, z, grid
        self.t = unit.t_s[None, :] / grid[:, None]
        self.a = np.broadcast_to(unit.a, self.t.shape)
        top = 2.0 ** math.ceil(math.log2(1.001 * float(f.max()) / float(grid.min())))
        ratio = f[None, :] / grid[:, None]
        self.v = [np.interp(ratio, *_unit_curve(kind, z, float(zt), top)) for zt in zetas]

    def shaper(self, i: int) -> Shaper:
        return standard_shaper(self.kind, float(self.grid[i]), self.z)


def _remaining(vs: list[np.ndarray], p: np.ndarray) -> np.ndarray:
    """Largest remaining vibration over the test damping ratios from V (n, bins) each."""
    thr = float(p.max()) / 20.0
    total = float(np.sum(np.maximum(p - thr, 0.0)))
    if total <= 0:
        return np.zeros(vs[0].shape[0])
    return np.max([np.sum(np.maximum(v * p - thr, 0.0), -1) / total for v in vs], axis=0)


class _Pool:
    """Candidates as (shaper maker, family, remaining, smoothing)."""

    def __init__(self, f, p, scv, zetas):
        self.f, self.p, self.scv, self.zetas = f, p, scv, zetas
        self.items: list[tuple] = []

    def extend(self, family: str, makers: list, r: np.ndarray, s: np.ndarray) -> None:
        self.items += [(m, family, float(ri), float(si)) for m, ri, si in zip(makers, r, s,
                                                                               strict=True)]

    def add(self, family: str, shaper: Shaper) -> None:
        r = remaining_many(shaper.t_s[None], shaper.a[None], self.f, self.p, self.zetas)
        s = smoothing_many(shaper.t_s[None], shaper.a[None], scv_mm_s=self.scv)
        self.extend(family, [lambda s=shaper: s], r, s)


def _standard(pool: _Pool, lo: float, hi: float) -> dict:
    """Every standard type at each design damping over 0.6 lo .. 1.6 hi in 0.2 Hz steps."""
    grid = np.arange(max(0.6 * lo, 1.0), 1.6 * hi, 0.2)
    fams = {}
    for kind in STANDARD_TYPES:
        for z in DESIGN_DAMPING:
            fam = _Family(kind, z, grid, pool.f, pool.zetas)
            r = _remaining(fam.v, pool.p)
            s = smoothing_many(fam.t, fam.a, scv_mm_s=pool.scv)
            pool.extend(f"{kind} (damping {z:g})",
                        [lambda fam=fam, i=i: fam.shaper(i) for i in range(grid.size)], r, s)
            fams[kind, z] = fam
    return fams


def _pairs(pool: _Pool, lo: float, hi: float, keep: int = 4) -> None:
    """Two-shaper convolutions (design damping 0.1): V of a convolution is the product of the
    factors' V, exactly, so the pairs of a 2.5 % grid over 0.7 lo .. 1.4 hi are scored from
    the factors' curves; the best `keep` of each type pair are refined on a 0.5 % grid."""
    grid = np.exp(np.arange(np.log(0.7 * lo), np.log(1.4 * hi), 0.025))
    fine = np.exp(np.arange(-0.025, 0.0251, 0.005))
    fams = {k: _Family(k, 0.1, grid, pool.f, pool.zetas) for k in CONVOLVED_TYPES}
    i, j = np.triu_indices(grid.size, 1)

    def score_pairs(f1: _Family, i1, f2: _Family, i2):
        r = _remaining([v1[i1] * v2[i2] for v1, v2 in zip(f1.v, f2.v, strict=True)], pool.p)
        t = (f1.t[i1][:, :, None] + f2.t[i2][:, None, :]).reshape(len(i1), -1)
        a = (f1.a[i1][:, :, None] * f2.a[i2][:, None, :]).reshape(len(i1), -1)
        return r, smoothing_many(t, a, scv_mm_s=pool.scv)

    for k1 in CONVOLVED_TYPES:
        for k2 in CONVOLVED_TYPES:
            r, s = score_pairs(fams[k1], i, fams[k2], j)
            for n in np.argsort(score_of(r, s))[:keep]:
                g1 = _Family(k1, 0.1, grid[i[n]] * fine, pool.f, pool.zetas)
                g2 = _Family(k2, 0.1, grid[j[n]] * fine, pool.f, pool.zetas)
                a1, a2 = (x.ravel() for x in np.meshgrid(np.arange(fine.size),
                                                         np.arange(fine.size), indexing="ij"))
                rr, ss = score_pairs(g1, a1, g2, a2)
                pool.extend(f"{k1}*{k2}", [lambda g1=g1, g2=g2, x=x, y=y: convolve(
                    [g1.shaper(x), g2.shaper(y)]) for x, y in zip(a1, a2, strict=True)], rr, ss)


def _si(pool: _Pool) -> None:
    """The shortest SI shaper with V <= 5 % over the half-power band of the PSD (where it
    exceeds half its peak) at damping 0.1."""
    from fcrm.shaping.si import si_shaper

    on = np.flatnonzero(pool.p > 0.5 * pool.p.max())
    lo, hi = float(pool.f[on[0]]), float(pool.f[on[-1]])
    if not lo > 0:
        return
    try:
        sh = si_shaper([(lo, max(hi, lo), 0.1)], SI_TOLERANCE, points_per_band=24)
    except FcrmInputError:  # no SI shaper for this band: the family is left out
        return
    pool.add("si", sh)


def _refine(pool: _Pool, kref: KlipperFit, starts: list[tuple[str, tuple]]) -> None:
    """Continuous refinement (Nelder-Mead) of a few starting designs: standard shapers in
    (log f, design damping), convolutions in (log f1, log f2, damping 1, damping 2), towards
    the least Klipper score inside the box of Klipper's pick (no more remaining vibration, no
    more smoothing), scored exactly; every design visited joins the pool."""
    from scipy.optimize import minimize

    rk, sk = kref.remaining_vibrations + INDIFFERENCE, kref.smoothing_mm
    ref = float(score_of(kref.remaining_vibrations, sk))

    def build(kinds, x):
        zs = np.clip(x[len(kinds):], 0.0, 0.45)
        parts = [standard_shaper(k, float(np.exp(lf)), float(z))
                 for k, lf, z in zip(kinds, x[:len(kinds)], zs, strict=True)]
        return parts[0] if len(parts) == 1 else convolve(parts)

    for family, (kinds, x0) in starts:
        def cost(x, kinds=kinds, family=family):
            sh = build(kinds, x)
            r = float(remaining_many(sh.t_s[None], sh.a[None], pool.f, pool.p, pool.zetas)[0])
            sm = float(smoothing_many(sh.t_s[None], sh.a[None], scv_mm_s=pool.scv)[0])
            pool.extend(family, [lambda sh=sh: sh], [r], [sm])
            over = max(0.0, r - rk) / max(rk, 1e-4) + max(0.0, sm - sk) / sk
            return float(score_of(r, sm)) + 10.0 * ref * over

        x0 = np.asarray(x0, float)
        step = np.concatenate([np.full(len(kinds), 0.03), np.full(len(kinds), 0.03)])
        simplex = np.vstack([x0] + [x0 + np.eye(x0.size)[i] * step[i] for i in range(x0.size)])
        minimize(cost, x0, method="Nelder-Mead",
                 options={"maxfev": 40 * x0.size, "initial_simplex": simplex, "xatol": 1e-4,
                          "fatol": 1e-9 * ref})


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

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.shaping import design_for_spectrum
    >>> f = np.arange(0.0, 200.0, 1.0)
    >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
    >>> d = design_for_spectrum(f, p, convolutions=False, si=False)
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

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import design_for_spectrum
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> design_for_spectrum(f, p, convolutions=False, si=False).wins in ("fcrm", "klipper")
        True
        """
        return "klipper" if self.family == "klipper" else "fcrm"

    def comparison(self) -> dict:
        """Recommended against Klipper's pick, by Klipper's score.

        Returns
        -------
        dict
            wins, remaining_vibrations_change (percentage points, < 0: less), smoothing_ratio
            (recommended / Klipper's), score_ratio.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import design_for_spectrum
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> d = design_for_spectrum(f, p, convolutions=False, si=False)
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

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import design_for_spectrum
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> sorted(design_for_spectrum(f, p, convolutions=False, si=False).to_dict())[:4]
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
            psd (frequency_hz) and vibration (shaper, frequency_hz) [-], the largest over the
            test damping ratios.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import design_for_spectrum
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> design_for_spectrum(f, p, convolutions=False, si=False).to_xarray().vibration.shape
        (2, 200)
        """
        import xarray as xr

        f = self.frequency_hz
        sh = [self.recommended.shaper, self.klipper.recommended.shaper]
        v = np.array([np.max([s.vibration(f, z) for z in TEST_DAMPING_RATIOS], 0) for s in sh])
        return xr.Dataset(
            {"psd": ("frequency_hz", self.psd),
             "vibration": (("shaper", "frequency_hz"), v, {"units": "1"})},
            coords={"frequency_hz": ("frequency_hz", f, {"units": "Hz"}),
                    "shaper": ["recommended", "klipper"]})

    def plot(self, ax=None):
        """Plot the scored PSD with the V curves of the recommendation and of Klipper's pick.

        %(plot_ax)s

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm.shaping import design_for_spectrum
        >>> f = np.arange(0.0, 200.0, 1.0)
        >>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)
        >>> design_for_spectrum(f, p, convolutions=False, si=False).plot().get_ylabel()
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
        r[i] = remaining_many(sh.t_s[None], sh.a[None], f, p, damping_ratios)[0]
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
        sh = mk()
        return fam, KlipperFit(sh, ri, si_, float(score_of(ri, si_)), sh.max_accel(scv_mm_s))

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
